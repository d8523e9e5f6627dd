//! Figure 11: sizing the tank (thesis §5).

use super::Ctx;
use crate::FigureError;
use crate::plot::{Figure, Legend, Panel, Series};
use vbs_model::analysis::linspace;
use vbs_model::analysis::size::{SizeInput, size};

/// Fig. 11: for neutral volumes V0,NB of 0.1–0.5 L, (a) the maximum force and (b) the
/// pressure ratio the tank must hold, against the tank volume, over `V0,NB < Vt < 2 V0,NB`.
pub fn fig11(ctx: &Ctx) -> Result<Figure, FigureError> {
    let v = ctx.params.actuator.nominal_voltage;
    let mut force = Panel::new(
        "(a) Fmax = ρ g (Vt − V0,NB)",
        "Tank volume Vt [L]",
        "Max. bidirectional force Fmax [N]",
    )
    .legend(Legend::UpperLeft);
    let mut ratio = Panel::new(
        "(b) Pg,f/Pg0 = Vt / (2 V0,NB − Vt)",
        "Tank volume Vt [L]",
        "Required pressure ratio Pg,f/Pg0 [-]",
    )
    .log_y()
    .y_range(1.0, 100.0)
    .legend(Legend::Best);
    for (k, v0_l) in [0.1, 0.2, 0.3, 0.4, 0.5].into_iter().enumerate() {
        let v0 = v0_l * 1e-3;
        let (mut x, mut f, mut r) = (Vec::new(), Vec::new(), Vec::new());
        // The open interval: stop short of both bounds, where the ratio is 1 and infinite.
        for vt in linspace(v0 * 1.001, v0 * 1.995, 200) {
            let s = size(
                &ctx.act,
                v,
                &SizeInput {
                    neutral_volume: Some(v0),
                    max_force: None,
                    tank_volume: Some(vt),
                },
            )?;
            x.push(vt * 1e3);
            f.push(s.max_force_n);
            r.push(s.pressure_ratio);
        }
        let label = format!("V0,NB = {v0_l} L");
        force = force.series(Series::new(label.clone(), x.clone(), f).color(k));
        ratio = ratio.series(Series::new(label, x, r).color(k));
    }
    Ok(Figure::new(
        "fig11_tank_sizing",
        "Fig. 11: neutral buoyancy volume, tank volume, force and pressure ratio",
    )
    .columns(2)
    .panel(force)
    .panel(ratio))
}
