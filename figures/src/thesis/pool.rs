//! The pool maneuvers of the demo platform from the water surface (thesis §8, its Figs. 18
//! and 19 as the model runs them): a dive from floating at a nearly fixed pitch by switching
//! the one pump between the tanks, and a pitch-up ascent by venting the fore tank from
//! neutral at depth, ending afloat. Beside Fig. 14, with the free surface drawn.

use super::Ctx;
use crate::FigureError;
use crate::plot::{Dash, Figure, Legend, Panel, Series};
use vbs_model::maneuver::{self, THETA, Vehicle, Z};
use vbs_model::ode::Options;
use vbs_model::params::Params;
use vbs_model::scenario::Scenario;

/// The maneuvers (scenarios of the demo platform's params), their labels and colours.
const MANEUVERS: [(&str, &str, usize, usize); 2] = [
    ("dive", "dive from floating, pump switched fore/aft", 4, 2),
    ("ascent", "ascent: fore vent open 2–12 s", 5, 1),
];

/// The parameter set the maneuvers come from: the figures' own when it has them, else the
/// built-in demo platform (the notional vehicle has no pool maneuvers).
fn params(ctx: &Ctx) -> Result<Params, FigureError> {
    let has = |p: &Params| MANEUVERS.iter().all(|m| p.scenarios.contains_key(m.0));
    if has(&ctx.params) {
        return Ok(ctx.params.clone());
    }
    let p = Params::demo_platform().map_err(|e| FigureError::Failed(e.to_string()))?;
    if has(&p) {
        Ok(p)
    } else {
        Err(FigureError::Failed(
            "the built-in demo platform lacks its pool maneuvers".into(),
        ))
    }
}

/// The figure: (a) depth with the surface, (b) pitch, (c) tank water, (d) pump current.
pub fn fig18(ctx: &Ctx) -> Result<Figure, FigureError> {
    let p = params(ctx)?;
    let vehicle = Vehicle::from_params(&p).map_err(|e| FigureError::BadInput(e.to_string()))?;
    let ml = 1e6 * vehicle.act.tank_volume;
    let mut depth = Panel::new(
        "(a) Depth of the CB (the water surface at 0)",
        "Time [s]",
        "Depth [m]",
    )
    .y_range(3.2, -0.3)
    .legend(Legend::LowerLeft);
    let mut pitch = Panel::new("(b) Pitch (nose up > 0)", "Time [s]", "Pitch [deg]")
        .y_range(-15.0, 32.0)
        .legend(Legend::UpperRight);
    let mut water = Panel::new(
        "(c) Tank water volumes (fore solid, aft dashed)",
        "Time [s]",
        "Water volume [ml]",
    )
    .y_range(80.0, 250.0)
    .legend(Legend::LowerRight);
    let mut current = Panel::new(
        "(d) Pump current (the start transient runs off scale)",
        "Time [s]",
        "Current [A]",
    )
    .y_range(-0.2, 1.6)
    .legend(Legend::UpperRight);
    let mut t_end = 0.0f64;
    for (name, label, c, light) in MANEUVERS {
        let s = Scenario::named(&p, name).map_err(|e| FigureError::BadInput(e.to_string()))?;
        let r = maneuver::run(
            vehicle.clone(),
            &s.plan,
            Options::with_rtol(1e-8),
            Some(0.02),
            |_| {},
        )
        .map_err(|e| FigureError::Failed(format!("pool maneuver {name}: {e}")))?;
        let t: Vec<f64> = r.samples.iter().map(|s| s.t).collect();
        t_end = t_end.max(r.last.t);
        let col =
            |f: &dyn Fn(&maneuver::Sample) -> f64| r.samples.iter().map(f).collect::<Vec<_>>();
        depth = depth.series(Series::new(label, t.clone(), col(&|s| s.y[Z])).color(c));
        pitch =
            pitch.series(Series::new(label, t.clone(), col(&|s| s.y[THETA].to_degrees())).color(c));
        water = water
            .series(
                Series::new(
                    format!("{name}: fore"),
                    t.clone(),
                    col(&|s| s.out.fill[0] * ml),
                )
                .color(c)
                .width(4),
            )
            .series(
                Series::new(
                    format!("{name}: aft"),
                    t.clone(),
                    col(&|s| s.out.fill[1] * ml),
                )
                .color(light)
                .dash(Dash::Dashed),
            );
        current = current.series(
            Series::new(
                name,
                t.clone(),
                col(&|s| s.out.current[0] + s.out.current[1]),
            )
            .color(c),
        );
    }
    depth = depth.series(
        Series::new("water surface", vec![0.0, t_end], vec![0.0, 0.0])
            .color(2)
            .dash(Dash::Dashed),
    );
    Ok(Figure::new(
        "fig18_pool_maneuvers",
        "Figs. 18–19: pool maneuvers of the demo platform, from and to the surface",
    )
    .columns(2)
    .panel(depth)
    .panel(pitch)
    .panel(water)
    .panel(current))
}
