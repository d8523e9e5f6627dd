//! Figures 2–7: one actuator (thesis §3).

use super::{Ctx, VOLTAGES};
use crate::FigureError;
use crate::plot::{Dash, Figure, Legend, Panel, Series};
use vbs_model::analysis::{efficiency, force, linspace, logspace, vent};

/// Relative tolerance of the figures' integrations.
const RTOL: f64 = 1e-8;

fn bar(p: f64) -> f64 {
    p / 1e5
}

/// Fig. 2: maximum bidirectional force per litre of tank against the design depth limit, for
/// tank pressure limits 5–25 bar in 4 bar steps (the pressure-limited case: Fmax/Vt holds for
/// any tank volume).
pub fn fig02(ctx: &Ctx) -> Result<Figure, FigureError> {
    let z = linspace(0.0, 100.0, 401);
    let mut panel = Panel::new(
        "Fmax = ρ g Vt (1 − Pg0/Pg,f) / 2, Pg0 = σ (Patm + ρ g Zmax)",
        "Depth limit Zmax [m]",
        "Max. bidirectional force per tank volume [N/L]",
    )
    .legend(Legend::UpperRight);
    let litres = ctx.act.tank_volume * 1e3;
    for (k, plim_bar) in [5.0, 9.0, 13.0, 17.0, 21.0, 25.0].into_iter().enumerate() {
        let mut y = Vec::with_capacity(z.len());
        let mut ended = false;
        for &zm in &z {
            let a = ctx.precharged_for(zm);
            let f = force::pressure_limited_force(&a, a.precharge, plim_bar * 1e5) / litres;
            // Stop each curve where it reaches zero (the precharge meets the rating).
            y.push(if ended { f64::NAN } else { f });
            ended |= f <= 0.0;
        }
        panel = panel.series(Series::new(format!("Pg,f = {plim_bar} bar"), z.clone(), y).color(k));
    }
    Ok(Figure::new(
        "fig02_max_force",
        "Fig. 2: maximum bidirectional actuation force",
    )
    .panel(panel))
}

/// Fig. 3: stall fill-fraction limit (eq. 14) against depth for 12–28 V, at the three
/// precharges 2.7 / 4.4 / 7.6 bar (design depths 15 / 30 / 60 m).
pub fn fig03(ctx: &Ctx) -> Result<Figure, FigureError> {
    let delta_ml = ctx.act.pump_displacement * 1e6;
    let mut fig = Figure::new(
        "fig03_fill_limit_vs_depth",
        format!("Fig. 3: fill fraction limit against depth (pump displacement {delta_ml} ml/rev)"),
    )
    .columns(3);
    for zmax in [15.0, 30.0, 60.0] {
        let a = ctx.precharged_for(zmax);
        let z = linspace(0.0, zmax, 121);
        let mut panel = Panel::new(
            format!(
                "Precharge {:.1} bar [depth limit {zmax} m]",
                bar(a.precharge)
            ),
            "Depth Z [m]",
            "Fill fraction limit (Vw/Vt)lim [-]",
        )
        .x_range(0.0, zmax)
        .y_range(0.0, 1.0)
        .legend(Legend::LowerRight);
        for (k, e) in VOLTAGES.into_iter().enumerate() {
            let y = z.iter().map(|&zz| a.stall_fill_limit(e, zz)).collect();
            panel = panel.series(Series::new(format!("{e} V"), z.clone(), y).color(k));
        }
        fig = fig.panel(panel);
    }
    Ok(fig)
}

/// Fig. 4: fill fraction against the pump torque normalised by the motor stall torque
/// `Ke E / R`, for 12–28 V at 4.4 and 7.6 bar (surface, ω = 0): each curve ends at 1, the
/// stall, where h = h_lim.
pub fn fig04(ctx: &Ctx) -> Result<Figure, FigureError> {
    let mut fig = Figure::new(
        "fig04_fill_vs_torque",
        "Fig. 4: fill fraction against normalised pump torque",
    )
    .columns(2);
    for zmax in [30.0, 60.0] {
        let a = ctx.precharged_for(zmax);
        let mut panel = Panel::new(
            format!(
                "Precharge {:.1} bar [depth limit {zmax} m]",
                bar(a.precharge)
            ),
            "Pump torque / motor stall torque, τ R / (Ke E) [-]",
            "Fill fraction h [-]",
        )
        .legend(Legend::UpperLeft);
        for (k, e) in VOLTAGES.into_iter().enumerate() {
            let h_lim = a.stall_fill_limit(e, 0.0);
            let stall_torque = a.ke * e / a.r;
            let (mut x, mut y) = (Vec::new(), Vec::new());
            if h_lim > 0.0 {
                for h in linspace(0.0, h_lim, 161) {
                    let tau = a.pump_torque(0.0, a.gas_pressure(h * a.tank_volume), a.p_atm);
                    x.push(tau / stall_torque);
                    y.push(h);
                }
            }
            panel = panel.series(Series::new(format!("{e} V"), x, y).color(k));
        }
        fig = fig.panel(panel);
    }
    Ok(fig)
}

/// Fig. 5: venting from h = 0.8 to empty at 4.4 bar (design depth 30 m), at the surface, for
/// vent area ratios 5e-5 … 3e-4 in steps of 5e-5; (b) the venting time against the ratio.
pub fn fig05(ctx: &Ctx) -> Result<Figure, FigureError> {
    let a = ctx.precharged_for(30.0);
    let mut curves = Panel::new(
        format!(
            "Venting from h = 0.8 at the surface, precharge {:.1} bar",
            bar(a.precharge)
        ),
        "Time [s]",
        "Fill fraction h [-]",
    )
    .legend(Legend::UpperRight);
    let (mut ks, mut ts) = (Vec::new(), Vec::new());
    for k in 1..=6 {
        let kappa = 5e-5 * k as f64;
        let r = vent::vent_time(&a, kappa, 0.8, 0.0, 0.0, RTOL)?;
        curves = curves.series(
            Series::new(
                format!("κ = {kappa:.1e}"),
                r.curve.t_s.clone(),
                r.curve.fill.clone(),
            )
            .color(k - 1),
        );
        ks.push(kappa);
        ts.push(r.vent_time_s);
    }
    let times = Panel::new(
        "Time to empty: each step of κ saves less",
        "Vent area ratio κ = Av/At [-]",
        "Venting time, h = 0.8 → 0 [s]",
    )
    .legend(Legend::None)
    .series(Series::new("vent time", ks, ts).color(0).markers());
    Ok(Figure::new("fig05_venting", "Fig. 5: ballast tank venting")
        .columns(2)
        .panel(curves)
        .panel(times))
}

/// Fig. 6: instantaneous efficiency (eq. 15) along a fill from empty at constant voltage,
/// 12–28 V, baseline displacement, 4.4 bar.
pub fn fig06(ctx: &Ctx) -> Result<Figure, FigureError> {
    let a = ctx.precharged_for(30.0);
    let mut panel = Panel::new(
        format!(
            "Pump displacement {} ml/rev, precharge {:.1} bar",
            a.pump_displacement * 1e6,
            bar(a.precharge)
        ),
        "Fill fraction h [-]",
        "Instantaneous efficiency β [-]",
    )
    .legend(Legend::Best)
    .y_range(0.0, 1.0);
    for (k, e) in VOLTAGES.into_iter().enumerate() {
        let r = efficiency::efficiency(&a, e, RTOL, 201)?;
        let c = r.curve.unwrap_or_default();
        panel = panel.series(Series::new(format!("{e} V"), c.fill, c.efficiency).color(k));
    }
    Ok(Figure::new(
        "fig06_efficiency_along_fill",
        "Fig. 6: instantaneous system efficiency along a fill",
    )
    .panel(panel))
}

/// Fig. 7: average efficiency (eq. 16) against pump displacement 0.005–0.7 ml/rev for
/// 12–28 V: (a) over the whole fill 0 … h_end, (b) over fills 0.4–0.8 (where reachable).
pub fn fig07(ctx: &Ctx) -> Result<Figure, FigureError> {
    let a = ctx.precharged_for(30.0);
    let deltas = logspace(0.005e-6, 0.7e-6, 36);
    let x_ml: Vec<f64> = deltas.iter().map(|d| d * 1e6).collect();
    let mut whole = Panel::new(
        "Average over the whole fill, 0 to h_end",
        "Pump displacement [ml/rev]",
        "Average efficiency [-]",
    )
    .log_x()
    .legend(Legend::LowerLeft)
    .y_range(0.0, 1.0);
    let mut mid = Panel::new(
        "Average over fills 0.4 to 0.8",
        "Pump displacement [ml/rev]",
        "Average efficiency [-]",
    )
    .log_x()
    .legend(Legend::LowerLeft)
    .y_range(0.0, 1.0);
    for (k, e) in VOLTAGES.into_iter().enumerate() {
        let (mut y1, mut y2) = (Vec::new(), Vec::new());
        for &d in &deltas {
            let r = efficiency::efficiency(&a.with_displacement(d), e, 1e-7, 0)?;
            y1.push(r.average_efficiency.unwrap_or(f64::NAN));
            y2.push(r.average_efficiency_04_08.unwrap_or(f64::NAN));
        }
        whole = whole.series(Series::new(format!("{e} V"), x_ml.clone(), y1).color(k));
        mid = mid.series(Series::new(format!("{e} V"), x_ml.clone(), y2).color(k));
    }
    let baseline = ctx.act.pump_displacement * 1e6;
    let mark = |p: Panel| {
        p.series(
            Series::new(
                format!("baseline {baseline} ml/rev"),
                vec![baseline, baseline],
                vec![0.0, 1.0],
            )
            .color(7)
            .dash(Dash::Dotted),
        )
    };
    Ok(Figure::new(
        "fig07_average_efficiency",
        format!(
            "Fig. 7: average system efficiency against pump displacement, precharge {:.1} bar",
            bar(a.precharge)
        ),
    )
    .columns(2)
    .panel(mark(whole))
    .panel(mark(mid)))
}
