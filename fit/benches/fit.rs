//! The fit's performance targets (issue 12): a 3-parameter fit of a 60 s log at 20 Hz in at
//! most 0.5 s wall, the default 6-parameter fit in at most 1 s, with their iterations and
//! model simulations. The log is the shipped identification maneuver (floating start) run by a
//! "true" vehicle with the virtual prototype's sensor noise; the free parameters start from the
//! file's values (5 to 20 % off). Each fit is timed on its own, its Jacobians' simulations on
//! every core (rayon); the median of 5 is reported, with the time of one model simulation of
//! the log as the baseline it is made of (fit time / simulation time is the figure that
//! travels between machines).
//!
//! `cargo bench -p vbs-fit --bench fit`
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "../tests/common/mod.rs"]
mod common;

use common::{log_of, plan, truth};
use std::time::Instant;
use vbs_fit::{FitOptions, InitialFill, default_free, extract, fit};
use vbs_model::params::Params;

fn main() {
    let truth = truth();
    let plan = plan(&truth);
    let log = log_of(&truth, &plan, 20.0, [0.002, 0.1f64.to_radians(), 0.01], 11);
    // Three free; the other three known (at the truth).
    let free: Vec<String> = [
        "actuator.nozzle_efficiency",
        "vehicle.enclosure.buoyancy",
        "actuator.pump_displacement",
    ]
    .map(String::from)
    .to_vec();
    let file = Params::demo_platform().unwrap();
    let mut base = truth.clone();
    for k in &free {
        base.set(k, file.get(k).unwrap()).unwrap();
    }
    let data = extract(&log, &base).unwrap();
    let opts = FitOptions {
        initial_fill: InitialFill::Params,
        ..FitOptions::default()
    };
    // Baseline: one simulation of the log (from the plan's floating start).
    let start = plan.start;
    let mut sims = Vec::new();
    for _ in 0..20 {
        let t = Instant::now();
        std::hint::black_box(vbs_fit::fit::predict(&truth, &data, start).unwrap());
        sims.push(t.elapsed().as_secs_f64());
    }
    sims.sort_by(f64::total_cmp);
    let sim = sims[sims.len() / 2];
    let report = |label: &str, free: &[String], base: &Params, target: f64| {
        let data = extract(&log, base).unwrap();
        let mut times = Vec::new();
        let mut last = None;
        for _ in 0..5 {
            let t = Instant::now();
            let r = fit(base, free, &data, &opts, &|_| {}).unwrap();
            times.push(t.elapsed().as_secs_f64());
            last = Some(r);
        }
        times.sort_by(f64::total_cmp);
        let r = last.unwrap();
        let fit_s = times[times.len() / 2];
        println!(
            "{label} fit, 60 s log at 20 Hz ({} samples): {:.3} s median of 5 (min {:.3}, max {:.3}); {} iterations, {} simulations ({:.2} ms each, the fit = {:.0} simulations' time); target <= {target} s",
            data.depth.len() + data.pitch.len() + data.current.len(),
            fit_s,
            times[0],
            times[times.len() - 1],
            r.iterations,
            r.simulations,
            sim * 1e3,
            fit_s / sim
        );
        eprintln!(
            "converged {} rmse {:?} starts {} warnings {:?}",
            r.converged, r.rmse, r.starts, r.warnings
        );
        for (k, e) in &r.estimates {
            let t = truth.get(k).unwrap();
            println!(
                "  {k} = {:.6e} ± {:.1e} (true {t:.6e})",
                e.value,
                e.std_error.unwrap_or(f64::NAN)
            );
        }
    };
    report("3-parameter", &free, &base, 0.5);
    // The default free set (vbs fit's), all six from the file.
    report("6-parameter (default)", &default_free(&file), &file, 1.0);
}
