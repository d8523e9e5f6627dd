//! `vbs analyze …`: the design analyses, as JSON or a summary, each with an optional plot.

use crate::cli::{Analyze, OutputSel, ParamsSel};
use crate::commands::{load_params, print_result};
use crate::design::force_params;
use crate::error::CliError;
use crate::figures::analysis_plots;
use crate::plot;
use vbs_model::actuator::Actuator;
use vbs_model::analysis::{self, cabs, efficiency, force, size, vent};
use vbs_model::params::Params;

/// Run one analysis.
pub fn run(a: Analyze) -> Result<(), CliError> {
    let out = output_of(&a);
    // A plot file the command cannot write is refused before any work.
    if let Some(path) = &out.plot {
        plot::check_extension(path).map_err(|e| plot_error(path, e))?;
    }
    let params = load_params(params_of(&a))?;
    let done = evaluate(&a, &params)?;
    if let Some(path) = &out.plot {
        let fig = (done.figure)()?;
        plot::render_to(&fig, path).map_err(|e| plot_error(path, e))?;
    }
    print_result(&done.json, out.json)
}

/// An analysis evaluated: the JSON `vbs analyze … --json` prints, and its plot (drawn on
/// demand).
pub struct Evaluation {
    /// The result, field for field as printed.
    pub json: serde_json::Value,
    /// Builds the analysis' figure around the point asked for.
    pub figure: Box<dyn FnOnce() -> Result<plot::Figure, CliError>>,
}

/// Evaluate analysis `a` (its own flags; its `--params`/`--set` are not read here) on the
/// parameter set `params`: what `vbs analyze` prints and what `vbs sweep` writes in a row.
pub fn evaluate(a: &Analyze, params: &Params) -> Result<Evaluation, CliError> {
    match *a {
        Analyze::FillLimit { voltage, depth, .. } => {
            let act = Actuator::from_params(params);
            let v = voltage.unwrap_or(params.actuator.nominal_voltage);
            let r = analysis::fill_limit(&act, v, depth)?;
            done(&r, move || analysis_plots::fill_limit(&act, v, depth))
        }
        Analyze::Force {
            depth_limit,
            pressure_limit,
            safety_factor,
            voltage,
            depth,
            ..
        } => {
            let params = force_params(params, depth_limit, pressure_limit, safety_factor)?;
            let act = Actuator::from_params(&params);
            let v = voltage.unwrap_or(params.actuator.nominal_voltage);
            let r = force::max_force(&act, v, depth)?;
            done(&r, move || {
                analysis_plots::force(&params, v, depth, depth_limit, pressure_limit)
            })
        }
        Analyze::VentTime {
            vent_ratio,
            from_fill,
            to_fill,
            depth,
            rtol,
            ..
        } => {
            check_rtol(rtol)?;
            let act = Actuator::from_params(params);
            let r = vent::vent_time(&act, vent_ratio, from_fill, to_fill, depth, rtol)?;
            let json = to_json(&r)?;
            done_json(json, move || {
                Ok(analysis_plots::vent(
                    &act, &r, vent_ratio, from_fill, to_fill, depth,
                ))
            })
        }
        Analyze::Efficiency {
            voltage,
            displacement,
            curve_points,
            rtol,
            ..
        } => {
            check_rtol(rtol)?;
            let mut params = params.clone();
            if let Some(d) = displacement {
                params.actuator.pump_displacement = d;
                params
                    .provenance
                    .insert("actuator.pump_displacement".into(), "--displacement".into());
                params
                    .validate()
                    .map_err(|e| CliError::BadInput(format!("--displacement {d}: {e}")))?;
            }
            let act = Actuator::from_params(&params);
            let v = voltage.unwrap_or(params.actuator.nominal_voltage);
            let r = efficiency::efficiency(&act, v, rtol, curve_points)?;
            let json = to_json(&r)?;
            done_json(json, move || Ok(analysis_plots::efficiency(&act, v, &r)))
        }
        Analyze::Cabs {
            depth,
            fill,
            cabs_pressure,
            cycles,
            efficiency: beta,
            water_volume,
            safety_factor,
            ..
        } => {
            let sigma = safety_factor.unwrap_or_else(|| params.safety_factor());
            let beta = match beta {
                Some(b) => b,
                None => default_efficiency(params, depth, sigma)?,
            };
            let input = cabs::CabsInput {
                depth,
                fill,
                cabs_pressure,
                cycles,
                efficiency: beta,
                water_volume,
                safety_factor: sigma,
                energy_density: cabs::LIPO_ENERGY_DENSITY,
                r_air: cabs::R_AIR,
                temperature: cabs::T_AIR,
            };
            let env = params.environment;
            let r = cabs::compare(&env, &input)?;
            done(&r, move || analysis_plots::cabs(&env, &input))
        }
        Analyze::Size {
            neutral_volume,
            max_force,
            tank_volume,
            voltage,
            ..
        } => {
            let act = Actuator::from_params(params);
            let v = voltage.unwrap_or(params.actuator.nominal_voltage);
            let input = size::SizeInput {
                neutral_volume,
                max_force,
                tank_volume,
            };
            let r = size::size(&act, v, &input)?;
            let json = to_json(&r)?;
            done_json(json, move || Ok(analysis_plots::size(&act, &r)))
        }
    }
}

/// The parameter selection of an analysis.
pub fn params_of(a: &Analyze) -> &ParamsSel {
    match a {
        Analyze::FillLimit { p, .. }
        | Analyze::Force { p, .. }
        | Analyze::VentTime { p, .. }
        | Analyze::Efficiency { p, .. }
        | Analyze::Cabs { p, .. }
        | Analyze::Size { p, .. } => p,
    }
}

fn to_json<T: serde::Serialize>(result: &T) -> Result<serde_json::Value, CliError> {
    serde_json::to_value(result)
        .map_err(|e| CliError::Failed(format!("cannot encode the result: {e}")))
}

fn done<T: serde::Serialize>(
    result: &T,
    figure: impl FnOnce() -> Result<plot::Figure, CliError> + 'static,
) -> Result<Evaluation, CliError> {
    done_json(to_json(result)?, figure)
}

fn done_json(
    json: serde_json::Value,
    figure: impl FnOnce() -> Result<plot::Figure, CliError> + 'static,
) -> Result<Evaluation, CliError> {
    Ok(Evaluation {
        json,
        figure: Box::new(figure),
    })
}

/// The output selection of an analysis.
fn output_of(a: &Analyze) -> &OutputSel {
    match a {
        Analyze::FillLimit { out, .. }
        | Analyze::Force { out, .. }
        | Analyze::VentTime { out, .. }
        | Analyze::Efficiency { out, .. }
        | Analyze::Cabs { out, .. }
        | Analyze::Size { out, .. } => out,
    }
}

/// `--plot PATH` could not be drawn: a bad name is the user's (exit 2), the rest the work's.
fn plot_error(path: &std::path::Path, e: plot::PlotError) -> CliError {
    match e {
        plot::PlotError::Extension { .. } | plot::PlotError::Io { .. } => {
            CliError::BadInput(format!("--plot {}: {e}", path.display()))
        }
        other => CliError::Failed(format!("--plot {}: {other}", path.display())),
    }
}

fn check_rtol(rtol: f64) -> Result<(), CliError> {
    if (1e-14..=1e-2).contains(&rtol) {
        Ok(())
    } else {
        Err(CliError::BadInput(format!(
            "--rtol {rtol}: outside what the integrator accepts (allowed: 1e-14 <= rtol <= 1e-2)"
        )))
    }
}

/// β̄ at the nominal voltage of a VBS whose precharge follows eq. 3 at the cycle depth.
fn default_efficiency(params: &Params, depth: f64, sigma: f64) -> Result<f64, CliError> {
    if !depth.is_finite() || depth < 0.0 {
        return Err(CliError::BadInput(format!(
            "--depth {depth}: the cycle depth must be a finite number of metres (allowed: >= 0)"
        )));
    }
    let p = params.with_depth_limit(depth, Some(sigma))?;
    let act = Actuator::from_params(&p);
    let e = efficiency::efficiency(&act, p.actuator.nominal_voltage, 1e-8, 0)?;
    e.average_efficiency.ok_or_else(|| {
        CliError::BadInput(format!(
            "at {} V the pump cannot fill a tank precharged for {depth} m, so there is no \
             average efficiency to use: give --efficiency",
            p.actuator.nominal_voltage
        ))
    })
}
