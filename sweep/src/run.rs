//! Running a sweep: a range of cases on a rayon pool in batches; each batch's rows are
//! collected in case order and written before the next starts, so the file is in case order
//! whatever the thread count, and memory does not grow with the number of cases (a random
//! design's summary keeps one number per output and case). A case that cannot run is a row
//! whose `status` says why; a panic in a case (a bug) is caught as its row's reason.

use crate::case::{Cell, Row};
use crate::error::SweepError;
use crate::output::{Collector, Rows, Spread};
use crate::spec::Spec;
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::io::Write;
use std::ops::Range;

/// How to run.
#[derive(Debug, Clone)]
pub struct Options {
    /// Threads (>= 1).
    pub jobs: usize,
    /// The cases to run (indices into the design).
    pub cases: Range<usize>,
    /// Collect each numeric output's spread (a random design's summary).
    pub summary: bool,
    /// Keep every row (a grid's plot draws them).
    pub keep_rows: bool,
}

/// What a sweep did.
#[derive(Debug, Default)]
pub struct Outcome {
    /// Cases run.
    pub cases: usize,
    /// Cases that could not run (their rows say why).
    pub failed: usize,
    /// The first case that failed and its reason.
    pub first_failure: Option<(usize, String)>,
    /// The scenarios' integrations alone, added up over the cases [s].
    pub integration_s: f64,
    /// Each numeric output's spread over the cases that gave it (with
    /// [`Options::summary`]; the `events` column left out).
    pub summary: BTreeMap<String, Spread>,
    /// Every row, in case order (with [`Options::keep_rows`]).
    pub rows: Vec<Row>,
}

impl Outcome {
    /// Whether every case failed (and there was at least one): a sweep that did nothing.
    pub fn all_failed(&self) -> bool {
        self.cases > 0 && self.failed == self.cases
    }
}

/// Run `opts.cases` of `spec`, writing the header and each row to `out` (CSV); `on_case` is
/// called once per case done, from any thread (a progress bar).
pub fn run<W: Write>(
    spec: &Spec,
    out: W,
    opts: &Options,
    on_case: &(dyn Fn() + Sync),
) -> Result<Outcome, SweepError> {
    let write_err = |e: &dyn std::fmt::Display| SweepError::Write(e.to_string());
    let keys: Vec<&str> = spec
        .design
        .keys()
        .iter()
        .map(|k| k.written.as_str())
        .collect();
    let mut rows = Rows::new(out, &keys, &spec.outputs).map_err(|e| write_err(&e))?;
    let mut collect = opts.summary.then(|| Collector::new(&spec.outputs));
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.jobs.max(1))
        .build()
        .map_err(|e| SweepError::Failed(format!("cannot start {} threads: {e}", opts.jobs)))?;
    let batch = (64 * opts.jobs).max(64);
    let (lo, hi) = (opts.cases.start, opts.cases.end);
    let mut outcome = Outcome {
        cases: hi.saturating_sub(lo),
        ..Outcome::default()
    };
    let mut start = lo;
    while start < hi {
        let end = (start + batch).min(hi);
        let batch_rows: Vec<Row> = pool.install(|| {
            (start..end)
                .into_par_iter()
                .map(|i| {
                    let r = guarded(spec, i);
                    on_case();
                    r
                })
                .collect()
        });
        for r in batch_rows {
            rows.write(&r).map_err(|e| write_err(&e))?;
            if r.status != "ok" {
                outcome.failed += 1;
                if outcome.first_failure.is_none() {
                    outcome.first_failure = Some((r.case, r.status.clone()));
                }
            }
            outcome.integration_s += r.integration_s;
            if let Some(c) = collect.as_mut() {
                c.add(&r);
            }
            if opts.keep_rows {
                outcome.rows.push(r);
            }
        }
        rows.flush().map_err(|e| write_err(&e))?;
        start = end;
    }
    if let Some(c) = &collect {
        outcome.summary = c.summary();
        outcome.summary.retain(|k, _| k != "events");
    }
    Ok(outcome)
}

/// Case `i`, a panic in it (a bug) caught as its row's reason, never the end of the sweep.
fn guarded(spec: &Spec, i: usize) -> Row {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| spec.row(i))).unwrap_or_else(|e| {
        let msg = e
            .downcast_ref::<String>()
            .cloned()
            .or_else(|| e.downcast_ref::<&str>().map(|s| s.to_string()))
            .unwrap_or_default();
        Row {
            case: i,
            values: spec.design.values(i),
            outputs: vec![Cell::Empty; spec.outputs.len()],
            status: format!("internal error (please report): {msg}"),
            integration_s: 0.0,
        }
    })
}

/// `K/N` → (K, N), 1 ≤ K ≤ N; the error says why not.
pub fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let bad = |why: &str| {
        format!("--shard {s}: {why} (allowed: K/N with whole numbers 1 <= K <= N, e.g. 2/3)")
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
pub fn shard_range(total: usize, k: usize, n: usize) -> Range<usize> {
    let at = |j: usize| ((j as u128 * total as u128) / n as u128) as usize;
    at(k - 1)..at(k)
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
                    let r = shard_range(total, k, n);
                    assert_eq!(r.start, next);
                    next = r.end;
                }
                assert_eq!(next, total);
            }
        }
        assert!(parse_shard("0/3").is_err());
        assert!(parse_shard("4/3").is_err());
        assert!(parse_shard("1/0").is_err());
        assert_eq!(parse_shard("2/3").unwrap(), (2, 3));
    }
}
