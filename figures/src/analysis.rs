//! The plots of `vbs analyze … --plot FILE`: the analysis' curve around the point asked for.
//! Their curves depend on what is asked, so each legend goes where it hides the least.

use crate::FigureError;
use crate::design::{deepest_design_depth, force_params};
use crate::plot::{Dash, Figure, Panel, Series};
use vbs_model::actuator::Actuator;
use vbs_model::analysis::cabs::{CabsInput, compare};
use vbs_model::analysis::efficiency::Efficiency;
use vbs_model::analysis::size::{Size, SizeInput, size as size_of};
use vbs_model::analysis::vent::VentTime;
use vbs_model::analysis::{force as force_analysis, linspace};
use vbs_model::params::{Environment, Params};

/// The point asked for, as a marker.
fn point(label: String, x: f64, y: f64) -> Series {
    Series::new(label, vec![x], vec![y]).color(5).markers_only()
}

/// Eq. 14 against depth at the voltage asked for, with the point.
pub fn fill_limit(act: &Actuator, voltage: f64, depth: f64) -> Result<Figure, FigureError> {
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
    .series(Series::new("eq. 14", z, y).color(0))
    .series(point(
        format!(
            "asked: {depth} m, {:.4}",
            act.stall_fill_limit(voltage, depth)
        ),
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
) -> Result<Figure, FigureError> {
    let sigma = params.actuator.safety_factor.unwrap_or(f64::NAN);
    let sweep_end = (2.0 * zmax).max(100.0);
    let deepest = deepest_design_depth(sigma, plim, &params.environment);
    let end = deepest.map_or(sweep_end, |d| d.min(sweep_end));
    let (mut x, mut y) = (Vec::new(), Vec::new());
    for z in linspace(0.0, end, 201) {
        let p = force_params(params, z, plim, None).map_err(|e| {
            FigureError::Failed(format!("the force plot at a design depth of {z} m: {e}"))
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
    .series(Series::new(label, x, y).color(0))
    .series(point(
        format!("asked: Zmax = {zmax} m, {:.3} N", f.max_force_n),
        zmax,
        f.max_force_n,
    ));
    Ok(Figure::new("force", "Maximum bidirectional force").panel(panel))
}

/// The venting trajectory asked for: from `from` to `to` (0: empty) at `depth`.
pub fn vent(act: &Actuator, r: &VentTime, kappa: f64, from: f64, to: f64, depth: f64) -> Figure {
    let end = if to > 0.0 {
        format!("{to}")
    } else {
        "empty".to_string()
    };
    let panel = Panel::new(
        format!(
            "κ = Av/At = {kappa:e}, precharge {:.2} bar",
            act.precharge / 1e5
        ),
        "Time [s]",
        "Fill fraction h [-]",
    )
    .series(Series::new("venting", r.curve.t_s.clone(), r.curve.fill.clone()).color(0));
    Figure::new(
        "vent_time",
        format!(
            "Venting from h = {from} to {end} at {depth} m: {:.3} s",
            r.vent_time_s
        ),
    )
    .panel(panel)
}

/// The instantaneous efficiency along the fill at `voltage`.
pub fn efficiency(act: &Actuator, voltage: f64, r: &Efficiency) -> Figure {
    let c = r.curve.clone().unwrap_or_default();
    let setting = format!(
        "{voltage} V, {} ml/rev, precharge {:.2} bar",
        act.pump_displacement * 1e6,
        act.precharge / 1e5
    );
    let title = match r.average_efficiency {
        Some(b) => format!("{setting}: average {:.1} %", b * 100.0),
        None => format!("{setting}: the pump cannot start"),
    };
    let panel = Panel::new(
        &title,
        "Fill fraction h [-]",
        "Instantaneous efficiency β [-]",
    )
    .y_range(0.0, 1.0)
    .series(Series::new("β (eq. 15)", c.fill, c.efficiency).color(0));
    Figure::new("efficiency", "Instantaneous system efficiency along a fill").panel(panel)
}

/// Storage volumes against the VBS efficiency, with the CABS's as a line and the break-even.
pub fn cabs(env: &Environment, input: &CabsInput) -> Result<Figure, FigureError> {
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
        "Energy storage volume [m³]",
    )
    .log_y()
    .series(Series::new("VBS (eq. 21)", betas.clone(), vbs).color(0))
    .series(
        Series::new("CABS (eq. 20)", betas, cabs)
            .color(1)
            .dash(Dash::Dashed),
    )
    .series(point(
        format!("asked: efficiency {:.3}", input.efficiency),
        input.efficiency,
        at.vbs_storage_volume_m3,
    ));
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
        format!("Fmax = ρ g (Vt − V0,NB), V0,NB = {:.4} L", v0 * 1e3),
        "Tank volume Vt [L]",
        "Max. bidirectional force Fmax [N]",
    )
    .series(Series::new("eq. 29", x.clone(), f).color(0))
    .series(point(
        format!("sized: Vt = {:.4} L", r.tank_volume_m3 * 1e3),
        r.tank_volume_m3 * 1e3,
        r.max_force_n,
    ));
    let ratio = Panel::new(
        "Pg,f/Pg0 = Vt / (2 V0,NB − Vt)",
        "Tank volume Vt [L]",
        "Required pressure ratio Pg,f/Pg0 [-]",
    )
    .log_y()
    .series(Series::new("pressure ratio", x, q).color(0))
    .series(point(
        format!("sized: ratio {:.2}", r.pressure_ratio),
        r.tank_volume_m3 * 1e3,
        r.pressure_ratio,
    ));
    Figure::new("size", "Tank sizing")
        .columns(2)
        .panel(force)
        .panel(ratio)
}

#[cfg(test)]
mod tests {
    use super::*;
    use vbs_model::analysis::vent::vent_time;

    #[test]
    fn the_vent_plot_names_what_was_asked() {
        let act = Actuator::from_params(&Params::notional().unwrap());
        let r = vent_time(&act, 1e-4, 0.7, 0.1, 10.0, 1e-8).unwrap();
        let fig = vent(&act, &r, 1e-4, 0.7, 0.1, 10.0);
        for needed in [
            "h = 0.7",
            "to 0.1",
            "at 10 m",
            &format!("{:.3} s", r.vent_time_s),
        ] {
            assert!(
                fig.title.contains(needed),
                "{:?} lacks {needed:?}",
                fig.title
            );
        }
        let panel = &fig.panels[0].title;
        assert!(
            panel.contains("κ = Av/At = 1e-4") && !panel.contains("kappa"),
            "{panel}"
        );
        let to_empty = vent_time(&act, 1e-4, 0.7, 0.0, 0.0, 1e-8).unwrap();
        let fig = vent(&act, &to_empty, 1e-4, 0.7, 0.0, 0.0);
        assert!(fig.title.contains("to empty at 0 m"), "{}", fig.title);
    }

    #[test]
    fn the_force_curve_ends_where_the_precharge_reaches_the_limit() {
        // 9 bar, sigma 1.1: the deepest design is (9e5 / 1.1 - Patm) / (rho g), about 71 m,
        // short of the sweep's 100 m; the curve ends there at zero force (Pg0 = Pg,f).
        let base = Params::notional().unwrap();
        let params = force_params(&base, 30.0, 9e5, Some(1.1)).unwrap();
        let env = &params.environment;
        let deepest = (9e5 / 1.1 - env.p_atm) / (env.rho * env.g);
        let fig = force(&params, 18.0, 0.0, 30.0, 9e5).unwrap();
        let curve = &fig.panels[0].series[0];
        let (&z_end, &f_end) = (curve.x.last().unwrap(), curve.y.last().unwrap());
        assert!(
            (z_end - deepest).abs() < 1e-6 * deepest,
            "{z_end} vs {deepest}"
        );
        assert!(f_end.abs() < 1e-6, "force at the end {f_end}");
        assert!(
            curve.label.contains(&format!("{deepest:.1} m")),
            "{}",
            curve.label
        );
    }
}
