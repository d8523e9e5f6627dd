//! The figure of a fit: measured against fitted, and the residuals, per signal.

use crate::error::CliError;
use std::path::Path;
use vbs_figures::plot::{self, Figure, Legend, Panel, Series};
use vbs_fit::fit::Prediction;
use vbs_fit::{Channels, LogData};

/// `v` with three significant digits (scientific below 1e-3).
fn three_digits(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        format!("{v}")
    } else if v.abs() < 1e-3 || v.abs() >= 1e5 {
        format!("{v:.2e}")
    } else {
        let decimals = (2 - v.abs().log10().floor() as i32).max(0);
        format!("{v:.*}", decimals as usize)
    }
}

/// Measured against fitted, and the residuals, for depth, pitch and current: the fitted curve
/// wide and under the measured one (thin, on top), so both stay visible where they agree; each
/// residual panel titled with its RMSE.
pub(super) fn draw(
    path: &Path,
    log: &Path,
    data: &LogData,
    prediction: &Prediction,
    rmse: Channels<f64>,
) -> Result<(), CliError> {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "fit".into());
    let log_name = log
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut fig = Figure::new(stem, format!("Fit of the model to {log_name}")).columns(2);
    let deg = 180.0 / std::f64::consts::PI;
    let signals = [
        (
            "Depth",
            "m",
            &data.depth,
            &prediction.depth,
            1.0,
            rmse.depth,
        ),
        (
            "Pitch",
            "deg",
            &data.pitch,
            &prediction.pitch,
            deg,
            rmse.pitch,
        ),
        (
            "Pump current",
            "A",
            &data.current,
            &prediction.current,
            1.0,
            rmse.current,
        ),
    ];
    for (name, unit, measured, fitted, scale, rmse) in signals {
        let m: Vec<f64> = measured.v.iter().map(|v| v * scale).collect();
        let f: Vec<f64> = fitted.iter().map(|v| v * scale).collect();
        let res: Vec<f64> = m.iter().zip(&f).map(|(a, b)| a - b).collect();
        fig = fig
            .panel(
                Panel::new(
                    format!("{name}: measured and fitted"),
                    "Time t [s]",
                    format!("{name} [{unit}]"),
                )
                .series(
                    Series::new("fitted (model)", measured.t.clone(), f)
                        .color(1)
                        .width(4),
                )
                .series(
                    Series::new("measured (log)", measured.t.clone(), m)
                        .color(0)
                        .width(1),
                ),
            )
            .panel(
                Panel::new(
                    format!(
                        "{name}: residual, RMSE {} {unit}",
                        three_digits(rmse * scale)
                    ),
                    "Time t [s]",
                    format!("Measured − fitted [{unit}]"),
                )
                .legend(Legend::None)
                .series(
                    Series::new("residual", measured.t.clone(), res)
                        .color(4)
                        .width(1),
                ),
            );
    }
    plot::render_to(&fig, path).map_err(|e| match e {
        plot::PlotError::Extension { .. } => {
            CliError::BadInput(format!("--plot {}: {e}", path.display()))
        }
        other => CliError::Failed(format!("cannot draw {}: {other}", path.display())),
    })
}

/// Each profile of `estimates` (Δχ² along the parameter, the others re-optimised; the 95 %
/// threshold 3.84) into `dir` as `KEY_profile.png`: the paths drawn.
pub(super) fn profiles(
    dir: &Path,
    estimates: &[(String, vbs_fit::Estimate)],
) -> Result<Vec<String>, CliError> {
    let mut out = Vec::new();
    for (key, e) in estimates {
        let Some(p) = &e.profile else { continue };
        // In linear standard errors from the estimate: a scale every parameter shares (a
        // noise-free log's interval is a millionth of the value wide).
        let scale = e
            .std_error
            .filter(|s| *s > 0.0)
            .unwrap_or(e.value.abs().max(1e-300));
        let unit = if e.std_error.is_some_and(|s| s > 0.0) {
            format!(
                "({key} − {}) / its linear standard error {}",
                three_digits(e.value),
                three_digits(scale)
            )
        } else {
            format!(
                "({key} − {}) / {}",
                three_digits(e.value),
                three_digits(scale)
            )
        };
        let (x, y): (Vec<f64>, Vec<f64>) = p
            .points
            .iter()
            .map(|q| ((q[0] - e.value) / scale, q[1]))
            .unzip();
        let (lo, hi) = x
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(*v), b.max(*v))
            });
        let threshold = Series::new(
            "95 % threshold (Δχ² = 3.84)",
            vec![lo, hi],
            vec![vbs_fit::CHI2_95; 2],
        )
        .color(3)
        .width(1);
        let interval = match p.ci95 {
            Some([a, b]) => format!("95 % [{a:.6e}, {b:.6e}]"),
            None => "not identifiable".into(),
        };
        let fig = Figure::new(
            format!("{key}_profile"),
            format!("Profile likelihood of {key}: {interval}"),
        )
        .panel(
            Panel::new(
                format!("{key}: the others re-optimised at each point"),
                unit,
                "Δχ² = 2 ΔC / s²",
            )
            .series(Series::new("profile", x, y).color(0).width(2))
            .series(threshold),
        );
        let path = dir.join(format!("{key}_profile.png"));
        plot::render_to(&fig, &path)
            .map_err(|e| CliError::Failed(format!("cannot draw {}: {e}", path.display())))?;
        out.push(path.display().to_string());
    }
    Ok(out)
}
