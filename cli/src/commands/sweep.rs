//! `vbs sweep SPEC.toml --out results.csv [--jobs N] [--shard K/N] [--json] [--plot FILE]`:
//! the options checked, the spec loaded (`vbs_sweep::spec`), the cases run
//! (`vbs_sweep::run`), the summary printed and the plot drawn.

use crate::cli::SweepArgs;
use crate::commands::plot_error;
use crate::error::CliError;
use crate::out::outln;
use serde::Serialize;
use std::collections::BTreeMap;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::time::Instant;
use vbs_figures::plot;
use vbs_sweep::SweepError;
use vbs_sweep::grid::Style;
use vbs_sweep::output::Spread;
use vbs_sweep::run::{self, Options, Outcome, parse_shard, shard_range};
use vbs_sweep::spec::Spec;

/// The `--json` summary's counts: what the cases did.
#[derive(Debug, Serialize)]
struct Counts<'a> {
    cases: usize,
    failed: usize,
    /// The scenarios' integrations alone, added up over the cases [s] (each `vbs simulate`'s
    /// `solver.wall_time_s`): the rest of `wall_time_s` × threads is the sweep's own cost.
    integration_s: f64,
    /// Each numeric output's spread, for a random design (empty for a grid).
    summary: &'a BTreeMap<String, Spread>,
    /// The first case that failed, and why.
    first_failure: Option<Failure>,
}

/// The `--json` summary.
#[derive(Debug, Serialize)]
struct Summary<'a> {
    #[serde(flatten)]
    counts: Counts<'a>,
    wall_time_s: f64,
    cases_per_s: f64,
    design: &'static str,
    total_cases: usize,
    first_case: usize,
    shard: Option<String>,
    jobs: usize,
    out: String,
    plot: Option<String>,
}

#[derive(Debug, Serialize)]
struct Failure {
    case: usize,
    status: String,
}

/// What the plot draws, checked before any case runs.
enum PlotPlan {
    /// A random design's band over time.
    Band,
    /// A grid's outputs over its keys.
    Grid {
        outputs: Vec<String>,
        style: Option<Style>,
    },
}

/// `vbs sweep`'s options, checked, and the spec loaded.
struct Config {
    spec: Spec,
    /// The spec's file name, as the figures name the sweep.
    spec_name: String,
    jobs: usize,
    cases: std::ops::Range<usize>,
    plot: Option<(PathBuf, PlotPlan)>,
}

/// Every option checked before work: the threads, the shard, the rows' file type, the plot's
/// extension and what it can draw of this spec.
fn config(args: &SweepArgs) -> Result<Config, CliError> {
    let jobs = match args.jobs {
        Some(0) => {
            return Err(CliError::BadInput(
                "--jobs 0: at least one thread is needed (allowed: N >= 1; default: all cores)"
                    .into(),
            ));
        }
        Some(j) => j,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let shard = args
        .shard
        .as_deref()
        .map(parse_shard)
        .transpose()
        .map_err(CliError::BadInput)?;
    let ext = args
        .out
        .extension()
        .and_then(|e| e.to_str())
        .map(str::to_ascii_lowercase);
    if ext.as_deref() != Some("csv") {
        return Err(CliError::BadInput(format!(
            "--out {}: vbs sweep writes CSV (allowed: a .csv file; scripts/sweep_dask.py also writes .parquet)",
            args.out.display()
        )));
    }
    if let Some(p) = &args.plot {
        plot::check_extension(p)
            .map_err(|e| CliError::BadInput(format!("--plot {}: {e}", p.display())))?;
    }
    let spec = Spec::load(&args.spec, !args.quiet)?;
    let spec_name = args
        .spec
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let plot = match &args.plot {
        None => None,
        Some(p) => Some((p.clone(), plot_plan(args, &spec, &spec_name, p)?)),
    };
    if plot.is_none() && (!args.plot_output.is_empty() || args.plot_as.is_some()) {
        return Err(CliError::BadInput(
            "--plot-output, --plot-as: choose what --plot draws (give --plot FILE)".into(),
        ));
    }
    let total = spec.design.len();
    let cases = shard.map_or(0..total, |(k, n)| shard_range(total, k, n));
    Ok(Config {
        spec,
        spec_name,
        jobs,
        cases,
        plot,
    })
}

/// What `--plot` draws of this spec: a random design's band (it needs a `[trace]`), or a
/// grid's outputs, checked by drawing it with no rows.
fn plot_plan(
    args: &SweepArgs,
    spec: &Spec,
    spec_name: &str,
    path: &Path,
) -> Result<PlotPlan, CliError> {
    if spec.design.is_random() {
        if spec.trace.is_none() {
            return Err(CliError::BadInput(format!(
                "--plot: draws the band of a random design's outputs over time; {} has no [trace] (allowed: a [random] design with a [trace], or a [grid])",
                args.spec.display()
            )));
        }
        if !args.plot_output.is_empty() || args.plot_as.is_some() {
            return Err(CliError::BadInput(
                "--plot-output, --plot-as: choose what a grid's plot draws; a random design's plot is the band of its [trace]".into(),
            ));
        }
        return Ok(PlotPlan::Band);
    }
    if args.shard.is_some() {
        return Err(CliError::BadInput(
            "--plot with --shard: a shard holds part of the grid (allowed: --plot on the whole sweep)".into(),
        ));
    }
    let outputs: Vec<String> = if args.plot_output.is_empty() {
        vbs_sweep::grid::plottable(spec)
            .first()
            .map(|c| vec![c.to_string()])
            .unwrap_or_default()
    } else {
        args.plot_output.clone()
    };
    let style = match args.plot_as.as_deref() {
        Some("heatmap") => Some(Style::HeatMap),
        Some(_) => Some(Style::Lines),
        None => None,
    };
    vbs_sweep::grid::figure(&stem(path), spec_name, spec, &[], &outputs, style)?;
    Ok(PlotPlan::Grid { outputs, style })
}

/// Run `vbs sweep`.
pub fn run(args: &SweepArgs) -> Result<(), CliError> {
    let started = Instant::now();
    let c = config(args)?;
    let file = std::fs::File::create(&args.out).map_err(|e| {
        CliError::BadInput(format!(
            "--out {}: cannot write it: {e}",
            args.out.display()
        ))
    })?;
    let bar = progress_bar(c.cases.len() as u64, args.quiet);
    let opts = Options {
        jobs: c.jobs,
        cases: c.cases.clone(),
        summary: c.spec.design.is_random() && (args.json || c.plot.is_some()),
        keep_rows: matches!(c.plot, Some((_, PlotPlan::Grid { .. }))),
    };
    let outcome =
        run::run(&c.spec, BufWriter::new(file), &opts, &|| bar.inc(1)).map_err(|e| match e {
            SweepError::Write(reason) => CliError::Failed(format!(
                "--out {}: cannot write it: {reason}",
                args.out.display()
            )),
            other => other.into(),
        })?;
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    // Nothing to draw when no case ran.
    let plotted = c.plot.as_ref().filter(|_| !outcome.all_failed());
    if let Some((path, plan)) = plotted {
        draw(&c, &outcome, path, plan)?;
    }
    if args.json {
        print_summary(
            args,
            &c,
            outcome_summary(&outcome),
            wall,
            plotted.map(|p| &p.0),
        )?;
    } else if !args.quiet {
        eprintln!(
            "vbs sweep: {} cases ({} failed) in {wall:.2} s -> {}",
            outcome.cases,
            outcome.failed,
            args.out.display()
        );
    }
    verdict(args, &outcome)
}

/// Draw the sweep's plot.
fn draw(c: &Config, outcome: &Outcome, path: &Path, plan: &PlotPlan) -> Result<(), CliError> {
    let fig = match (plan, &c.spec.trace) {
        (PlotPlan::Grid { outputs, style }, _) => vbs_sweep::grid::figure(
            &stem(path),
            &c.spec_name,
            &c.spec,
            &outcome.rows,
            outputs,
            *style,
        )?,
        (PlotPlan::Band, Some(t)) => vbs_sweep::band::figure(
            &stem(path),
            &c.spec_name,
            t,
            &outcome.summary,
            outcome.cases - outcome.failed,
        ),
        (PlotPlan::Band, None) => return Ok(()),
    };
    plot::render_to(&fig, path).map_err(|e| plot_error(path, e))
}

/// The counts of the summary, from what the sweep did.
fn outcome_summary(outcome: &Outcome) -> Counts<'_> {
    Counts {
        cases: outcome.cases,
        failed: outcome.failed,
        integration_s: outcome.integration_s,
        summary: &outcome.summary,
        first_failure: outcome
            .first_failure
            .as_ref()
            .map(|(case, status)| Failure {
                case: *case,
                status: status.clone(),
            }),
    }
}

/// Print the `--json` summary.
fn print_summary(
    args: &SweepArgs,
    c: &Config,
    counts: Counts<'_>,
    wall: f64,
    plotted: Option<&PathBuf>,
) -> Result<(), CliError> {
    let s = Summary {
        cases_per_s: counts.cases as f64 / wall.max(1e-9),
        wall_time_s: wall,
        design: if c.spec.design.is_random() {
            "random"
        } else {
            "grid"
        },
        total_cases: c.spec.design.len(),
        first_case: c.cases.start,
        shard: args.shard.clone(),
        jobs: c.jobs,
        out: args.out.display().to_string(),
        plot: plotted.map(|p| p.display().to_string()),
        counts,
    };
    let text = serde_json::to_string_pretty(&s)
        .map_err(|e| CliError::Failed(format!("cannot encode the summary: {e}")))?;
    outln!("{text}")
}

/// The exit: a sweep that did nothing is a failure; one whose cases partly ran is not, unless
/// `--fail-on-error`.
fn verdict(args: &SweepArgs, outcome: &Outcome) -> Result<(), CliError> {
    match &outcome.first_failure {
        Some((case, why)) if outcome.all_failed() => Err(CliError::Failed(format!(
            "every case failed ({} of {}; their rows in {} say why); the first, case {case}: {why}",
            outcome.failed,
            outcome.cases,
            args.out.display()
        ))),
        Some((case, why)) if args.fail_on_error => Err(CliError::Failed(format!(
            "{} of {} cases failed (--fail-on-error; their rows in {} say why); the first, case {case}: {why}",
            outcome.failed,
            outcome.cases,
            args.out.display()
        ))),
        _ => Ok(()),
    }
}

/// A plot file's stem, the figure's name.
fn stem(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "sweep".into())
}

fn progress_bar(len: u64, quiet: bool) -> indicatif::ProgressBar {
    if quiet {
        return indicatif::ProgressBar::hidden();
    }
    let b = indicatif::ProgressBar::new(len);
    b.set_style(
        indicatif::ProgressStyle::with_template(
            "{spinner} sweep [{bar:40}] {pos}/{len} cases, {rate} cases/s, {eta} left",
        )
        .map(|s| {
            s.with_key(
                "rate",
                |st: &indicatif::ProgressState, w: &mut dyn std::fmt::Write| {
                    let _ = write!(w, "{:.0}", st.per_sec());
                },
            )
        })
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    b
}
