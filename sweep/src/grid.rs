//! `vbs sweep --plot` for a grid design: each chosen output against the swept keys, from the
//! rows of the sweep. One key: the output against it. Two keys: the output against one of
//! them as lines, one per value of the other (as many as the palette tells apart), or as a
//! heat map over both with a labelled colour bar. A case that failed is shown as failed, never
//! as a value: a gap in its line and a cross on the axis below it, a hatched cell.

use crate::case::{Cell, Row};
use crate::design::Design;
use crate::error::SweepError;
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
        let geometric = |r0: f64| {
            v.windows(2)
                .all(|w| ((w[1] / w[0]) / r0 - 1.0).abs() < 1e-6)
        };
        v.len() >= 3
            && v.iter().all(|&x| x > 0.0)
            && v.windows(2).all(|w| w[1] > w[0])
            && v[v.len() - 1] / v[0] >= 10.0
            && geometric(v[1] / v[0])
    }
}

fn bad(what: String) -> SweepError {
    SweepError::BadInput(format!("--plot: {what}"))
}

/// What a case gave for output column `k`: `Some(value)` (NaN where it ran and left the output
/// empty), `None` if it failed.
fn value_of(row: &Row, k: usize) -> Option<f64> {
    match (row.status.as_str(), row.outputs.get(k)) {
        ("ok", Some(Cell::Num(x))) => Some(*x),
        ("ok", _) => Some(f64::NAN),
        _ => None,
    }
}

/// The output columns `outputs` name, each with its index among the spec's outputs.
fn columns<'a>(
    name: &str,
    spec: &Spec,
    outputs: &'a [String],
) -> Result<Vec<(usize, &'a str)>, SweepError> {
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
    Ok(columns)
}

/// The plot of a grid, resolved and checked: its keys, which is the x axis and which makes
/// the lines (or the heat map's rows), the style, the output columns.
struct Layout<'a> {
    axes: Vec<Axis<'a>>,
    x_axis: usize,
    other: Option<usize>,
    xs: Vec<f64>,
    style: Style,
    columns: Vec<(usize, &'a str)>,
}

impl<'a> Layout<'a> {
    fn new(
        name: &str,
        spec: &'a Spec,
        outputs: &'a [String],
        style: Option<Style>,
    ) -> Result<Self, SweepError> {
        let Design::Grid(axes) = &spec.design else {
            return Err(bad("a grid's plot needs a [grid] design".into()));
        };
        let axes: Vec<Axis<'a>> = axes
            .iter()
            .map(|(k, v)| Axis {
                name: k.written.as_str(),
                values: v,
            })
            .collect();
        let (x_axis, other) = match axes.as_slice() {
            [_] => (0, None),
            [a, b] => {
                // x: the key with more values (numbers); the other makes the lines or the rows.
                let (a_num, b_num) = (a.numbers().is_some(), b.numbers().is_some());
                let x = usize::from(b_num && (b.values.len() >= a.values.len() || !a_num));
                (x, Some(1 - x))
            }
            [] => return Err(bad(format!("{name} sweeps no key"))),
            _ => {
                let names: Vec<&str> = axes.iter().map(|a| a.name).collect();
                return Err(bad(format!(
                    "a grid is drawn over one or two swept keys; {name} sweeps {} ({})",
                    axes.len(),
                    names.join(", ")
                )));
            }
        };
        let xa = &axes[x_axis];
        let Some(xs) = xa.numbers() else {
            return Err(bad(format!(
                "`{}` takes text values: it cannot be an axis (sweep a number against it)",
                xa.name
            )));
        };
        let style = match (other, style) {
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
        if let (Style::HeatMap, Some(l)) = (style, other)
            && axes[l].numbers().is_none()
        {
            return Err(bad(format!(
                "`{}` takes text values: a heat map needs numbers on both keys (draw lines: --plot-as lines)",
                axes[l].name
            )));
        }
        let columns = columns(name, spec, outputs)?;
        Ok(Layout {
            axes,
            x_axis,
            other,
            xs,
            style,
            columns,
        })
    }

    /// The row of the case at value `i` of the x key and value `j` of the other (the grid's
    /// last key counts fastest).
    fn case<'r>(&self, rows: &'r [Row], i: usize, j: usize) -> Option<&'r Row> {
        let (i0, i1) = if self.x_axis == 0 { (i, j) } else { (j, i) };
        let n1 = self.axes.get(1).map_or(1, |a| a.values.len());
        let index = i0 * n1 + i1;
        // Rows come in case order from the first case run: look there first.
        let at = rows.first().map_or(0, |r| index.wrapping_sub(r.case));
        match rows.get(at) {
            Some(r) if r.case == index => Some(r),
            _ => rows.iter().find(|r| r.case == index),
        }
    }

    /// Output column `k` (`output`) as a heat map over both keys.
    fn heat_panel(&self, rows: &[Row], k: usize, output: &str) -> Panel {
        let (xa, la) = (&self.axes[self.x_axis], &self.axes[self.other.unwrap_or(0)]);
        let ys = la.numbers().unwrap_or_default();
        let mut z = Vec::with_capacity(self.xs.len() * ys.len());
        let mut failed = Vec::with_capacity(z.capacity());
        for j in 0..ys.len() {
            for i in 0..self.xs.len() {
                let v = self.case(rows, i, j).map(|r| value_of(r, k));
                z.push(v.flatten().unwrap_or(f64::NAN));
                failed.push(matches!(v, Some(None)));
            }
        }
        let mut panel = Panel::new(
            format!("{output} over {} and {}", xa.name, la.name),
            xa.name.to_string(),
            la.name.to_string(),
        )
        .heat_map(HeatMap {
            x: self.xs.clone(),
            y: ys,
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
        panel
    }

    /// Output column `k` (`output`) against the x key, a line per value of the other; each
    /// line's failed cases a rug of crosses in its colour.
    fn line_panel(&self, rows: &[Row], k: usize, output: &str) -> Panel {
        let xa = &self.axes[self.x_axis];
        let mut panel = Panel::new(
            format!("{output} against {}", xa.name),
            xa.name.to_string(),
            output.to_string(),
        );
        if xa.geometric() {
            panel = panel.log_x();
        }
        let lines: Vec<Option<&Value>> = match self.other {
            None => vec![None],
            Some(l) => self.axes[l].values.iter().map(Some).collect(),
        };
        for (j, line) in lines.iter().enumerate() {
            let colour = LINE_COLOURS[j % LINE_COLOURS.len()];
            let mut y = Vec::with_capacity(self.xs.len());
            let mut failed_x = Vec::new();
            for (i, &x) in self.xs.iter().enumerate() {
                match self.case(rows, i, j).map(|r| value_of(r, k)) {
                    Some(Some(v)) => y.push(v),
                    Some(None) => {
                        y.push(f64::NAN);
                        failed_x.push(x);
                    }
                    None => y.push(f64::NAN),
                }
            }
            let label = match (line, self.other) {
                (Some(v), Some(l)) => format!("{} = {}", self.axes[l].name, v.text()),
                _ => output.to_string(),
            };
            let mut s = Series::new(&label, self.xs.clone(), y).color(colour);
            if self.xs.len() <= 40 {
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
        panel
    }
}

/// The figure `stem` of the grid sweep `name` (its spec's file name): `outputs` (numeric
/// output columns of the spec) over the swept keys, from `rows` (in case order). Called with
/// no rows, it checks what the plot would draw (an error is the input's).
pub fn figure(
    stem: &str,
    name: &str,
    spec: &Spec,
    rows: &[Row],
    outputs: &[String],
    style: Option<Style>,
) -> Result<Figure, SweepError> {
    let layout = Layout::new(name, spec, outputs, style)?;
    let failed = rows.iter().filter(|r| r.status != "ok").count();
    let title = if failed > 0 {
        format!("Sweep {name}: {} cases ({failed} failed)", rows.len())
    } else {
        format!("Sweep {name}: {} cases", rows.len())
    };
    let mut fig = Figure::new(stem, title).columns(layout.columns.len().min(2));
    for &(k, output) in &layout.columns {
        fig = fig.panel(match layout.style {
            Style::HeatMap => layout.heat_panel(rows, k, output),
            Style::Lines => layout.line_panel(rows, k, output),
        });
    }
    Ok(fig)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    /// The spec `text` loaded (written to a temporary file) and every case run.
    fn swept(name: &str, text: &str) -> (Spec, Vec<Row>) {
        let dir = std::env::temp_dir().join(format!("vbs-grid-test-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        let spec = Spec::load(&path, false).unwrap();
        let rows = (0..spec.design.len()).map(|i| spec.row(i)).collect();
        (spec, rows)
    }

    const FAILING: &str = r#"
run = "analyze:fill-limit"
[grid]
"actuator.motor_resistance" = [-1.0, 5.0, 13.8]
"actuator.nominal_voltage" = [12.0, 18.0]
"#;

    #[test]
    fn failed_cases_are_shown_failed_never_as_values() {
        let (spec, rows) = swept("failing.toml", FAILING);
        assert_eq!(rows.iter().filter(|r| r.status != "ok").count(), 2);
        let out = vec!["fill_fraction_limit".to_string()];
        // Lines: x is the key with more values, one line per voltage.
        let fig = figure("f", "failing.toml", &spec, &rows, &out, None).unwrap();
        let p = &fig.panels[0];
        assert_eq!(p.x_label, "actuator.motor_resistance");
        let lines: Vec<&Series> = p.series.iter().filter(|s| !s.style.rug).collect();
        let rugs: Vec<&Series> = p.series.iter().filter(|s| s.style.rug).collect();
        assert_eq!(lines.len(), 2);
        assert_eq!(lines[0].label, "actuator.nominal_voltage = 12.0");
        for (line, rug) in lines.iter().zip(&rugs) {
            // The failed case is a gap (not a zero) and a cross at its x, in its line's colour.
            assert_eq!(line.x, vec![-1.0, 5.0, 13.8]);
            assert!(line.y[0].is_nan() && line.y[1].is_finite() && line.y[2].is_finite());
            assert_eq!(rug.x, vec![-1.0]);
            assert_eq!(rug.style.color, line.style.color);
            assert!(rug.label.ends_with(": failed"), "{}", rug.label);
        }
        // The values are the rows' own.
        let at = |r: f64, v: f64| {
            let row = rows
                .iter()
                .find(|row| row.values == [Value::Num(r), Value::Num(v)])
                .unwrap();
            match row.outputs[0] {
                Cell::Num(x) => x,
                _ => f64::NAN,
            }
        };
        assert_eq!(lines[1].y[2].to_bits(), at(13.8, 18.0).to_bits());
        // A heat map: the failed cells marked failed, with no value; the others the rows'.
        let fig = figure(
            "f",
            "failing.toml",
            &spec,
            &rows,
            &out,
            Some(Style::HeatMap),
        )
        .unwrap();
        let h = fig.panels[0].heat.as_ref().unwrap();
        assert_eq!((h.x.len(), h.y.len()), (3, 2));
        assert_eq!(h.failed, vec![true, false, false, true, false, false]);
        assert!(h.z[0].is_nan() && h.z[3].is_nan());
        assert_eq!(h.z[5].to_bits(), at(13.8, 18.0).to_bits());
        assert_eq!(h.label, "fill_fraction_limit");
    }

    #[test]
    fn what_cannot_be_drawn_is_refused_naming_why() {
        let (spec, rows) = swept("failing2.toml", FAILING);
        let bad = |out: &str, style| {
            figure("f", "s.toml", &spec, &rows, &[out.to_string()], style)
                .unwrap_err()
                .to_string()
        };
        let e = bad("nope", None);
        assert!(
            e.contains("--plot-output nope") && e.contains("fill_fraction_limit"),
            "{e}"
        );
        let (three, rows3) = swept(
            "three.toml",
            "run = \"analyze:fill-limit\"\n[grid]\n\"actuator.motor_resistance\" = [5.0]\n\"actuator.nominal_voltage\" = [12.0]\n\"args.depth\" = [0.0]\n",
        );
        let e = figure(
            "f",
            "three.toml",
            &three,
            &rows3,
            &["fill_fraction_limit".into()],
            None,
        )
        .unwrap_err();
        assert!(
            e.is_bad_input() && e.to_string().contains("sweeps 3"),
            "{e}"
        );
        let (one, rows1) = swept(
            "one.toml",
            "run = \"analyze:fill-limit\"\n[grid]\n\"actuator.nominal_voltage\" = { from = 1.0, to = 100.0, steps = 5, log = true }\n",
        );
        let e = figure(
            "f",
            "one.toml",
            &one,
            &rows1,
            &["precharge_pa".into()],
            Some(Style::HeatMap),
        )
        .unwrap_err();
        assert!(e.to_string().contains("two swept keys"), "{e}");
        // A geometric range is drawn on a log axis.
        let fig = figure(
            "f",
            "one.toml",
            &one,
            &rows1,
            &["stall_pressure_pa".into()],
            None,
        )
        .unwrap();
        assert!(fig.panels[0].x_log);
        assert!(
            !figure("f", "s.toml", &spec, &rows, &["precharge_pa".into()], None)
                .unwrap()
                .panels[0]
                .x_log
        );
    }
}
