//! `vbs fit LOG.mcap`: the model's unknown parameters from a log (docs/interfaces.md §3.6), with
//! standard errors, 95 % intervals, correlations, warnings for what the log cannot determine,
//! RMSE per signal and a plot of the fit and its residuals.

use crate::cli::FitArgs;
use crate::commands::load_params;
use crate::error::CliError;
use crate::out::outln;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;
use vbs_figures::plot::{self, Figure, Legend, Panel, Series};
use vbs_fit::{
    Channels, Estimate, FitError, FitOptions, FitResult, InitialFill, KeyList, LogData,
    default_free, extract, fit,
};
use vbs_model::params::{DEMO_PLATFORM_TOML, NOTIONAL_VEHICLE_TOML, Params};
use vbs_telemetry::InitialState;

/// The JSON of a fit.
#[derive(Debug, Serialize)]
struct Report {
    parameters: BTreeMap<String, Estimate>,
    rmse: Rmse,
    converged: bool,
    /// The fitted model explains the log: on every signal residuals within 10 times the noise.
    explains_log: bool,
    iterations: usize,
    residual_plot: Option<String>,
    warnings: Vec<String>,
    correlation: Correlation,
    /// The start fitted alongside (a nuisance: the logged first samples are noisy), or, for a
    /// floating start, the floating pose of the fitted set (derived: no errors).
    start: BTreeMap<String, Estimate>,
    /// Whether the run was taken to start floating at the surface.
    start_floating: bool,
    /// What was taken from the log's metadata (how the run was made): `params`,
    /// `initial_fill`, `start`.
    from_log_metadata: Vec<&'static str>,
    /// The noise levels the residuals were weighted with.
    sigma: Rmse,
    simulations: usize,
    starts: usize,
    samples: Samples,
    input_source: &'static str,
    params: String,
    wall_time_s: f64,
}

#[derive(Debug, Serialize)]
struct Rmse {
    depth_m: f64,
    pitch_rad: f64,
    current_a: f64,
}

impl From<Channels<f64>> for Rmse {
    fn from(c: Channels<f64>) -> Self {
        Self {
            depth_m: c.depth,
            pitch_rad: c.pitch,
            current_a: c.current,
        }
    }
}

#[derive(Debug, Serialize)]
struct Correlation {
    names: Vec<String>,
    /// Null where a parameter is undetermined.
    matrix: Vec<Vec<Option<f64>>>,
}

#[derive(Debug, Serialize)]
struct Samples {
    depth: usize,
    pitch: usize,
    current: usize,
    input_changes: usize,
}

/// The parameter set: `--params` if given, else the set as used that the log's metadata
/// carries (`vbs simulate` and the recorder write it), else the set it names (a file that
/// exists here, or a built-in set), else the notional vehicle. The second: whether the log's
/// own set was used.
fn params_for(args: &FitArgs, log: &vbs_telemetry::Log) -> Result<(Params, bool), CliError> {
    if args.p.params.is_some() {
        return Ok((load_params(&args.p)?, false));
    }
    let meta = log.file_metadata().unwrap_or_default();
    let named = &meta.params;
    if let Some(text) = &meta.params_toml {
        let source = format!("the log's metadata (the set as used: {named})");
        let p = Params::parse_with_overrides(text, &source, &args.p.set).map_err(|e| {
            CliError::BadInput(format!(
                "{}: its metadata's parameter set is not valid ({e}); give --params",
                args.log.display()
            ))
        })?;
        return Ok((p, true));
    }
    // "data/x.toml with --set a=b": the file is the part before the overrides.
    let file = meta.params_source().to_string();
    if !file.is_empty() && Path::new(&file).is_file() {
        let text = std::fs::read_to_string(&file).map_err(|e| {
            CliError::BadInput(format!(
                "{file} (named by the log's metadata): cannot read it: {e}"
            ))
        })?;
        return Ok((
            Params::parse_with_overrides(&text, &file, &args.p.set)?,
            false,
        ));
    }
    let (text, source) = if named.contains("demo_platform") {
        (
            DEMO_PLATFORM_TOML,
            "built-in demo platform (data/demo_platform.toml), as the log names it",
        )
    } else {
        (
            NOTIONAL_VEHICLE_TOML,
            "built-in notional vehicle (data/notional_vehicle.toml)",
        )
    };
    Ok((
        Params::parse_with_overrides(text, source, &args.p.set)?,
        false,
    ))
}

/// How the log's metadata says the run started, if it does.
fn logged_initial_state(log: &vbs_telemetry::Log) -> Option<InitialState> {
    log.file_metadata()?.initial_state
}

fn initial_fill(text: &str) -> Result<InitialFill, CliError> {
    let bad = |why: &str| {
        CliError::BadInput(format!(
            "--initial-fill {text}: {why} (allowed: params, neutral, a fill H in [0, 1) for both tanks, or HF,HA)"
        ))
    };
    match text {
        "params" => Ok(InitialFill::Params),
        "neutral" => Ok(InitialFill::Neutral),
        _ => {
            let v: Vec<f64> = text
                .split(',')
                .map(|x| x.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| bad("not a number"))?;
            if v.iter().any(|h| !(0.0..1.0).contains(h)) {
                return Err(bad("a fill is outside [0, 1)"));
            }
            match v.as_slice() {
                [h] => Ok(InitialFill::Fixed([*h, *h])),
                [f, a] => Ok(InitialFill::Fixed([*f, *a])),
                _ => Err(bad("one or two fills")),
            }
        }
    }
}

/// The user's words for a fit that cannot be made: the flag a refused key came from, what is
/// allowed, what to do.
fn refusal(e: FitError) -> CliError {
    let flag = |list: KeyList| match list {
        KeyList::Free => "--free",
        KeyList::PerRun => "--per-run",
    };
    CliError::BadInput(match e {
        FitError::NothingToFit => "--free: no parameter to fit".into(),
        FitError::NoRuns => "no log to fit: give one or more LOG.mcap".into(),
        FitError::NamedTwice { list, key } => format!("{} {key}: named twice", flag(list)),
        FitError::UnknownKey { list, key, source } => format!(
            "{} {key}: {source} (the numeric keys are listed by `vbs params`)",
            flag(list)
        ),
        FitError::NotANumber { list, key } => format!(
            "{} {key}: not a number, cannot be fitted (the topology is a choice: give it in the params file or with --params)",
            flag(list)
        ),
        FitError::NeutralFloating { .. } => "--initial-fill neutral: the log starts floating at the surface, which a vehicle at its neutral fills (W = B) cannot do; give the fills (H or HF,HA), use the params' (`params`), or free actuator.initial_fill".into(),
        FitError::Failed(f) => format!("{}", FitError::Failed(f)),
    })
}

fn sigma(name: &str, v: Option<f64>) -> Result<Option<f64>, CliError> {
    match v {
        Some(s) if !(s.is_finite() && s > 0.0) => Err(CliError::BadInput(format!(
            "--{name} {s}: a noise level must be a positive number"
        ))),
        other => Ok(other),
    }
}

/// Run `vbs fit`.
pub fn run(args: &FitArgs) -> Result<(), CliError> {
    let started = Instant::now();
    // The plot file is checked before the fit, so a bad name does not lose a long result.
    let plot_path = (!args.no_plot).then(|| {
        args.plot
            .clone()
            .unwrap_or_else(|| beside(&args.log, "_fit.png"))
    });
    if let Some(path) = &plot_path {
        plot::check_extension(path)
            .map_err(|e| CliError::BadInput(format!("--plot {}: {e}", path.display())))?;
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| {
                CliError::BadInput(format!(
                    "--plot {}: cannot create the directory {}: {e}",
                    path.display(),
                    dir.display()
                ))
            })?;
        }
    }
    let bytes = std::fs::read(&args.log)
        .map_err(|e| CliError::BadInput(format!("{}: cannot read it: {e}", args.log.display())))?;
    let log = vbs_telemetry::read_log(&bytes).map_err(|e| {
        CliError::BadInput(format!(
            "{}: not a readable MCAP log: {e}",
            args.log.display()
        ))
    })?;
    let (params, params_from_log) = params_for(args, &log)?;
    let free = if args.free.is_empty() {
        default_free(&params)
    } else {
        args.free.clone()
    };
    vbs_fit::check_free(&params, &free).map_err(refusal)?;
    let logged = logged_initial_state(&log);
    let explicit_fill = args.initial_fill.as_deref().map(initial_fill).transpose()?;
    let (fill, fill_from_log) = match (explicit_fill, logged) {
        (Some(f), _) => (f, false),
        (None, Some(s)) => (InitialFill::Fixed([s.fill_fore, s.fill_aft]), true),
        (None, None) => (InitialFill::Held, false),
    };
    let floating = match args.start.as_str() {
        "float" => Some(true),
        "rest" => Some(false),
        _ => logged.map(|s| s.floating),
    };
    let mut from_log: Vec<&'static str> = Vec::new();
    if params_from_log {
        from_log.push("params");
    }
    if fill_from_log {
        from_log.push("initial_fill");
    }
    if logged.is_some() && args.start == "auto" {
        from_log.push("start");
    }
    let data = extract(&log, &params)
        .map_err(|e| CliError::BadInput(format!("{}: {e}", args.log.display())))?;
    if args.starts == 0 {
        return Err(CliError::BadInput(
            "--starts 0: at least one start is needed".into(),
        ));
    }
    let opts = FitOptions {
        sigma: Channels::new(
            sigma("sigma-depth", args.sigma_depth)?,
            sigma("sigma-pitch", args.sigma_pitch)?,
            sigma("sigma-current", args.sigma_current)?,
        ),
        max_starts: args.starts,
        start: None,
        initial_fill: fill,
        floating,
        // The fills are searched only where nothing said what they were.
        search_fills: explicit_fill.is_none() && !fill_from_log,
        fit_fills: None,
    };
    if !args.quiet && !from_log.is_empty() {
        eprintln!(
            "vbs fit: from the log's metadata (how the run was made): {}; override with --params, --initial-fill, --start",
            from_log.join(", ")
        );
    }
    if !args.quiet {
        eprintln!(
            "vbs fit: {} ({} depth, {} pitch, {} current samples over {:.1} s; inputs from {}); params: {}; free: {}",
            args.log.display(),
            data.depth.len(),
            data.pitch.len(),
            data.current.len(),
            data.t_end,
            data.input_source,
            params.source,
            free.join(", ")
        );
    }
    let bar = (!args.quiet).then(|| {
        let b = indicatif::ProgressBar::new_spinner();
        b.set_style(
            indicatif::ProgressStyle::with_template("{spinner} fitting: {msg} ({elapsed})")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_spinner()),
        );
        b
    });
    let progress = |n: usize| {
        if let Some(b) = bar.as_ref().filter(|_| n.is_multiple_of(4)) {
            b.set_message(format!("{n} simulations"));
            b.tick();
        }
    };
    let result = fit(&params, &free, &data, &opts, &progress).map_err(refusal)?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    if let Some(path) = &plot_path {
        draw(path, &args.log, &data, &result)?;
    }
    let plot_path = plot_path.map(|p| p.display().to_string());
    let report = Report {
        parameters: result.estimates.iter().cloned().collect(),
        rmse: Rmse::from(result.rmse),
        converged: result.converged,
        explains_log: result.explains_log(),
        iterations: result.iterations,
        residual_plot: plot_path,
        warnings: result.warnings.clone(),
        correlation: Correlation {
            names: result.estimates.iter().map(|e| e.0.clone()).collect(),
            matrix: result
                .correlation
                .iter()
                .map(|row| row.iter().map(|c| c.is_finite().then_some(*c)).collect())
                .collect(),
        },
        start: result.start.iter().cloned().collect(),
        start_floating: result.floating,
        from_log_metadata: from_log,
        sigma: Rmse::from(result.sigma),
        simulations: result.simulations,
        starts: result.starts,
        samples: Samples {
            depth: data.depth.len(),
            pitch: data.pitch.len(),
            current: data.current.len(),
            input_changes: data.inputs.len().saturating_sub(1),
        },
        input_source: data.input_source,
        params: params.source.clone(),
        wall_time_s: started.elapsed().as_secs_f64(),
    };
    if args.json {
        let text = serde_json::to_string_pretty(&report)
            .map_err(|e| CliError::Failed(format!("cannot encode the result: {e}")))?;
        outln!("{text}")?;
    } else {
        print_summary(&report)?;
    }
    for w in &report.warnings {
        if !args.quiet {
            eprintln!("vbs fit: warning: {w}");
        }
    }
    if !report.explains_log {
        return Err(CliError::Failed(format!(
            "the model does not explain the log: {}; the values above are not the vehicle's. Try: the fills at the start (--initial-fill HF,HA), how it started (--start rest|float), more free parameters (--free, e.g. actuator.initial_fill or vehicle.NAME.x), or the parameter set of the vehicle logged (--params)",
            result.unexplained().join("; ")
        )));
    }
    if !report.converged {
        return Err(CliError::Failed(format!(
            "the fit did not converge in {} iterations (from {} starts); the values above are the best found",
            report.iterations, report.starts
        )));
    }
    Ok(())
}

fn beside(log: &Path, suffix: &str) -> PathBuf {
    let stem = log
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "log".into());
    log.with_file_name(format!("{stem}{suffix}"))
}

fn print_summary(r: &Report) -> Result<(), CliError> {
    for (k, e) in &r.parameters {
        match (e.std_error, e.ci95) {
            (Some(se), Some([lo, hi])) => outln!(
                "{k} = {:.6e} ± {se:.2e} (95 %: {lo:.6e} … {hi:.6e}; from {:.6e})",
                e.value,
                e.initial
            )?,
            _ => outln!(
                "{k} = {:.6e} (undetermined by this log; from {:.6e})",
                e.value,
                e.initial
            )?,
        }
    }
    outln!(
        "rmse: depth {:.4} m, pitch {:.5} rad, current {:.4} A; converged {} after {} iterations, {} simulations",
        r.rmse.depth_m,
        r.rmse.pitch_rad,
        r.rmse.current_a,
        r.converged,
        r.iterations,
        r.simulations
    )?;
    if let Some(p) = &r.residual_plot {
        outln!("plot: {p}")?;
    }
    Ok(())
}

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
fn draw(path: &Path, log: &Path, data: &LogData, r: &FitResult) -> Result<(), CliError> {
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
            &r.prediction.depth,
            1.0,
            r.rmse.depth,
        ),
        (
            "Pitch",
            "deg",
            &data.pitch,
            &r.prediction.pitch,
            deg,
            r.rmse.pitch,
        ),
        (
            "Pump current",
            "A",
            &data.current,
            &r.prediction.current,
            1.0,
            r.rmse.current,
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
