//! # vbs-fit
//!
//! Identification of the VBS model's unknown parameters from logs — pool recordings by
//! `vbs-bridge` or `vbs simulate --out x.mcap` runs, one schema: each log's input history is
//! rebuilt from `/vbs/actuators` (or `/vbs/command`), the model of a parameter set is driven
//! with it from the logged start, and the chosen free parameters are fitted by weighted
//! nonlinear least squares to depth, pitch and pump current — of one log, or of several at
//! once, with parameters shared by every run and others fitted once per run (the trim) — with
//! standard errors, 95 % intervals (linear, or from the profile likelihood) and correlations,
//! held-out runs predicted, and warnings for what the logs cannot determine. Pure: bytes in,
//! numbers out.

pub mod channels;
pub mod coords;
pub mod error;
pub mod fit;
pub mod joint;
pub mod log;
mod polish;
pub mod predict;
pub mod problem;
pub mod profile;
pub mod result;
mod search;
pub mod start;
mod uncertainty;

pub use channels::{Channels, Signal};
pub use error::{FailedStage, Failure, FitError, KeyList, SimFailure};
pub use fit::{FitOptions, fit};
pub use joint::{JointOptions, Run, RunOptions, default_per_run, fit_runs};
pub use log::{LogData, LogError, extract};
pub use profile::{CHI2_95, ProfileSummary, profile_intervals};
pub use result::{Estimate, FitResult, JointResult, Residuals, RunResult};
pub use start::{InitialFill, Pose};

use vbs_model::params::{Key, ParamKey, Params};

/// Check the keys to fit before any work: each a numeric parameter of `params`, named once.
pub fn check_free(params: &Params, keys: &[String]) -> Result<(), FitError> {
    if keys.is_empty() {
        return Err(FitError::NothingToFit);
    }
    coords::check_keys(params, keys, KeyList::Free)
}

/// The default free parameters: the vent nozzle efficiency, the neutral-buoyancy trim (the
/// buoyancy of the largest non-tank component and its position along the hull), and the motor
/// and pump constants the current shows (torque constant, resistance, displacement).
pub fn default_free(params: &Params) -> Vec<String> {
    let mut keys = vec![ParamKey::Table(Key::NozzleEfficiency).to_string()];
    keys.extend(default_per_run(params));
    keys.extend(
        [
            Key::MotorTorqueConstant,
            Key::MotorResistance,
            Key::PumpDisplacement,
        ]
        .map(|k| ParamKey::Table(k).to_string()),
    );
    keys
}
