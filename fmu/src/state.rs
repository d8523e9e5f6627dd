//! The Co-Simulation state machine's vocabulary, FMI 2.0 and 3.0 alike: the status (fmi2Status
//! and fmi3Status have the same values), the states an instance can be in, and the masks of
//! the states each call is allowed in (as the Reference FMUs keep them: [`mask`] for FMI 2.0,
//! [`mask3`] for FMI 3.0). The instance checks every call against its mask.

/// fmi2Status, fmi3Status.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
#[repr(i32)]
pub enum Status {
    /// fmi2OK.
    Ok = 0,
    /// fmi2Warning.
    Warning = 1,
    /// fmi2Discard.
    Discard = 2,
    /// fmi2Error.
    Error = 3,
    /// fmi2Fatal.
    Fatal = 4,
}

/// The Co-Simulation states an instance can be in (FMI 2.0 names; FMI 3.0 names:
/// [`State::name`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    /// After fmi2Instantiate / fmi3InstantiateCoSimulation or Reset.
    Instantiated = 1,
    /// Between Enter- and ExitInitializationMode.
    InitializationMode = 2,
    /// After initialisation and after each successful step (FMI 3.0: Step Mode).
    StepComplete = 4,
    /// After a step that failed (not used: failures terminate; FMI 3.0: Step Discarded).
    StepFailed = 8,
    /// After Terminate or an error.
    Terminated = 16,
    /// FMI 3.0 only: Event Mode (eventModeUsed), after fmi3ExitInitializationMode and
    /// fmi3EnterEventMode, until fmi3EnterStepMode.
    EventMode = 32,
}

impl State {
    /// The state's name in the standard of `version` (2 or 3), as messages say it.
    pub fn name(self, version: u8) -> &'static str {
        match (self, version) {
            (State::Instantiated, _) => "Instantiated",
            (State::InitializationMode, _) => "InitializationMode",
            (State::StepComplete, 2) => "StepComplete",
            (State::StepComplete, _) => "StepMode",
            (State::StepFailed, 2) => "StepFailed",
            (State::StepFailed, _) => "StepDiscarded",
            (State::Terminated, _) => "Terminated",
            (State::EventMode, _) => "EventMode",
        }
    }

    /// The state as a word of a saved state.
    pub(crate) fn code(self) -> f64 {
        self as i32 as f64
    }

    /// The state of a word written by [`State::code`].
    pub(crate) fn from_code(c: f64) -> Option<Self> {
        Some(match c as i32 {
            1 => State::Instantiated,
            2 => State::InitializationMode,
            4 => State::StepComplete,
            8 => State::StepFailed,
            16 => State::Terminated,
            32 => State::EventMode,
            _ => return None,
        })
    }
}

/// Masks of allowed states.
pub mod mask {
    use super::State::*;
    /// Any state of a live instance.
    pub const ANY: u32 = Instantiated as u32
        | InitializationMode as u32
        | StepComplete as u32
        | StepFailed as u32
        | Terminated as u32;
    /// fmi2SetupExperiment, fmi2EnterInitializationMode.
    pub const INSTANTIATED: u32 = Instantiated as u32;
    /// fmi2ExitInitializationMode.
    pub const INIT: u32 = InitializationMode as u32;
    /// fmi2DoStep.
    pub const STEP: u32 = StepComplete as u32;
    /// fmi2Terminate.
    pub const TERMINATE: u32 = StepComplete as u32 | StepFailed as u32;
    /// fmi2Get*.
    pub const GET: u32 =
        InitializationMode as u32 | StepComplete as u32 | StepFailed as u32 | Terminated as u32;
    /// fmi2Set*.
    pub const SET: u32 = Instantiated as u32 | InitializationMode as u32 | StepComplete as u32;
    /// fmi2GetStatus and friends.
    pub const STATUS: u32 = StepComplete as u32 | StepFailed as u32 | Terminated as u32;
}

/// Masks of allowed states in FMI 3.0 Co-Simulation (the standard's state machine, §4.2.1).
pub mod mask3 {
    use super::State::*;
    /// Any state of a live instance.
    pub const ANY: u32 = super::mask::ANY | EventMode as u32;
    /// fmi3EnterInitializationMode.
    pub const INSTANTIATED: u32 = Instantiated as u32;
    /// fmi3ExitInitializationMode.
    pub const INIT: u32 = InitializationMode as u32;
    /// fmi3DoStep, fmi3EnterEventMode.
    pub const STEP: u32 = StepComplete as u32;
    /// fmi3EnterStepMode, fmi3UpdateDiscreteStates.
    pub const EVENT: u32 = EventMode as u32;
    /// fmi3Terminate.
    pub const TERMINATE: u32 = StepComplete as u32 | StepFailed as u32 | EventMode as u32;
    /// fmi3Get*.
    pub const GET: u32 = InitializationMode as u32
        | EventMode as u32
        | StepComplete as u32
        | StepFailed as u32
        | Terminated as u32;
    /// fmi3Set*.
    pub const SET: u32 =
        Instantiated as u32 | InitializationMode as u32 | EventMode as u32 | StepComplete as u32;
    /// fmi3GetOutputDerivatives.
    pub const OUTPUT_DERIVATIVES: u32 = StepComplete as u32 | StepFailed as u32 | Terminated as u32;
}
