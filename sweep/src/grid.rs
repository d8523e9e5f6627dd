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
