//! Benchmarks of the vehicle: each 60 s maneuver of Fig. 14 at rtol 1e-8, no output; and the
//! pool maneuvers of data/demo_platform.toml that cross the surface (`dive` from floating,
//! `ascent` to floating) against the same inputs run deep enough (20 m) never to reach it —
//! the cost of the free surface (issue: at most 2x).
//!
//! `cargo bench -p vbs-model --bench maneuvers` (figures in docs/performance.md).
#![allow(clippy::expect_used)] // a benchmark that cannot run its model should stop loudly

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use vbs_model::events::EventKind;
use vbs_model::maneuver::{Start, Vehicle, Z, run};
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

    let p = Params::demo_platform().expect("built-in params load");
    let vehicle = Vehicle::from_params(&p).expect("the demo platform builds");
    let mut g = c.benchmark_group("surface_rtol_1e-8");
    for name in ["dive", "ascent"] {
        let crossing = Scenario::named(&p, name).expect("built-in scenario").plan;
        let mut deep = crossing.clone();
        deep.start = Start {
            depth: 20.0,
            ..crossing.start
        };
        let opts = Options::with_rtol(1e-8);
        for (label, plan) in [("crossing", &crossing), ("submerged", &deep)] {
            let r = run(vehicle.clone(), plan, opts, Some(0.1), |_| {}).expect("runs");
            eprintln!(
                "{name} {label}: {} steps, {} rejected, {} right-hand-side evaluations, {} events, {} surface events, least depth {:.3} m",
                r.stats.steps,
                r.stats.rejected,
                r.stats.rhs_evaluations,
                r.stats.events,
                r.events
                    .iter()
                    .filter(|e| e.kind == EventKind::Surface)
                    .count(),
                r.samples
                    .iter()
                    .map(|s| s.y[Z])
                    .fold(f64::INFINITY, f64::min),
            );
            g.bench_function(format!("{name}_{label}"), |b| {
                b.iter(|| {
                    run(black_box(vehicle.clone()), plan, opts, None, |_| {})
                        .expect("runs")
                        .last
                        .t
                })
            });
        }
    }
    g.finish();
}

criterion_group!(maneuvers, benches);
criterion_main!(maneuvers);
