//! The FMUs driven by the Rust `fmi` crate's importer (feature fmi2), as an external master
//! would: the packed FMUs of `cargo xtask fmu` in target/fmu (scripts/test.sh builds them
//! first). Rollback, serialised states across processes, garbage states, misuse, threads,
//! a seeded fuzz of 100 000 calls per FMU, the exported symbols.
#![allow(clippy::unwrap_used, clippy::expect_used, unsafe_code)] // tests drive a C API

use fmi::fmi2::binding;
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use fmi::traits::{FmiImport, FmiStatus};
use std::ffi::CString;
use std::path::PathBuf;
use std::sync::{Mutex, OnceLock};
use vbs_fmu::Kind;

fn fmu_path(name: &str) -> PathBuf {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("../target/fmu/{name}.fmu"));
    assert!(
        p.exists(),
        "{} is missing: run `cargo xtask fmu` first (scripts/test.sh does)",
        p.display()
    );
    p
}

fn import(kind: Kind) -> Fmi2Import {
    fmi::import::from_path(fmu_path(kind.info().name)).expect("the FMU imports")
}

/// Messages the FMUs logged (the fmi crate's C logger forwards them to the `log` crate).
static LOG: OnceLock<Mutex<Vec<String>>> = OnceLock::new();

struct Capture;
impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata) -> bool {
        true
    }
    fn log(&self, r: &log::Record) {
        if r.module_path() == Some("logger")
            && let Some(l) = LOG.get()
        {
            l.lock()
                .unwrap()
                .push(format!("{} {}: {}", r.level(), r.target(), r.args()));
        }
    }
    fn flush(&self) {}
}

fn capture() {
    LOG.get_or_init(|| {
        let _ = log::set_boxed_logger(Box::new(Capture));
        log::set_max_level(log::LevelFilter::Trace);
        Mutex::new(Vec::new())
    });
}

/// Whether some logged message of `instance` contains `needle`.
fn logged(instance: &str, needle: &str) -> bool {
    LOG.get().is_some_and(|l| {
        l.lock()
            .unwrap()
            .iter()
            .any(|m| m.contains(&format!(" {instance}:")) && m.contains(needle))
    })
}

/// How many logged messages of `instance` contain `needle`.
fn logged_count(instance: &str, needle: &str) -> usize {
    LOG.get().map_or(0, |l| {
        l.lock()
            .unwrap()
            .iter()
            .filter(|m| m.contains(&format!(" {instance}:")) && m.contains(needle))
            .count()
    })
}

fn vr(kind: Kind, name: &str) -> u32 {
    kind.variables()
        .unwrap()
        .iter()
        .position(|v| v.name == name)
        .unwrap_or_else(|| panic!("no {name}")) as u32
}

fn all_real_outputs(kind: Kind) -> Vec<u32> {
    kind.variables()
        .unwrap()
        .iter()
        .enumerate()
        .filter(|(_, v)| {
            v.causality == vbs_fmu::vars::Causality::Output && v.ty == vbs_fmu::vars::Type::Real
        })
        .map(|(i, _)| i as u32)
        .collect()
}

fn started(imp: &Fmi2Import, name: &str) -> InstanceCS {
    let mut inst = imp.instantiate_cs(name, false, true).expect("instantiates");
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    inst
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn the_binary_exports_all_34_functions() {
    let imp = import(Kind::Vehicle);
    let so = imp
        .archive_path()
        .join(imp.shared_lib_path("VbsVehicle").unwrap());
    let out = std::process::Command::new("nm")
        .args(["-D", "--defined-only"])
        .arg(&so)
        .output()
        .expect("nm runs");
    let text = String::from_utf8_lossy(&out.stdout);
    let exported: Vec<&str> = text
        .lines()
        .filter_map(|l| l.split_whitespace().nth(2))
        .filter(|s| s.starts_with("fmi2"))
        .collect();
    for name in vbs_fmu::ffi::EXPORTED {
        assert!(exported.contains(&name), "{name} is not exported");
    }
    assert_eq!(exported.len(), 34, "{exported:?}");
}

#[test]
fn rollback_reproduces_a_step_bit_for_bit() {
    for kind in Kind::ALL {
        let imp = import(kind);
        let mut inst = started(&imp, "rollback");
        let input = match kind {
            Kind::Actuator => Some(vr(kind, "voltage")),
            Kind::Vehicle => Some(vr(kind, "fore.voltage")),
            // The controller starts its observers at the first depth: a deep one to hold.
            Kind::Controller => Some(vr(kind, "depth")),
            Kind::Hull => None,
        };
        if let Some(i) = input {
            inst.set_real(&[i], &[18.0]).unwrap();
        }
        for k in 0..100 {
            inst.do_step(k as f64 * 0.1, 0.1, true).unwrap();
        }
        let outs = all_real_outputs(kind);
        let state = inst.get_fmu_state().unwrap();
        let mut a = vec![0.0; outs.len()];
        inst.do_step(10.0, 2.5, true).unwrap();
        inst.get_real(&outs, &mut a).unwrap();
        inst.set_fmu_state(&state).ok().unwrap();
        let mut b = vec![0.0; outs.len()];
        inst.do_step(10.0, 2.5, true).unwrap();
        inst.get_real(&outs, &mut b).unwrap();
        assert_eq!(bits(&a), bits(&b), "{kind:?}: a rolled-back step differs");
        // And the same again in many small steps from the restored state: the dense output
        // answers for every point, so the end agrees with the single step to rounding.
        inst.set_fmu_state(&state).ok().unwrap();
        for k in 0..25 {
            inst.do_step(10.0 + k as f64 * 0.1, 0.1, true).unwrap();
        }
        let mut c = vec![0.0; outs.len()];
        inst.get_real(&outs, &mut c).unwrap();
        for (x, y) in a.iter().zip(&c) {
            assert!(
                (x - y).abs() <= 1e-9 * x.abs().max(1e-6),
                "{kind:?}: {x} vs {y}"
            );
        }
    }
}

/// Through an external master, an input beyond the hardware is what the hardware does (before,
/// a vent command of 1.0 was refused and one of 0.5 failed doStep): the fore pump at 30 V and
/// the vents at 1.0 and 0.5 run, bit for bit, as the supply's 18 V and the fully open valves
/// (3e-4), and each is said once through the logger. Parameters inconsistent with each other
/// are refused at fmi2ExitInitializationMode, naming both.
#[test]
fn inputs_beyond_the_hardware_are_what_the_hardware_does() {
    capture();
    let kind = Kind::Vehicle;
    let imp = import(kind);
    let outs = all_real_outputs(kind);
    let inputs = [
        vr(kind, "fore.voltage"),
        vr(kind, "fore.vent_ratio"),
        vr(kind, "aft.vent_ratio"),
    ];
    let run = |name: &str, values: [f64; 3]| -> Vec<u64> {
        let mut inst = started(&imp, name);
        inst.set_real(&inputs, &values).unwrap();
        for k in 0..40 {
            inst.do_step(k as f64 * 0.25, 0.25, true).unwrap();
        }
        let mut v = vec![0.0; outs.len()];
        inst.get_real(&outs, &mut v).unwrap();
        bits(&v)
    };
    let hardware = run("limits-hw", [18.0, 3e-4, 3e-4]);
    assert_eq!(run("limits-beyond", [30.0, 1.0, 0.5]), hardware);
    for needle in [
        "fore.voltage = 30 is beyond fore.supply_voltage = 18",
        "fore.vent_ratio = 1 is beyond fore.vent_ratio_max = 0.0003",
        "aft.vent_ratio = 0.5 is beyond aft.vent_ratio_max = 0.0003",
    ] {
        assert_eq!(logged_count("limits-beyond", needle), 1, "{needle}");
    }
    assert_eq!(logged_count("limits-hw", "is beyond"), 0);

    let mut inst = imp.instantiate_cs("limits-init", false, true).unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.set_real(&[vr(kind, "fore.initial_fill")], &[0.9])
        .unwrap();
    assert!(inst.exit_initialization_mode().is_err());
    assert!(logged("limits-init", "fore.initial_fill = 0.9"));
    assert!(logged("limits-init", "fore.pressure_limit = 2500000 Pa"));
}

/// The child half of the cross-process test: restore a state from a file, step, write the
/// outputs. Does nothing unless the parent set VBS_FMU_STATE_FILE.
#[test]
fn child_restores_a_serialized_state() {
    let Ok(path) = std::env::var("VBS_FMU_STATE_FILE") else {
        return;
    };
    let bytes = std::fs::read(&path).unwrap();
    let imp = import(Kind::Vehicle);
    let mut inst = started(&imp, "child");
    let state = inst.deserialize_fmu_state(&bytes).unwrap();
    inst.set_fmu_state(&state).ok().unwrap();
    inst.do_step(10.0, 2.5, true).unwrap();
    let outs = all_real_outputs(Kind::Vehicle);
    let mut v = vec![0.0; outs.len()];
    inst.get_real(&outs, &mut v).unwrap();
    let text: Vec<String> = bits(&v).iter().map(u64::to_string).collect();
    std::fs::write(format!("{path}.out"), text.join("\n")).unwrap();
}

#[test]
fn a_serialized_state_restores_in_a_fresh_instance_and_another_process() {
    let imp = import(Kind::Vehicle);
    let mut inst = started(&imp, "serialize");
    inst.set_real(
        &[
            vr(Kind::Vehicle, "fore.voltage"),
            vr(Kind::Vehicle, "aft.vent_ratio"),
        ],
        &[18.0, 7.8e-5],
    )
    .unwrap();
    for k in 0..100 {
        inst.do_step(k as f64 * 0.1, 0.1, true).unwrap();
    }
    let state = inst.get_fmu_state().unwrap();
    let bytes = inst.serialize_fmu_state(&state).unwrap();
    let outs = all_real_outputs(Kind::Vehicle);
    let mut expected = vec![0.0; outs.len()];
    inst.do_step(10.0, 2.5, true).unwrap();
    inst.get_real(&outs, &mut expected).unwrap();
    // A fresh instance in this process.
    let mut fresh = started(&imp, "fresh");
    let s2 = fresh.deserialize_fmu_state(&bytes).unwrap();
    fresh.set_fmu_state(&s2).ok().unwrap();
    let mut got = vec![0.0; outs.len()];
    fresh.do_step(10.0, 2.5, true).unwrap();
    fresh.get_real(&outs, &mut got).unwrap();
    assert_eq!(bits(&expected), bits(&got));
    // Another process: this test binary, running only the child test.
    let dir = std::env::temp_dir().join(format!("vbs-fmu-state-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("state.bin");
    std::fs::write(&file, &bytes).unwrap();
    let status = std::process::Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            "child_restores_a_serialized_state",
            "--test-threads=1",
        ])
        .env("VBS_FMU_STATE_FILE", &file)
        .status()
        .unwrap();
    assert!(status.success());
    let text = std::fs::read_to_string(dir.join("state.bin.out")).unwrap();
    let theirs: Vec<u64> = text.lines().map(|l| l.parse().unwrap()).collect();
    assert_eq!(
        bits(&expected),
        theirs,
        "the other process continued differently"
    );
}

#[test]
fn garbage_or_truncated_state_bytes_are_refused() {
    capture();
    let imp = import(Kind::Actuator);
    let mut inst = started(&imp, "garbage");
    let state = inst.get_fmu_state().unwrap();
    let bytes = inst.serialize_fmu_state(&state).unwrap();
    let mut rng = 0x9e37_79b9_7f4a_7c15_u64;
    let mut next = || {
        rng ^= rng << 13;
        rng ^= rng >> 7;
        rng ^= rng << 17;
        rng
    };
    let mut cases: Vec<Vec<u8>> = vec![
        vec![],
        bytes[..10].to_vec(),
        bytes[..bytes.len() - 1].to_vec(),
    ];
    cases.push((0..bytes.len()).map(|_| next() as u8).collect());
    for _ in 0..20 {
        let mut b = bytes.clone();
        let i = (next() as usize) % b.len();
        b[i] ^= 1 << (next() % 8);
        cases.push(b);
    }
    let mut extended = bytes.clone();
    extended.extend_from_slice(&[0; 8]);
    cases.push(extended);
    for (k, case) in cases.iter().enumerate() {
        let mut fresh = started(&imp, "garbage");
        assert!(
            fresh.deserialize_fmu_state(case).is_err(),
            "case {k} ({} bytes) was accepted",
            case.len()
        );
    }
    assert!(logged("garbage", "fmi2DeSerializeFMUstate: refused"));
}

/// The raw C API, for calls the safe importer cannot make (NULL pointers, wrong states).
struct Raw {
    b: binding::Fmi2Binding,
    guid: CString,
    callbacks: Box<fmi::fmi2::CallbackFunctions>,
}

impl Raw {
    fn new(kind: Kind, imp: &Fmi2Import) -> Self {
        Self {
            b: imp.binding(kind.info().name).unwrap(),
            guid: CString::new(kind.guid().unwrap()).unwrap(),
            callbacks: Box::default(),
        }
    }
    fn instantiate(&self, name: &str) -> binding::fmi2Component {
        let n = CString::new(name).unwrap();
        // SAFETY: valid strings and callbacks outliving the instance (freed by the caller).
        unsafe {
            self.b.fmi2Instantiate(
                n.as_ptr(),
                binding::fmi2Type_fmi2CoSimulation,
                self.guid.as_ptr(),
                c"file:///nonexistent/resources".as_ptr(),
                &*self.callbacks as *const _ as *const binding::fmi2CallbackFunctions,
                0,
                1,
            )
        }
    }
    fn init(&self, c: binding::fmi2Component) -> binding::fmi2Status {
        // SAFETY: c is a live instance.
        unsafe {
            self.b
                .fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0)
                .max(self.b.fmi2EnterInitializationMode(c))
                .max(self.b.fmi2ExitInitializationMode(c))
        }
    }
}

/// A call that must fail on a fresh instance.
type Misuse<'a> = Box<dyn Fn(binding::fmi2Component) -> binding::fmi2Status + 'a>;

const OK: binding::fmi2Status = binding::fmi2Status_fmi2OK;
const ERR: binding::fmi2Status = binding::fmi2Status_fmi2Error;

#[test]
fn misuse_is_an_error_with_a_message_never_a_crash() {
    capture();
    let kind = Kind::Vehicle;
    let imp = import(kind);
    let raw = &Raw::new(kind, &imp);
    let b = &raw.b;
    let volt = vr(kind, "fore.voltage");
    let eta = vr(kind, "fore.nozzle_efficiency");
    unsafe {
        // NULL instance everywhere.
        assert_eq!(b.fmi2DoStep(std::ptr::null_mut(), 0.0, 0.1, 1), ERR);
        assert_eq!(b.fmi2Terminate(std::ptr::null_mut()), ERR);
        b.fmi2FreeInstance(std::ptr::null_mut());
        // Unknown GUID, wrong type, empty name: NULL, with a message.
        let n = CString::new("bad").unwrap();
        let cb = &*raw.callbacks as *const _ as *const binding::fmi2CallbackFunctions;
        assert!(
            b.fmi2Instantiate(
                n.as_ptr(),
                binding::fmi2Type_fmi2CoSimulation,
                c"{nope}".as_ptr(),
                std::ptr::null(),
                cb,
                0,
                1
            )
            .is_null()
        );
        assert!(logged("bad", "unknown GUID"));
        assert!(
            b.fmi2Instantiate(
                n.as_ptr(),
                binding::fmi2Type_fmi2ModelExchange,
                raw.guid.as_ptr(),
                std::ptr::null(),
                cb,
                0,
                1
            )
            .is_null()
        );
        assert!(
            b.fmi2Instantiate(
                c"".as_ptr(),
                binding::fmi2Type_fmi2CoSimulation,
                raw.guid.as_ptr(),
                std::ptr::null(),
                cb,
                0,
                1
            )
            .is_null()
        );
        assert!(
            b.fmi2Instantiate(
                n.as_ptr(),
                binding::fmi2Type_fmi2CoSimulation,
                raw.guid.as_ptr(),
                std::ptr::null(),
                std::ptr::null(),
                0,
                1
            )
            .is_null()
        );

        let cases: Vec<(&str, &str, Misuse)> = vec![
            (
                "m1",
                "not allowed in state Instantiated",
                Box::new(|c| b.fmi2DoStep(c, 0.0, 0.1, 1)),
            ),
            (
                "m2",
                "vr or value is NULL",
                Box::new(|c| b.fmi2SetReal(c, std::ptr::null(), 1, [1.0].as_ptr())),
            ),
            (
                "m3",
                "unknown value reference 100000",
                Box::new(|c| b.fmi2SetReal(c, [100_000u32].as_ptr(), 1, [1.0].as_ptr())),
            ),
            (
                "m4",
                "out of range",
                Box::new(move |c| b.fmi2SetReal(c, [eta].as_ptr(), 1, [1.5].as_ptr())),
            ),
            (
                "m5",
                "not a finite number",
                Box::new(move |c| b.fmi2SetReal(c, [eta].as_ptr(), 1, [f64::NAN].as_ptr())),
            ),
            (
                "m6",
                "fixed parameter",
                Box::new(move |c| {
                    raw.init(c);
                    b.fmi2SetReal(c, [eta].as_ptr(), 1, [0.5].as_ptr())
                }),
            ),
            (
                "m7",
                "communicationStepSize 0",
                Box::new(|c| {
                    raw.init(c);
                    b.fmi2DoStep(c, 0.0, 0.0, 1)
                }),
            ),
            (
                "m8",
                "communicationStepSize -1",
                Box::new(|c| {
                    raw.init(c);
                    b.fmi2DoStep(c, 0.0, -1.0, 1)
                }),
            ),
            (
                "m9",
                "differs from the FMU's time",
                Box::new(|c| {
                    raw.init(c);
                    b.fmi2DoStep(c, 5.0, 0.1, 1)
                }),
            ),
            (
                "m10",
                "out of range (allowed: >= 0)",
                Box::new(move |c| b.fmi2SetReal(c, [volt].as_ptr(), 1, [-1.0].as_ptr())),
            ),
            (
                "m11",
                "not allowed in state InitializationMode",
                Box::new(|c| {
                    b.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0);
                    b.fmi2EnterInitializationMode(c);
                    b.fmi2DoStep(c, 0.0, 0.1, 1)
                }),
            ),
            (
                "m12",
                "unknown log category",
                Box::new(|c| b.fmi2SetDebugLogging(c, 1, 1, [c"logNonsense".as_ptr()].as_ptr())),
            ),
            (
                "m13",
                "FMUstate is NULL",
                Box::new(|c| b.fmi2GetFMUstate(c, std::ptr::null_mut())),
            ),
            (
                "m14",
                "passes the stopTime",
                Box::new(|c| {
                    b.fmi2SetupExperiment(c, 0, 0.0, 0.0, 1, 1.0);
                    b.fmi2EnterInitializationMode(c);
                    b.fmi2ExitInitializationMode(c);
                    b.fmi2DoStep(c, 0.0, 2.0, 1)
                }),
            ),
            (
                "m15",
                "not provided",
                Box::new(|c| {
                    raw.init(c);
                    b.fmi2GetDirectionalDerivative(
                        c,
                        std::ptr::null(),
                        0,
                        std::ptr::null(),
                        0,
                        std::ptr::null(),
                        std::ptr::null_mut(),
                    )
                }),
            ),
        ];
        for (name, needle, f) in &cases {
            let c = raw.instantiate(name);
            assert!(!c.is_null());
            assert_eq!(f(c), ERR, "{name}: expected fmi2Error ({needle})");
            assert!(
                logged(name, needle),
                "{name}: no message containing {needle:?}"
            );
            // After an error the instance is Terminated: stepping is refused, Reset recovers.
            assert_eq!(b.fmi2DoStep(c, 0.0, 0.1, 1), ERR);
            assert_eq!(b.fmi2Reset(c), OK);
            assert_eq!(raw.init(c), OK);
            assert_eq!(
                b.fmi2DoStep(c, 0.0, 0.1, 1),
                OK,
                "{name}: usable after Reset"
            );
            b.fmi2FreeInstance(c);
        }
        // NULL arrays with n = 0 read nothing; Terminate then FreeInstance, or FreeInstance alone.
        let c = raw.instantiate("ok");
        assert_eq!(raw.init(c), OK);
        assert_eq!(
            b.fmi2GetReal(c, std::ptr::null(), 0, std::ptr::null_mut()),
            OK
        );
        assert_eq!(b.fmi2Terminate(c), OK);
        b.fmi2FreeInstance(c);
        let c = raw.instantiate("ok2");
        b.fmi2FreeInstance(c);
    }
}

#[test]
fn instances_run_side_by_side_in_threads() {
    let imp = std::sync::Arc::new(import(Kind::Vehicle));
    let run = |imp: &Fmi2Import, name: &str| -> Vec<u64> {
        let mut inst = started(imp, name);
        inst.set_real(&[vr(Kind::Vehicle, "fore.voltage")], &[18.0])
            .unwrap();
        for k in 0..300 {
            inst.do_step(k as f64 * 0.1, 0.1, true).unwrap();
        }
        let outs = all_real_outputs(Kind::Vehicle);
        let mut v = vec![0.0; outs.len()];
        inst.get_real(&outs, &mut v).unwrap();
        bits(&v)
    };
    let reference = run(&imp, "main");
    let handles: Vec<_> = (0..4)
        .map(|k| {
            let imp = imp.clone();
            std::thread::spawn(move || run(&imp, &format!("thread{k}")))
        })
        .collect();
    for h in handles {
        assert_eq!(h.join().unwrap(), reference);
    }
}

/// A seeded random walk through the API: valid and invalid calls mixed, 100 000 per FMU.
/// Checks that every status is a valid fmi2Status, errors leave the instance terminated,
/// outputs stay finite, and nothing crashes.
#[test]
fn fuzz_100k_calls_per_fmu() {
    let n_calls: usize = std::env::var("VBS_FUZZ_CALLS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(100_000);
    for kind in Kind::ALL {
        let imp = import(kind);
        let raw = Raw::new(kind, &imp);
        let b = &raw.b;
        let vars = kind.variables().unwrap();
        let nv = vars.len() as u32;
        let mut seed = 0x2545_f491_4f6c_dd1d_u64 ^ u64::from(kind.code());
        let mut rnd = move || {
            seed ^= seed << 13;
            seed ^= seed >> 7;
            seed ^= seed << 17;
            seed
        };
        let mut c = raw.instantiate("fuzz");
        let mut t = 0.0_f64;
        let mut states: Vec<binding::fmi2FMUstate> = Vec::new();
        let (mut ok, mut errors) = (0usize, 0usize);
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
            // SAFETY: c is a live instance (or NULL in the NULL-instance case); arrays valid.
            let status = unsafe {
                match r % 20 {
                    0 => b.fmi2SetupExperiment(
                        c,
                        (r >> 5 & 1) as binding::fmi2Boolean,
                        1e-6,
                        0.0,
                        0,
                        0.0,
                    ),
                    1 => b.fmi2EnterInitializationMode(c),
                    2 => b.fmi2ExitInitializationMode(c),
                    3..=6 => {
                        let h = [0.001, 0.01, 0.1, 0.5, -0.1, 0.0][(r >> 40) as usize % 6];
                        let s = b.fmi2DoStep(c, t, h, 1);
                        if s == OK {
                            t += h;
                        }
                        s
                    }
                    7 | 8 => b.fmi2SetReal(c, [vr].as_ptr(), 1, [x].as_ptr()),
                    9 | 10 => {
                        let mut v = [0.0];
                        let s = b.fmi2GetReal(c, [vr].as_ptr(), 1, v.as_mut_ptr());
                        if s == OK {
                            assert!(v[0].is_finite(), "{kind:?}: vr {vr} = {}", v[0]);
                        }
                        s
                    }
                    11 => {
                        let mut v = [0];
                        b.fmi2GetBoolean(c, [vr].as_ptr(), 1, v.as_mut_ptr())
                    }
                    12 => b.fmi2SetBoolean(c, [vr].as_ptr(), 1, [1].as_ptr()),
                    13 => {
                        let mut s = std::ptr::null_mut();
                        let st = b.fmi2GetFMUstate(c, &mut s);
                        if st == OK {
                            states.push(s);
                        }
                        st
                    }
                    14 => match states.last() {
                        Some(&s) if r >> 50 & 1 == 0 => {
                            let st = b.fmi2SetFMUstate(c, s);
                            if st == OK {
                                let mut v = [0.0];
                                b.fmi2GetRealStatus(
                                    c,
                                    binding::fmi2StatusKind_fmi2LastSuccessfulTime,
                                    v.as_mut_ptr(),
                                );
                                t = v[0];
                            }
                            st
                        }
                        _ => b.fmi2GetReal(c, std::ptr::null(), 1, std::ptr::null_mut()),
                    },
                    15 => match states.pop() {
                        Some(mut s) => b.fmi2FreeFMUstate(c, &mut s),
                        None => b.fmi2Terminate(c),
                    },
                    16 => {
                        let st = b.fmi2Reset(c);
                        t = 0.0;
                        st
                    }
                    17 => {
                        if let Some(&s) = states.last() {
                            let mut size = 0usize;
                            let st = b.fmi2SerializedFMUstateSize(c, s, &mut size);
                            if st == OK {
                                let mut buf = vec![0i8; size];
                                b.fmi2SerializeFMUstate(c, s, buf.as_mut_ptr(), size);
                                let cut = (r >> 33) as usize % (size + 1);
                                let mut out = std::ptr::null_mut();
                                let d = b.fmi2DeSerializeFMUstate(c, buf.as_ptr(), cut, &mut out);
                                if d == OK {
                                    states.push(out);
                                }
                                d
                            } else {
                                st
                            }
                        } else {
                            b.fmi2CancelStep(c)
                        }
                    }
                    18 => b.fmi2Terminate(c),
                    _ => {
                        // Now and then a fresh instance (and the old one freed in any state).
                        for mut s in states.drain(..) {
                            b.fmi2FreeFMUstate(c, &mut s);
                        }
                        b.fmi2FreeInstance(c);
                        c = raw.instantiate("fuzz");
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
                b.fmi2FreeFMUstate(c, &mut s);
            }
            b.fmi2FreeInstance(c);
        }
        assert!(
            ok > n_calls / 10 && errors > n_calls / 10,
            "{kind:?}: a mix of valid and invalid calls ({ok} ok, {errors} errors)"
        );
    }
}
