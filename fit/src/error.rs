//! Why a fit cannot be made or did not succeed. The words here are the fit's; the command line
//! composes the user's (its flag names, what to try next) from the variants.

use vbs_model::params::ParamError;

/// Which list of keys a refused key came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum KeyList {
    /// The free parameters, shared by every run.
    Free,
    /// The parameters fitted once per run.
    PerRun,
}

/// A model simulation that could not be made: of which run, where it stopped, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct SimFailure {
    /// The run (its index among the logs fitted).
    pub run: usize,
    /// The time it reached [s] (None: it could not start — no vehicle, no floating pose).
    pub t: Option<f64>,
    /// Why.
    pub reason: String,
}

impl std::fmt::Display for SimFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.t {
            Some(t) => write!(f, "run {} at t = {t:.3} s: {}", self.run, self.reason),
            None => write!(f, "run {}, at its start: {}", self.run, self.reason),
        }
    }
}

/// What a fit that failed had reached.
#[derive(Debug, Clone, PartialEq)]
pub struct Failure {
    /// What could not be done.
    pub stage: FailedStage,
    /// The last estimates (the best point reached, else the start), each coordinate by name.
    pub estimates: Vec<(String, f64)>,
    /// Their cost (half the weighted sum of squares), where they could be simulated.
    pub cost: Option<f64>,
    /// The simulation that failed, if one did.
    pub simulation: Option<SimFailure>,
}

/// Where a fit failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FailedStage {
    /// No start could be simulated, even stepped back towards the parameter set's values.
    NoStart,
    /// The optimum's neighbourhood could not be simulated for its Jacobian.
    AroundOptimum,
}

impl std::fmt::Display for FailedStage {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            FailedStage::NoStart => "the model could not be simulated at any start",
            FailedStage::AroundOptimum => "the model could not be simulated around the optimum",
        })
    }
}

/// Why a fit cannot be made, or failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// No key to fit.
    #[error("no parameter to fit")]
    NothingToFit,
    /// No log to fit.
    #[error("no log to fit")]
    NoRuns,
    /// A key named twice.
    #[error("{key}: named twice")]
    NamedTwice {
        /// Its list.
        list: KeyList,
        /// The key.
        key: String,
    },
    /// A key the parameter set does not have.
    #[error("{key}: {source}")]
    UnknownKey {
        /// Its list.
        list: KeyList,
        /// The key.
        key: String,
        /// Why (boxed: the parameter table's error is large).
        source: Box<ParamError>,
    },
    /// A key that is not a number.
    #[error(
        "{key}: not a number, cannot be fitted (the topology is a choice of the parameter set)"
    )]
    NotANumber {
        /// Its list.
        list: KeyList,
        /// The key.
        key: String,
    },
    /// Neutral fills for a run that starts floating.
    #[error(
        "run {run} starts floating at the surface, which a vehicle at its neutral fills (W = B) cannot do"
    )]
    NeutralFloating {
        /// The run.
        run: usize,
    },
    /// The fit ran and failed: what it had reached.
    #[error("{}{}", .0.stage, .0.simulation.as_ref().map(|s| format!(" ({s})")).unwrap_or_default())]
    Failed(Box<Failure>),
}
