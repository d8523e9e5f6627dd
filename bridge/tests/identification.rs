//! Identification from what the pool team records: the virtual prototype (`vbs-bridge
//! sim-vehicle`, a "true" vehicle off the params file by a few to 20 %, seeded sensor noise
//! at the default levels, the telemetry rates of the pool prototype) recorded by `vbs-bridge
//! record` running the shipped identification plan over a pty, then fitted (`vbs-fit`, as
//! `vbs fit` does). The recordings start floating at the surface, dive and surface again
//! (issue 9). Issue 5: every estimate within 3 % of the truth on each of 20 seeds, and
//! the reported 95 % intervals honest — the truth inside at least 17 times of 20 for each
//! parameter (for a correct interval the count is binomial(20, 0.95): below 17 with
//! probability 1.6 %).
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::{bridge, repo, truth_sets};
use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use vbs_fit::{FitOptions, default_free, extract, fit};
use vbs_model::params::Params;

/// The virtual prototype and the recorder run this many times faster than real time.
const SPEED: &str = "10";

struct Guard(Child);

impl Drop for Guard {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// Record the identification plan against the virtual prototype with noise seed `seed`;
/// the log's bytes and the recorder's summary.
fn record(seed: u64) -> (Vec<u8>, String) {
    // Kept after the test (in the target directory), for a look at any that fails.
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("identification");
    std::fs::create_dir_all(&dir).unwrap();
    let sets: Vec<String> = truth_sets()
        .iter()
        .flat_map(|(k, v)| ["--set".to_string(), format!("{k}={v}")])
        .collect();
    let mut sim = Guard(
        Command::new(bridge())
            .args([
                "sim-vehicle",
                "--pty",
                "--quiet",
                "--speed",
                SPEED,
                "--seed",
                &seed.to_string(),
            ])
            // The plan's start (data/identification_plan.toml) is sim-vehicle's default, as a
            // pool session starts: floating at rest at the surface, both tanks at the params'
            // initial fill; the plan dives it and it surfaces again at the end.
            .args(&sets)
            .stdout(Stdio::piped())
            .stderr(Stdio::inherit())
            .spawn()
            .unwrap(),
    );
    let mut line = String::new();
    BufReader::new(sim.0.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let pty = line.trim().to_string();
    let out = dir.join(format!("seed-{seed}.mcap"));
    let plan = repo().join("data/identification_plan.toml");
    let o = Command::new(bridge())
        .args([
            "record",
            "--quiet",
            "--port",
            &pty,
            "--speed",
            SPEED,
            "--duration",
            "61",
        ])
        .arg("--out")
        .arg(&out)
        .arg("--script")
        .arg(&plan)
        .output()
        .unwrap();
    assert_eq!(
        o.status.code(),
        Some(0),
        "record (seed {seed}): {}",
        String::from_utf8_lossy(&o.stderr)
    );
    drop(sim);
    let bytes = std::fs::read(&out).unwrap();
    (bytes, String::from_utf8_lossy(&o.stdout).into_owned())
}

#[test]
fn twenty_seeded_pool_recordings_give_the_parameters_to_3_percent_with_honest_intervals() {
    let mut truth = Params::demo_platform().unwrap();
    for (k, v) in truth_sets() {
        truth.set(&k, v).unwrap();
    }
    // The fit starts from the file, as the pool team's would, with `vbs fit`'s defaults: the
    // fills at the start the params' own, the floating start told from the log.
    let base = Params::demo_platform().unwrap();
    let free = default_free(&base);
    let opts = FitOptions::default();
    let seeds = 20u64;
    let t0 = std::time::Instant::now();
    // Two workers (the CI machine's cores), first recording every other seed each, then
    // fitting: the fits' CPU does not compete with the recordings, whose vehicle runs 10x
    // real time (its 3 s GCS failsafe is 0.3 s of a held-up recorder; a command it applies
    // 10 ms late is 0.1 s of pumping too many).
    let in_two = |job: &(dyn Fn(u64) -> (u64, vbs_fit::FitResult, String) + Sync)| {
        std::thread::scope(|scope| {
            let workers: Vec<_> = (0..2u64)
                .map(|w| {
                    scope.spawn(move || {
                        (0..seeds)
                            .filter(|s| s % 2 == w)
                            .map(job)
                            .collect::<Vec<_>>()
                    })
                })
                .collect();
            workers
                .into_iter()
                .flat_map(|w| w.join().unwrap())
                .collect::<Vec<_>>()
        })
    };
    let recordings: Vec<(u64, Vec<u8>, String)> = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..2u64)
            .map(|w| {
                scope.spawn(move || {
                    (0..seeds)
                        .filter(|s| s % 2 == w)
                        .map(|seed| {
                            let (bytes, summary) = record(seed);
                            (seed, bytes, summary)
                        })
                        .collect::<Vec<_>>()
                })
            })
            .collect();
        workers
            .into_iter()
            .flat_map(|w| w.join().unwrap())
            .collect()
    });
    let by_seed = |seed: u64| {
        recordings
            .iter()
            .find(|(s, _, _)| *s == seed)
            .map(|(_, b, m)| (b, m))
            .unwrap()
    };
    let results: Vec<(u64, vbs_fit::FitResult, String)> = in_two(&|seed| {
        let (bytes, summary) = by_seed(seed);
        let log = vbs_telemetry::read_log(bytes).unwrap();
        let data = extract(&log, &base).unwrap();
        assert_eq!(data.input_source, "/vbs/actuators");
        (
            seed,
            fit(&base, &free, &data, &opts, &|_| {}).unwrap(),
            summary.clone(),
        )
    });
    let mut inside = vec![0usize; free.len()];
    let mut worst = vec![0.0f64; free.len()];
    for (seed, r, summary) in &results {
        assert!(r.converged, "seed {seed}: {:?}", r.warnings);
        assert!(
            r.floating,
            "seed {seed}: the log's start not taken as floating"
        );
        // No warning but the one that says the linear intervals are too narrow along a
        // valley of the cost (the fit's own word that they are not to be trusted there; its
        // intervals still count below, as they are).
        let others: Vec<&String> = r
            .warnings
            .iter()
            .filter(|w| !w.starts_with("the cost's quadratic model is off at the optimum"))
            .collect();
        assert!(
            others.is_empty(),
            "seed {seed}: {others:?}; recording: {summary}"
        );
        for (k, (key, e)) in r.estimates.iter().enumerate() {
            let t = truth.get(key).unwrap();
            let rel = ((e.value - t) / t).abs();
            worst[k] = worst[k].max(rel);
            assert!(
                rel < 0.03,
                "seed {seed}: {key} = {} (true {t}) ± {:?}; rmse {:?}, sigma {:?}; recording: {summary}",
                e.value,
                e.std_error,
                r.rmse,
                r.sigma
            );
            let [lo, hi] = e
                .ci95
                .unwrap_or_else(|| panic!("seed {seed}: {key} undetermined: {:?}", r.warnings));
            if lo <= t && t <= hi {
                inside[k] += 1;
            }
        }
    }
    eprintln!(
        "{seeds} recordings fitted in {:.1} s; worst relative error and truth inside the 95 % interval: {:?}",
        t0.elapsed().as_secs_f64(),
        free.iter()
            .zip(worst.iter().zip(&inside))
            .collect::<Vec<_>>()
    );
    for (key, n) in free.iter().zip(&inside) {
        assert!(*n >= 17, "{key}: inside the interval {n} of {seeds} times");
    }
}
