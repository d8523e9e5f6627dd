//! The performance target: a 3-parameter fit on a 60 s log at 20 Hz in under 2 s on
//! one core, with its iterations and model simulations. The log is the shipped
//! identification maneuver run by a "true" vehicle with the virtual prototype's sensor
//! noise; the three free parameters start from the file's values (5 to 10 % off). Each fit
//! is timed on its own (one thread); the median of 5 is reported, with the time of one model
//! simulation of the log as the baseline it is made of (fit time / simulation time is the
//! machine-independent figure).
//!
//! `cargo bench -p vbs-fit --bench fit`
#![allow(clippy::unwrap_used, clippy::expect_used)]

#[path = "../tests/common/mod.rs"]
mod common;

use common::{log_of, plan, truth};
use std::time::Instant;
use vbs_fit::{FitOptions, InitialFill, extract, fit};
use vbs_model::maneuver::Start;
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
    // Baseline: one simulation of the log.
    let start = Start {
        depth: plan.start.depth,
        pitch: None,
        fill: plan.start.fill,
    };
    let mut sims = Vec::new();
    for _ in 0..20 {
        let t = Instant::now();
        std::hint::black_box(vbs_fit::fit::predict(&truth, &data, start).unwrap());
        sims.push(t.elapsed().as_secs_f64());
    }
    sims.sort_by(f64::total_cmp);
    let sim = sims[sims.len() / 2];
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..5 {
        let t = Instant::now();
        let r = fit(&base, &free, &data, &opts, &|_| {}).unwrap();
        times.push(t.elapsed().as_secs_f64());
        last = Some(r);
    }
    times.sort_by(f64::total_cmp);
    let r = last.unwrap();
    let fit_s = times[times.len() / 2];
    println!(
        "3-parameter fit, 60 s log at 20 Hz ({} samples): {:.3} s median of 5 (min {:.3}, max {:.3}); {} iterations, {} simulations ({:.2} ms each, the fit = {:.0} simulations' time); target < 2 s",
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
}
