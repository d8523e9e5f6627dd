//! The plot of one run over time, in the style of the figures: depth (the free surface drawn,
//! depth growing downwards), pitch, the tanks' fills and the pump current, the run's events
//! marked. `vbs simulate --plot` draws the model's run; a recorder draws a log (measured: no
//! fills unless the log has them).

use crate::plot::{Dash, Figure, Legend, Panel, Series};

/// One run over time.
#[derive(Debug, Clone, Default)]
pub struct Trajectory {
    /// The figure's title (what ran).
    pub title: String,
    /// Time [s].
    pub t: Vec<f64>,
    /// Depth of the CB [m] (positive down).
    pub depth: Vec<f64>,
    /// Pitch [deg].
    pub pitch_deg: Vec<f64>,
    /// The fill fractions of the fore and aft tanks, if known.
    pub fill: Option<[Vec<f64>; 2]>,
    /// The pump currents [A], each with its label (`fore`, `aft`, or one `pump`).
    pub current: Vec<(String, Vec<f64>)>,
    /// The events: time [s] and what happened (events of one kind share a colour).
    pub events: Vec<(f64, String)>,
}

/// The palette colours of the events' kinds, in order of first appearance.
const EVENT_COLOURS: [usize; 6] = [5, 3, 6, 1, 0, 7];

/// `v` at time `at`, linearly between the samples of `t` (NaN outside them).
fn at_time(t: &[f64], v: &[f64], at: f64) -> f64 {
    let k = t.partition_point(|&x| x < at);
    match (
        k.checked_sub(1).and_then(|i| t.get(i).zip(v.get(i))),
        t.get(k).zip(v.get(k)),
    ) {
        (_, Some((&tk, &vk))) if tk == at => vk,
        (Some((&t0, &v0)), Some((&t1, &v1))) if t1 > t0 => v0 + (at - t0) / (t1 - t0) * (v1 - v0),
        _ => f64::NAN,
    }
}

/// The depth against time, the free surface at 0, depth growing downwards; each kind of event
/// a series of markers on the curve, in a colour of its own.
fn depth_panel(run: &Trajectory, t0: f64, t1: f64) -> Panel {
    let t = &run.t;
    let mut kinds: Vec<&str> = Vec::new();
    for (_, k) in &run.events {
        if !kinds.contains(&k.as_str()) {
            kinds.push(k);
        }
    }
    let colour = |k: usize| EVENT_COLOURS[k % EVENT_COLOURS.len()];
    let mut depth = Panel::new("(a) Depth", "Time t [s]", "Depth Z [m]")
        .y_down()
        .series(
            Series::new("free surface", vec![t0, t1], vec![0.0, 0.0])
                .color(2)
                .dash(Dash::Dashed),
        )
        .series(Series::new("depth", t.clone(), run.depth.clone()).color(4));
    for (k, kind) in kinds.iter().enumerate() {
        let times: Vec<f64> = run
            .events
            .iter()
            .filter(|(_, e)| e == kind)
            .map(|(at, _)| *at)
            .collect();
        let z = times.iter().map(|&at| at_time(t, &run.depth, at)).collect();
        depth = depth.series(
            Series::new(*kind, times, z)
                .color(colour(k))
                .width(3)
                .markers_only(),
        );
    }
    depth
}

/// The figure `name` of a run: (a) depth, (b) pitch, (c) fills (when known), (d) pump
/// current; the events as markers on the depth curve, one colour per kind, and as a rug of
/// their times under the other panels.
pub fn figure(name: &str, run: &Trajectory) -> Figure {
    let t = &run.t;
    let (t0, t1) = (
        t.first().copied().unwrap_or(0.0),
        t.last().copied().unwrap_or(0.0),
    );
    let depth = depth_panel(run, t0, t1);
    let times: Vec<f64> = run.events.iter().map(|(at, _)| *at).collect();
    let rug = |panel: Panel| {
        if times.is_empty() {
            panel
        } else {
            let n = times.len();
            panel.series(
                Series::new("events", times.clone(), vec![f64::NAN; n])
                    .color(7)
                    .rug(),
            )
        }
    };
    let pitch = rug(Panel::new("(b) Pitch", "Time t [s]", "Pitch θ [deg]")
        .series(Series::new("pitch", t.clone(), run.pitch_deg.clone()).color(4)))
    .legend(Legend::Best);
    let mut fig = Figure::new(name, run.title.clone())
        .columns(2)
        .panel(depth)
        .panel(pitch);
    if let Some([fore, aft]) = &run.fill {
        fig = fig.panel(rug(Panel::new(
            "(c) Tank fills",
            "Time t [s]",
            "Fill fraction [1]",
        )
        .series(
            Series::new("fore", t.clone(), fore.clone())
                .color(4)
                .width(3),
        )
        .series(
            Series::new("aft", t.clone(), aft.clone())
                .color(5)
                .dash(Dash::Dashed),
        )));
    }
    let mut current = Panel::new(
        if run.fill.is_some() {
            "(d) Pump current"
        } else {
            "(c) Pump current"
        },
        "Time t [s]",
        "Current [A]",
    );
    for (k, (label, i)) in run.current.iter().enumerate() {
        let s = Series::new(label, t.clone(), i.clone());
        current = current.series(if k == 0 {
            s.color(4).width(3)
        } else {
            s.color(5).dash(Dash::Dashed)
        });
    }
    fig.panel(rug(current))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn events_sit_on_the_depth_curve_one_series_per_kind() {
        let t: Vec<f64> = (0..=10).map(f64::from).collect();
        let run = Trajectory {
            title: "a run".into(),
            depth: t.iter().map(|v| 0.1 * v).collect(),
            pitch_deg: vec![0.0; 11],
            fill: Some([vec![0.5; 11], vec![0.4; 11]]),
            current: vec![("fore".into(), vec![1.0; 11])],
            events: vec![
                (2.5, "stall (fore)".into()),
                (7.0, "surfaced".into()),
                (8.0, "stall (fore)".into()),
            ],
            t,
        };
        let fig = figure("run", &run);
        assert_eq!(fig.panels.len(), 4);
        let depth = &fig.panels[0];
        assert!(depth.y_down);
        let stall = depth
            .series
            .iter()
            .find(|s| s.label == "stall (fore)")
            .unwrap();
        assert_eq!(stall.x, vec![2.5, 8.0]);
        assert!((stall.y[0] - 0.25).abs() < 1e-12 && (stall.y[1] - 0.8).abs() < 1e-12);
        assert!(stall.style.markers && !stall.style.line);
        // The surface is drawn, and the other panels mark the events' times.
        assert!(
            depth
                .series
                .iter()
                .any(|s| s.label == "free surface" && s.y == [0.0, 0.0])
        );
        for p in &fig.panels[1..] {
            let rug = p.series.iter().find(|s| s.style.rug).unwrap();
            assert_eq!(rug.x, vec![2.5, 7.0, 8.0], "{}", p.title);
        }
        // A measured log without fills: three panels.
        let measured = Trajectory { fill: None, ..run };
        assert_eq!(figure("log", &measured).panels.len(), 3);
        assert!(at_time(&[0.0, 1.0], &[0.0, 2.0], 3.0).is_nan());
    }
}
