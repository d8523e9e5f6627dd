//! Stepping and the status queries; the derivative functions this FMU does not provide.

use super::shim::call;
use super::types::{
    Fmi2Boolean, Fmi2Component, Fmi2Integer, Fmi2Real, Fmi2Status, Fmi2StatusKind, Fmi2String,
    Fmi2ValueReference, OK,
};
use crate::instance::Instance;
use crate::state::{Status, mask};

/// fmi2DoStepStatus.
const DO_STEP_STATUS: Fmi2StatusKind = 0;
/// fmi2LastSuccessfulTime.
const LAST_SUCCESSFUL_TIME: Fmi2StatusKind = 2;
/// fmi2Terminated.
const TERMINATED: Fmi2StatusKind = 3;

/// A call this FMU does not provide: after the state check, fmi2Error saying why.
macro_rules! not_provided {
    ($(#[$doc:meta])* $name:ident($($arg:ident: $ty:ty),* $(,)?), $allowed:expr, $why:expr) => {
        $(#[$doc])*
        ///
        /// # Safety
        /// `c` a live instance.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(c: Fmi2Component, $($arg: $ty),*) -> Fmi2Status {
            const F: &str = stringify!($name);
            // SAFETY: instance by the contract.
            unsafe { call(c, F, $allowed, |inst| inst.fail(F, $why)) }
        }
    };
}

not_provided!(
    /// fmi2GetDirectionalDerivative (providesDirectionalDerivative = false).
    fmi2GetDirectionalDerivative(
        _v_unknown: *const Fmi2ValueReference,
        _n_unknown: usize,
        _v_known: *const Fmi2ValueReference,
        _n_known: usize,
        _dv_known: *const Fmi2Real,
        _dv_unknown: *mut Fmi2Real,
    ),
    mask::GET,
    "not provided by this FMU (providesDirectionalDerivative=\"false\")"
);

not_provided!(
    /// fmi2SetRealInputDerivatives (canInterpolateInputs = false).
    fmi2SetRealInputDerivatives(
        _vr: *const Fmi2ValueReference,
        _nvr: usize,
        _order: *const Fmi2Integer,
        _value: *const Fmi2Real,
    ),
    mask::SET,
    "not supported (canInterpolateInputs=\"false\": inputs are held constant over a step)"
);

not_provided!(
    /// fmi2GetRealOutputDerivatives (maxOutputDerivativeOrder = 0).
    fmi2GetRealOutputDerivatives(
        _vr: *const Fmi2ValueReference,
        _nvr: usize,
        _order: *const Fmi2Integer,
        _value: *mut Fmi2Real,
    ),
    mask::STATUS,
    "not supported (maxOutputDerivativeOrder=\"0\")"
);

not_provided!(
    /// fmi2CancelStep (steps are synchronous: never allowed).
    fmi2CancelStep(),
    mask::ANY,
    "steps are synchronous: there is no step to cancel"
);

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

/// A status query: `$answers` (of the kinds `$kind` in [`fmi2StatusKind`](Fmi2StatusKind))
/// is written with what `$answer` returns for the instance; any other kind is fmi2Discard; a
/// NULL `value` is an error. Without `$answers`, every kind is fmi2Discard.
macro_rules! status_query {
    ($(#[$doc:meta])* $name:ident, $c_type:ty) => {
        $(#[$doc])*
        ///
        /// # Safety
        /// `c` a live instance.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(
            c: Fmi2Component,
            _kind: Fmi2StatusKind,
            _value: *mut $c_type,
        ) -> Fmi2Status {
            // SAFETY: instance by the contract.
            unsafe { call(c, stringify!($name), mask::STATUS, |_| Status::Discard) }
        }
    };
    ($(#[$doc:meta])* $name:ident, $c_type:ty, $answers:expr, $answer:expr) => {
        $(#[$doc])*
        ///
        /// # Safety
        /// `c` a live instance; `value` writable.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(
            c: Fmi2Component,
            kind: Fmi2StatusKind,
            value: *mut $c_type,
        ) -> Fmi2Status {
            let answer: fn(&Instance) -> $c_type = $answer;
            // SAFETY: instance and pointer by the contract.
            unsafe {
                call(c, stringify!($name), mask::STATUS, |inst| {
                    if value.is_null() {
                        return inst.fail(stringify!($name), "value is NULL");
                    }
                    if kind != $answers {
                        return Status::Discard;
                    }
                    *value = answer(inst);
                    Status::Ok
                })
            }
        }
    };
}

status_query!(
    /// fmi2GetStatus (fmi2DoStepStatus: always fmi2OK once a step returned).
    fmi2GetStatus,
    Fmi2Status,
    DO_STEP_STATUS,
    |_| OK
);
status_query!(
    /// fmi2GetRealStatus (fmi2LastSuccessfulTime).
    fmi2GetRealStatus,
    Fmi2Real,
    LAST_SUCCESSFUL_TIME,
    Instance::last_successful_time
);
status_query!(
    /// fmi2GetIntegerStatus (nothing to report).
    fmi2GetIntegerStatus,
    Fmi2Integer
);
status_query!(
    /// fmi2GetBooleanStatus (fmi2Terminated: the slave never asks to end the simulation).
    fmi2GetBooleanStatus,
    Fmi2Boolean,
    TERMINATED,
    |_| 0
);
status_query!(
    /// fmi2GetStringStatus (nothing to report).
    fmi2GetStringStatus,
    Fmi2String
);
