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
use std::time::Instant;
use vbs_figures::plot;
use vbs_sweep::SweepError;
use vbs_sweep::grid::Style;
use vbs_sweep::output::Spread;
use vbs_sweep::run::{self, Options, parse_shard, shard_range};
use vbs_sweep::spec::Spec;

/// The `--json` summary.
#[derive(Debug, Serialize)]
struct Summary {
    cases: usize,
    failed: usize,
    wall_time_s: f64,
    cases_per_s: f64,
    /// The scenarios' integrations alone, added up over the cases [s] (each `vbs simulate`'s
    /// `solver.wall_time_s`): the rest of `wall_time_s` × threads is the sweep's own cost.
    integration_s: f64,
    /// Each numeric output's spread, for a random design (empty for a grid).
    summary: BTreeMap<String, Spread>,
    design: &'static str,
    total_cases: usize,
    first_case: usize,
    shard: Option<String>,
    jobs: usize,
    out: String,
    plot: Option<String>,
    /// The first case that failed, and why.
    first_failure: Option<Failure>,
}

#[derive(Debug, Serialize)]
struct Failure {
    case: usize,
    status: String,
}

/// Run `vbs sweep`.
pub fn run(args: &SweepArgs) -> Result<(), CliError> {
    let started = Instant::now();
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
    if args.plot.is_some() && spec.design.is_random() && spec.trace.is_none() {
        return Err(CliError::BadInput(format!(
            "--plot: draws the band of a random design's outputs over time; {} has no [trace] (allowed: a [random] design with a [trace], or a [grid])",
            args.spec.display()
        )));
    }
    let grid_plot = args.plot.is_some() && !spec.design.is_random();
    if !grid_plot && (!args.plot_output.is_empty() || args.plot_as.is_some()) {
        return Err(CliError::BadInput(
            "--plot-output, --plot-as: choose what a grid's plot draws; a random design's plot is the band of its [trace]".into(),
        ));
    }
    if grid_plot && args.shard.is_some() {
        return Err(CliError::BadInput(
            "--plot with --shard: a shard holds part of the grid (allowed: --plot on the whole sweep)".into(),
        ));
    }
    let plot_outputs: Vec<String> = if args.plot_output.is_empty() {
        vbs_sweep::grid::plottable(&spec)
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
    let spec_name = args
        .spec
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    if grid_plot {
        // What the plot would draw is checked before any case runs.
        if let Some(p) = &args.plot {
            vbs_sweep::grid::figure(&stem(p), &spec_name, &spec, &[], &plot_outputs, style)?;
        }
    }
    let total = spec.design.len();
    let cases = shard.map_or(0..total, |(k, n)| shard_range(total, k, n));
    let file = std::fs::File::create(&args.out).map_err(|e| {
        CliError::BadInput(format!(
            "--out {}: cannot write it: {e}",
            args.out.display()
        ))
    })?;
    let bar = progress_bar(cases.len() as u64, args.quiet);
    let opts = Options {
        jobs,
        cases: cases.clone(),
        summary: spec.design.is_random() && (args.json || args.plot.is_some()),
        keep_rows: grid_plot,
    };
    let mut outcome =
        run::run(&spec, BufWriter::new(file), &opts, &|| bar.inc(1)).map_err(|e| match e {
            SweepError::Write(reason) => CliError::Failed(format!(
                "--out {}: cannot write it: {reason}",
                args.out.display()
            )),
            other => other.into(),
        })?;
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    // Nothing to draw when no case ran.
    let plotted = args.plot.as_ref().filter(|_| !outcome.all_failed());
    if let Some(p) = plotted {
        let fig = match &spec.trace {
            Some(t) if spec.design.is_random() => vbs_sweep::band::figure(
                &stem(p),
                &spec_name,
                t,
                &outcome.summary,
                outcome.cases - outcome.failed,
            ),
            _ => vbs_sweep::grid::figure(
                &stem(p),
                &spec_name,
                &spec,
                &outcome.rows,
                &plot_outputs,
                style,
            )?,
        };
        plot::render_to(&fig, p).map_err(|e| plot_error(p, e))?;
    }
    if args.json {
        let s = Summary {
            cases: outcome.cases,
            failed: outcome.failed,
            wall_time_s: wall,
            cases_per_s: outcome.cases as f64 / wall.max(1e-9),
            integration_s: outcome.integration_s,
            summary: std::mem::take(&mut outcome.summary),
            design: if spec.design.is_random() {
                "random"
            } else {
                "grid"
            },
            total_cases: total,
            first_case: cases.start,
            shard: args.shard.clone(),
            jobs,
            out: args.out.display().to_string(),
            plot: plotted.map(|p| p.display().to_string()),
            first_failure: outcome
                .first_failure
                .as_ref()
                .map(|(case, status)| Failure {
                    case: *case,
                    status: status.clone(),
                }),
        };
        let text = serde_json::to_string_pretty(&s)
            .map_err(|e| CliError::Failed(format!("cannot encode the summary: {e}")))?;
        outln!("{text}")?;
    } else if !args.quiet {
        eprintln!(
            "vbs sweep: {} cases ({} failed) in {wall:.2} s -> {}",
            outcome.cases,
            outcome.failed,
            args.out.display()
        );
    }
    // A sweep that did nothing is a failure; one whose cases partly ran is not, unless asked.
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
fn stem(path: &std::path::Path) -> String {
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
