//! The fit of one log: weighted nonlinear least squares of the model of a parameter set driven
//! by the log's inputs to its depth, pitch and pump current; Levenberg–Marquardt on
//! transformed parameters that keep each inside its physical range; uncertainty from the
//! Jacobian at the optimum. The special case of [`crate::joint::fit_runs`], exactly as it
//! always was.

use crate::channels::Channels;
use crate::error::FitError;
use crate::joint::{JointOptions, Run, RunOptions, fit_runs};
use crate::log::LogData;
use crate::start::{InitialFill, Pose};
use vbs_model::params::Params;

pub use crate::joint::SIGMA_FLOOR;
pub use crate::polish::{POLISH_DECREASE, POLISH_STEPS};
pub use crate::predict::{Prediction, predict};
pub use crate::result::{EXPLAINS_LIMIT, Estimate, FitResult};
pub use crate::search::{FIRST_START_PATIENCE, LM_TOLERANCE, POOR_FIT};
pub use crate::start::{logged_start, starts_at_surface};
pub use crate::uncertainty::{
    CORRELATED_SPREAD, CORRELATION_LIMIT, ERROR_MARGIN, RANK_FLOOR, RANK_TOLERANCE,
};

/// Fit options of one log.
#[derive(Debug, Clone, PartialEq)]
pub struct FitOptions {
    /// Noise levels to use instead of estimating them [m, rad, A].
    pub sigma: Channels<Option<f64>>,
    /// Largest number of starts.
    pub max_starts: usize,
    /// The initial depth and pitch, fixed, instead of fitting them from the log's first
    /// samples.
    pub start: Option<Pose>,
    /// The tanks' fills at the start.
    pub initial_fill: InitialFill,
    /// Whether the log starts with the vehicle floating at rest (then the start is the
    /// floating equilibrium of each parameter set tried and its fills); None: decided from
    /// the log (floating when the logged start has the vehicle at the surface).
    pub floating: Option<bool>,
    /// Where the model does not explain the log with the params' fills at the start (the fills
    /// not given), fit both fills at the start alongside and keep that if it does better.
    pub search_fills: bool,
    /// Fit the fills at the start (fore, aft) alongside, from these values.
    pub fit_fills: Option<[f64; 2]>,
}

impl Default for FitOptions {
    fn default() -> Self {
        let run = RunOptions::default();
        Self {
            sigma: run.sigma,
            max_starts: JointOptions::default().max_starts,
            start: run.start,
            initial_fill: run.initial_fill,
            floating: run.floating,
            search_fills: run.search_fills,
            fit_fills: run.fit_fills,
        }
    }
}

impl FitOptions {
    /// The options of its run.
    pub fn run(&self) -> RunOptions {
        RunOptions {
            sigma: self.sigma,
            start: self.start,
            initial_fill: self.initial_fill,
            floating: self.floating,
            search_fills: self.search_fills,
            fit_fills: self.fit_fills,
        }
    }
}

/// Fit the free parameters of `params` to `data`.
pub fn fit(
    params: &Params,
    free_keys: &[String],
    data: &LogData,
    opts: &FitOptions,
    progress: &dyn Fn(usize),
) -> Result<FitResult, FitError> {
    let run = Run {
        label: "the log".into(),
        data,
        options: opts.run(),
    };
    let joint = JointOptions {
        max_starts: opts.max_starts,
        per_run: Vec::new(),
    };
    fit_runs(params, free_keys, &[run], &joint, progress).map(FitResult::from)
}
