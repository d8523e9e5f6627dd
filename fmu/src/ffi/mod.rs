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

mod lifecycle;
mod states;
mod step;
mod values;

pub use lifecycle::*;
pub use states::*;
pub use step::*;
pub use values::*;

use crate::instance::Instance;
use crate::logging::LogSink;
use crate::state::Status;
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
#[inline]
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
