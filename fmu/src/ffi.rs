//! The FMI 2.0 C interface: all 34 common and Co-Simulation `fmi2*` functions.
//!
//! This is the crate's only `unsafe` code, and it is thin: each function checks its pointers
//! (a NULL instance or a NULL array with n > 0 is fmi2Error; a NULL array with n = 0 reads or
//! writes nothing), turns C arguments into Rust values, and calls the safe [`Instance`] method
//! inside `catch_unwind`, so that no panic crosses the boundary (a caught panic is logged and
//! returned as fmi2Error). The allowed states of every call are checked by the instance.
//!
//! Types are written out here from the FMI 2.0 headers (fmi2TypesPlatform.h,
//! fmi2FunctionTypes.h) rather than generated, so building needs no libclang; tests/abi.rs
//! checks every exported signature against the `fmi` crate's generated bindings.
#![allow(unsafe_code)]

use crate::info::LogCategory;
use crate::instance::Instance;
use crate::logging::LogSink;
use crate::snapshot::Snapshot;
use crate::state::{Status, mask};
use crate::vars::Type;
use std::ffi::{CStr, CString, c_char, c_int, c_uint, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// fmi2Component.
pub type Fmi2Component = *mut c_void;
/// fmi2ComponentEnvironment.
pub type Fmi2ComponentEnvironment = *mut c_void;
/// fmi2FMUstate.
pub type Fmi2FmuState = *mut c_void;
/// fmi2ValueReference.
pub type Fmi2ValueReference = u32;
/// fmi2Real.
pub type Fmi2Real = f64;
/// fmi2Integer.
pub type Fmi2Integer = c_int;
/// fmi2Boolean.
pub type Fmi2Boolean = c_int;
/// fmi2String.
pub type Fmi2String = *const c_char;
/// fmi2Byte.
pub type Fmi2Byte = c_char;
/// fmi2Status. The C enums are `unsigned int` on the System V targets these FMUs are built
/// for (an enum without negative values), as the `fmi` crate's bindings see them.
pub type Fmi2Status = c_uint;
/// fmi2Type (the C enum, as [`Fmi2Status`]).
pub type Fmi2Type = c_uint;
/// fmi2StatusKind (the C enum, as [`Fmi2Status`]).
pub type Fmi2StatusKind = c_uint;

/// fmi2CallbackLogger: `(env, instanceName, status, category, message, ...)`.
pub type Fmi2CallbackLogger = Option<
    unsafe extern "C" fn(
        Fmi2ComponentEnvironment,
        Fmi2String,
        Fmi2Status,
        Fmi2String,
        Fmi2String,
        ...
    ),
>;

/// fmi2CallbackFunctions.
#[repr(C)]
pub struct Fmi2CallbackFunctions {
    /// The logger.
    pub logger: Fmi2CallbackLogger,
    /// allocateMemory (never used: canNotUseMemoryManagementFunctions).
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    /// freeMemory (never used).
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    /// stepFinished (asynchronous steps are not supported).
    pub step_finished: Option<unsafe extern "C" fn(Fmi2ComponentEnvironment, Fmi2Status)>,
    /// The environment pointer handed back to the logger.
    pub component_environment: Fmi2ComponentEnvironment,
}

/// fmi2CoSimulation.
pub const FMI2_CO_SIMULATION: Fmi2Type = 1;
const ERROR: Fmi2Status = Status::Error as Fmi2Status;
const OK: Fmi2Status = Status::Ok as Fmi2Status;

/// A C string argument as `&str` (NULL or invalid UTF-8 is None).
///
/// # Safety
/// `p` is NULL or points to a NUL-terminated string valid for the call.
unsafe fn str_arg<'a>(p: Fmi2String) -> Option<&'a str> {
    if p.is_null() {
        return None;
    }
    // SAFETY: non-NULL and NUL-terminated by the caller's contract (FMI 2.0 §2.1.2).
    unsafe { CStr::from_ptr(p) }.to_str().ok()
}

/// An input array: None for NULL with n > 0 (an error), empty for n = 0.
///
/// # Safety
/// `p` is NULL or points to `n` valid elements for the duration of the call.
unsafe fn arr<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        return Some(&[]);
    }
    if p.is_null() {
        return None;
    }
    // SAFETY: non-NULL, `n` elements by the caller's contract.
    Some(unsafe { std::slice::from_raw_parts(p, n) })
}

/// An output array (see [`arr`]).
///
/// # Safety
/// `p` is NULL or points to `n` writable elements for the duration of the call.
unsafe fn arr_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        return Some(&mut []);
    }
    if p.is_null() {
        return None;
    }
    // SAFETY: non-NULL, `n` writable elements by the caller's contract.
    Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

/// Run `f` on the instance behind `c` after checking its state against `allowed`; catch
/// panics.
///
/// # Safety
/// `c` is NULL or a pointer returned by [`fmi2Instantiate`] and not yet freed, used by one
/// thread at a time (FMI 2.0 §2.1.5).
unsafe fn call(
    c: Fmi2Component,
    function: &str,
    allowed: u32,
    f: impl FnOnce(&mut Instance) -> Status,
) -> Fmi2Status {
    if c.is_null() {
        return ERROR;
    }
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: see the function's contract; the pointer came from Box::into_raw.
        let inst = unsafe { &mut *(c as *mut Instance) };
        match inst.check_state(function, allowed) {
            Ok(()) => f(inst),
            Err(s) => s,
        }
    }));
    match outcome {
        Ok(s) => s as Fmi2Status,
        Err(_) => {
            let _ = catch_unwind(AssertUnwindSafe(|| {
                // SAFETY: as above; the instance's data is plain Rust and still valid.
                let inst = unsafe { &mut *(c as *mut Instance) };
                inst.fail(
                    function,
                    "internal error: a panic was caught at the FMI boundary",
                );
            }));
            ERROR
        }
    }
}

/// Build the log sink calling the host's logger with a `"%s"` format only.
fn sink(functions: &Fmi2CallbackFunctions, name: &str) -> Option<LogSink> {
    let logger = functions.logger?;
    let env = functions.component_environment;
    let name = CString::new(name.replace('\0', " ")).ok()?;
    Some(Box::new(
        move |status: Status, category: &str, msg: &str| {
            let (Ok(cat), Ok(m)) = (
                CString::new(category.replace('\0', " ")),
                CString::new(msg.replace('\0', " ")),
            ) else {
                return;
            };
            // SAFETY: the host gave this logger and environment at fmi2Instantiate, valid for the
            // instance's life; every string passed is NUL-terminated and outlives the call; the
            // format is a literal "%s" with exactly one string argument.
            unsafe {
                logger(
                    env,
                    name.as_ptr(),
                    status as Fmi2Status,
                    cat.as_ptr(),
                    c"%s".as_ptr(),
                    m.as_ptr(),
                )
            };
        },
    ))
}

/// fmi2GetTypesPlatform.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

/// fmi2GetVersion.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// fmi2Instantiate.
///
/// # Safety
/// Arguments as FMI 2.0 §2.1.5: strings NULL or NUL-terminated; `functions` NULL or valid
/// for the instance's life.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
    instance_name: Fmi2String,
    fmu_type: Fmi2Type,
    fmu_guid: Fmi2String,
    _fmu_resource_location: Fmi2String,
    functions: *const Fmi2CallbackFunctions,
    _visible: Fmi2Boolean,
    logging_on: Fmi2Boolean,
) -> Fmi2Component {
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        if functions.is_null() {
            return std::ptr::null_mut();
        }
        // SAFETY: non-NULL and valid by the contract.
        let functions = unsafe { &*functions };
        // SAFETY: strings by the contract.
        let name = unsafe { str_arg(instance_name) }.unwrap_or("");
        let sink = sink(functions, name);
        let refuse = |msg: &str| {
            if let Some(s) = &sink {
                s(Status::Error, LogCategory::StatusError.name(), msg);
            }
            std::ptr::null_mut()
        };
        if name.trim().is_empty() {
            return refuse("fmi2Instantiate: the instance name is NULL or empty");
        }
        if fmu_type != FMI2_CO_SIMULATION {
            return refuse("fmi2Instantiate: only fmi2CoSimulation is supported");
        }
        // SAFETY: strings by the contract.
        let Some(guid) = (unsafe { str_arg(fmu_guid) }) else {
            return refuse("fmi2Instantiate: the GUID is NULL");
        };
        match Instance::new(name, guid, logging_on != 0, sink) {
            Ok(inst) => Box::into_raw(Box::new(inst)) as Fmi2Component,
            Err(e) => {
                // The sink moved into the failed instance attempt: log through a new one.
                if let Some(s) = self::sink(functions, name) {
                    s(Status::Error, LogCategory::StatusError.name(), &e);
                }
                std::ptr::null_mut()
            }
        }
    }));
    outcome.unwrap_or(std::ptr::null_mut())
}

/// fmi2FreeInstance.
///
/// # Safety
/// `c` is NULL or a live instance; it must not be used afterwards.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: Fmi2Component) {
    if c.is_null() {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: created by Box::into_raw in fmi2Instantiate; freed once (contract).
        drop(unsafe { Box::from_raw(c as *mut Instance) });
    }));
}

/// fmi2SetDebugLogging.
///
/// # Safety
/// `c` a live instance; `categories` NULL or `n` valid C strings.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: Fmi2Component,
    logging_on: Fmi2Boolean,
    n: usize,
    categories: *const Fmi2String,
) -> Fmi2Status {
    // SAFETY: array by the contract.
    let cats = unsafe { arr(categories, n) };
    // SAFETY: instance by the contract.
    unsafe {
        call(c, "fmi2SetDebugLogging", mask::ANY, |inst| {
            let Some(cats) = cats else {
                return inst.fail(
                    "fmi2SetDebugLogging",
                    "categories is NULL with nCategories > 0",
                );
            };
            let mut names = Vec::with_capacity(cats.len());
            for &p in cats {
                // SAFETY: each element a C string by the contract.
                match str_arg(p) {
                    Some(s) => names.push(s.to_string()),
                    None => {
                        return inst.fail("fmi2SetDebugLogging", "a category is NULL or not UTF-8");
                    }
                }
            }
            inst.set_debug_logging(logging_on != 0, &names)
        })
    }
}

/// fmi2SetupExperiment.
///
/// # Safety
/// `c` a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: Fmi2Component,
    tolerance_defined: Fmi2Boolean,
    tolerance: Fmi2Real,
    start_time: Fmi2Real,
    stop_time_defined: Fmi2Boolean,
    stop_time: Fmi2Real,
) -> Fmi2Status {
    // SAFETY: instance by the contract.
    unsafe {
        call(c, "fmi2SetupExperiment", mask::INSTANTIATED, |inst| {
            inst.setup_experiment(
                (tolerance_defined != 0).then_some(tolerance),
                start_time,
                (stop_time_defined != 0).then_some(stop_time),
            )
        })
    }
}

/// fmi2EnterInitializationMode.
///
/// # Safety
/// `c` a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: Fmi2Component) -> Fmi2Status {
    // SAFETY: instance by the contract.
    unsafe {
        call(c, "fmi2EnterInitializationMode", mask::INSTANTIATED, |i| {
            i.enter_initialization_mode()
        })
    }
}

/// fmi2ExitInitializationMode.
///
/// # Safety
/// `c` a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: Fmi2Component) -> Fmi2Status {
    // SAFETY: instance by the contract.
    unsafe {
        call(c, "fmi2ExitInitializationMode", mask::INIT, |i| {
            i.exit_initialization_mode()
        })
    }
}

/// fmi2Terminate.
///
/// # Safety
/// `c` a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: Fmi2Component) -> Fmi2Status {
    // SAFETY: instance by the contract.
    unsafe { call(c, "fmi2Terminate", mask::TERMINATE, |i| i.terminate()) }
}

/// fmi2Reset.
///
/// # Safety
/// `c` a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: Fmi2Component) -> Fmi2Status {
    // SAFETY: instance by the contract.
    unsafe { call(c, "fmi2Reset", mask::ANY, |i| i.reset()) }
}

/// Shared by the typed getters: read `n` values as f64 and convert each with `put`.
///
/// # Safety
/// As the getters.
unsafe fn get_values<T>(
    c: Fmi2Component,
    function: &str,
    ty: Type,
    vr: *const Fmi2ValueReference,
    n: usize,
    value: *mut T,
    put: impl Fn(f64) -> T,
) -> Fmi2Status {
    // SAFETY: arrays by the contract.
    let (vrs, out) = unsafe { (arr(vr, n), arr_mut(value, n)) };
    // SAFETY: instance by the contract.
    unsafe {
        call(c, function, mask::GET, |inst| {
            let (Some(vrs), Some(out)) = (vrs, out) else {
                return inst.fail(function, "vr or value is NULL with nvr > 0");
            };
            let mut tmp = vec![0.0; vrs.len()];
            let s = inst.get(function, ty, vrs, &mut tmp);
            if s == Status::Ok {
                for (o, x) in out.iter_mut().zip(tmp) {
                    *o = put(x);
                }
            }
            s
        })
    }
}

/// Shared by the typed setters.
///
/// # Safety
/// As the setters.
unsafe fn set_values<T: Copy>(
    c: Fmi2Component,
    function: &str,
    ty: Type,
    vr: *const Fmi2ValueReference,
    n: usize,
    value: *const T,
    take: impl Fn(T) -> f64,
) -> Fmi2Status {
    // SAFETY: arrays by the contract.
    let (vrs, vals) = unsafe { (arr(vr, n), arr(value, n)) };
    // SAFETY: instance by the contract.
    unsafe {
        call(c, function, mask::SET, |inst| {
            let (Some(vrs), Some(vals)) = (vrs, vals) else {
                return inst.fail(function, "vr or value is NULL with nvr > 0");
            };
            let v: Vec<f64> = vals.iter().map(|x| take(*x)).collect();
            inst.set(function, ty, vrs, &v)
        })
    }
}

/// fmi2GetReal.
///
/// # Safety
/// `c` a live instance; `vr` and `value` NULL or `nvr` valid elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetReal(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut Fmi2Real,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { get_values(c, "fmi2GetReal", Type::Real, vr, nvr, value, |x| x) }
}

/// fmi2GetInteger (this FMU has no Integer variables: any reference is unknown).
///
/// # Safety
/// As [`fmi2GetReal`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetInteger(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut Fmi2Integer,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { no_variables(c, "fmi2GetInteger", mask::GET, vr, nvr, value.is_null()) }
}

/// fmi2GetBoolean.
///
/// # Safety
/// As [`fmi2GetReal`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut Fmi2Boolean,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        get_values(c, "fmi2GetBoolean", Type::Boolean, vr, nvr, value, |x| {
            c_int::from(x != 0.0)
        })
    }
}

/// fmi2GetString (no String variables).
///
/// # Safety
/// As [`fmi2GetReal`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetString(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *mut Fmi2String,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { no_variables(c, "fmi2GetString", mask::GET, vr, nvr, value.is_null()) }
}

/// fmi2SetReal.
///
/// # Safety
/// As [`fmi2GetReal`], `value` read only.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetReal(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const Fmi2Real,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { set_values(c, "fmi2SetReal", Type::Real, vr, nvr, value, |x| x) }
}

/// fmi2SetInteger (no Integer variables).
///
/// # Safety
/// As [`fmi2SetReal`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetInteger(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const Fmi2Integer,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { no_variables(c, "fmi2SetInteger", mask::SET, vr, nvr, value.is_null()) }
}

/// fmi2SetBoolean.
///
/// # Safety
/// As [`fmi2SetReal`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const Fmi2Boolean,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe {
        set_values(c, "fmi2SetBoolean", Type::Boolean, vr, nvr, value, |x| {
            if x != 0 { 1.0 } else { 0.0 }
        })
    }
}

/// fmi2SetString (no String variables).
///
/// # Safety
/// As [`fmi2SetReal`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetString(
    c: Fmi2Component,
    vr: *const Fmi2ValueReference,
    nvr: usize,
    value: *const Fmi2String,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { no_variables(c, "fmi2SetString", mask::SET, vr, nvr, value.is_null()) }
}

/// Integer and String accessors: every reference is unknown (n = 0 is a no-op).
///
/// # Safety
/// As the accessors.
unsafe fn no_variables(
    c: Fmi2Component,
    function: &str,
    allowed: u32,
    vr: *const Fmi2ValueReference,
    n: usize,
    value_null: bool,
) -> Fmi2Status {
    // SAFETY: array by the contract.
    let vrs = unsafe { arr(vr, n) };
    // SAFETY: instance by the contract.
    unsafe {
        call(c, function, allowed, |inst| match vrs {
            None => inst.fail(function, "vr is NULL with nvr > 0"),
            Some([]) => Status::Ok,
            Some(_) if value_null => inst.fail(function, "value is NULL with nvr > 0"),
            Some(v) => {
                let msg = format!(
                    "unknown value reference {} (this FMU has no variables of this type)",
                    v[0]
                );
                inst.fail(function, &msg)
            }
        })
    }
}

/// fmi2GetFMUstate.
///
/// # Safety
/// `c` a live instance; `state` NULL or pointing to NULL or to a state of this library not
/// yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status {
    // SAFETY: instance and pointers by the contract.
    unsafe {
        call(c, "fmi2GetFMUstate", mask::ANY, |inst| {
            if state.is_null() {
                return inst.fail("fmi2GetFMUstate", "FMUstate is NULL");
            }
            let snap = inst.snapshot();
            if (*state).is_null() {
                *state = Box::into_raw(Box::new(snap)) as Fmi2FmuState;
            } else {
                // Reuse a state handed out before (FMI 2.0 §2.1.8).
                *(*state as *mut Snapshot) = snap;
            }
            Status::Ok
        })
    }
}

/// fmi2SetFMUstate.
///
/// # Safety
/// `c` a live instance; `state` NULL or a state of this library not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: Fmi2Component, state: Fmi2FmuState) -> Fmi2Status {
    // SAFETY: instance and pointer by the contract.
    unsafe {
        call(c, "fmi2SetFMUstate", mask::ANY, |inst| {
            if state.is_null() {
                return inst.fail("fmi2SetFMUstate", "FMUstate is NULL");
            }
            let snap = &*(state as *const Snapshot);
            inst.restore(snap)
        })
    }
}

/// fmi2FreeFMUstate.
///
/// # Safety
/// `c` a live instance; `state` NULL or pointing to NULL or to a state not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: Fmi2Component,
    state: *mut Fmi2FmuState,
) -> Fmi2Status {
    // SAFETY: instance and pointers by the contract.
    unsafe {
        call(c, "fmi2FreeFMUstate", mask::ANY, |_| {
            if !state.is_null() && !(*state).is_null() {
                drop(Box::from_raw(*state as *mut Snapshot));
                *state = std::ptr::null_mut();
            }
            Status::Ok
        })
    }
}

/// fmi2SerializedFMUstateSize.
///
/// # Safety
/// `c` a live instance; `state` a state not yet freed; `size` writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: Fmi2Component,
    state: Fmi2FmuState,
    size: *mut usize,
) -> Fmi2Status {
    // SAFETY: instance and pointers by the contract.
    unsafe {
        call(c, "fmi2SerializedFMUstateSize", mask::ANY, |inst| {
            if state.is_null() || size.is_null() {
                return inst.fail("fmi2SerializedFMUstateSize", "FMUstate or size is NULL");
            }
            *size = (*(state as *const Snapshot)).to_bytes().len();
            Status::Ok
        })
    }
}

/// fmi2SerializeFMUstate.
///
/// # Safety
/// `c` a live instance; `state` a state not yet freed; `bytes` `size` writable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: Fmi2Component,
    state: Fmi2FmuState,
    bytes: *mut Fmi2Byte,
    size: usize,
) -> Fmi2Status {
    // SAFETY: instance and pointers by the contract.
    unsafe {
        call(c, "fmi2SerializeFMUstate", mask::ANY, |inst| {
            if state.is_null() {
                return inst.fail("fmi2SerializeFMUstate", "FMUstate is NULL");
            }
            let data = (*(state as *const Snapshot)).to_bytes();
            if size < data.len() {
                let msg = format!(
                    "buffer of {size} bytes for a state of {} bytes (ask fmi2SerializedFMUstateSize)",
                    data.len()
                );
                return inst.fail("fmi2SerializeFMUstate", &msg);
            }
            let Some(out) = arr_mut(bytes as *mut u8, data.len()) else {
                return inst.fail("fmi2SerializeFMUstate", "serializedState is NULL");
            };
            out.copy_from_slice(&data);
            Status::Ok
        })
    }
}

/// fmi2DeSerializeFMUstate.
///
/// # Safety
/// `c` a live instance; `bytes` `size` readable bytes; `state` writable, pointing to NULL or
/// to a state not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: Fmi2Component,
    bytes: *const Fmi2Byte,
    size: usize,
    state: *mut Fmi2FmuState,
) -> Fmi2Status {
    // SAFETY: instance and pointers by the contract.
    unsafe {
        call(c, "fmi2DeSerializeFMUstate", mask::ANY, |inst| {
            if state.is_null() {
                return inst.fail("fmi2DeSerializeFMUstate", "FMUstate is NULL");
            }
            let Some(data) = arr(bytes as *const u8, size) else {
                return inst.fail("fmi2DeSerializeFMUstate", "serializedState is NULL");
            };
            match inst.deserialize(data) {
                Ok(snap) => {
                    if (*state).is_null() {
                        *state = Box::into_raw(Box::new(snap)) as Fmi2FmuState;
                    } else {
                        *(*state as *mut Snapshot) = snap;
                    }
                    Status::Ok
                }
                Err(e) => inst.fail("fmi2DeSerializeFMUstate", &format!("refused: {e}")),
            }
        })
    }
}

/// fmi2GetDirectionalDerivative (not provided: providesDirectionalDerivative = false).
///
/// # Safety
/// `c` a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: Fmi2Component,
    _v_unknown: *const Fmi2ValueReference,
    _n_unknown: usize,
    _v_known: *const Fmi2ValueReference,
    _n_known: usize,
    _dv_known: *const Fmi2Real,
    _dv_unknown: *mut Fmi2Real,
) -> Fmi2Status {
    // SAFETY: instance by the contract.
    unsafe {
        call(c, "fmi2GetDirectionalDerivative", mask::GET, |inst| {
            inst.fail(
                "fmi2GetDirectionalDerivative",
                "not provided by this FMU (providesDirectionalDerivative=\"false\")",
            )
        })
    }
}

/// fmi2SetRealInputDerivatives (not supported: canInterpolateInputs = false).
///
/// # Safety
/// `c` a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: Fmi2Component,
    _vr: *const Fmi2ValueReference,
    _nvr: usize,
    _order: *const Fmi2Integer,
    _value: *const Fmi2Real,
) -> Fmi2Status {
    // SAFETY: instance by the contract.
    unsafe {
        call(c, "fmi2SetRealInputDerivatives", mask::SET, |inst| {
            inst.fail("fmi2SetRealInputDerivatives", "not supported (canInterpolateInputs=\"false\": inputs are held constant over a step)")
        })
    }
}

/// fmi2GetRealOutputDerivatives (not supported: maxOutputDerivativeOrder = 0).
///
/// # Safety
/// `c` a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: Fmi2Component,
    _vr: *const Fmi2ValueReference,
    _nvr: usize,
    _order: *const Fmi2Integer,
    _value: *mut Fmi2Real,
) -> Fmi2Status {
    // SAFETY: instance by the contract.
    unsafe {
        call(c, "fmi2GetRealOutputDerivatives", mask::STATUS, |inst| {
            inst.fail(
                "fmi2GetRealOutputDerivatives",
                "not supported (maxOutputDerivativeOrder=\"0\")",
            )
        })
    }
}

/// fmi2DoStep.
///
/// # Safety
/// `c` a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(
    c: Fmi2Component,
    t: Fmi2Real,
    h: Fmi2Real,
    _no_set_fmu_state_prior: Fmi2Boolean,
) -> Fmi2Status {
    // SAFETY: instance by the contract.
    unsafe { call(c, "fmi2DoStep", mask::STEP, |i| i.do_step(t, h)) }
}

/// fmi2CancelStep (steps are synchronous: never allowed).
///
/// # Safety
/// `c` a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CancelStep(c: Fmi2Component) -> Fmi2Status {
    // SAFETY: instance by the contract.
    unsafe {
        call(c, "fmi2CancelStep", mask::ANY, |i| {
            i.fail(
                "fmi2CancelStep",
                "steps are synchronous: there is no step to cancel",
            )
        })
    }
}

/// fmi2GetStatus (fmi2DoStepStatus: always fmi2OK once a step returned).
///
/// # Safety
/// `c` a live instance; `value` writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStatus(
    c: Fmi2Component,
    kind: Fmi2StatusKind,
    value: *mut Fmi2Status,
) -> Fmi2Status {
    // SAFETY: instance and pointer by the contract.
    unsafe {
        call(c, "fmi2GetStatus", mask::STATUS, |inst| {
            if value.is_null() {
                return inst.fail("fmi2GetStatus", "value is NULL");
            }
            match kind {
                0 => {
                    *value = OK;
                    Status::Ok
                }
                _ => Status::Discard,
            }
        })
    }
}

/// fmi2GetRealStatus (fmi2LastSuccessfulTime).
///
/// # Safety
/// `c` a live instance; `value` writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: Fmi2Component,
    kind: Fmi2StatusKind,
    value: *mut Fmi2Real,
) -> Fmi2Status {
    // SAFETY: instance and pointer by the contract.
    unsafe {
        call(c, "fmi2GetRealStatus", mask::STATUS, |inst| {
            if value.is_null() {
                return inst.fail("fmi2GetRealStatus", "value is NULL");
            }
            match kind {
                2 => {
                    *value = inst.last_successful_time();
                    Status::Ok
                }
                _ => Status::Discard,
            }
        })
    }
}

/// fmi2GetIntegerStatus (nothing to report).
///
/// # Safety
/// `c` a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: Fmi2Component,
    _kind: Fmi2StatusKind,
    _value: *mut Fmi2Integer,
) -> Fmi2Status {
    // SAFETY: instance by the contract.
    unsafe { call(c, "fmi2GetIntegerStatus", mask::STATUS, |_| Status::Discard) }
}

/// fmi2GetBooleanStatus (fmi2Terminated: the slave never asks to end the simulation).
///
/// # Safety
/// `c` a live instance; `value` writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: Fmi2Component,
    kind: Fmi2StatusKind,
    value: *mut Fmi2Boolean,
) -> Fmi2Status {
    // SAFETY: instance and pointer by the contract.
    unsafe {
        call(c, "fmi2GetBooleanStatus", mask::STATUS, |inst| {
            if value.is_null() {
                return inst.fail("fmi2GetBooleanStatus", "value is NULL");
            }
            match kind {
                3 => {
                    *value = 0;
                    Status::Ok
                }
                _ => Status::Discard,
            }
        })
    }
}

/// fmi2GetStringStatus (nothing to report).
///
/// # Safety
/// `c` a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: Fmi2Component,
    _kind: Fmi2StatusKind,
    _value: *mut Fmi2String,
) -> Fmi2Status {
    // SAFETY: instance by the contract.
    unsafe { call(c, "fmi2GetStringStatus", mask::STATUS, |_| Status::Discard) }
}

/// The names of the exported functions (tests compare them with the binary's symbols).
pub const EXPORTED: [&str; 34] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];
