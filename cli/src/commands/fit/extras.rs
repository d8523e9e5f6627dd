//! After the fit: held-out runs predicted with its estimates, each run left out in turn, and
//! the fitted parameter file.

use super::input::Loaded;
use super::report::{LeftOut, Moved, Validation, validation};
use crate::error::CliError;
use std::path::Path;
use vbs_fit::{Estimate, FitError, JointOptions, JointResult, Run, fit_runs};
use vbs_model::params::Params;

/// `params` with the estimates written in.
pub(super) fn with_estimates(
    params: &Params,
    estimates: &[(String, Estimate)],
) -> Result<Params, FitError> {
    let mut p = params.clone();
    for (key, e) in estimates {
        // The keys were checked against this set before the fit.
        p.set(key.as_str(), e.value)
            .map_err(|source| FitError::UnknownKey {
                list: vbs_fit::KeyList::Free,
                key: key.clone(),
                source: Box::new(source),
            })?;
    }
    Ok(p)
}

/// The held-out run `held` predicted by `params` with the estimates `shared` fixed and only
/// the `per_run` parameters (and its start) fitted, as a pool team does with a new day's
/// trim.
pub(super) fn validate(
    params: &Params,
    shared: &[(String, Estimate)],
    per_run: &[String],
    held: &Loaded,
    max_starts: usize,
    progress: &dyn Fn(usize),
) -> Result<Validation, FitError> {
    let base = with_estimates(params, shared)?;
    let run = Run {
        label: held.label(),
        data: &held.data,
        options: held.options.clone(),
    };
    let opts = JointOptions {
        max_starts,
        per_run: Vec::new(),
    };
    let j = fit_runs(&base, per_run, &[run], &opts, progress)?;
    let mut v = validation(held.label(), &j.runs[0], j.warnings.clone());
    v.parameters = super::report::reported(&j.shared, &j.warnings, false);
    Ok(v)
}

/// Each run left out in turn: the others refitted (their shared estimates against those of
/// all, in standard errors of all) and the left-out run predicted with them.
pub(super) fn leave_one_out(
    params: &Params,
    free: &[String],
    runs: &[Loaded],
    all: &JointResult,
    opts: &JointOptions,
    progress: &dyn Fn(usize),
) -> Result<Vec<LeftOut>, FitError> {
    let mut out = Vec::with_capacity(runs.len());
    for (k, left) in runs.iter().enumerate() {
        let others: Vec<Run<'_>> = runs
            .iter()
            .enumerate()
            .filter(|(r, _)| *r != k)
            .map(|(_, l)| Run {
                label: l.label(),
                data: &l.data,
                options: l.options.clone(),
            })
            .collect();
        let refit = fit_runs(params, free, &others, opts, progress)?;
        let shared: Vec<(String, Estimate)> = refit
            .shared
            .iter()
            .filter(|(key, _)| all.shared.iter().any(|(a, _)| a == key))
            .cloned()
            .collect();
        let parameters = shared
            .iter()
            .filter_map(|(key, e)| {
                let (_, a) = all.shared.iter().find(|(a, _)| a == key)?;
                let shift = a.std_error.map(|se| (e.value - a.value) / se);
                Some((
                    key.clone(),
                    Moved {
                        value: e.value,
                        shift_in_std_errors: shift,
                        null_reason: shift.is_none().then(|| {
                            "the fit of all runs does not determine it: no standard error to \
                             measure the move in"
                                .to_string()
                        }),
                    },
                ))
            })
            .collect();
        let prediction = validate(
            params,
            &shared,
            &opts.per_run,
            left,
            opts.max_starts,
            progress,
        )?;
        out.push(LeftOut {
            log: left.label(),
            parameters,
            prediction,
        });
    }
    Ok(out)
}

/// Write `params` with the estimates written in, each marked in its provenance with the logs
/// it was fitted to and its 95 % interval, to `path` (a parameter file every command loads).
pub(super) fn write_params(
    path: &Path,
    params: &Params,
    estimates: &[(String, Estimate)],
    logs: &[String],
) -> Result<(), CliError> {
    let mut p = with_estimates(params, estimates)
        .map_err(|e| CliError::Failed(format!("--params-out {}: {e}", path.display())))?;
    for (key, e) in estimates {
        let interval = match e.ci95 {
            Some([lo, hi]) => format!("95 % [{lo:.6e}, {hi:.6e}]"),
            None => "undetermined by the logs (no interval)".into(),
        };
        p.provenance.insert(
            key.clone(),
            format!("fitted: {}, {interval}", logs.join(", ")),
        );
    }
    p.source = path.display().to_string();
    std::fs::write(path, p.to_toml()).map_err(|e| {
        CliError::Failed(format!(
            "--params-out {}: cannot write it: {e}",
            path.display()
        ))
    })
}
