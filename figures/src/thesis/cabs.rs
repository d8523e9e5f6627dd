//! Figures 8–9: against a consumable compressed-air buoyancy system (thesis §4).

use super::Ctx;
use crate::FigureError;
use crate::plot::{Dash, Figure, Legend, Panel, Series};
use vbs_model::analysis::cabs::{CabsInput, LIPO_ENERGY_DENSITY, R_AIR, T_AIR, compare};
use vbs_model::analysis::linspace;

fn input(ctx: &Ctx, depth: f64, fill: f64, p_cabs: f64, beta: f64) -> CabsInput {
    CabsInput {
        depth,
        fill,
        cabs_pressure: p_cabs,
        cycles: 20.0,
        efficiency: beta,
        water_volume: 1.0,
        safety_factor: ctx.sigma(),
        energy_density: LIPO_ENERGY_DENSITY,
        r_air: R_AIR,
        temperature: T_AIR,
    }
}

/// Fig. 8: ideal energy per cycle per m³ of water against the VBS fill-fraction limit H, at
/// cycle depths 15, 30 and 60 m: the VBS's isothermal work (and its gauge-based figure,
/// which meets the CABS as H → 0) against the CABS's `(Pg0 − Patm) Vw,max`.
pub fn fig08(ctx: &Ctx) -> Result<Figure, FigureError> {
    let env = &ctx.params.environment;
    let fills = linspace(0.01, 0.95, 95);
    let mut panel = Panel::new(
        "Energy per descent/ascent cycle, per m³ of water volume limit",
        "VBS fill fraction limit H [-]",
        "Ideal energy per cycle [MJ per m³ of water]",
    )
    .legend(Legend::UpperLeft);
    for (k, depth) in [15.0, 30.0, 60.0].into_iter().enumerate() {
        let (mut vbs, mut gauge, mut cabs) = (Vec::new(), Vec::new(), Vec::new());
        for &h in &fills {
            let c = compare(env, &input(ctx, depth, h, 350e5, 1.0))?;
            vbs.push(c.vbs_energy_per_cycle_j / 1e6);
            gauge.push(c.vbs_gauge_energy_per_cycle_j / 1e6);
            cabs.push(c.cabs_energy_per_cycle_j / 1e6);
        }
        panel = panel
            .series(Series::new(format!("VBS Wgas, {depth} m"), fills.clone(), vbs).color(k))
            .series(
                Series::new(
                    format!("VBS Wgas − Patm Vw, {depth} m"),
                    fills.clone(),
                    gauge,
                )
                .color(k)
                .dash(Dash::Dashed),
            )
            .series(
                Series::new(
                    format!("CABS (Pg0 − Patm) Vw, {depth} m"),
                    fills.clone(),
                    cabs,
                )
                .color(k)
                .dash(Dash::Dotted),
            );
    }
    Ok(Figure::new(
        "fig08_energy_per_cycle",
        "Fig. 8: ideal energy per cycle, VBS against CABS",
    )
    .panel(panel))
}

/// Fig. 9: energy storage volume for N = 20 cycles per m³ of water against the design depth:
/// (a) CABS at 207, 300 and 350 bar against a VBS with H = 0.8 at average efficiencies 15–72 %;
/// (b) the break-even efficiency (equal volumes) for H = 0.8 and 0.9.
pub fn fig09(ctx: &Ctx) -> Result<Figure, FigureError> {
    let env = &ctx.params.environment;
    let depths = linspace(1.0, 100.0, 100);
    let pressures = [207e5, 300e5, 350e5];
    let mut volumes = Panel::new(
        "Storage volume for 20 cycles (VBS: H = 0.8)",
        "Depth limit Zmax [m]",
        "Energy storage volume [m³ per m³ of water]",
    )
    .log_y()
    .legend(Legend::LowerRight);
    for (k, p) in pressures.into_iter().enumerate() {
        let y = depths
            .iter()
            .map(|&z| compare(env, &input(ctx, z, 0.8, p, 1.0)).map(|c| c.cabs_storage_volume_m3))
            .collect::<Result<Vec<_>, _>>()?;
        volumes = volumes.series(
            Series::new(format!("CABS {} bar", p / 1e5), depths.clone(), y)
                .color(k)
                .dash(Dash::Dashed),
        );
    }
    for (k, beta) in [0.15, 0.3, 0.5, 0.72].into_iter().enumerate() {
        let y = depths
            .iter()
            .map(|&z| {
                compare(env, &input(ctx, z, 0.8, 350e5, beta)).map(|c| c.vbs_storage_volume_m3)
            })
            .collect::<Result<Vec<_>, _>>()?;
        volumes = volumes.series(
            Series::new(
                format!("VBS, efficiency {:.0} %", beta * 100.0),
                depths.clone(),
                y,
            )
            .color(k + 3),
        );
    }
    let mut breakeven = Panel::new(
        "Break-even VBS efficiency (equal storage volumes)",
        "Depth limit Zmax [m]",
        "Break-even average efficiency [-]",
    )
    .y_range(0.0, 1.0)
    .legend(Legend::UpperRight);
    for (j, h) in [0.8, 0.9].into_iter().enumerate() {
        for (k, p) in pressures.into_iter().enumerate() {
            let y = depths
                .iter()
                .map(|&z| {
                    compare(env, &input(ctx, z, h, p, 0.5))
                        .map(|c| c.break_even_efficiency.unwrap_or(f64::NAN))
                })
                .collect::<Result<Vec<_>, _>>()?;
            let dash = if j == 0 { Dash::Solid } else { Dash::Dashed };
            breakeven = breakeven.series(
                Series::new(format!("H = {h}, {} bar", p / 1e5), depths.clone(), y)
                    .color(k)
                    .dash(dash),
            );
        }
    }
    Ok(Figure::new(
        "fig09_storage_volume",
        "Fig. 9: energy storage volume, VBS against CABS (N = 20)",
    )
    .columns(2)
    .panel(volumes)
    .panel(breakeven))
}
