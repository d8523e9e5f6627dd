//! Creation, logging, initialisation, termination, reset.

use super::shim::{arr, call, sink, str_arg};
use super::types::{
    FMI2_CO_SIMULATION, Fmi2Boolean, Fmi2CallbackFunctions, Fmi2Component, Fmi2Real, Fmi2Status,
    Fmi2String, Fmi2Type,
};
use crate::info::LogCategory;
use crate::instance::Instance;
use crate::state::{Status, mask};
use std::ffi::c_char;
use std::panic::{AssertUnwindSafe, catch_unwind};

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
