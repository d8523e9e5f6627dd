//! The FMI 2.0 Co-Simulation state machine's vocabulary: fmi2Status, the states an instance
//! can be in, and the masks of the states each call is allowed in (as the Reference FMUs keep
//! them). The instance checks every call against its mask.

/// fmi2Status.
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

/// The FMI 2.0 Co-Simulation states an instance can be in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum State {
    /// After fmi2Instantiate or fmi2Reset.
    Instantiated = 1,
    /// Between Enter- and ExitInitializationMode.
    InitializationMode = 2,
    /// After initialisation and after each successful step.
    StepComplete = 4,
    /// After a step that failed (not used: failures terminate).
    StepFailed = 8,
    /// After fmi2Terminate or an error.
    Terminated = 16,
}

impl State {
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
