//! `vbs sweep SPEC.toml --out results.csv [--jobs N] [--shard K/N] [--json]`: a design over
//! params keys and analysis flags, each case a scenario or an analysis, one CSV row per case.
//!
//! The cases run on a rayon pool of `--jobs` threads in batches; each batch's rows are
//! collected in case order and written before the next starts, so the file is in case order
//! whatever the thread count and memory does not grow with the number of cases (a random
//! design's summary keeps one number per output and case). `--shard K/N` runs the K-th of N
//! contiguous slices of the same case list, with the same indices. A case that cannot run is
//! a row whose `status` says why; the sweep exits 0 when it ran, 2 for a bad spec.

mod band;
mod case;
mod design;
mod output;
mod spec;

use crate::cli::SweepArgs;
use crate::error::CliError;
use crate::out::outln;
use crate::plot;
use rayon::prelude::*;
use serde::Serialize;
use std::collections::BTreeMap;
use std::io::BufWriter;
use std::time::Instant;

/// A scenario's outputs (`vbs simulate --json`'s final state, energy and events).
pub const SCENARIO_OUTPUTS: [&str; 7] = [
    "depth_m",
    "pitch_deg",
    "fill_fore",
    "fill_aft",
    "heave_velocity_m_s",
    "energy_j",
    "events",
];

/// The outputs a `[trace]` can sample over time.
pub const TRACE_OUTPUTS: [&str; 6] = [
    "depth_m",
    "pitch_deg",
    "fill_fore",
    "fill_aft",
    "heave_velocity_m_s",
    "energy_j",
];

/// The numeric fields of each analysis' JSON, in the order `vbs analyze --json` prints them
/// (strings, booleans and curves are left out: a row holds numbers). A field the analysis
/// leaves out or null for a case (e.g. efficiency where the pump cannot start) is empty.
pub fn analysis_columns(name: &str) -> &'static [&'static str] {
    match name {
        "fill-limit" => &["fill_fraction_limit", "precharge_pa", "stall_pressure_pa"],
        "force" => &[
            "max_force_n",
            "precharge_pa",
            "pressure_fill_limit",
            "stall_fill_limit",
            "water_volume_max_m3",
        ],
        "vent-time" => &["equilibrium_fill", "vent_time_s"],
        "efficiency" => &[
            "average_efficiency",
            "average_efficiency_04_08",
            "displacement_m3_per_rev",
            "energy_j",
            "fill_fraction_limit",
            "fill_time_s",
            "pressure_fill_limit",
            "stall_fill_limit",
            "voltage_v",
        ],
        "cabs" => &[
            "air_mass_per_cycle_kg",
            "break_even_efficiency",
            "cabs_energy_per_cycle_j",
            "cabs_storage_volume_m3",
            "efficiency_used",
            "precharge_pa",
            "tank_volume_m3",
            "vbs_battery_energy_per_cycle_j",
            "vbs_energy_per_cycle_j",
            "vbs_gauge_energy_per_cycle_j",
            "vbs_storage_volume_m3",
            "water_volume_m3",
        ],
        "size" => &[
            "max_force_n",
            "neutral_volume_m3",
            "pressure_ratio",
            "pump_stall_pressure_pa",
            "required_pressure_limit_pa",
            "tank_volume_m3",
            "water_volume_max_m3",
        ],
        _ => &[],
    }
}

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
    summary: BTreeMap<String, output::Spread>,
    design: &'static str,
    total_cases: usize,
    first_case: usize,
    shard: Option<String>,
    jobs: usize,
    out: String,
    plot: Option<String>,
}

/// `--shard K/N` → (K, N), 1 ≤ K ≤ N.
fn parse_shard(s: &str) -> Result<(usize, usize), CliError> {
    let bad = |why: &str| {
        CliError::BadInput(format!(
            "--shard {s}: {why} (allowed: K/N with whole numbers 1 <= K <= N, e.g. 2/3)"
        ))
    };
    let (k, n) = s.split_once('/').ok_or_else(|| bad("not K/N"))?;
    let k: usize = k
        .trim()
        .parse()
        .map_err(|_| bad("K is not a whole number"))?;
    let n: usize = n
        .trim()
        .parse()
        .map_err(|_| bad("N is not a whole number"))?;
    if n == 0 {
        return Err(bad("N = 0: there is no slice"));
    }
    if k == 0 || k > n {
        return Err(bad(&format!("K = {k} is not between 1 and N = {n}")));
    }
    Ok((k, n))
}

/// The cases of shard K of N over `total`: `[⌊(K−1) total/N⌋, ⌊K total/N⌋)`.
fn shard_range(total: usize, k: usize, n: usize) -> (usize, usize) {
    let at = |j: usize| ((j as u128 * total as u128) / n as u128) as usize;
    (at(k - 1), at(k))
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
    let shard = args.shard.as_deref().map(parse_shard).transpose()?;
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
    let spec = spec::Spec::load(&args.spec, !args.quiet)?;
    if args.plot.is_some() && (spec.trace.is_none() || !spec.design.is_random()) {
        return Err(CliError::BadInput(format!(
            "--plot: draws the band of a random design's outputs over time; {} has {} (allowed: a [random] design with a [trace])",
            args.spec.display(),
            if spec.design.is_random() {
                "no [trace]"
            } else {
                "a [grid]"
            }
        )));
    }
    let total = spec.design.len();
    let (lo, hi) = shard.map_or((0, total), |(k, n)| shard_range(total, k, n));
    let file = std::fs::File::create(&args.out).map_err(|e| {
        CliError::BadInput(format!(
            "--out {}: cannot write it: {e}",
            args.out.display()
        ))
    })?;
    let keys: Vec<&str> = spec
        .design
        .keys()
        .iter()
        .map(|k| k.written.as_str())
        .collect();
    let write_err = |e: &dyn std::fmt::Display| {
        CliError::Failed(format!(
            "--out {}: cannot write it: {e}",
            args.out.display()
        ))
    };
    let mut rows =
        output::Rows::new(BufWriter::new(file), &keys, &spec.outputs).map_err(|e| write_err(&e))?;
    let numeric: Vec<String> = spec
        .outputs
        .iter()
        .filter(|c| c.as_str() != "events")
        .cloned()
        .collect();
    let mut collect = (spec.design.is_random() && (args.json || args.plot.is_some()))
        .then(|| output::Collector::new(&spec.outputs));
    let bar = progress_bar((hi - lo) as u64, args.quiet);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| CliError::Failed(format!("cannot start {jobs} threads: {e}")))?;
    let batch = (64 * jobs).max(64);
    let mut failed = 0;
    let mut integration_s = 0.0;
    let mut start = lo;
    while start < hi {
        let end = (start + batch).min(hi);
        let batch_rows: Vec<case::Row> = pool.install(|| {
            (start..end)
                .into_par_iter()
                .map(|i| {
                    let r = guarded(&spec, i);
                    bar.inc(1);
                    r
                })
                .collect()
        });
        for r in &batch_rows {
            rows.write(r).map_err(|e| write_err(&e))?;
            if r.status != "ok" {
                failed += 1;
            }
            integration_s += r.integration_s;
            if let Some(c) = collect.as_mut() {
                c.add(r);
            }
        }
        rows.flush().map_err(|e| write_err(&e))?;
        start = end;
    }
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    let mut summary = collect.as_ref().map(|c| c.summary()).unwrap_or_default();
    summary.retain(|k, _| numeric.contains(k));
    if let (Some(p), Some(t)) = (&args.plot, &spec.trace) {
        band::draw(p, &args.spec, t, &summary, hi - lo - failed)?;
    }
    if args.json {
        let s = Summary {
            cases: hi - lo,
            failed,
            wall_time_s: wall,
            cases_per_s: (hi - lo) as f64 / wall.max(1e-9),
            integration_s,
            summary,
            design: if spec.design.is_random() {
                "random"
            } else {
                "grid"
            },
            total_cases: total,
            first_case: lo,
            shard: args.shard.clone(),
            jobs,
            out: args.out.display().to_string(),
            plot: args.plot.as_ref().map(|p| p.display().to_string()),
        };
        let text = serde_json::to_string_pretty(&s)
            .map_err(|e| CliError::Failed(format!("cannot encode the summary: {e}")))?;
        outln!("{text}")?;
    } else if !args.quiet {
        eprintln!(
            "vbs sweep: {} cases ({failed} failed) in {wall:.2} s -> {}",
            hi - lo,
            args.out.display()
        );
    }
    Ok(())
}

/// Case `i`, a panic in it (a bug) caught as its row's reason, never the end of the sweep.
fn guarded(spec: &spec::Spec, i: usize) -> case::Row {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| spec.row(i))).unwrap_or_else(|e| {
        let msg = e
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_default();
        case::Row {
            case: i,
            values: spec.design.values(i),
            outputs: vec![case::Cell::Empty; spec.outputs.len()],
            status: format!("internal error (please report): {msg}"),
            integration_s: 0.0,
        }
    })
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

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn shards_tile_the_cases() {
        for total in [0usize, 1, 2, 7, 1000] {
            for n in 1..=5 {
                let mut next = 0;
                for k in 1..=n {
                    let (a, b) = shard_range(total, k, n);
                    assert_eq!(a, next);
                    next = b;
                }
                assert_eq!(next, total);
            }
        }
        assert!(parse_shard("0/3").is_err());
        assert!(parse_shard("4/3").is_err());
        assert!(parse_shard("1/0").is_err());
        assert_eq!(parse_shard("2/3").unwrap(), (2, 3));
    }

    /// The columns of each analysis are exactly the numeric (or null) fields of its JSON, in
    /// the printed order: a field added to an analysis fails here until it has its column.
    #[test]
    fn analysis_columns_are_the_numeric_fields_of_each_analysis() {
        use design::Value;
        let p = vbs_model::params::Params::notional().unwrap();
        let t = |s: &str| Value::Text(s.to_string());
        let cases: [(&str, Vec<(&str, Value)>); 6] = [
            ("fill-limit", vec![]),
            (
                "force",
                vec![("depth-limit", t("30")), ("pressure-limit", t("9e5"))],
            ),
            ("vent-time", vec![("vent-ratio", t("1e-4"))]),
            ("efficiency", vec![("curve-points", t("3"))]),
            (
                "cabs",
                vec![
                    ("depth", t("30")),
                    ("fill", t("0.8")),
                    ("cabs-pressure", t("3.5e7")),
                ],
            ),
            (
                "size",
                vec![("neutral-volume", t("2e-4")), ("tank-volume", t("2.5e-4"))],
            ),
        ];
        for (name, args) in cases {
            let args: Vec<(String, Value)> =
                args.into_iter().map(|(f, v)| (f.to_string(), v)).collect();
            let a = case::parse_analysis(name, &args).unwrap();
            let json = crate::commands::analyze::evaluate(&a, &p).unwrap().json;
            let numeric: Vec<&str> = json
                .as_object()
                .unwrap()
                .iter()
                .filter(|(_, v)| v.is_number() || v.is_null())
                .map(|(k, _)| k.as_str())
                .collect();
            assert_eq!(numeric, analysis_columns(name), "{name}: {json}");
        }
    }
}
