//! Stepping (fmi3DoStep, with early return), and every function of FMI 3.0 these FMUs do not
//! provide — Model Exchange, Scheduled Execution, clocks, configuration, derivatives,
//! dependencies: each checks its instance and state, then is fmi3Error saying why (fmusim and
//! fmpy load every symbol of the standard, so all are exported).

use super::types::{
    Fmi3Boolean, Fmi3DependencyKind, Fmi3Float64, Fmi3Instance, Fmi3Int32, Fmi3IntervalQualifier,
    Fmi3Status, Fmi3UInt64, Fmi3ValueReference,
};
use crate::ffi::shim::call;
use crate::state::mask3;

/// fmi3DoStep: a step from `t` over `h`; when the importer allowed early return it ends at
/// the first event of the model inside it (`earlyReturn`, `lastSuccessfulTime` the event's
/// time), asking for Event Mode when that is used (`eventHandlingNeeded`). The FMU never asks
/// to terminate.
///
/// # Safety
/// `c` a live instance; the four result pointers writable (NULL is an error).
#[unsafe(no_mangle)]
#[allow(clippy::too_many_arguments)] // the standard's signature
pub unsafe extern "C" fn fmi3DoStep(
    c: Fmi3Instance,
    t: Fmi3Float64,
    h: Fmi3Float64,
    _no_set_fmu_state_prior_to_current_point: Fmi3Boolean,
    event_handling_needed: *mut Fmi3Boolean,
    terminate_simulation: *mut Fmi3Boolean,
    early_return: *mut Fmi3Boolean,
    last_successful_time: *mut Fmi3Float64,
) -> Fmi3Status {
    const F: &str = "fmi3DoStep";
    // SAFETY: instance and pointers by the contract.
    unsafe {
        call(c, F, mask3::STEP, |inst| {
            if event_handling_needed.is_null()
                || terminate_simulation.is_null()
                || early_return.is_null()
                || last_successful_time.is_null()
            {
                return inst.fail(
                    F,
                    "eventHandlingNeeded, terminateSimulation, earlyReturn or lastSuccessfulTime is NULL",
                );
            }
            let (status, end) = inst.do_step3(t, h);
            *event_handling_needed = end.event_handling_needed;
            *terminate_simulation = false;
            *early_return = end.early_return;
            *last_successful_time = end.last_successful_time;
            status
        })
    }
}

/// A call this FMU does not provide: after the state check, fmi3Error saying why.
macro_rules! not_provided {
    ($(#[$doc:meta])* $name:ident($($arg:ident: $ty:ty),* $(,)?), $allowed:expr, $why:expr) => {
        $(#[$doc])*
        ///
        /// # Safety
        /// `c` a live instance.
        #[unsafe(no_mangle)]
        #[allow(clippy::too_many_arguments)] // the standard's signature
        pub unsafe extern "C" fn $name(c: Fmi3Instance, $($arg: $ty),*) -> Fmi3Status {
            const F: &str = stringify!($name);
            // SAFETY: instance by the contract.
            unsafe { call(c, F, $allowed, |inst| inst.fail(F, $why)) }
        }
    };
}

const ME_ONLY: &str = "a Model Exchange function: this FMU is Co-Simulation only";
const NO_CLOCKS: &str = "this FMU has no clocks";

not_provided!(
    /// fmi3GetOutputDerivatives (maxOutputDerivativeOrder = 0).
    fmi3GetOutputDerivatives(
        _vr: *const Fmi3ValueReference,
        _n_vr: usize,
        _orders: *const Fmi3Int32,
        _values: *mut Fmi3Float64,
        _n_values: usize,
    ),
    mask3::OUTPUT_DERIVATIVES,
    "not provided by this FMU (maxOutputDerivativeOrder=\"0\")"
);
not_provided!(
    /// fmi3GetDirectionalDerivative (providesDirectionalDerivatives = false).
    fmi3GetDirectionalDerivative(
        _unknowns: *const Fmi3ValueReference,
        _n_unknowns: usize,
        _knowns: *const Fmi3ValueReference,
        _n_knowns: usize,
        _seed: *const Fmi3Float64,
        _n_seed: usize,
        _sensitivity: *mut Fmi3Float64,
        _n_sensitivity: usize,
    ),
    mask3::GET,
    "not provided by this FMU (providesDirectionalDerivatives=\"false\")"
);
not_provided!(
    /// fmi3GetAdjointDerivative (providesAdjointDerivatives = false).
    fmi3GetAdjointDerivative(
        _unknowns: *const Fmi3ValueReference,
        _n_unknowns: usize,
        _knowns: *const Fmi3ValueReference,
        _n_knowns: usize,
        _seed: *const Fmi3Float64,
        _n_seed: usize,
        _sensitivity: *mut Fmi3Float64,
        _n_sensitivity: usize,
    ),
    mask3::GET,
    "not provided by this FMU (providesAdjointDerivatives=\"false\")"
);
not_provided!(
    /// fmi3GetNumberOfVariableDependencies (the ModelStructure declares them).
    fmi3GetNumberOfVariableDependencies(
        _vr: Fmi3ValueReference,
        _n: *mut usize,
    ),
    mask3::ANY,
    "not provided by this FMU: every output is declared dependent on every input in modelDescription.xml"
);
not_provided!(
    /// fmi3GetVariableDependencies (the ModelStructure declares them).
    fmi3GetVariableDependencies(
        _dependent: Fmi3ValueReference,
        _element_indices_of_dependent: *mut usize,
        _independents: *mut Fmi3ValueReference,
        _element_indices_of_independents: *mut usize,
        _kinds: *mut Fmi3DependencyKind,
        _n: usize,
    ),
    mask3::ANY,
    "not provided by this FMU: every output is declared dependent on every input in modelDescription.xml"
);
not_provided!(
    /// fmi3EnterConfigurationMode (no structural parameters).
    fmi3EnterConfigurationMode(),
    mask3::ANY,
    "this FMU has no structural parameters (no Configuration Mode)"
);
not_provided!(
    /// fmi3ExitConfigurationMode (no structural parameters).
    fmi3ExitConfigurationMode(),
    mask3::ANY,
    "this FMU has no structural parameters (no Configuration Mode)"
);
not_provided!(
    /// fmi3GetIntervalDecimal (no clocks).
    fmi3GetIntervalDecimal(
        _vr: *const Fmi3ValueReference,
        _n: usize,
        _intervals: *mut Fmi3Float64,
        _qualifiers: *mut Fmi3IntervalQualifier,
    ),
    mask3::ANY,
    NO_CLOCKS
);
not_provided!(
    /// fmi3GetIntervalFraction (no clocks).
    fmi3GetIntervalFraction(
        _vr: *const Fmi3ValueReference,
        _n: usize,
        _counters: *mut Fmi3UInt64,
        _resolutions: *mut Fmi3UInt64,
        _qualifiers: *mut Fmi3IntervalQualifier,
    ),
    mask3::ANY,
    NO_CLOCKS
);
not_provided!(
    /// fmi3GetShiftDecimal (no clocks).
    fmi3GetShiftDecimal(_vr: *const Fmi3ValueReference, _n: usize, _shifts: *mut Fmi3Float64),
    mask3::ANY,
    NO_CLOCKS
);
not_provided!(
    /// fmi3GetShiftFraction (no clocks).
    fmi3GetShiftFraction(
        _vr: *const Fmi3ValueReference,
        _n: usize,
        _counters: *mut Fmi3UInt64,
        _resolutions: *mut Fmi3UInt64,
    ),
    mask3::ANY,
    NO_CLOCKS
);
not_provided!(
    /// fmi3SetIntervalDecimal (no clocks).
    fmi3SetIntervalDecimal(
        _vr: *const Fmi3ValueReference,
        _n: usize,
        _intervals: *const Fmi3Float64,
    ),
    mask3::ANY,
    NO_CLOCKS
);
not_provided!(
    /// fmi3SetIntervalFraction (no clocks).
    fmi3SetIntervalFraction(
        _vr: *const Fmi3ValueReference,
        _n: usize,
        _counters: *const Fmi3UInt64,
        _resolutions: *const Fmi3UInt64,
    ),
    mask3::ANY,
    NO_CLOCKS
);
not_provided!(
    /// fmi3SetShiftDecimal (no clocks).
    fmi3SetShiftDecimal(_vr: *const Fmi3ValueReference, _n: usize, _shifts: *const Fmi3Float64),
    mask3::ANY,
    NO_CLOCKS
);
not_provided!(
    /// fmi3SetShiftFraction (no clocks).
    fmi3SetShiftFraction(
        _vr: *const Fmi3ValueReference,
        _n: usize,
        _counters: *const Fmi3UInt64,
        _resolutions: *const Fmi3UInt64,
    ),
    mask3::ANY,
    NO_CLOCKS
);
not_provided!(
    /// fmi3EvaluateDiscreteStates (providesEvaluateDiscreteStates = false).
    fmi3EvaluateDiscreteStates(),
    mask3::ANY,
    "not provided by this FMU (providesEvaluateDiscreteStates=\"false\")"
);
not_provided!(
    /// fmi3ActivateModelPartition (Scheduled Execution).
    fmi3ActivateModelPartition(_clock: Fmi3ValueReference, _activation_time: Fmi3Float64),
    mask3::ANY,
    "a Scheduled Execution function: this FMU is Co-Simulation only"
);
not_provided!(
    /// fmi3EnterContinuousTimeMode (Model Exchange).
    fmi3EnterContinuousTimeMode(),
    mask3::ANY,
    ME_ONLY
);
not_provided!(
    /// fmi3CompletedIntegratorStep (Model Exchange).
    fmi3CompletedIntegratorStep(
        _no_set_fmu_state_prior_to_current_point: Fmi3Boolean,
        _enter_event_mode: *mut Fmi3Boolean,
        _terminate_simulation: *mut Fmi3Boolean,
    ),
    mask3::ANY,
    ME_ONLY
);
not_provided!(
    /// fmi3SetTime (Model Exchange).
    fmi3SetTime(_time: Fmi3Float64),
    mask3::ANY,
    ME_ONLY
);
not_provided!(
    /// fmi3SetContinuousStates (Model Exchange).
    fmi3SetContinuousStates(_x: *const Fmi3Float64, _n: usize),
    mask3::ANY,
    ME_ONLY
);
not_provided!(
    /// fmi3GetContinuousStateDerivatives (Model Exchange).
    fmi3GetContinuousStateDerivatives(_dx: *mut Fmi3Float64, _n: usize),
    mask3::ANY,
    ME_ONLY
);
not_provided!(
    /// fmi3GetEventIndicators (Model Exchange).
    fmi3GetEventIndicators(_z: *mut Fmi3Float64, _n: usize),
    mask3::ANY,
    ME_ONLY
);
not_provided!(
    /// fmi3GetContinuousStates (Model Exchange).
    fmi3GetContinuousStates(_x: *mut Fmi3Float64, _n: usize),
    mask3::ANY,
    ME_ONLY
);
not_provided!(
    /// fmi3GetNominalsOfContinuousStates (Model Exchange).
    fmi3GetNominalsOfContinuousStates(_nominals: *mut Fmi3Float64, _n: usize),
    mask3::ANY,
    ME_ONLY
);
not_provided!(
    /// fmi3GetNumberOfEventIndicators (Model Exchange).
    fmi3GetNumberOfEventIndicators(_n: *mut usize),
    mask3::ANY,
    ME_ONLY
);
not_provided!(
    /// fmi3GetNumberOfContinuousStates (Model Exchange).
    fmi3GetNumberOfContinuousStates(_n: *mut usize),
    mask3::ANY,
    ME_ONLY
);
