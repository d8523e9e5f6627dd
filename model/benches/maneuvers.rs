//! Benchmarks of the vehicle: each 60 s maneuver of Fig. 14 at rtol 1e-8, no output.
//!
//! `cargo bench -p vbs-model --bench maneuvers` (figures in the README).
#![allow(clippy::expect_used)] // a benchmark that cannot run its model should stop loudly

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use vbs_model::maneuver::{Vehicle, run};
use vbs_model::ode::Options;
use vbs_model::params::Params;
use vbs_model::scenario::Scenario;

fn benches(c: &mut Criterion) {
    let p = Params::notional().expect("built-in params load");
    let vehicle = Vehicle::from_params(&p).expect("the notional vehicle builds");
    let mut g = c.benchmark_group("maneuver_60s_rtol_1e-8");
    for name in ["pitch", "pitch_depth", "depth"] {
        let plan = Scenario::named(&p, name).expect("built-in scenario").plan;
        let r = run(
            vehicle.clone(),
            &plan,
            Options::with_rtol(1e-8),
            None,
            |_| {},
        )
        .expect("runs");
        eprintln!(
            "{name}: {} steps, {} rejected, {} right-hand-side evaluations, {} events",
            r.stats.steps, r.stats.rejected, r.stats.rhs_evaluations, r.stats.events
        );
        g.bench_function(name, |b| {
            b.iter(|| {
                run(
                    black_box(vehicle.clone()),
                    &plan,
                    Options::with_rtol(1e-8),
                    None,
                    |_| {},
                )
                .expect("runs")
                .last
                .t
            })
        });
    }
    g.finish();
}

criterion_group!(maneuvers, benches);
criterion_main!(maneuvers);
