//! The JSON of `vbs fit` (docs/interfaces.md §3.6): of one log as it always was; of several
//! logs the shared estimates and each run's; held-out runs, leave-one-out, and a failed fit's
//! last estimates.

use serde::Serialize;
use std::collections::BTreeMap;
use vbs_fit::{Channels, Estimate, JointResult, LogData, Residuals, RunResult};

/// The JSON of a fit of one log.
#[derive(Debug, Serialize)]
pub(super) struct Report {
    pub parameters: BTreeMap<String, Reported>,
    pub rmse: Rmse,
    pub converged: bool,
    /// The fitted model explains the log: on every signal residuals within 10 times the noise.
    pub explains_log: bool,
    pub iterations: usize,
    pub residual_plot: Option<String>,
    pub warnings: Vec<String>,
    pub correlation: Correlation,
    /// The start fitted alongside (a nuisance: the logged first samples are noisy), or, for a
    /// floating start, the floating pose of the fitted set (derived: no errors).
    pub start: BTreeMap<String, Reported>,
    /// Whether the run was taken to start floating at the surface.
    pub start_floating: bool,
    /// What was taken from the log's metadata (how the run was made): `params`,
    /// `initial_fill`, `start`.
    pub from_log_metadata: Vec<&'static str>,
    /// The noise levels the residuals were weighted with.
    pub sigma: Rmse,
    pub simulations: usize,
    pub starts: usize,
    pub samples: Samples,
    pub input_source: &'static str,
    pub params: String,
    /// Held-out runs predicted with the estimates (only where `--validate` asked).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub validation: Option<Vec<Validation>>,
    /// The fitted parameter file written (only where `--params-out` asked).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub params_out: Option<String>,
    /// The profiles drawn (only where `--plot-profiles` asked).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub profile_plots: Option<Vec<String>>,
    pub wall_time_s: f64,
}

/// The JSON of a fit of several logs: the shared estimates, then each run's.
#[derive(Debug, Serialize)]
pub(super) struct JointReport {
    /// Each run: its log, its own estimates, its start, how well the model follows it.
    pub runs: Vec<RunReport>,
    /// The shared parameters' estimates.
    pub parameters: BTreeMap<String, Reported>,
    pub converged: bool,
    /// Every run explained.
    pub explains_logs: bool,
    pub iterations: usize,
    pub warnings: Vec<String>,
    /// The parameters (shared, then each run's own, named with their run) and their
    /// correlations.
    pub correlation: Correlation,
    /// The parameters fitted once per run.
    pub per_run: Vec<String>,
    pub simulations: usize,
    pub starts: usize,
    pub params: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub validation: Option<Vec<Validation>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub leave_one_out: Option<Vec<LeftOut>>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub params_out: Option<String>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub profile_plots: Option<Vec<String>>,
    pub wall_time_s: f64,
}

/// One run of a fit of several.
#[derive(Debug, Serialize)]
pub(super) struct RunReport {
    pub log: String,
    /// Its own parameters (the per-run ones).
    pub parameters: BTreeMap<String, Reported>,
    pub start: BTreeMap<String, Reported>,
    pub start_floating: bool,
    pub rmse: Rmse,
    /// RMSE over the measured signal's range (null for a flat signal).
    pub nrmse: Nrmse,
    pub explains_log: bool,
    pub sigma: Rmse,
    pub from_log_metadata: Vec<&'static str>,
    pub samples: Samples,
    pub input_source: &'static str,
    pub residual_plot: Option<String>,
}

/// A held-out run predicted with the shared estimates, only its per-run parameters fitted.
#[derive(Debug, Serialize)]
pub(super) struct Validation {
    pub log: String,
    /// Its per-run parameters fitted (the shared ones fixed at the estimates).
    pub parameters: BTreeMap<String, Reported>,
    pub rmse: Rmse,
    pub nrmse: Nrmse,
    /// The model with the estimates explains it.
    pub explains_log: bool,
    pub warnings: Vec<String>,
}

/// A run left out: how far each shared estimate moves without it, and how well the others'
/// estimates predict it.
#[derive(Debug, Serialize)]
pub(super) struct LeftOut {
    pub log: String,
    /// Each shared estimate without the run, and its move in standard errors of the fit of
    /// all runs.
    pub parameters: BTreeMap<String, Moved>,
    /// The left-out run predicted (its per-run parameters fitted).
    pub prediction: Validation,
}

/// A shared estimate refitted without a run.
#[derive(Debug, Serialize)]
pub(super) struct Moved {
    pub value: f64,
    /// Its move from the estimate of all runs, in that estimate's standard errors (null where
    /// it has none).
    pub shift_in_std_errors: Option<f64>,
    /// Why the shift is null (absent when it is not).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub null_reason: Option<String>,
}

/// A fit that failed: what it had reached, why, and what to do.
#[derive(Debug, Serialize)]
pub(super) struct FailureReport {
    pub failed: &'static str,
    pub reason: String,
    /// The last estimates (the best point reached, else the start), each coordinate by name.
    pub estimates: BTreeMap<String, f64>,
    /// Their cost (half the weighted sum of squares), where they could be simulated.
    pub cost: Option<f64>,
    /// The simulation that failed.
    pub simulation: Option<FailedSimulation>,
    pub next_step: String,
    pub params: String,
    pub wall_time_s: f64,
}

#[derive(Debug, Serialize)]
pub(super) struct FailedSimulation {
    pub log: String,
    /// The time it reached [s] (null: it could not start).
    pub t_s: Option<f64>,
    pub reason: String,
}

#[derive(Debug, Serialize)]
pub(super) struct Rmse {
    pub depth_m: f64,
    pub pitch_rad: f64,
    pub current_a: f64,
}

impl From<Channels<f64>> for Rmse {
    fn from(c: Channels<f64>) -> Self {
        Self {
            depth_m: c.depth,
            pitch_rad: c.pitch,
            current_a: c.current,
        }
    }
}

/// NRMSE per signal (dimensionless; null for a flat signal).
#[derive(Debug, Serialize)]
pub(super) struct Nrmse {
    pub depth: Option<f64>,
    pub pitch: Option<f64>,
    pub current: Option<f64>,
    /// Why one is null (absent when none is).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub null_reason: Option<String>,
}

impl From<Channels<f64>> for Nrmse {
    fn from(c: Channels<f64>) -> Self {
        let c = c.map(|v| v.is_finite().then_some(v));
        let flat: Vec<&str> = [
            ("depth", c.depth),
            ("pitch", c.pitch),
            ("current", c.current),
        ]
        .iter()
        .filter(|(_, v)| v.is_none())
        .map(|(n, _)| *n)
        .collect();
        Self {
            depth: c.depth,
            pitch: c.pitch,
            current: c.current,
            null_reason: (!flat.is_empty()).then(|| {
                format!(
                    "{}: the measured signal is flat (no range to divide by)",
                    flat.join(", ")
                )
            }),
        }
    }
}

#[derive(Debug, Serialize)]
pub(super) struct Correlation {
    pub names: Vec<String>,
    /// Null where a parameter is undetermined.
    pub matrix: Vec<Vec<Option<f64>>>,
    /// Which parameters have no correlations, and why (absent when all have).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub null_reason: Option<String>,
}

impl Correlation {
    pub fn of(names: Vec<String>, matrix: &[Vec<f64>]) -> Self {
        let matrix: Vec<Vec<Option<f64>>> = matrix
            .iter()
            .map(|row| row.iter().map(|c| c.is_finite().then_some(*c)).collect())
            .collect();
        let without: Vec<&str> = names
            .iter()
            .zip(&matrix)
            .filter(|(_, row)| row.iter().any(Option::is_none))
            .map(|(n, _)| n.as_str())
            .collect();
        let null_reason = (!without.is_empty()).then(|| {
            format!(
                "null where a parameter the log does not determine meets another: {} (see \
                 parameters)",
                without.join(", ")
            )
        });
        Self {
            names,
            matrix,
            null_reason,
        }
    }
}

/// An estimate as reported: where its error and interval are null, why.
#[derive(Debug, Serialize)]
pub(super) struct Reported {
    #[serde(flatten)]
    pub estimate: Estimate,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub null_reason: Option<String>,
}

/// Why the log cannot determine `name`: the fit's warning about it, else the general reason.
fn undetermined(name: &str, warnings: &[String]) -> String {
    let head = format!("{name}: ");
    match warnings.iter().find_map(|w| w.strip_prefix(&head)) {
        Some(w) => format!("the log does not determine it: {w}"),
        None => "the log does not determine it (the residuals do not change with it, or only as \
                 with the other free parameters)"
            .to_string(),
    }
}

/// The estimates with a reason beside each null error; a start derived rather than fitted (a
/// floating start's pose) says so.
pub(super) fn reported(
    estimates: &[(String, Estimate)],
    warnings: &[String],
    derived: bool,
) -> BTreeMap<String, Reported> {
    estimates
        .iter()
        .map(|(name, e)| {
            let null = e.std_error.is_none() || e.ci95.is_none();
            let null_reason = null.then(|| {
                if derived {
                    "derived, not fitted: the floating pose of the fitted set, so it has no \
                     error of its own"
                        .to_string()
                } else {
                    undetermined(name, warnings)
                }
            });
            (
                name.clone(),
                Reported {
                    estimate: e.clone(),
                    null_reason,
                },
            )
        })
        .collect()
}

#[derive(Debug, Serialize)]
pub(super) struct Samples {
    pub depth: usize,
    pub pitch: usize,
    pub current: usize,
    pub input_changes: usize,
}

impl Samples {
    pub fn of(data: &LogData) -> Self {
        Self {
            depth: data.depth.len(),
            pitch: data.pitch.len(),
            current: data.current.len(),
            input_changes: data.inputs.len().saturating_sub(1),
        }
    }
}

/// A validation's JSON of its fit.
pub(super) fn validation(log: String, r: &RunResult, warnings: Vec<String>) -> Validation {
    Validation {
        log,
        parameters: reported(&r.per_run, &warnings, false),
        rmse: Rmse::from(r.residuals.rmse),
        nrmse: Nrmse::from(r.residuals.nrmse),
        explains_log: r.explains_log(),
        warnings,
    }
}

/// A run's JSON in a fit of several.
pub(super) fn run_report(
    r: &RunResult,
    data: &LogData,
    from_log: Vec<&'static str>,
    plot: Option<String>,
) -> RunReport {
    let Residuals {
        rmse, nrmse, sigma, ..
    } = r.residuals;
    RunReport {
        log: r.label.clone(),
        parameters: reported(&r.per_run, &[], false),
        start: reported(&r.start, &[], r.floating),
        start_floating: r.floating,
        rmse: Rmse::from(rmse),
        nrmse: Nrmse::from(nrmse),
        explains_log: r.explains_log(),
        sigma: Rmse::from(sigma),
        from_log_metadata: from_log,
        samples: Samples::of(data),
        input_source: data.input_source,
        residual_plot: plot,
    }
}

/// The shared estimates by key.
pub(super) fn shared(j: &JointResult) -> BTreeMap<String, Reported> {
    reported(&j.shared, &j.warnings, false)
}
