//! What a fit found: estimates with their uncertainty, per run and shared, how well each run is
//! explained, and the work it took.

use crate::channels::{Channels, Signal};
use crate::predict::Prediction;
use vbs_model::params::Params;

/// Residuals above this many times the noise on a signal: the model does not explain the log.
pub const EXPLAINS_LIMIT: f64 = 10.0;

/// The estimate of one parameter.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Estimate {
    /// Fitted value.
    pub value: f64,
    /// Value in the params file (for a start coordinate: the logged value).
    pub initial: f64,
    /// Standard error (null where the log cannot determine the parameter).
    pub std_error: Option<f64>,
    /// 95 % interval (null likewise): the linear one, `value ± 1.96 std_error`, or the profile
    /// likelihood's where profiles were asked for.
    pub ci95: Option<[f64; 2]>,
    /// The profile likelihood's findings, where profiles were asked for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub profile: Option<crate::profile::ProfileSummary>,
}

impl Estimate {
    /// A value with its standard error (none: undetermined) and the linear 95 % interval.
    pub fn linear(value: f64, initial: f64, std_error: Option<f64>) -> Self {
        Self {
            value,
            initial,
            std_error,
            ci95: std_error.map(|se| [value - 1.96 * se, value + 1.96 * se]),
            profile: None,
        }
    }
}

/// A parameter's estimate by key.
pub type Named = (String, Estimate);

/// How well the model of a run's parameter set follows its log.
#[derive(Debug, Clone, PartialEq)]
pub struct Residuals {
    /// RMSE per signal [m, rad, A].
    pub rmse: Channels<f64>,
    /// RMSE over the measured signal's range (max − min; NaN for a flat signal).
    pub nrmse: Channels<f64>,
    /// The noise levels the residuals were weighted with.
    pub sigma: Channels<f64>,
    /// RMS residual over the noise level: about 1 where the model explains the log.
    pub noise_ratio: Channels<f64>,
}

impl Residuals {
    /// Of `prediction` against the log `data`, with noise levels `sigma`.
    pub fn of(prediction: &Prediction, data: &crate::log::LogData, sigma: Channels<f64>) -> Self {
        let series = data.signals();
        let rmse = prediction
            .as_ref()
            .zip(series)
            .map(|(p, s)| crate::predict::rms(p, &s.v));
        let range = series.map(|s| {
            let (lo, hi) =
                s.v.iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                        (lo.min(*v), hi.max(*v))
                    });
            hi - lo
        });
        Self {
            nrmse: rmse
                .zip(range)
                .map(|(e, r)| if r > 0.0 { e / r } else { f64::NAN }),
            noise_ratio: rmse.zip(sigma).map(|(e, s)| e / s),
            rmse,
            sigma,
        }
    }

    /// Whether the model explains the log: on every signal the residuals within
    /// [`EXPLAINS_LIMIT`] times its noise level.
    pub fn explains_log(&self) -> bool {
        self.noise_ratio.iter().all(|r| *r <= EXPLAINS_LIMIT)
    }

    /// The signals the model does not explain, with their ratio of residuals to noise, for a
    /// message.
    pub fn unexplained(&self) -> Vec<String> {
        self.noise_ratio
            .zip(self.rmse.zip(self.sigma))
            .signals()
            .filter(|(_, (r, _))| *r > EXPLAINS_LIMIT)
            .map(|(s, (r, (rmse, sigma)))| describe(s, *r, *rmse, *sigma))
            .collect()
    }
}

fn describe(s: Signal, ratio: f64, rmse: f64, sigma: f64) -> String {
    let (name, unit) = (s.name(), s.unit());
    format!(
        "{name}: residuals {ratio:.0} times the noise (RMSE {rmse:.3e} {unit} against a noise of {sigma:.1e} {unit})"
    )
}

/// What a fit found of one run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunResult {
    /// The run's name (its log).
    pub label: String,
    /// Its own parameters (in a fit of several runs).
    pub per_run: Vec<Named>,
    /// Its start coordinates fitted alongside ([`crate::coords::START_DEPTH`], …), or for a
    /// floating start the fitted set's floating pose (derived, without errors), and its fills
    /// where they were fitted.
    pub start: Vec<Named>,
    /// How well the fitted model follows it.
    pub residuals: Residuals,
    /// The best prediction.
    pub prediction: Prediction,
    /// The run's fitted parameter set (the shared parameters and its own).
    pub params: Params,
    /// The run started floating at rest.
    pub floating: bool,
    /// Half the sum of its squared weighted residuals at the optimum.
    pub cost: f64,
}

impl RunResult {
    /// Whether the fitted model explains this run's log ([`Residuals::explains_log`]).
    pub fn explains_log(&self) -> bool {
        self.residuals.explains_log()
    }
}

/// What a fit of one run or several found.
#[derive(Debug, Clone, PartialEq)]
pub struct JointResult {
    /// The shared parameters' estimates, in the order asked for (of one run: every free
    /// parameter).
    pub shared: Vec<Named>,
    /// Each run's.
    pub runs: Vec<RunResult>,
    /// Whether the optimiser converged and the polishing settled.
    pub converged: bool,
    /// Optimiser iterations (residual evaluations of the accepted path, best start).
    pub iterations: usize,
    /// Model simulations in all (each of a run; every start, the Jacobians, the covariance).
    pub simulations: usize,
    /// Starts tried.
    pub starts: usize,
    /// Warnings, each naming the parameters concerned.
    pub warnings: Vec<String>,
    /// The parameters' names (shared, then each run's own) and their correlation matrix (NaN
    /// where undetermined).
    pub correlation: (Vec<String>, Vec<Vec<f64>>),
    /// Half the sum of squared weighted residuals at the optimum.
    pub cost: f64,
    /// Where the cost's quadratic model is off at the optimum: the Δχ² a Gauss-Newton step
    /// on the accurate Jacobian predicted and no part of it gave (the optimum hopped off as
    /// far as that lowered the cost). The linear intervals are then not to be trusted along
    /// that step: a long valley whose floor the Jacobian does not resolve; the profile's are.
    pub quadratic_mismatch: Option<f64>,
    /// The optimum, for profiles.
    pub(crate) optimum: crate::profile::Optimum,
}

impl JointResult {
    /// Whether every run is explained.
    pub fn explains_logs(&self) -> bool {
        self.runs.iter().all(RunResult::explains_log)
    }
}

/// What a fit of one log found.
#[derive(Debug, Clone, PartialEq)]
pub struct FitResult {
    /// Estimates of the free parameters, in the order asked for.
    pub estimates: Vec<Named>,
    /// Estimates of the start coordinates fitted alongside ([`crate::coords::START_DEPTH`],
    /// [`crate::coords::START_PITCH`]); for a floating start the best set's pose (derived,
    /// without errors).
    pub start: Vec<Named>,
    /// RMSE per signal [m, rad, A].
    pub rmse: Channels<f64>,
    /// Whether the optimiser converged.
    pub converged: bool,
    /// Optimiser iterations (residual evaluations of the accepted path, best start).
    pub iterations: usize,
    /// Model simulations in all (every start, the Jacobians, the covariance).
    pub simulations: usize,
    /// Warnings, each naming the parameters concerned.
    pub warnings: Vec<String>,
    /// Correlation matrix of the free parameters (rows and columns in the order of
    /// `estimates`; NaN where undetermined).
    pub correlation: Vec<Vec<f64>>,
    /// The noise levels used.
    pub sigma: Channels<f64>,
    /// The best prediction.
    pub prediction: Prediction,
    /// The best parameter set.
    pub params: Params,
    /// Starts tried.
    pub starts: usize,
    /// The run started floating at rest (the start is each parameter set's floating
    /// equilibrium; `start` then holds the best set's pose, derived, without errors).
    pub floating: bool,
    /// Each signal's RMS residual over its noise level: about 1 where the model explains the
    /// log.
    pub noise_ratio: Channels<f64>,
    /// Half the sum of squared weighted residuals at the optimum.
    pub cost: f64,
}

impl FitResult {
    /// Whether the fitted model explains the log: on every signal the residuals within
    /// [`EXPLAINS_LIMIT`] times its noise level.
    pub fn explains_log(&self) -> bool {
        self.noise_ratio.iter().all(|r| *r <= EXPLAINS_LIMIT)
    }

    /// The signals the model does not explain, with their ratio of residuals to noise, for a
    /// message.
    pub fn unexplained(&self) -> Vec<String> {
        Residuals {
            rmse: self.rmse,
            nrmse: Channels::splat(f64::NAN),
            sigma: self.sigma,
            noise_ratio: self.noise_ratio,
        }
        .unexplained()
    }
}

impl From<JointResult> for FitResult {
    /// The fit of one run (the first, of several).
    fn from(mut j: JointResult) -> Self {
        let run = j.runs.swap_remove(0);
        Self {
            estimates: j.shared,
            start: run.start,
            rmse: run.residuals.rmse,
            converged: j.converged,
            iterations: j.iterations,
            simulations: j.simulations,
            warnings: j.warnings,
            correlation: j.correlation.1,
            sigma: run.residuals.sigma,
            prediction: run.prediction,
            params: run.params,
            starts: j.starts,
            floating: run.floating,
            noise_ratio: run.residuals.noise_ratio,
            cost: j.cost,
        }
    }
}
