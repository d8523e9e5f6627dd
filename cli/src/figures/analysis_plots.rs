//! The plots of `vbs analyze … --plot FILE`: the analysis' curve around the point asked for.

use crate::design::{deepest_design_depth, force_params};
use crate::error::CliError;
use crate::plot::{Dash, Figure, Legend, Panel, Series};
use vbs_model::actuator::Actuator;
use vbs_model::analysis::cabs::{CabsInput, compare};
use vbs_model::analysis::efficiency::Efficiency;
use vbs_model::analysis::size::{Size, SizeInput, size as size_of};
use vbs_model::analysis::vent::VentTime;
use vbs_model::analysis::{force as force_analysis, linspace};
use vbs_model::params::{Environment, Params};

fn point(label: &str, x: f64, y: f64) -> Series {
    Series::new(label, vec![x], vec![y]).color(5).markers()
}

/// Eq. 14 against depth at the voltage asked for, with the point.
pub fn fill_limit(act: &Actuator, voltage: f64, depth: f64) -> Result<Figure, CliError> {
    let z = linspace(0.0, (2.0 * depth).max(60.0), 241);
    let y = z
        .iter()
        .map(|&zz| act.stall_fill_limit(voltage, zz))
        .collect();
    let panel = Panel::new(
        format!("{voltage} V, precharge {:.2} bar", act.precharge / 1e5),
        "Depth Z [m]",
        "Fill fraction limit [-]",
    )
    .legend(Legend::LowerRight)
    .series(Series::new("eq. 14", z, y).color(0))
    .series(point(
        "asked",
        depth.max(0.0),
        act.stall_fill_limit(voltage, depth),
    ));
    Ok(Figure::new("fill_limit", "Stall fill-fraction limit").panel(panel))
}

/// Eq. 13 against the design depth at the pressure limit asked for.
///
/// The curve ends where the precharge of eq. 3 reaches the pressure limit (deeper designs do
/// not exist: no water could be pumped), and the panel's title says so; any other failure at a
/// point of the sweep fails the plot, naming the point.
pub fn force(
    params: &Params,
    voltage: f64,
    depth: f64,
    zmax: f64,
    plim: f64,
) -> Result<Figure, CliError> {
    let sigma = params.actuator.safety_factor.unwrap_or(f64::NAN);
    let sweep_end = (2.0 * zmax).max(100.0);
    let deepest = deepest_design_depth(sigma, plim, &params.environment);
    let end = deepest.map_or(sweep_end, |d| d.min(sweep_end));
    let (mut x, mut y) = (Vec::new(), Vec::new());
    for z in linspace(0.0, end, 201) {
        let p = force_params(params, z, plim, None).map_err(|e| {
            CliError::Failed(format!("the force plot at a design depth of {z} m: {e}"))
        })?;
        let f = force_analysis::max_force(&Actuator::from_params(&p), voltage, depth)?;
        x.push(z);
        y.push(f.max_force_n);
    }
    let at = force_params(params, zmax, plim, None)?;
    let f = force_analysis::max_force(&Actuator::from_params(&at), voltage, depth)?;
    let title = format!(
        "Pg,f = {:.1} bar, {voltage} V, tank at {depth} m, σ = {sigma}",
        plim / 1e5
    );
    // Where the precharge reaches the pressure limit before the sweep's end, say so.
    let label = if deepest.is_some_and(|d| d < sweep_end) {
        format!("eq. 13 (ends at {end:.1} m: Pg0 = Pg,f)")
    } else {
        "eq. 13".to_string()
    };
    let panel = Panel::new(
        title,
        "Depth limit Zmax [m]",
        "Max. bidirectional force [N]",
    )
    .legend(Legend::UpperRight)
    .series(Series::new(label, x, y).color(0))
    .series(point("asked", zmax, f.max_force_n));
    Ok(Figure::new("force", "Maximum bidirectional force").panel(panel))
}

/// The venting trajectory.
pub fn vent(r: &VentTime, kappa: f64) -> Figure {
    let panel = Panel::new(
        format!("kappa = {kappa:e}"),
        "Time [s]",
        "Fill fraction h [-]",
    )
    .legend(Legend::UpperRight)
    .series(Series::new("venting", r.curve.t_s.clone(), r.curve.fill.clone()).color(0));
    Figure::new("vent_time", format!("Venting: {:.3} s", r.vent_time_s)).panel(panel)
}

/// The instantaneous efficiency along the fill.
pub fn efficiency(r: &Efficiency) -> Figure {
    let c = r.curve.clone().unwrap_or_default();
    let title = match r.average_efficiency {
        Some(b) => format!("Efficiency along the fill: average {:.1} %", b * 100.0),
        None => "The pump cannot start".to_string(),
    };
    let panel = Panel::new(
        &title,
        "Fill fraction h [-]",
        "Instantaneous efficiency beta [-]",
    )
    .y_range(0.0, 1.0)
    .legend(Legend::LowerLeft)
    .series(Series::new("beta (eq. 15)", c.fill, c.efficiency).color(0));
    Figure::new("efficiency", "Instantaneous system efficiency").panel(panel)
}

/// Storage volumes against the VBS efficiency, with the CABS's as a line and the break-even.
pub fn cabs(env: &Environment, input: &CabsInput) -> Result<Figure, CliError> {
    let betas = linspace(0.05, 1.0, 96);
    let mut vbs = Vec::new();
    let mut cabs = Vec::new();
    for &b in &betas {
        let c = compare(
            env,
            &CabsInput {
                efficiency: b,
                ..*input
            },
        )?;
        vbs.push(c.vbs_storage_volume_m3);
        cabs.push(c.cabs_storage_volume_m3);
    }
    let at = compare(env, input)?;
    let panel = Panel::new(
        format!(
            "{} m, H = {}, {} bar, N = {}",
            input.depth,
            input.fill,
            input.cabs_pressure / 1e5,
            input.cycles
        ),
        "VBS average efficiency [-]",
        "Energy storage volume [m^3]",
    )
    .log_y()
    .legend(Legend::UpperRight)
    .series(Series::new("VBS (eq. 21)", betas.clone(), vbs).color(0))
    .series(
        Series::new("CABS (eq. 20)", betas, cabs)
            .color(1)
            .dash(Dash::Dashed),
    )
    .series(point("asked", input.efficiency, at.vbs_storage_volume_m3));
    Ok(Figure::new("cabs", "Energy storage volume, VBS against CABS").panel(panel))
}

/// Force and pressure ratio against the tank volume at the neutral volume found.
pub fn size(act: &Actuator, r: &Size) -> Figure {
    let v0 = r.neutral_volume_m3;
    let (mut x, mut f, mut q) = (Vec::new(), Vec::new(), Vec::new());
    for vt in linspace(v0 * 1.001, v0 * 1.995, 200) {
        let input = SizeInput {
            neutral_volume: Some(v0),
            max_force: None,
            tank_volume: Some(vt),
        };
        if let Ok(s) = size_of(act, act.nominal_voltage, &input) {
            x.push(vt * 1e3);
            f.push(s.max_force_n);
            q.push(s.pressure_ratio);
        }
    }
    let force = Panel::new(
        format!("V0,NB = {:.4} L", v0 * 1e3),
        "Tank volume Vt [L]",
        "Fmax [N]",
    )
    .legend(Legend::UpperLeft)
    .series(Series::new("eq. 29", x.clone(), f).color(0))
    .series(point("sized", r.tank_volume_m3 * 1e3, r.max_force_n));
    let ratio = Panel::new(
        "Required pressure ratio",
        "Tank volume Vt [L]",
        "Pg,f/Pg0 [-]",
    )
    .log_y()
    .legend(Legend::UpperLeft)
    .series(Series::new("Vt/(2 V0,NB - Vt)", x, q).color(0))
    .series(point("sized", r.tank_volume_m3 * 1e3, r.pressure_ratio));
    Figure::new("size", "Tank sizing")
        .columns(2)
        .panel(force)
        .panel(ratio)
}
