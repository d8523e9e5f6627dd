//! The fit's result as text (without `--json`).

use super::report::{JointReport, Report, Reported, Validation};
use crate::error::CliError;
use crate::out::outln;
use std::collections::BTreeMap;

fn estimates(parameters: &BTreeMap<String, Reported>, indent: &str) -> Result<(), CliError> {
    for (k, e) in parameters {
        let e = &e.estimate;
        match (e.std_error, e.ci95) {
            (Some(se), Some([lo, hi])) => outln!(
                "{indent}{k} = {:.6e} ± {se:.2e} (95 %: {lo:.6e} … {hi:.6e}; from {:.6e})",
                e.value,
                e.initial
            )?,
            _ => outln!(
                "{indent}{k} = {:.6e} (undetermined by this log; from {:.6e})",
                e.value,
                e.initial
            )?,
        }
    }
    Ok(())
}

fn validations(v: &Option<Vec<Validation>>) -> Result<(), CliError> {
    for v in v.iter().flatten() {
        outln!(
            "held out {}: depth NRMSE {}, explains it: {}",
            v.log,
            v.nrmse
                .depth
                .map_or("-".into(), |n| format!("{:.2} %", 100.0 * n)),
            v.explains_log
        )?;
        estimates(&v.parameters, "  ")?;
    }
    Ok(())
}

/// One log's.
pub(super) fn single(r: &Report) -> Result<(), CliError> {
    estimates(&r.parameters, "")?;
    outln!(
        "rmse: depth {:.4} m, pitch {:.5} rad, current {:.4} A; converged {} after {} iterations, {} simulations",
        r.rmse.depth_m,
        r.rmse.pitch_rad,
        r.rmse.current_a,
        r.converged,
        r.iterations,
        r.simulations
    )?;
    if let Some(p) = &r.residual_plot {
        outln!("plot: {p}")?;
    }
    validations(&r.validation)?;
    if let Some(p) = &r.params_out {
        outln!("fitted parameters: {p}")?;
    }
    Ok(())
}

/// Several logs'.
pub(super) fn joint(r: &JointReport) -> Result<(), CliError> {
    outln!("shared by the {} runs:", r.runs.len())?;
    estimates(&r.parameters, "  ")?;
    for run in &r.runs {
        outln!(
            "{}: rmse depth {:.4} m, pitch {:.5} rad, current {:.4} A; explains it: {}",
            run.log,
            run.rmse.depth_m,
            run.rmse.pitch_rad,
            run.rmse.current_a,
            run.explains_log
        )?;
        estimates(&run.parameters, "  ")?;
        if let Some(p) = &run.residual_plot {
            outln!("  plot: {p}")?;
        }
    }
    outln!(
        "converged {} after {} iterations, {} simulations",
        r.converged,
        r.iterations,
        r.simulations
    )?;
    validations(&r.validation)?;
    for l in r.leave_one_out.iter().flatten() {
        let moves: Vec<String> = l
            .parameters
            .iter()
            .map(|(k, m)| {
                m.shift_in_std_errors
                    .map_or(format!("{k} {:.6e}", m.value), |s| format!("{k} {s:+.1} σ"))
            })
            .collect();
        outln!(
            "without {}: {}; it predicted with depth NRMSE {}",
            l.log,
            moves.join(", "),
            l.prediction
                .nrmse
                .depth
                .map_or("-".into(), |n| format!("{:.2} %", 100.0 * n))
        )?;
    }
    if let Some(p) = &r.params_out {
        outln!("fitted parameters: {p}")?;
    }
    Ok(())
}
