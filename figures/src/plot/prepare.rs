//! Preparation: a figure validated, each panel's axes chosen from its data and its curves
//! split at gaps and clipped to the axes (everything that needs no drawing backend).

use super::axes::{Axis, auto_range, make_axis, to_axis};
use super::clip::{ClipRect, clip_run};
use super::model::{Figure, Panel, Series};
use super::output::PlotError;

/// A series ready to draw: clipped polylines and visible points, in axis space.
pub(super) struct PreparedSeries<'a> {
    pub(super) series: &'a Series,
    pub(super) paths: Vec<Vec<(f64, f64)>>,
    pub(super) points: Vec<(f64, f64)>,
}

pub(super) struct PreparedPanel<'a> {
    pub(super) panel: &'a Panel,
    pub(super) x: Axis,
    pub(super) y: Axis,
    pub(super) series: Vec<PreparedSeries<'a>>,
}

fn invalid(fig: &Figure, reason: String) -> PlotError {
    PlotError::Invalid {
        figure: fig.name.clone(),
        reason,
    }
}

fn validate(fig: &Figure) -> Result<(), PlotError> {
    if fig.name.is_empty() || fig.name.contains(['/', '\\']) {
        return Err(invalid(
            fig,
            "the name must be a non-empty file stem without path separators".into(),
        ));
    }
    if fig.panels.is_empty() {
        return Err(PlotError::NoPanels {
            figure: fig.name.clone(),
        });
    }
    if fig.columns == 0 {
        return Err(invalid(fig, "columns must be at least 1".into()));
    }
    for (i, p) in fig.panels.iter().enumerate() {
        for (j, s) in p.series.iter().enumerate() {
            if s.x.len() != s.y.len() {
                return Err(PlotError::LengthMismatch {
                    figure: fig.name.clone(),
                    panel: i + 1,
                    panel_title: p.title.clone(),
                    index: j + 1,
                    series: s.label.clone(),
                    x_len: s.x.len(),
                    y_len: s.y.len(),
                });
            }
        }
        for (axis, range, log) in [("x", p.x_range, p.x_log), ("y", p.y_range, p.y_log)] {
            if let Some((a, b)) = range {
                let what = format!("panel {} ({:?}): {axis} range ({a}, {b})", i + 1, p.title);
                if !a.is_finite() || !b.is_finite() {
                    return Err(invalid(fig, format!("{what} is not finite")));
                }
                if log && (a <= 0.0 || b <= 0.0) {
                    return Err(invalid(
                        fig,
                        format!("{what} is not positive on a log axis"),
                    ));
                }
                if to_axis(a, log) == to_axis(b, log) {
                    return Err(invalid(fig, format!("{what} is empty")));
                }
            }
        }
    }
    Ok(())
}

pub(super) fn prepare(fig: &Figure) -> Result<Vec<PreparedPanel<'_>>, PlotError> {
    validate(fig)?;
    Ok(fig.panels.iter().map(prepare_panel).collect())
}

fn prepare_panel(panel: &Panel) -> PreparedPanel<'_> {
    let runs: Vec<Vec<Vec<(f64, f64)>>> = panel
        .series
        .iter()
        .map(|s| finite_runs(&s.x, &s.y, panel.x_log, panel.y_log))
        .collect();
    let user =
        |r: Option<(f64, f64)>, log: bool| r.map(|(a, b)| (to_axis(a, log), to_axis(b, log)));
    let ux = user(panel.x_range, panel.x_log);
    let uy = user(panel.y_range, panel.y_log);
    let within =
        |v: f64, r: Option<(f64, f64)>| r.is_none_or(|(a, b)| v >= a.min(b) && v <= a.max(b));
    let all = || runs.iter().flatten().flatten().copied();
    let (x0, x1) = ux
        .unwrap_or_else(|| auto_range(all().filter(|p| within(p.1, uy)).map(|p| p.0), panel.x_log));
    let (y0, y1) = uy
        .unwrap_or_else(|| auto_range(all().filter(|p| within(p.0, ux)).map(|p| p.1), panel.y_log));
    let x = make_axis(x0, x1, panel.x_log);
    let y = make_axis(y0, y1, panel.y_log);
    let rect = ClipRect::new(&x, &y);
    let series = panel
        .series
        .iter()
        .zip(runs)
        .map(|(s, runs)| PreparedSeries {
            series: s,
            points: runs
                .iter()
                .flatten()
                .copied()
                .filter(|&p| rect.contains(p))
                .collect(),
            paths: runs.iter().flat_map(|r| clip_run(r, &rect)).collect(),
        })
        .collect();
    PreparedPanel {
        panel,
        x,
        y,
        series,
    }
}

/// Split a curve at its undrawable points (non-finite, or non-positive on a
/// log axis) into runs of consecutive drawable points, in axis space.
/// Pairs beyond the shorter of `x` and `y` are ignored.
pub(super) fn finite_runs(x: &[f64], y: &[f64], x_log: bool, y_log: bool) -> Vec<Vec<(f64, f64)>> {
    let mut runs = Vec::new();
    let mut current = Vec::new();
    for (&xv, &yv) in x.iter().zip(y) {
        let p = (to_axis(xv, x_log), to_axis(yv, y_log));
        if p.0.is_finite() && p.1.is_finite() {
            current.push(p);
        } else if !current.is_empty() {
            runs.push(std::mem::take(&mut current));
        }
    }
    if !current.is_empty() {
        runs.push(current);
    }
    runs
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::output::{render, render_to};
    use crate::plot::testutil::temp_dir;

    #[test]
    fn mismatched_lengths_name_the_series() {
        let fig = Figure::new("bad", "Bad").panel(
            Panel::new("First panel", "x [m]", "y [m]")
                .series(Series::new("ok", vec![1.0, 2.0], vec![1.0, 2.0]))
                .series(Series::new(
                    "broken curve",
                    vec![1.0, 2.0, 3.0],
                    vec![1.0, 2.0],
                )),
        );
        let dir = temp_dir("mismatch");
        let err = render(&fig, &dir).unwrap_err();
        assert!(
            matches!(
                err,
                PlotError::LengthMismatch {
                    panel: 1,
                    index: 2,
                    ..
                }
            ),
            "{err:?}"
        );
        let msg = err.to_string();
        assert!(
            msg.contains("broken curve") && msg.contains("First panel"),
            "{msg}"
        );
        assert!(msg.contains('3') && msg.contains('2'), "{msg}");
        // Nothing written.
        assert!(!dir.join("bad.png").exists());
    }

    #[test]
    fn no_panels_and_bad_columns_are_errors() {
        let dir = temp_dir("empty");
        let err = render(&Figure::new("empty", "Empty"), &dir).unwrap_err();
        assert!(matches!(err, PlotError::NoPanels { .. }), "{err:?}");
        let fig = Figure::new("zero", "")
            .panel(Panel::new("", "", ""))
            .columns(0);
        assert!(matches!(render(&fig, &dir), Err(PlotError::Invalid { .. })));
        let fig = Figure::new("range", "").panel(Panel::new("", "", "").log_x().x_range(0.0, 10.0));
        assert!(matches!(render(&fig, &dir), Err(PlotError::Invalid { .. })));
        let fig = Figure::new("range", "").panel(Panel::new("", "", "").y_range(2.0, 2.0));
        assert!(matches!(render(&fig, &dir), Err(PlotError::Invalid { .. })));
    }

    #[test]
    fn nan_splits_a_line() {
        let runs = finite_runs(
            &[1.0, f64::NAN, 3.0, 4.0],
            &[1.0, 2.0, 3.0, 4.0],
            false,
            false,
        );
        assert_eq!(runs, vec![vec![(1.0, 1.0)], vec![(3.0, 3.0), (4.0, 4.0)]]);
        let runs = finite_runs(
            &[1.0, 2.0, 3.0],
            &[f64::INFINITY, 2.0, f64::NEG_INFINITY],
            false,
            false,
        );
        assert_eq!(runs, vec![vec![(2.0, 2.0)]]);
        assert!(finite_runs(&[], &[], false, false).is_empty());
        // Non-positive values are gaps on a log axis.
        let runs = finite_runs(&[1.0, 2.0, 3.0], &[10.0, 0.0, 100.0], false, true);
        assert_eq!(runs, vec![vec![(1.0, 1.0)], vec![(3.0, 2.0)]]);
    }

    #[test]
    fn log_axis_ignores_non_positive_values() {
        let fig = Figure::new("log", "Log").panel(
            Panel::new("p", "x [-]", "y [-]")
                .log_x()
                .log_y()
                .series(Series::new(
                    "s",
                    vec![-1.0, 0.0, 1.0, 10.0, 1000.0],
                    vec![5.0, 0.0, -3.0, 1e-3, 1e2],
                ))
                .series(Series::new("nothing", vec![0.0], vec![-1.0])),
        );
        let panels = prepare(&fig).unwrap();
        let p = &panels[0];
        // Only (10, 1e-3) and (1000, 1e2) are drawable on both log axes:
        // x spans decades 1..3 and y decades -3..2, padded by 3 %.
        assert!(p.x.min() > 0.9 && p.x.min() < 1.0, "{:?}", p.x);
        assert!(p.x.max() > 3.0 && p.x.max() < 3.1, "{:?}", p.x);
        assert!(p.y.min() > -3.2 && p.y.min() < -3.0, "{:?}", p.y);
        assert!(p.y.ticks.contains(&0.0) && p.y.labels.contains(&"1".to_string()));
        assert!(
            p.y.labels.contains(&"0.001".to_string()),
            "{:?}",
            p.y.labels
        );
        let dir = temp_dir("log");
        render_to(&fig, &dir.join("log.png")).unwrap();
        render_to(&fig, &dir.join("log.SVG")).unwrap();
        assert!(dir.join("log.png").is_file() && dir.join("log.SVG").is_file());
    }

    #[test]
    fn explicit_range_clips_and_can_flip() {
        let fig = Figure::new("clip", "").panel(
            Panel::new("", "x", "y")
                .x_range(0.0, 10.0)
                .y_range(100.0, 0.0)
                .series(Series::new(
                    "s",
                    vec![-5.0, 5.0, 15.0],
                    vec![50.0, 50.0, 200.0],
                )),
        );
        let panels = prepare(&fig).unwrap();
        let p = &panels[0];
        assert_eq!((p.y.start, p.y.end), (100.0, 0.0));
        let paths = &p.series[0].paths;
        assert_eq!(paths.len(), 1);
        let path = &paths[0];
        assert!(
            (path[0].0 - 0.0).abs() < 1e-6 && (path[0].1 - 50.0).abs() < 1e-6,
            "{path:?}"
        );
        for &(x, y) in path {
            assert!(
                (-1e-6..=10.0 + 1e-6).contains(&x) && (-1e-6..=100.0 + 1e-6).contains(&y),
                "{path:?}"
            );
        }
        assert_eq!(p.series[0].points, vec![(5.0, 50.0)]);
        let dir = temp_dir("clip");
        render(&fig, &dir).unwrap();
    }
}
