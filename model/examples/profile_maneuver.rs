//! Runs one of the notional vehicle's maneuvers many times without output, for a profiler
//! (`perf record`), and prints the time per run and per step:
//!
//! `cargo run --release -p vbs-model --example profile_maneuver -- [pitch|pitch_depth|depth] [RTOL] [RUNS]`
//! (default: depth 1e-6 1000).
#![allow(clippy::expect_used)] // a profiling aid that cannot run its model should stop loudly

use vbs_model::maneuver::{Vehicle, run};
use vbs_model::ode::Options;
use vbs_model::params::Params;
use vbs_model::scenario::Scenario;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).map_or("depth", String::as_str);
    let rtol: f64 = args
        .get(2)
        .map_or(1e-6, |s| s.parse().expect("RTOL is a number"));
    let n: u32 = args
        .get(3)
        .map_or(1000, |s| s.parse().expect("RUNS is a count"));
    let p = Params::notional().expect("built-in params load");
    let vehicle = Vehicle::from_params(&p).expect("the notional vehicle builds");
    let plan = Scenario::named(&p, name)
        .expect("a scenario of the notional vehicle")
        .plan;
    let opts = Options::with_rtol(rtol);
    let t0 = std::time::Instant::now();
    let mut steps = 0;
    for _ in 0..n.max(1) {
        steps = run(vehicle.clone(), &plan, opts, None, |_| {})
            .expect("the maneuver runs")
            .stats
            .steps;
    }
    let per_run = t0.elapsed().as_secs_f64() / f64::from(n.max(1)) * 1e6;
    println!(
        "{name} rtol {rtol:e}: {steps} steps, {per_run:.1} us per run, {:.2} us per step",
        per_run / steps.max(1) as f64
    );
}
