//! `vbs sweep --plot`: a random design's traced outputs over time, as the median and the
//! 90 % band (5 % and 95 % quantiles at each sample time) of the cases that ran.

use crate::output::Spread;
use crate::spec::Trace;
use std::collections::BTreeMap;
use vbs_figures::plot::{Dash, Figure, Panel, Series};

/// Axis label of each traced output.
fn label(output: &str) -> &'static str {
    match output {
        "depth_m" => "Depth Z [m]",
        "pitch_deg" => "Pitch θ [deg]",
        "fill_fore" => "Fore fill fraction [1]",
        "fill_aft" => "Aft fill fraction [1]",
        "heave_velocity_m_s" => "Heave velocity dZ/dt [m/s]",
        _ => "Energy [J]",
    }
}

/// The deviations' unit: depth in millimetres, the rest as the output.
fn deviation_unit(output: &str) -> (f64, &'static str) {
    match output {
        "depth_m" => (1e3, "mm"),
        "pitch_deg" => (1.0, "deg"),
        "heave_velocity_m_s" => (1e3, "mm/s"),
        "energy_j" => (1.0, "J"),
        _ => (1.0, "1"),
    }
}

/// The band of each traced output: the figure `stem` of the sweep `name` (its spec's file
/// name), from the summary of its `ok_cases` cases that ran.
pub fn figure(
    stem: &str,
    name: &str,
    trace: &Trace,
    summary: &BTreeMap<String, Spread>,
    ok_cases: usize,
) -> Figure {
    let times = trace.times();
    let columns = trace.columns();
    let mut fig = Figure::new(
        stem,
        format!("Monte Carlo of {name}: {ok_cases} cases, the median and the 90 % band"),
    )
    .columns(2);
    for (j, o) in trace.outputs.iter().enumerate() {
        let cols = &columns[j * times.len()..(j + 1) * times.len()];
        let pick = |f: fn(&Spread) -> Option<f64>| -> Vec<f64> {
            cols.iter()
                .map(|c| summary.get(c).and_then(f).unwrap_or(f64::NAN))
                .collect()
        };
        let (q05, q50, q95) = (pick(|s| s.q05), pick(|s| s.q50), pick(|s| s.q95));
        let title = match o.split('_').next() {
            Some("depth") => "Depth",
            Some("pitch") => "Pitch",
            Some("fill") => "Fill",
            Some("heave") => "Heave velocity",
            _ => "Energy",
        };
        let panel = Panel::new(
            format!("{title}: median and 90 % band"),
            "Time t [s]",
            label(o),
        )
        .series(
            Series::new("95 % quantile", times.clone(), q95.clone())
                .color(4)
                .dash(Dash::Dashed)
                .width(2),
        )
        .series(
            Series::new("median", times.clone(), q50.clone())
                .color(0)
                .width(3),
        )
        .series(
            Series::new("5 % quantile", times.clone(), q05.clone())
                .color(5)
                .dash(Dash::Dashed)
                .width(2),
        );
        // Depth grows downwards, as the vehicle sees it.
        let panel = if *o == "depth_m" {
            let lo = q05.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = q95.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            if lo.is_finite() && hi.is_finite() && hi > lo {
                let pad = 0.05 * (hi - lo);
                panel.y_range(hi + pad, lo - pad)
            } else {
                panel
            }
        } else {
            panel
        };
        // The band about the median, magnified: a narrow band is invisible at the scale of the
        // response.
        let (scale, unit) = deviation_unit(o);
        let dev =
            |q: &[f64]| -> Vec<f64> { q.iter().zip(&q50).map(|(a, m)| (a - m) * scale).collect() };
        let spread = Panel::new(
            format!("{title}: the band about the median"),
            "Time t [s]",
            format!("Quantile − median [{unit}]"),
        )
        .series(
            Series::new("95 % quantile − median", times.clone(), dev(&q95))
                .color(4)
                .width(2),
        )
        .series(
            Series::new("5 % quantile − median", times.clone(), dev(&q05))
                .color(5)
                .width(2),
        );
        fig = fig.panel(panel).panel(spread);
    }
    fig
}
