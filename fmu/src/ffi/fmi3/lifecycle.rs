//! Creation, logging, initialisation, the modes, termination, reset.

use super::types::{
    Fmi3Boolean, Fmi3Float64, Fmi3Instance, Fmi3InstanceEnvironment,
    Fmi3IntermediateUpdateCallback, Fmi3LogMessageCallback, Fmi3Status, Fmi3String,
    Fmi3ValueReference,
};
use super::types::{
    Fmi3ClockUpdateCallback, Fmi3LockPreemptionCallback, Fmi3UnlockPreemptionCallback,
};
use crate::ffi::shim::{arr, call, str_arg};
use crate::info::LogCategory;
use crate::instance::{Api, Instance};
use crate::logging::LogSink;
use crate::state::{Status, mask3};
use std::ffi::{CString, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// The host's logMessage callback as a log sink (None: the host gave none).
pub(super) fn sink(log: Fmi3LogMessageCallback, env: Fmi3InstanceEnvironment) -> Option<LogSink> {
    let log = log?;
    Some(Box::new(
        move |status: Status, category: &str, msg: &str| {
            let (Ok(cat), Ok(m)) = (
                CString::new(category.replace('\0', " ")),
                CString::new(msg.replace('\0', " ")),
            ) else {
                return;
            };
            // SAFETY: the host gave this callback and environment at instantiation, valid for
            // the instance's life; both strings are NUL-terminated and outlive the call.
            unsafe { log(env, status as Fmi3Status, cat.as_ptr(), m.as_ptr()) };
        },
    ))
}

/// fmi3GetVersion.
#[unsafe(no_mangle)]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

/// fmi3InstantiateCoSimulation. Intermediate update is not provided: the callback is never
/// called and no variable can be required for it.
///
/// # Safety
/// Arguments as FMI 3.0 §2.3.1: strings NULL or NUL-terminated; the array NULL or
/// `n_required` valid elements; the callbacks NULL or valid for the instance's life.
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)] // the standard's signature
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instance_name: Fmi3String,
    instantiation_token: Fmi3String,
    _resource_path: Fmi3String,
    _visible: Fmi3Boolean,
    logging_on: Fmi3Boolean,
    event_mode_used: Fmi3Boolean,
    early_return_allowed: Fmi3Boolean,
    _required_intermediate_variables: *const Fmi3ValueReference,
    n_required_intermediate_variables: usize,
    instance_environment: Fmi3InstanceEnvironment,
    log_message: Fmi3LogMessageCallback,
    _intermediate_update: Fmi3IntermediateUpdateCallback,
) -> Fmi3Instance {
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        let refuse = |msg: &str| {
            if let Some(s) = sink(log_message, instance_environment) {
                s(Status::Error, LogCategory::StatusError.name(), msg);
            }
            std::ptr::null_mut()
        };
        // SAFETY: strings by the contract.
        let name = unsafe { str_arg(instance_name) }.unwrap_or("");
        if name.trim().is_empty() {
            return refuse("fmi3InstantiateCoSimulation: the instance name is NULL or empty");
        }
        // SAFETY: strings by the contract.
        let Some(token) = (unsafe { str_arg(instantiation_token) }) else {
            return refuse("fmi3InstantiateCoSimulation: the instantiationToken is NULL");
        };
        if n_required_intermediate_variables > 0 {
            return refuse(
                "fmi3InstantiateCoSimulation: requiredIntermediateVariables given, but this FMU provides no intermediate update (providesIntermediateUpdate=\"false\")",
            );
        }
        let api = Api::Fmi3 {
            event_mode_used,
            early_return_allowed,
        };
        let log = sink(log_message, instance_environment);
        match Instance::with_api(api, name, token, logging_on, log) {
            Ok(inst) => Box::into_raw(Box::new(inst)) as Fmi3Instance,
            Err(e) => refuse(&e),
        }
    }));
    outcome.unwrap_or(std::ptr::null_mut())
}

/// fmi3InstantiateModelExchange: these FMUs are Co-Simulation only (NULL, with a message).
///
/// # Safety
/// As fmi3InstantiateCoSimulation.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    _instance_name: Fmi3String,
    _instantiation_token: Fmi3String,
    _resource_path: Fmi3String,
    _visible: Fmi3Boolean,
    _logging_on: Fmi3Boolean,
    instance_environment: Fmi3InstanceEnvironment,
    log_message: Fmi3LogMessageCallback,
) -> Fmi3Instance {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        if let Some(s) = sink(log_message, instance_environment) {
            s(
                Status::Error,
                LogCategory::StatusError.name(),
                "fmi3InstantiateModelExchange: this FMU is Co-Simulation only (use fmi3InstantiateCoSimulation)",
            );
        }
    }));
    std::ptr::null_mut()
}

/// fmi3InstantiateScheduledExecution: not supported (NULL, with a message).
///
/// # Safety
/// As fmi3InstantiateCoSimulation.
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)] // the standard's signature
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    _instance_name: Fmi3String,
    _instantiation_token: Fmi3String,
    _resource_path: Fmi3String,
    _visible: Fmi3Boolean,
    _logging_on: Fmi3Boolean,
    instance_environment: Fmi3InstanceEnvironment,
    log_message: Fmi3LogMessageCallback,
    _clock_update: Fmi3ClockUpdateCallback,
    _lock_preemption: Fmi3LockPreemptionCallback,
    _unlock_preemption: Fmi3UnlockPreemptionCallback,
) -> Fmi3Instance {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        if let Some(s) = sink(log_message, instance_environment) {
            s(
                Status::Error,
                LogCategory::StatusError.name(),
                "fmi3InstantiateScheduledExecution: this FMU is Co-Simulation only (use fmi3InstantiateCoSimulation)",
            );
        }
    }));
    std::ptr::null_mut()
}

/// fmi3FreeInstance.
///
/// # Safety
/// `c` is NULL or a live instance; it must not be used afterwards.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3FreeInstance(c: Fmi3Instance) {
    if c.is_null() {
        return;
    }
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: created by Box::into_raw at instantiation; freed once (contract).
        drop(unsafe { Box::from_raw(c as *mut Instance) });
    }));
}

/// fmi3SetDebugLogging.
///
/// # Safety
/// `c` a live instance; `categories` NULL or `n` valid C strings.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    c: Fmi3Instance,
    logging_on: Fmi3Boolean,
    n: usize,
    categories: *const Fmi3String,
) -> Fmi3Status {
    const F: &str = "fmi3SetDebugLogging";
    // SAFETY: array by the contract.
    let cats = unsafe { arr(categories, n) };
    // SAFETY: instance by the contract.
    unsafe {
        call(c, F, mask3::ANY, |inst| {
            let Some(cats) = cats else {
                return inst.fail(F, "categories is NULL with nCategories > 0");
            };
            let mut names = Vec::with_capacity(cats.len());
            for &p in cats {
                // SAFETY: each element a C string by the contract.
                match str_arg(p) {
                    Some(s) => names.push(s.to_string()),
                    None => return inst.fail(F, "a category is NULL or not UTF-8"),
                }
            }
            inst.set_debug_logging(logging_on, &names)
        })
    }
}

/// fmi3EnterInitializationMode: the experiment (tolerance, start and stop time) and
/// Initialization Mode.
///
/// # Safety
/// `c` a live instance.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    c: Fmi3Instance,
    tolerance_defined: Fmi3Boolean,
    tolerance: Fmi3Float64,
    start_time: Fmi3Float64,
    stop_time_defined: Fmi3Boolean,
    stop_time: Fmi3Float64,
) -> Fmi3Status {
    // SAFETY: instance by the contract.
    unsafe {
        call(c, "fmi3EnterInitializationMode", mask3::INSTANTIATED, |i| {
            let s = i.setup_experiment(
                tolerance_defined.then_some(tolerance),
                start_time,
                stop_time_defined.then_some(stop_time),
            );
            if s != Status::Ok {
                return s;
            }
            i.enter_initialization_mode()
        })
    }
}

/// One call that checks the state and runs an instance method.
macro_rules! mode_call {
    ($(#[$doc:meta])* $name:ident, $allowed:expr, $method:ident) => {
        $(#[$doc])*
        ///
        /// # Safety
        /// `c` a live instance.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(c: Fmi3Instance) -> Fmi3Status {
            // SAFETY: instance by the contract.
            unsafe { call(c, stringify!($name), $allowed, |i| i.$method()) }
        }
    };
}

mode_call!(
    /// fmi3ExitInitializationMode: on to Step Mode, or to Event Mode when it is used.
    fmi3ExitInitializationMode,
    mask3::INIT,
    exit_initialization_mode
);
mode_call!(
    /// fmi3EnterEventMode (only when the importer said it uses Event Mode).
    fmi3EnterEventMode,
    mask3::STEP,
    enter_event_mode
);
mode_call!(
    /// fmi3EnterStepMode.
    fmi3EnterStepMode,
    mask3::EVENT,
    enter_step_mode
);
mode_call!(
    /// fmi3Terminate.
    fmi3Terminate,
    mask3::TERMINATE,
    terminate
);
mode_call!(
    /// fmi3Reset.
    fmi3Reset,
    mask3::ANY,
    reset
);

/// fmi3UpdateDiscreteStates: nothing left to update (see
/// [`Instance::update_discrete_states`]); every flag false, no next event time.
///
/// # Safety
/// `c` a live instance; each pointer NULL (not written) or writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
    c: Fmi3Instance,
    discrete_states_need_update: *mut Fmi3Boolean,
    terminate_simulation: *mut Fmi3Boolean,
    nominals_of_continuous_states_changed: *mut Fmi3Boolean,
    values_of_continuous_states_changed: *mut Fmi3Boolean,
    next_event_time_defined: *mut Fmi3Boolean,
    next_event_time: *mut Fmi3Float64,
) -> Fmi3Status {
    // SAFETY: instance and pointers by the contract.
    unsafe {
        call(c, "fmi3UpdateDiscreteStates", mask3::EVENT, |i| {
            let flags = i.update_discrete_states();
            for (p, v) in [
                discrete_states_need_update,
                terminate_simulation,
                nominals_of_continuous_states_changed,
                values_of_continuous_states_changed,
                next_event_time_defined,
            ]
            .into_iter()
            .zip(flags)
            {
                if !p.is_null() {
                    *p = v;
                }
            }
            if !next_event_time.is_null() {
                *next_event_time = 0.0;
            }
            Status::Ok
        })
    }
}
