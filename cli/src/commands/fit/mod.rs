//! `vbs fit LOG.mcap [LOG2.mcap …]`: the model's unknown parameters from one log or a day of
//! them (docs/interfaces.md §3.6), with standard errors, 95 % intervals, correlations,
//! warnings for what the logs cannot determine, RMSE per signal and a plot of each fit and its
//! residuals; held-out runs predicted, each run left out in turn, the fitted parameter file.
//! Every exit says why, and a fit that failed prints what it had reached and what to do.

mod draw;
mod extras;
mod input;
mod report;

use crate::cli::FitArgs;
use crate::error::CliError;
use crate::out::outln;
use input::Loaded;
use report::{
    Correlation, FailedSimulation, FailureReport, JointReport, Report, Rmse, Samples, Validation,
};
use std::path::{Path, PathBuf};
use std::time::Instant;
use vbs_figures::plot;
use vbs_fit::{
    Estimate, FailedStage, Failure, FitError, FitResult, JointOptions, KeyList, Run, default_free,
    default_per_run, fit_runs,
};
use vbs_model::params::Params;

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
        FitError::Failed(f) => FitError::Failed(f).to_string(),
    })
}

/// What to try after a fit that failed.
fn next_step(stage: FailedStage) -> &'static str {
    match stage {
        FailedStage::NoStart => {
            "start nearer the vehicle's values (--set KEY=VALUE, or --params of this vehicle), free fewer parameters (--free), or check how the run started (--start rest|float, --initial-fill)"
        }
        FailedStage::AroundOptimum => {
            "refit from the estimates above (--set KEY=VALUE for each), free fewer parameters (--free), or check how the run started (--start rest|float, --initial-fill)"
        }
    }
}

/// A fit that failed: its JSON (what it had reached, the failing simulation, what to do) on
/// stdout, and the error to exit with. Other errors: the user's words for them.
fn failed(
    args: &FitArgs,
    e: FitError,
    runs: &[Loaded],
    params: &Params,
    started: Instant,
) -> CliError {
    let FitError::Failed(f) = e else {
        return refusal(e);
    };
    let Failure {
        stage,
        estimates,
        cost,
        simulation,
    } = *f.clone();
    let reason = FitError::Failed(f).to_string();
    let report = FailureReport {
        failed: match stage {
            FailedStage::NoStart => "no_start",
            FailedStage::AroundOptimum => "around_optimum",
        },
        reason: reason.clone(),
        estimates: estimates.into_iter().collect(),
        cost,
        simulation: simulation.map(|s| FailedSimulation {
            log: runs.get(s.run).map(Loaded::label).unwrap_or_default(),
            t_s: s.t,
            reason: s.reason,
        }),
        next_step: next_step(stage).into(),
        params: params.source.clone(),
        wall_time_s: started.elapsed().as_secs_f64(),
    };
    if args.json {
        if let Ok(text) = serde_json::to_string_pretty(&report) {
            let _ = outln!("{text}");
        }
    } else {
        for (k, v) in &report.estimates {
            let _ = outln!("{k} = {v:.6e} (last estimate, not converged)");
        }
    }
    CliError::Failed(format!("{reason}. Next: {}", next_step(stage)))
}

/// The plot of each log: with one log `--plot` or beside it (`LOG_fit.png`), with several
/// beside each; none with `--no-plot`. Checked (and their directories made) before the fit,
/// so a bad name does not lose a long result.
fn plot_paths(args: &FitArgs) -> Result<Vec<Option<PathBuf>>, CliError> {
    if args.no_plot {
        return Ok(vec![None; args.logs.len()]);
    }
    if args.plot.is_some() && args.logs.len() > 1 {
        return Err(CliError::BadInput(
            "--plot names one file; with several logs each plot goes beside its log (LOG_fit.png), or give --no-plot".into(),
        ));
    }
    let mut out = Vec::with_capacity(args.logs.len());
    for log in &args.logs {
        let path = args.plot.clone().unwrap_or_else(|| beside(log, "_fit.png"));
        plot::check_extension(&path)
            .map_err(|e| CliError::BadInput(format!("--plot {}: {e}", path.display())))?;
        check_output(&path, "--plot")?;
        out.push(Some(path));
    }
    Ok(out)
}

/// An output file's directory made, before any work.
fn check_output(path: &Path, flag: &str) -> Result<(), CliError> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| {
            CliError::BadInput(format!(
                "{flag} {}: cannot create the directory {}: {e}",
                path.display(),
                dir.display()
            ))
        })?;
    }
    Ok(())
}

/// The per-run parameters: `--per-run` (`none`: none), else the trim.
fn per_run_keys(args: &FitArgs, params: &Params) -> Vec<String> {
    match args.per_run.as_slice() {
        [] => default_per_run(params),
        [none] if none == "none" => Vec::new(),
        keys => keys.to_vec(),
    }
}

/// The fit's pieces, read and checked before any work.
struct Setup {
    params: Params,
    free: Vec<String>,
    per_run: Vec<String>,
    runs: Vec<Loaded>,
    held: Vec<Loaded>,
    plots: Vec<Option<PathBuf>>,
}

fn setup(args: &FitArgs) -> Result<Setup, CliError> {
    let plots = plot_paths(args)?;
    if let Some(path) = &args.params_out {
        check_output(path, "--params-out")?;
    }
    if let Some(dir) = &args.plot_profiles {
        if args.intervals != "profile" {
            return Err(CliError::BadInput(
                "--plot-profiles: draws the profiles of --intervals profile; give that too".into(),
            ));
        }
        std::fs::create_dir_all(dir).map_err(|e| {
            CliError::BadInput(format!(
                "--plot-profiles {}: cannot create the directory: {e}",
                dir.display()
            ))
        })?;
    }
    let first = args.logs.first().ok_or_else(|| refusal(FitError::NoRuns))?;
    let logs: Vec<vbs_telemetry::Log> = args
        .logs
        .iter()
        .map(|p| input::read(p))
        .collect::<Result<_, _>>()?;
    let (params, params_from_log) = input::params_for(args, first, &logs[0])?;
    let free = if args.free.is_empty() {
        default_free(&params)
    } else {
        args.free.clone()
    };
    vbs_fit::check_free(&params, &free).map_err(refusal)?;
    let per_run = per_run_keys(args, &params);
    vbs_fit::coords::check_keys(&params, &per_run, KeyList::PerRun).map_err(refusal)?;
    if !args.validate.is_empty() && per_run.is_empty() {
        return Err(CliError::BadInput(
            "--validate: a held-out run is predicted with its per-run parameters fitted, and --per-run none leaves none; give --per-run KEY,…".into(),
        ));
    }
    if args.leave_one_out && args.logs.len() < 2 {
        return Err(CliError::BadInput(
            "--leave-one-out: needs two or more logs (each left out in turn)".into(),
        ));
    }
    let runs = args
        .logs
        .iter()
        .zip(&logs)
        .map(|(p, log)| input::load(args, p, log, &params, params_from_log))
        .collect::<Result<Vec<_>, _>>()?;
    if args.starts == 0 {
        return Err(CliError::BadInput(
            "--starts 0: at least one start is needed".into(),
        ));
    }
    let held = args
        .validate
        .iter()
        .map(|p| {
            let log = input::read(p)?;
            input::load(args, p, &log, &params, params_from_log)
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Setup {
        params,
        free,
        per_run,
        runs,
        held,
        plots,
    })
}

/// What the fit is about to do, on stderr.
fn announce(args: &FitArgs, s: &Setup) {
    if args.quiet {
        return;
    }
    for run in &s.runs {
        if !run.from_log.is_empty() {
            eprintln!(
                "vbs fit: from the log's metadata (how the run was made): {}; override with --params, --initial-fill, --start",
                run.from_log.join(", ")
            );
        }
        let d = &run.data;
        eprintln!(
            "vbs fit: {} ({} depth, {} pitch, {} current samples over {:.1} s; inputs from {}); params: {}; free: {}",
            run.path.display(),
            d.depth.len(),
            d.pitch.len(),
            d.current.len(),
            d.t_end,
            d.input_source,
            s.params.source,
            s.free.join(", ")
        );
    }
    if s.runs.len() > 1 && !s.per_run.is_empty() {
        eprintln!("vbs fit: per run: {}", s.per_run.join(", "));
    }
}

/// A spinner with the simulations run, on stderr (none with `--quiet`).
fn spinner(quiet: bool) -> Option<indicatif::ProgressBar> {
    (!quiet).then(|| {
        let b = indicatif::ProgressBar::new_spinner();
        b.set_style(
            indicatif::ProgressStyle::with_template("{spinner} fitting: {msg} ({elapsed})")
                .unwrap_or_else(|_| indicatif::ProgressStyle::default_spinner()),
        );
        b
    })
}

/// Run `vbs fit`.
pub fn run(args: &FitArgs) -> Result<(), CliError> {
    let started = Instant::now();
    let s = setup(args)?;
    announce(args, &s);
    let bar = spinner(args.quiet);
    let progress = |n: usize| {
        if let Some(b) = bar.as_ref().filter(|_| n.is_multiple_of(4)) {
            b.set_message(format!("{n} simulations"));
            b.tick();
        }
    };
    let outcome = if s.runs.len() == 1 {
        single(args, &s, &progress, started)
    } else {
        joint(args, &s, &progress, started)
    };
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let outcome = outcome.map_err(|e| match e {
        Fail::Fit(e) => failed(args, e, &s.runs, &s.params, started),
        Fail::Cli(e) => e,
    })?;
    verdict(args, outcome)
}

/// Why a fit did not give a result: the fit's error (a failed fit reports what it reached) or
/// the command line's.
enum Fail {
    Fit(FitError),
    Cli(CliError),
}

impl From<FitError> for Fail {
    fn from(e: FitError) -> Self {
        Fail::Fit(e)
    }
}

impl From<CliError> for Fail {
    fn from(e: CliError) -> Self {
        Fail::Cli(e)
    }
}

/// What the report says of the fit, for the exit.
struct Outcome {
    warnings: Vec<String>,
    /// The signals of the runs not explained (empty: all are).
    unexplained: Vec<String>,
    converged: bool,
    iterations: usize,
    starts: usize,
    /// Held-out runs the estimates do not explain.
    unvalidated: Vec<String>,
}

/// Warnings on stderr, then the exit: an unexplained log or a fit that did not converge is a
/// failure (the values were printed, and are not the vehicle's).
fn verdict(args: &FitArgs, o: Outcome) -> Result<(), CliError> {
    if !args.quiet {
        for w in &o.warnings {
            eprintln!("vbs fit: warning: {w}");
        }
    }
    if !o.unexplained.is_empty() {
        return Err(CliError::Failed(format!(
            "the model does not explain the log: {}; the values above are not the vehicle's. Try: the fills at the start (--initial-fill HF,HA), how it started (--start rest|float), more free parameters (--free, e.g. actuator.initial_fill or vehicle.NAME.x), or the parameter set of the vehicle logged (--params)",
            o.unexplained.join("; ")
        )));
    }
    if !o.converged {
        return Err(CliError::Failed(format!(
            "the fit did not converge in {} iterations (from {} starts); the values above are the best found",
            o.iterations, o.starts
        )));
    }
    if !o.unvalidated.is_empty() {
        return Err(CliError::Failed(format!(
            "the estimates do not explain the held-out run{} {}: the model fitted to the logs does not carry over; the values above are what the fitted logs say. Try: more maneuvers in the fit, or the held-out run's fills and start (--initial-fill, --start)",
            if o.unvalidated.len() > 1 { "s" } else { "" },
            o.unvalidated.join(", ")
        )));
    }
    Ok(())
}

/// Held-out runs predicted with `shared` (see [`extras::validate`]).
fn validations(
    args: &FitArgs,
    s: &Setup,
    shared: &[(String, Estimate)],
    progress: &dyn Fn(usize),
) -> Result<Option<Vec<Validation>>, FitError> {
    if s.held.is_empty() {
        return Ok(None);
    }
    let shared: Vec<(String, Estimate)> = shared
        .iter()
        .filter(|(k, _)| !s.per_run.contains(k))
        .cloned()
        .collect();
    s.held
        .iter()
        .map(|h| extras::validate(&s.params, &shared, &s.per_run, h, args.starts, progress))
        .collect::<Result<Vec<_>, _>>()
        .map(Some)
}

/// The fitted parameter file, if asked for: its path.
fn params_out(
    args: &FitArgs,
    s: &Setup,
    estimates: &[(String, Estimate)],
) -> Result<Option<String>, CliError> {
    let Some(path) = &args.params_out else {
        return Ok(None);
    };
    let logs: Vec<String> = s.runs.iter().map(Loaded::label).collect();
    extras::write_params(path, &s.params, estimates, &logs)?;
    Ok(Some(path.display().to_string()))
}

fn print<T: serde::Serialize>(
    args: &FitArgs,
    report: &T,
    text: impl FnOnce() -> Result<(), CliError>,
) -> Result<(), CliError> {
    if args.json {
        let text = serde_json::to_string_pretty(report)
            .map_err(|e| CliError::Failed(format!("cannot encode the result: {e}")))?;
        outln!("{text}")?;
        Ok(())
    } else {
        text()
    }
}

/// The fit of one log, as it always was.
fn single(
    args: &FitArgs,
    s: &Setup,
    progress: &dyn Fn(usize),
    started: Instant,
) -> Result<Outcome, Fail> {
    let run = &s.runs[0];
    let runs = [Run {
        label: "the log".into(),
        data: &run.data,
        options: run.options.clone(),
    }];
    // As vbs_fit::fit does, and the profiles where asked for.
    let opts = JointOptions {
        max_starts: args.starts,
        per_run: Vec::new(),
    };
    let mut j = fit_runs(&s.params, &s.free, &runs, &opts, progress)?;
    let profile_plots = profiles(args, s, &runs, &mut j, progress)?;
    let result = FitResult::from(j);
    if let Some(path) = &s.plots[0] {
        draw::draw(path, &run.path, &run.data, &result.prediction, result.rmse)?;
    }
    let validation = validations(args, s, &result.estimates, progress)?;
    let params_out = params_out(args, s, &result.estimates)?;
    let report = Report {
        parameters: report::reported(&result.estimates, &result.warnings, false),
        rmse: Rmse::from(result.rmse),
        converged: result.converged,
        explains_log: result.explains_log(),
        iterations: result.iterations,
        residual_plot: s.plots[0].as_ref().map(|p| p.display().to_string()),
        warnings: result.warnings.clone(),
        correlation: Correlation::of(
            result.estimates.iter().map(|e| e.0.clone()).collect(),
            &result.correlation,
        ),
        start: report::reported(&result.start, &result.warnings, result.floating),
        start_floating: result.floating,
        from_log_metadata: run.from_log.clone(),
        sigma: Rmse::from(result.sigma),
        simulations: result.simulations,
        starts: result.starts,
        samples: Samples::of(&run.data),
        input_source: run.data.input_source,
        params: s.params.source.clone(),
        validation,
        params_out,
        profile_plots,
        wall_time_s: started.elapsed().as_secs_f64(),
    };
    print(args, &report, || summary::single(&report))?;
    Ok(Outcome {
        warnings: report.warnings.clone(),
        unexplained: if report.explains_log {
            Vec::new()
        } else {
            result.unexplained()
        },
        converged: report.converged,
        iterations: report.iterations,
        starts: report.starts,
        unvalidated: unvalidated(&report.validation),
    })
}

fn unvalidated(v: &Option<Vec<Validation>>) -> Vec<String> {
    v.iter()
        .flatten()
        .filter(|v| !v.explains_log)
        .map(|v| v.log.clone())
        .collect()
}

/// The joint fit of several logs.
fn joint(
    args: &FitArgs,
    s: &Setup,
    progress: &dyn Fn(usize),
    started: Instant,
) -> Result<Outcome, Fail> {
    let runs: Vec<Run<'_>> = s
        .runs
        .iter()
        .map(|l| Run {
            label: l.label(),
            data: &l.data,
            options: l.options.clone(),
        })
        .collect();
    let opts = JointOptions {
        max_starts: args.starts,
        per_run: s.per_run.clone(),
    };
    let mut j = fit_runs(&s.params, &s.free, &runs, &opts, progress)?;
    let profile_plots = profiles(args, s, &runs, &mut j, progress)?;
    for ((r, l), path) in j.runs.iter().zip(&s.runs).zip(&s.plots) {
        if let Some(path) = path {
            draw::draw(path, &l.path, &l.data, &r.prediction, r.residuals.rmse)?;
        }
    }
    let validation = validations(args, s, &j.shared, progress)?;
    let leave_one_out = if args.leave_one_out {
        Some(extras::leave_one_out(
            &s.params, &s.free, &s.runs, &j, &opts, progress,
        )?)
    } else {
        None
    };
    let params_out = params_out(args, s, &j.shared)?;
    let report = JointReport {
        runs: j
            .runs
            .iter()
            .zip(&s.runs)
            .zip(&s.plots)
            .map(|((r, l), p)| {
                report::run_report(
                    r,
                    &l.data,
                    l.from_log.clone(),
                    p.as_ref().map(|p| p.display().to_string()),
                )
            })
            .collect(),
        parameters: report::shared(&j),
        converged: j.converged,
        explains_logs: j.explains_logs(),
        iterations: j.iterations,
        warnings: j.warnings.clone(),
        correlation: Correlation::of(j.correlation.0.clone(), &j.correlation.1),
        per_run: s.per_run.clone(),
        simulations: j.simulations,
        starts: j.starts,
        params: s.params.source.clone(),
        validation,
        leave_one_out,
        params_out,
        profile_plots,
        wall_time_s: started.elapsed().as_secs_f64(),
    };
    print(args, &report, || summary::joint(&report))?;
    let unexplained = j
        .runs
        .iter()
        .filter(|r| !r.explains_log())
        .map(|r| format!("{}: {}", r.label, r.residuals.unexplained().join(", ")))
        .collect();
    Ok(Outcome {
        warnings: report.warnings.clone(),
        unexplained,
        converged: report.converged,
        iterations: report.iterations,
        starts: report.starts,
        unvalidated: unvalidated(&report.validation),
    })
}

/// With `--intervals profile`, the shared parameters' profile intervals in place of the
/// linear ones, and their plots where `--plot-profiles` asks (the paths drawn).
fn profiles(
    args: &FitArgs,
    s: &Setup,
    runs: &[Run<'_>],
    j: &mut vbs_fit::JointResult,
    progress: &dyn Fn(usize),
) -> Result<Option<Vec<String>>, CliError> {
    if args.intervals != "profile" {
        return Ok(None);
    }
    vbs_fit::profile_intervals(&s.params, runs, j, progress);
    match &args.plot_profiles {
        Some(dir) => draw::profiles(dir, &j.shared).map(Some),
        None => Ok(None),
    }
}

fn beside(log: &Path, suffix: &str) -> PathBuf {
    let stem = log
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "log".into());
    log.with_file_name(format!("{stem}{suffix}"))
}

mod summary;
