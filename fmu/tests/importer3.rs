//! The FMI 3.0 FMUs (target/fmu/fmi3, `cargo xtask fmu`) through the raw FMI 3.0 C API as
//! the `fmi` crate binds it (feature fmi3): every misuse probe of the FMI 2.0 suite
//! (tests/importer.rs) in its FMI 3.0 form, and those FMI 3.0 adds (NULL result pointers,
//! Event Mode not announced, value counts, types, Model Exchange calls, garbage states), each
//! fmi3Error with a message through the host's logMessage, never a crash; after it the
//! instance refuses to step until fmi3Reset, and then steps again. fmi3Reset reruns the same
//! bit for bit; a seeded fuzz of valid and invalid calls crashes nothing.
#![allow(clippy::unwrap_used, clippy::expect_used, unsafe_code)] // tests drive a C API

use fmi::fmi3::binding as b;
use std::ffi::{CStr, CString, c_char, c_void};
use std::path::PathBuf;
use std::sync::Mutex;
use vbs_fmu::Kind;

/// The binary of the packed FMU, unpacked into a directory of this test process (the `fmi`
/// crate's importer cannot read these modelDescriptions: fmi-schema 0.8 spells FMI 3.0's
/// BaseUnit exponents `A` and `K` as `a` and `k`, and its strict parser refuses the standard's
/// `A`).
fn binding(kind: Kind) -> b::Fmi3Binding {
    let name = kind.info().name;
    let p =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../target/fmu/fmi3/{name}.fmu"));
    assert!(
        p.exists(),
        "{} is missing: run `cargo xtask fmu` first (scripts/test.sh does)",
        p.display()
    );
    let mut zip = zip::ZipArchive::new(std::fs::File::open(&p).unwrap()).unwrap();
    let inner = format!("binaries/x86_64-linux/{name}.so");
    let mut entry = zip.by_name(&inner).expect("the FMU has its Linux binary");
    // A file of its own per load: rewriting a library another test has mapped is SIGBUS.
    static LOADS: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = LOADS.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let dir = std::env::temp_dir().join(format!("vbs-fmu3-{}-{n}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let so = dir.join(format!("{name}.so"));
    std::io::copy(&mut entry, &mut std::fs::File::create(&so).unwrap()).unwrap();
    // SAFETY: our own FMU's library; its initialisers do nothing.
    unsafe { b::Fmi3Binding::new(&so) }.expect("the FMU's binary loads")
}

fn vr(kind: Kind, name: &str) -> u32 {
    kind.variables()
        .unwrap()
        .iter()
        .position(|v| v.name == name)
        .unwrap_or_else(|| panic!("no {name}")) as u32
}

/// Messages logged, with the instance environment (a case number) they came with.
static LOG: Mutex<Vec<(usize, String)>> = Mutex::new(Vec::new());

unsafe extern "C" fn logger(
    env: b::fmi3InstanceEnvironment,
    _status: b::fmi3Status,
    category: b::fmi3String,
    message: b::fmi3String,
) {
    // SAFETY: the FMU passes NUL-terminated strings valid for the call.
    let (cat, msg) = unsafe {
        (
            CStr::from_ptr(category).to_string_lossy().into_owned(),
            CStr::from_ptr(message).to_string_lossy().into_owned(),
        )
    };
    LOG.lock()
        .unwrap()
        .push((env as usize, format!("[{cat}] {msg}")));
}

fn logged(id: usize, needle: &str) -> bool {
    LOG.lock()
        .unwrap()
        .iter()
        .any(|(i, m)| *i == id && m.contains(needle))
}

fn messages(id: usize) -> Vec<String> {
    LOG.lock()
        .unwrap()
        .iter()
        .filter(|(i, _)| *i == id)
        .map(|(_, m)| m.clone())
        .collect()
}

const OK: b::fmi3Status = b::fmi3Status_fmi3OK;
const ERR: b::fmi3Status = b::fmi3Status_fmi3Error;

/// The raw C API of one FMU.
struct Raw {
    b: b::Fmi3Binding,
    token: CString,
}

impl Raw {
    fn new(kind: Kind) -> Self {
        Self {
            b: binding(kind),
            token: CString::new(kind.guid().unwrap()).unwrap(),
        }
    }

    /// A Co-Simulation instance logging to case `id`.
    fn instantiate(&self, id: usize, event_mode: bool, early: bool) -> b::fmi3Instance {
        let name = CString::new(format!("case{id}")).unwrap();
        // SAFETY: valid strings; the logger is a static function.
        unsafe {
            self.b.fmi3InstantiateCoSimulation(
                name.as_ptr(),
                self.token.as_ptr(),
                c"/nonexistent/resources/".as_ptr(),
                false,
                true,
                event_mode,
                early,
                std::ptr::null(),
                0,
                id as *mut c_void,
                Some(logger),
                None,
            )
        }
    }

    /// Initialise from 0 s without a stop time.
    fn init(&self, c: b::fmi3Instance) -> b::fmi3Status {
        // SAFETY: c is a live instance.
        unsafe {
            self.b
                .fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0)
                .max(self.b.fmi3ExitInitializationMode(c))
        }
    }

    /// A step, its status and flags (event handling needed, early return, last successful time).
    fn step(&self, c: b::fmi3Instance, t: f64, h: f64) -> (b::fmi3Status, bool, bool, f64) {
        let (mut needed, mut terminate, mut early, mut last) = (false, false, false, f64::NAN);
        // SAFETY: c is a live instance, the pointers are to locals.
        let s = unsafe {
            self.b.fmi3DoStep(
                c,
                t,
                h,
                true,
                &mut needed,
                &mut terminate,
                &mut early,
                &mut last,
            )
        };
        assert!(!terminate, "the FMU never asks to terminate");
        (s, needed, early, last)
    }
}

/// A call that must fail on a fresh instance.
type Misuse<'a> = Box<dyn Fn(b::fmi3Instance) -> b::fmi3Status + 'a>;

#[test]
fn fmi3_misuse_is_an_error_with_a_message_never_a_crash() {
    let kind = Kind::Vehicle;
    let raw = &Raw::new(kind);
    let f = &raw.b;
    let volt = vr(kind, "fore.voltage");
    let eta = vr(kind, "fore.nozzle_efficiency");
    let floating = vr(kind, "initial_floating");
    let null = std::ptr::null_mut();
    unsafe {
        // NULL instance everywhere.
        assert_eq!(raw.step(null, 0.0, 0.1).0, ERR);
        assert_eq!(f.fmi3Terminate(null), ERR);
        assert_eq!(f.fmi3Reset(null), ERR);
        f.fmi3FreeInstance(null);

        // Instantiation refused: NULL, with a message.
        let refused = |id: usize, name: &CStr, token: &CStr, required: &[u32], needle: &str| {
            let c = f.fmi3InstantiateCoSimulation(
                name.as_ptr(),
                token.as_ptr(),
                std::ptr::null(),
                false,
                false,
                false,
                false,
                required.as_ptr(),
                required.len(),
                id as *mut c_void,
                Some(logger),
                None,
            );
            assert!(c.is_null(), "instantiation {id} accepted");
            assert!(
                logged(id, needle),
                "{id}: {:?} lacks {needle:?}",
                messages(id)
            );
        };
        refused(1000, c"bad", c"{nope}", &[], "instantiationToken");
        refused(1001, c"", &raw.token, &[], "instance name is NULL or empty");
        refused(1002, c"bad", &raw.token, &[volt], "intermediate update");
        let me = f.fmi3InstantiateModelExchange(
            c"me".as_ptr(),
            raw.token.as_ptr(),
            std::ptr::null(),
            false,
            false,
            1003 as *mut c_void,
            Some(logger),
        );
        assert!(me.is_null());
        assert!(logged(1003, "Co-Simulation only"), "{:?}", messages(1003));
        let se = f.fmi3InstantiateScheduledExecution(
            c"se".as_ptr(),
            raw.token.as_ptr(),
            std::ptr::null(),
            false,
            false,
            1004 as *mut c_void,
            Some(logger),
            None,
            None,
            None,
        );
        assert!(se.is_null());
        assert!(
            !messages(1004).is_empty(),
            "Scheduled Execution refused silently"
        );
        // With no logger at all: NULL, no crash.
        let quiet = f.fmi3InstantiateCoSimulation(
            c"quiet".as_ptr(),
            c"{nope}".as_ptr(),
            std::ptr::null(),
            false,
            false,
            false,
            false,
            std::ptr::null(),
            0,
            null,
            None,
            None,
        );
        assert!(quiet.is_null());

        let init = |c| raw.init(c);
        let step = |c, t, h| raw.step(c, t, h).0;
        let cases: Vec<(&str, Misuse)> = vec![
            // The FMI 2.0 suite's probes, in FMI 3.0 form.
            (
                "not allowed in state Instantiated",
                Box::new(|c| step(c, 0.0, 0.1)),
            ),
            (
                "NULL",
                Box::new(|c| f.fmi3SetFloat64(c, std::ptr::null(), 1, [1.0].as_ptr(), 1)),
            ),
            (
                "unknown value reference 100000",
                Box::new(|c| f.fmi3SetFloat64(c, [100_000u32].as_ptr(), 1, [1.0].as_ptr(), 1)),
            ),
            (
                "out of range",
                Box::new(move |c| f.fmi3SetFloat64(c, [eta].as_ptr(), 1, [1.5].as_ptr(), 1)),
            ),
            (
                "not a finite number",
                Box::new(move |c| f.fmi3SetFloat64(c, [eta].as_ptr(), 1, [f64::NAN].as_ptr(), 1)),
            ),
            (
                "fixed parameter",
                Box::new(move |c| {
                    init(c);
                    f.fmi3SetFloat64(c, [eta].as_ptr(), 1, [0.5].as_ptr(), 1)
                }),
            ),
            (
                "communicationStepSize 0",
                Box::new(|c| {
                    init(c);
                    step(c, 0.0, 0.0)
                }),
            ),
            (
                "communicationStepSize -1",
                Box::new(|c| {
                    init(c);
                    step(c, 0.0, -1.0)
                }),
            ),
            (
                "differs from the FMU's time",
                Box::new(|c| {
                    init(c);
                    step(c, 5.0, 0.1)
                }),
            ),
            (
                "out of range (allowed: >= 0)",
                Box::new(move |c| f.fmi3SetFloat64(c, [volt].as_ptr(), 1, [-1.0].as_ptr(), 1)),
            ),
            (
                "not allowed in state InitializationMode",
                Box::new(|c| {
                    f.fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0);
                    step(c, 0.0, 0.1)
                }),
            ),
            (
                "unknown log category",
                Box::new(|c| {
                    let cats: [*const c_char; 1] = [c"logNonsense".as_ptr()];
                    f.fmi3SetDebugLogging(c, true, 1, cats.as_ptr())
                }),
            ),
            (
                "FMUState is NULL",
                Box::new(|c| f.fmi3GetFMUState(c, std::ptr::null_mut())),
            ),
            (
                "passes the stopTime",
                Box::new(|c| {
                    f.fmi3EnterInitializationMode(c, false, 0.0, 0.0, true, 1.0);
                    f.fmi3ExitInitializationMode(c);
                    step(c, 0.0, 2.0)
                }),
            ),
            (
                "not provided",
                Box::new(|c| {
                    init(c);
                    f.fmi3GetDirectionalDerivative(
                        c,
                        std::ptr::null(),
                        0,
                        std::ptr::null(),
                        0,
                        std::ptr::null(),
                        0,
                        std::ptr::null_mut(),
                        0,
                    )
                }),
            ),
            // FMI 3.0's own.
            (
                "is NULL",
                Box::new(|c| {
                    init(c);
                    let (mut a, mut t, mut e) = (false, false, false);
                    f.fmi3DoStep(
                        c,
                        0.0,
                        0.1,
                        true,
                        &mut a,
                        &mut t,
                        &mut e,
                        std::ptr::null_mut(),
                    )
                }),
            ),
            (
                "Event Mode",
                Box::new(|c| {
                    init(c);
                    f.fmi3EnterEventMode(c)
                }),
            ),
            (
                "nValues = 2 for 1 value references",
                Box::new(move |c| f.fmi3SetFloat64(c, [volt].as_ptr(), 1, [1.0, 2.0].as_ptr(), 2)),
            ),
            (
                "Boolean",
                Box::new(move |c| f.fmi3SetFloat64(c, [floating].as_ptr(), 1, [1.0].as_ptr(), 1)),
            ),
            (
                "Float64",
                Box::new(move |c| f.fmi3SetInt32(c, [volt].as_ptr(), 1, [1].as_ptr(), 1)),
            ),
            (
                "Co-Simulation only",
                Box::new(|c| {
                    init(c);
                    let mut n = 0usize;
                    f.fmi3GetNumberOfContinuousStates(c, &mut n)
                }),
            ),
            (
                "refused",
                Box::new(|c| {
                    init(c);
                    let mut s: b::fmi3FMUState = std::ptr::null_mut();
                    f.fmi3DeserializeFMUState(c, [7u8; 10].as_ptr(), 10, &mut s)
                }),
            ),
            (
                "no variables of this type",
                Box::new(|c| f.fmi3GetClock(c, [volt].as_ptr(), 1, [false].as_mut_ptr())),
            ),
        ];
        for (k, (needle, probe)) in cases.iter().enumerate() {
            let c = raw.instantiate(k, false, false);
            assert!(!c.is_null(), "case {k}: instantiates");
            assert_eq!(probe(c), ERR, "case {k}: expected fmi3Error ({needle})");
            assert!(
                logged(k, needle),
                "case {k}: no message containing {needle:?} in {:?}",
                messages(k)
            );
            // After an error the instance steps no more; fmi3Reset recovers it.
            assert_eq!(
                raw.step(c, 0.0, 0.1).0,
                ERR,
                "case {k}: stepped after an error"
            );
            assert_eq!(f.fmi3Reset(c), OK, "case {k}");
            assert_eq!(raw.init(c), OK, "case {k}");
            assert_eq!(
                raw.step(c, 0.0, 0.1).0,
                OK,
                "case {k}: usable after fmi3Reset"
            );
            f.fmi3FreeInstance(c);
        }
        // NULL arrays with n = 0 read nothing; Terminate then FreeInstance, or FreeInstance alone.
        let c = raw.instantiate(2000, false, false);
        assert_eq!(raw.init(c), OK);
        assert_eq!(
            f.fmi3GetFloat64(c, std::ptr::null(), 0, std::ptr::null_mut(), 0),
            OK
        );
        assert_eq!(f.fmi3Terminate(c), OK);
        f.fmi3FreeInstance(c);
        let c = raw.instantiate(2001, false, false);
        f.fmi3FreeInstance(c);
    }
}

/// fmi3Reset puts a stepped instance back to its instantiation: the same run again is the
/// same bit for bit, with early return and Event Mode (the announced flags survive Reset).
#[test]
fn fmi3_reset_runs_the_same_again_bit_for_bit() {
    let kind = Kind::Vehicle;
    let raw = Raw::new(kind);
    let outs: Vec<u32> = kind
        .variables()
        .unwrap()
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == vbs_fmu::vars::Causality::Output)
        .filter(|(_, v)| v.ty == vbs_fmu::vars::Type::Real)
        .map(|(i, _)| i as u32)
        .collect();
    let c = raw.instantiate(3000, true, true);
    assert!(!c.is_null());
    let run = || -> (Vec<u64>, usize) {
        assert_eq!(raw.init(c), OK);
        let (mut a, mut t, mut n, mut v, mut d, mut e) = (false, false, false, false, false, 0.0);
        // SAFETY: c is live; pointers to locals.
        unsafe {
            // Initialisation ends in Event Mode when the importer uses it.
            assert_eq!(
                raw.b
                    .fmi3UpdateDiscreteStates(c, &mut a, &mut t, &mut n, &mut v, &mut d, &mut e),
                OK
            );
            assert_eq!(raw.b.fmi3EnterStepMode(c), OK);
            assert_eq!(
                raw.b.fmi3SetFloat64(
                    c,
                    [vr(kind, "fore.voltage")].as_ptr(),
                    1,
                    [18.0].as_ptr(),
                    1
                ),
                OK
            );
        }
        let (mut time, mut early) = (0.0, 0);
        for k in 1..=35 {
            let target = f64::from(k);
            while time < target {
                let (s, needed, returned, last) = raw.step(c, time, target - time);
                assert_eq!(s, OK);
                if returned {
                    assert!(needed, "early return in Event Mode asks for event handling");
                    early += 1;
                    time = last;
                    // SAFETY: as above.
                    unsafe {
                        assert_eq!(raw.b.fmi3EnterEventMode(c), OK);
                        assert_eq!(
                            raw.b.fmi3UpdateDiscreteStates(
                                c, &mut a, &mut t, &mut n, &mut v, &mut d, &mut e
                            ),
                            OK
                        );
                        assert_eq!(raw.b.fmi3EnterStepMode(c), OK);
                    }
                } else {
                    time = target;
                }
            }
        }
        let mut y = vec![0.0; outs.len()];
        // SAFETY: as above, sizes match.
        let s = unsafe {
            raw.b
                .fmi3GetFloat64(c, outs.as_ptr(), outs.len(), y.as_mut_ptr(), y.len())
        };
        assert_eq!(s, OK);
        (y.iter().map(|x| x.to_bits()).collect(), early)
    };
    let (first, early) = run();
    assert!(
        early >= 1,
        "the fore pump at 18 V stalls within 35 s (29.16 s)"
    );
    // SAFETY: c is live.
    assert_eq!(unsafe { raw.b.fmi3Reset(c) }, OK);
    let (again, early_again) = run();
    assert_eq!(first, again, "the run after fmi3Reset differs");
    assert_eq!(early, early_again);
    // SAFETY: c is live, freed once.
    unsafe { raw.b.fmi3FreeInstance(c) };
}

/// A seeded random walk through the FMI 3.0 API, valid and invalid calls mixed (50 000 per
/// FMU, 4 s; `VBS_FUZZ_CALLS` for more), instances with and without early return and Event Mode:
/// every status a valid fmi3Status, every Float64 got finite, an early return inside its step,
/// and nothing crashes.
#[test]
fn fmi3_fuzz_50k_calls_per_fmu() {
    let n_calls: usize = std::env::var("VBS_FUZZ_CALLS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(50_000);
    for kind in Kind::ALL {
        let raw = Raw::new(kind);
        let f = &raw.b;
        let vars = kind.variables().unwrap();
        let nv = vars.len() as u32;
        let time_vr = vr(kind, "time");
        let mut seed = 0x9e37_79b9_7f4a_7c15_u64 ^ u64::from(kind.code());
        let mut rnd = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        let id = 5000 + kind.code() as usize;
        let mut c = raw.instantiate(id, false, false);
        let mut t = 0.0_f64;
        let mut states: Vec<b::fmi3FMUState> = Vec::new();
        let (mut ok, mut errors, mut early) = (0usize, 0usize, 0usize);
        let (mut n1, mut n2, mut n3, mut n4, mut n5, mut te) =
            (false, false, false, false, false, 0.0);
        for _ in 0..n_calls {
            let r = rnd();
            let vr = (r >> 8) as u32 % (nv + 3);
            let x = match (r >> 20) % 6 {
                0 => 0.0,
                1 => f64::NAN,
                2 => -1.0,
                3 => ((r >> 30) % 1000) as f64 * 1e-3,
                4 => 1e300,
                _ => vars.get(vr as usize).and_then(|v| v.start).unwrap_or(0.5),
            };
            // SAFETY: c is a live instance; arrays and pointers valid for the calls.
            let status = unsafe {
                match r % 22 {
                    0 => f.fmi3EnterInitializationMode(c, r >> 5 & 1 == 1, 1e-6, 0.0, false, 0.0),
                    1 => f.fmi3ExitInitializationMode(c),
                    2..=5 => {
                        let h = [0.001, 0.01, 0.1, 0.5, 5.0, -0.1, 0.0][(r >> 40) as usize % 7];
                        let (s, _, returned, last) = raw.step(c, t, h);
                        if s == OK {
                            if returned {
                                assert!(
                                    t < last && last < t + h,
                                    "{kind:?}: {last} outside {t}+{h}"
                                );
                                early += 1;
                                t = last;
                            } else {
                                t += h;
                            }
                        }
                        s
                    }
                    6 | 7 => f.fmi3SetFloat64(c, [vr].as_ptr(), 1, [x].as_ptr(), 1),
                    8 | 9 => {
                        let mut v = [0.0];
                        let s = f.fmi3GetFloat64(c, [vr].as_ptr(), 1, v.as_mut_ptr(), 1);
                        if s == OK {
                            assert!(v[0].is_finite(), "{kind:?}: vr {vr} = {}", v[0]);
                        }
                        s
                    }
                    10 => {
                        let mut v = [false];
                        f.fmi3GetBoolean(c, [vr].as_ptr(), 1, v.as_mut_ptr(), 1)
                    }
                    11 => f.fmi3SetBoolean(c, [vr].as_ptr(), 1, [true].as_ptr(), 1),
                    12 => {
                        let v = [(r >> 44) as i32 % 3];
                        f.fmi3SetInt32(c, [vr].as_ptr(), 1, v.as_ptr(), 1)
                    }
                    13 => {
                        let mut s = std::ptr::null_mut();
                        let st = f.fmi3GetFMUState(c, &mut s);
                        if st == OK {
                            states.push(s);
                        }
                        st
                    }
                    14 => match states.last() {
                        Some(&s) => {
                            let st = f.fmi3SetFMUState(c, s);
                            let mut v = [0.0];
                            if st == OK
                                && f.fmi3GetFloat64(c, [time_vr].as_ptr(), 1, v.as_mut_ptr(), 1)
                                    == OK
                            {
                                t = v[0];
                            }
                            st
                        }
                        None => f.fmi3GetFloat64(c, std::ptr::null(), 1, std::ptr::null_mut(), 1),
                    },
                    15 => match states.pop() {
                        Some(mut s) => f.fmi3FreeFMUState(c, &mut s),
                        None => f.fmi3Terminate(c),
                    },
                    16 => {
                        t = 0.0;
                        f.fmi3Reset(c)
                    }
                    17 => match states.last() {
                        Some(&s) => {
                            let mut size = 0usize;
                            let st = f.fmi3SerializedFMUStateSize(c, s, &mut size);
                            if st == OK {
                                let mut buf = vec![0u8; size];
                                f.fmi3SerializeFMUState(c, s, buf.as_mut_ptr(), size);
                                let cut = (r >> 33) as usize % (size + 1);
                                let mut out = std::ptr::null_mut();
                                let d = f.fmi3DeserializeFMUState(c, buf.as_ptr(), cut, &mut out);
                                if d == OK {
                                    states.push(out);
                                }
                                d
                            } else {
                                st
                            }
                        }
                        None => f.fmi3EnterEventMode(c),
                    },
                    18 => f.fmi3EnterEventMode(c),
                    19 => {
                        let s = f.fmi3UpdateDiscreteStates(
                            c, &mut n1, &mut n2, &mut n3, &mut n4, &mut n5, &mut te,
                        );
                        f.fmi3EnterStepMode(c).max(s)
                    }
                    20 => f.fmi3Terminate(c),
                    _ => {
                        // Now and then a fresh instance, early return and Event Mode drawn.
                        for mut s in states.drain(..) {
                            f.fmi3FreeFMUState(c, &mut s);
                        }
                        f.fmi3FreeInstance(c);
                        c = raw.instantiate(id, r >> 45 & 1 == 1, r >> 46 & 1 == 1);
                        assert!(!c.is_null());
                        t = 0.0;
                        OK
                    }
                }
            };
            assert!((0..=4).contains(&status), "{kind:?}: status {status}");
            if status == OK {
                ok += 1;
            } else {
                errors += 1;
            }
        }
        // SAFETY: live instance and its states.
        unsafe {
            for mut s in states.drain(..) {
                f.fmi3FreeFMUState(c, &mut s);
            }
            f.fmi3FreeInstance(c);
        }
        LOG.lock().unwrap().retain(|(i, _)| *i != id);
        assert!(
            ok > n_calls / 10 && errors > n_calls / 10,
            "{kind:?}: a mix of valid and invalid calls ({ok} ok, {errors} errors)"
        );
        eprintln!("{kind:?}: {n_calls} calls, {ok} ok, {errors} errors, {early} early returns");
    }
}
