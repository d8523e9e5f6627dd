//! `vbs sweep --plot` for a grid design: each chosen output against the swept keys, from the
//! rows of the sweep. One key: the output against it. Two keys: the output against one of
//! them as lines, one per value of the other (as many as the palette tells apart), or as a
//! heat map over both with a labelled colour bar. A case that failed is shown as failed, never
//! as a value: a gap in its line and a cross on the axis below it, a hatched cell.

use crate::SweepError;
use crate::case::{Cell, Row};
use crate::design::Design;
use crate::spec::Spec;
use crate::value::Value;
use vbs_figures::plot::{Figure, HeatMap, Panel, Series};

/// How two swept keys are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// The output against one key, a line per value of the other.
    Lines,
    /// A heat map over both keys.
    HeatMap,
}

/// The most lines one panel draws (the palette's colours); more values of the second key
/// make a heat map unless lines are asked for.
pub const MAX_LINES: usize = 8;

/// The palette colours of the lines, in order (black, blue, vermillion, green, purple,
/// orange, sky blue, grey).
const LINE_COLOURS: [usize; 8] = [0, 4, 5, 3, 6, 1, 2, 7];

/// The numeric outputs of a spec a plot can draw (the scenario's `events` is text).
pub fn plottable(spec: &Spec) -> Vec<&str> {
    spec.outputs
        .iter()
        .map(String::as_str)
        .filter(|c| *c != "events")
        .collect()
}

/// One swept key of the grid: its name and values.
struct Axis<'a> {
    name: &'a str,
    values: &'a [Value],
}

impl Axis<'_> {
    fn numbers(&self) -> Option<Vec<f64>> {
        self.values.iter().map(Value::as_f64).collect()
    }

    /// Whether the values are spaced geometrically (a `log = true` range, or one written so):
    /// drawn on a log axis.
    fn geometric(&self) -> bool {
        let Some(v) = self.numbers() else {
            return false;
        };
        v.len() >= 3 && v.iter().all(|&x| x > 0.0) && v.windows(2).all(|w| w[1] > w[0]) && {
            let r0 = v[1] / v[0];
            r0 > 1.5
                && v.windows(2)
                    .all(|w| ((w[1] / w[0]) / r0 - 1.0).abs() < 1e-6)
        }
    }
}

fn bad(what: String) -> SweepError {
    SweepError::BadInput(format!("--plot: {what}"))
}

/// The figure `stem` of the grid sweep `name` (its spec's file name): `outputs` (numeric
/// output columns of the spec) over the swept keys, from `rows` (every case, in case order).
pub fn figure(
    stem: &str,
    name: &str,
    spec: &Spec,
    rows: &[Row],
    outputs: &[String],
    style: Option<Style>,
) -> Result<Figure, SweepError> {
    let Design::Grid(axes) = &spec.design else {
        return Err(bad("a grid's plot needs a [grid] design".into()));
    };
    let axes: Vec<Axis<'_>> = axes
        .iter()
        .map(|(k, v)| Axis {
            name: k.written.as_str(),
            values: v,
        })
        .collect();
    if axes.len() > 2 {
        let names: Vec<&str> = axes.iter().map(|a| a.name).collect();
        return Err(bad(format!(
            "a grid is drawn over one or two swept keys; {name} sweeps {} ({})",
            axes.len(),
            names.join(", ")
        )));
    }
    let allowed = plottable(spec);
    let mut columns = Vec::new();
    for o in outputs {
        match spec.outputs.iter().position(|c| c == o) {
            Some(k) if allowed.contains(&o.as_str()) => columns.push((k, o.as_str())),
            _ => {
                return Err(bad(format!(
                    "--plot-output {o}: not a numeric output of {name} (allowed: {})",
                    allowed.join(", ")
                )));
            }
        }
    }
    if columns.is_empty() {
        return Err(bad(format!("{name} has no numeric output to draw")));
    }
    let value_of = |row: &Row, k: usize| match (row.status.as_str(), row.outputs.get(k)) {
        ("ok", Some(Cell::Num(x))) => Some(*x),
        ("ok", _) => Some(f64::NAN),
        _ => None, // failed
    };
    let failed = rows.iter().filter(|r| r.status != "ok").count();
    let title = format!(
        "Sweep {name}: {} cases{}",
        rows.len(),
        if failed > 0 {
            format!(" ({failed} failed)")
        } else {
            String::new()
        }
    );
    let mut fig = Figure::new(stem, title).columns(columns.len().min(2));
    // The case of grid index (i0, i1): the last key counts fastest.
    let n1 = axes.get(1).map_or(1, |a| a.values.len());
    let case = |i0: usize, i1: usize| rows.iter().find(|r| r.case == i0 * n1 + i1);
    let (x_axis, line_axis) = match axes.as_slice() {
        [_] => (0, None),
        [a, b] => {
            // x: the key with more values (numbers); the other makes the lines or the rows.
            let (a_num, b_num) = (a.numbers().is_some(), b.numbers().is_some());
            let x = if b_num && (b.values.len() >= a.values.len() || !a_num) {
                1
            } else {
                0
            };
            (x, Some(1 - x))
        }
        _ => return Err(bad(format!("{name} sweeps no key"))),
    };
    let xa = &axes[x_axis];
    let Some(xs) = xa.numbers() else {
        return Err(bad(format!(
            "`{}` takes text values: it cannot be an axis (sweep a number against it)",
            xa.name
        )));
    };
    let style = match (line_axis, style) {
        (None, Some(Style::HeatMap)) => {
            return Err(bad(format!(
                "a heat map needs two swept keys; {name} sweeps one ({})",
                xa.name
            )));
        }
        (None, _) => Style::Lines,
        (Some(l), None) if axes[l].values.len() > MAX_LINES => Style::HeatMap,
        (Some(_), None) => Style::Lines,
        (Some(_), Some(s)) => s,
    };
    let index = |i: usize, j: usize| if x_axis == 0 { (i, j) } else { (j, i) };
    for (k, output) in columns {
        let mut panel = Panel::new(
            format!("{output} against {}", xa.name),
            xa.name.to_string(),
            output.to_string(),
        );
        if xa.geometric() {
            panel = panel.log_x();
        }
        match (style, line_axis) {
            (Style::HeatMap, Some(l)) => {
                let la = &axes[l];
                let Some(ys) = la.numbers() else {
                    return Err(bad(format!(
                        "`{}` takes text values: a heat map needs numbers on both keys (draw lines: --plot-as lines)",
                        la.name
                    )));
                };
                let mut z = Vec::with_capacity(xs.len() * ys.len());
                let mut failed = Vec::with_capacity(z.capacity());
                for j in 0..ys.len() {
                    for i in 0..xs.len() {
                        let (i0, i1) = index(i, j);
                        let v = case(i0, i1).map(|r| value_of(r, k));
                        z.push(v.flatten().unwrap_or(f64::NAN));
                        failed.push(matches!(v, Some(None)));
                    }
                }
                panel = Panel::new(
                    format!("{output} over {} and {}", xa.name, la.name),
                    xa.name.to_string(),
                    la.name.to_string(),
                )
                .heat_map(HeatMap {
                    x: xs.clone(),
                    y: ys.clone(),
                    z,
                    label: output.to_string(),
                    failed,
                    failed_label: "failed case".into(),
                });
                if xa.geometric() {
                    panel = panel.log_x();
                }
                if la.geometric() {
                    panel = panel.log_y();
                }
            }
            _ => {
                let lines: Vec<Option<(usize, &Value)>> = match line_axis {
                    None => vec![None],
                    Some(l) => axes[l].values.iter().enumerate().map(Some).collect(),
                };
                for (n, line) in lines.iter().enumerate() {
                    let colour = LINE_COLOURS[n % LINE_COLOURS.len()];
                    let mut y = Vec::with_capacity(xs.len());
                    let mut failed_x = Vec::new();
                    for (i, &x) in xs.iter().enumerate() {
                        let (i0, i1) = index(i, line.map_or(0, |(j, _)| j));
                        match case(i0, i1).map(|r| value_of(r, k)) {
                            Some(Some(v)) => y.push(v),
                            Some(None) => {
                                y.push(f64::NAN);
                                failed_x.push(x);
                            }
                            None => y.push(f64::NAN),
                        }
                    }
                    let label = match (line, line_axis) {
                        (Some((_, v)), Some(l)) => format!("{} = {}", axes[l].name, v.text()),
                        _ => output.to_string(),
                    };
                    let mut s = Series::new(&label, xs.clone(), y).color(colour);
                    if xs.len() <= 40 {
                        s = s.markers();
                    }
                    panel = panel.series(s);
                    if !failed_x.is_empty() {
                        let n = failed_x.len();
                        panel = panel.series(
                            Series::new(format!("{label}: failed"), failed_x, vec![f64::NAN; n])
                                .color(colour)
                                .rug(),
                        );
                    }
                }
            }
        }
        fig = fig.panel(panel);
    }
    Ok(fig)
}
