//! Preparation: a figure validated, each panel's axes chosen from its data and its curves
//! split at gaps and clipped to the axes (everything that needs no drawing backend).

use super::axes::{Axis, auto_range, make_axis, to_axis};
use super::clip::{ClipRect, clip_run};
use super::error::PlotError;
use super::model::{Figure, HeatMap, Panel, Series};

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
    pub(super) heat: Option<PreparedHeat>,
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
        if let Some(h) = &p.heat {
            let what = format!("panel {} ({:?}): heat map", i + 1, p.title);
            let cells = h.x.len().checked_mul(h.y.len());
            if cells != Some(h.z.len())
                || h.z.is_empty()
                || !(h.failed.is_empty() || h.failed.len() == h.z.len())
            {
                return Err(invalid(
                    fig,
                    format!(
                        "{what} has {} values for {} x {} cells",
                        h.z.len(),
                        h.x.len(),
                        h.y.len()
                    ),
                ));
            }
            let bad = |c: &[f64], log: bool| c.iter().any(|v| !to_axis(*v, log).is_finite());
            if bad(&h.x, p.x_log) || bad(&h.y, p.y_log) {
                return Err(invalid(
                    fig,
                    format!("{what}: a cell centre is not finite (or not positive on a log axis)"),
                ));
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
    // A rug's y is not read: its points stand on the axis (placed below, once it is known).
    let runs: Vec<Vec<Vec<(f64, f64)>>> = panel
        .series
        .iter()
        .map(|s| {
            if s.style.rug {
                let zeros = vec![0.0; s.x.len()];
                finite_runs(&s.x, &zeros, panel.x_log, false)
            } else {
                finite_runs(&s.x, &s.y, panel.x_log, panel.y_log)
            }
        })
        .collect();
    let heat = panel.heat.as_ref().map(|h| heat_cells(h, panel));
    let user =
        |r: Option<(f64, f64)>, log: bool| r.map(|(a, b)| (to_axis(a, log), to_axis(b, log)));
    let ux = user(panel.x_range, panel.x_log);
    let uy = user(panel.y_range, panel.y_log);
    let within =
        |v: f64, r: Option<(f64, f64)>| r.is_none_or(|(a, b)| v >= a.min(b) && v <= a.max(b));
    let corners = heat
        .iter()
        .flat_map(|(cells, _)| cells.iter().flat_map(|c| [(c.x0, c.y0), (c.x1, c.y1)]));
    let all = || {
        panel
            .series
            .iter()
            .zip(&runs)
            .filter(|(s, _)| !s.style.rug)
            .flat_map(|(_, r)| r.iter().flatten().copied())
            .chain(corners.clone())
    };
    let pad = if heat.is_some() { 0.0 } else { PAD };
    let (x0, x1) = ux.unwrap_or_else(|| {
        auto_range(
            all().filter(|p| within(p.1, uy)).map(|p| p.0),
            panel.x_log,
            pad,
        )
    });
    let (y0, y1) = uy.unwrap_or_else(|| {
        let (lo, hi) = auto_range(
            all().filter(|p| within(p.0, ux)).map(|p| p.1),
            panel.y_log,
            pad,
        );
        if panel.y_down { (hi, lo) } else { (lo, hi) }
    });
    let x = make_axis(x0, x1, panel.x_log);
    let y = make_axis(y0, y1, panel.y_log);
    let rect = ClipRect::new(&x, &y);
    let series = panel
        .series
        .iter()
        .zip(runs)
        .map(|(s, runs)| prepare_series(s, &runs, &rect, y.start))
        .collect();
    let heat = heat.map(|(cells, scale)| PreparedHeat {
        cells: cells.into_iter().filter_map(|c| c.cut(&rect)).collect(),
        scale,
    });
    PreparedPanel {
        panel,
        x,
        y,
        series,
        heat,
    }
}

/// A series' runs (axis space) cut to `rect`: its paths and visible points; a rug's points
/// stand on the bottom of the axes (`bottom`, the y axis' start).
fn prepare_series<'a>(
    s: &'a Series,
    runs: &[Vec<(f64, f64)>],
    rect: &ClipRect,
    bottom: f64,
) -> PreparedSeries<'a> {
    let points = runs.iter().flatten().copied();
    if s.style.rug {
        return PreparedSeries {
            series: s,
            points: points
                .map(|(px, _)| (px, bottom))
                .filter(|&p| rect.contains(p))
                .collect(),
            paths: Vec::new(),
        };
    }
    PreparedSeries {
        series: s,
        points: points.filter(|&p| rect.contains(p)).collect(),
        paths: runs.iter().flat_map(|r| clip_run(r, rect)).collect(),
    }
}

/// The padding of an automatic range, on each side, as a fraction of the data's span.
const PAD: f64 = 0.03;

/// A heat map's cell in axis space, its value (NaN: none) and whether it failed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct HeatCell {
    pub(super) x0: f64,
    pub(super) x1: f64,
    pub(super) y0: f64,
    pub(super) y1: f64,
    pub(super) z: f64,
    pub(super) failed: bool,
}

impl HeatCell {
    /// The part of the cell inside `rect`, if any.
    fn cut(self, rect: &ClipRect) -> Option<HeatCell> {
        let (x0, x1) = (
            self.x0.min(self.x1).max(rect.x0),
            self.x0.max(self.x1).min(rect.x1),
        );
        let (y0, y1) = (
            self.y0.min(self.y1).max(rect.y0),
            self.y0.max(self.y1).min(rect.y1),
        );
        (x0 < x1 && y0 < y1).then_some(HeatCell {
            x0,
            x1,
            y0,
            y1,
            ..self
        })
    }
}

/// A heat map ready to draw: its cells cut to the axes, and its colour bar's axis (the
/// finite values' range, ticked).
pub(super) struct PreparedHeat {
    pub(super) cells: Vec<HeatCell>,
    pub(super) scale: Axis,
}

/// The cells of a heat map (edges half way between the centres, in axis space; the outer
/// ones as far out as the inner neighbours) and the axis of its values.
fn heat_cells(h: &HeatMap, panel: &Panel) -> (Vec<HeatCell>, Axis) {
    let xe = edges(&h.x, panel.x_log);
    let ye = edges(&h.y, panel.y_log);
    let mut cells = Vec::new();
    for j in 0..h.y.len() {
        for i in 0..h.x.len() {
            let k = j * h.x.len() + i;
            let z = h.z.get(k).copied().unwrap_or(f64::NAN);
            let failed = h.failed.get(k).copied().unwrap_or(false);
            let (x0, x1, y0, y1) = (xe[i], xe[i + 1], ye[j], ye[j + 1]);
            if [x0, x1, y0, y1].iter().all(|v| v.is_finite()) {
                cells.push(HeatCell {
                    x0,
                    x1,
                    y0,
                    y1,
                    z,
                    failed,
                });
            }
        }
    }
    let (lo, hi) =
        h.z.iter()
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            });
    let (lo, hi) = if lo > hi {
        (0.0, 1.0)
    } else if hi - lo <= 1e-12 * lo.abs().max(hi.abs()) {
        auto_range([lo].into_iter(), false, 0.0)
    } else {
        (lo, hi)
    };
    (cells, make_axis(lo, hi, false))
}

/// The `n + 1` edges of `n` cells centred at `centres` (axis space).
fn edges(centres: &[f64], log: bool) -> Vec<f64> {
    let c: Vec<f64> = centres.iter().map(|&v| to_axis(v, log)).collect();
    match c.len() {
        0 => Vec::new(),
        1 => {
            let half = if log || c[0] == 0.0 {
                0.5
            } else {
                0.1 * c[0].abs()
            };
            vec![c[0] - half, c[0] + half]
        }
        n => {
            let mut e = Vec::with_capacity(n + 1);
            e.push(c[0] - (c[1] - c[0]) / 2.0);
            e.extend(c.windows(2).map(|w| (w[0] + w[1]) / 2.0));
            e.push(c[n - 1] + (c[n - 1] - c[n - 2]) / 2.0);
            e
        }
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
