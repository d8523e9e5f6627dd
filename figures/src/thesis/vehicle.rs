//! Figure 14: the vehicle's step responses (thesis §7, docs/model.md §9).

use super::Ctx;
use crate::FigureError;
use crate::plot::{Dash, Figure, Legend, Panel, Series};
use vbs_model::maneuver::{self, THETA, Vehicle, Z};
use vbs_model::ode::Options;
use vbs_model::scenario::{BUILT_IN, Scenario};

/// The three maneuvers in the thesis' colours: blue, black, red (the fore tank's curves).
const COLOURS: [usize; 3] = [4, 0, 5];
/// The aft tank's curves, dashed, in the light partner of each colour (sky blue, grey,
/// orange) and narrower than the fore ones under them, so that an aft curve on top of its
/// fore one (maneuver 3: both tanks alike) is still seen, and so is the fore one.
const AFT_COLOURS: [usize; 3] = [2, 7, 1];
const LABELS: [&str; 3] = [
    "1: pitch only (fore 18 V to stall, aft vent 7.8e-5)",
    "2: pitch and depth (fore 12 V)",
    "3: depth only (both 14 V)",
];

/// Whether the params can make Fig. 14 (a vehicle and the three scenarios).
pub fn available(ctx: &Ctx) -> bool {
    ctx.params.hull.is_some()
        && BUILT_IN
            .iter()
            .all(|n| ctx.params.scenarios.contains_key(*n))
}

/// Fig. 14: (a) pitch, (b) depth, (c) tank water volumes, (d) motor currents, for the three
/// maneuvers of docs/model.md §9 from 5 m at the static pitch with both tanks at 0.4.
pub fn fig14(ctx: &Ctx) -> Result<Figure, FigureError> {
    if !available(ctx) {
        return Err(FigureError::BadInput(format!(
            "Fig. 14 needs a vehicle ([hull], [vehicle]) and the scenarios {} in {}",
            BUILT_IN.join(", "),
            ctx.params.source
        )));
    }
    let vehicle =
        Vehicle::from_params(&ctx.params).map_err(|e| FigureError::BadInput(e.to_string()))?;
    let mut pitch = Panel::new("(a) Pitch", "Time [s]", "Pitch [deg]")
        .y_range(-100.0, 5.0)
        .legend(Legend::LowerRight);
    let mut depth = Panel::new("(b) Depth", "Time [s]", "Depth [m]").legend(Legend::UpperLeft);
    let mut water = Panel::new(
        "(c) Tank water volumes (fore solid, aft dashed)",
        "Time [s]",
        "Water volume [ml]",
    )
    .y_range(-6.0, 300.0)
    .legend(Legend::UpperRight);
    let mut current = Panel::new(
        "(d) Motor currents (fore solid, aft dashed)",
        "Time [s]",
        "Current [A]",
    )
    .y_range(-0.05, 1.6)
    .legend(Legend::UpperRight);
    for (k, name) in BUILT_IN.iter().enumerate() {
        let plan = Scenario::named(&ctx.params, name)
            .map_err(|e| FigureError::BadInput(e.to_string()))?
            .plan;
        let r = maneuver::run(
            vehicle.clone(),
            &plan,
            Options::with_rtol(1e-8),
            Some(0.05),
            |_| {},
        )
        .map_err(|e| FigureError::Failed(format!("Fig. 14, scenario {name}: {e}")))?;
        let t: Vec<f64> = r.samples.iter().map(|s| s.t).collect();
        let col =
            |f: &dyn Fn(&maneuver::Sample) -> f64| r.samples.iter().map(f).collect::<Vec<_>>();
        let (c, aft, label) = (COLOURS[k], AFT_COLOURS[k], LABELS[k]);
        let (fore_label, aft_label) = (format!("{}: fore", k + 1), format!("{}: aft", k + 1));
        pitch =
            pitch.series(Series::new(label, t.clone(), col(&|s| s.y[THETA].to_degrees())).color(c));
        depth = depth.series(Series::new(label, t.clone(), col(&|s| s.y[Z])).color(c));
        let ml = |tank: usize| col(&|s| s.out.fill[tank] * ctx.act.tank_volume * 1e6);
        water = water
            .series(Series::new(&fore_label, t.clone(), ml(0)).color(c).width(4))
            .series(
                Series::new(&aft_label, t.clone(), ml(1))
                    .color(aft)
                    .dash(Dash::Dashed),
            );
        current = current
            .series(
                Series::new(fore_label, t.clone(), col(&|s| s.out.current[0]))
                    .color(c)
                    .width(4),
            )
            .series(
                Series::new(aft_label, t.clone(), col(&|s| s.out.current[1]))
                    .color(aft)
                    .dash(Dash::Dashed),
            );
    }
    Ok(Figure::new(
        "fig14_step_responses",
        "Fig. 14: vehicle and VBS step responses from 5 m",
    )
    .columns(2)
    .panel(pitch)
    .panel(depth)
    .panel(water)
    .panel(current))
}
