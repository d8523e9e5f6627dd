//! Benchmarks of the actuator model: a fill from empty to stall at rtol 1e-8.
//!
//! `cargo bench -p vbs-model --bench actuator` (see docs/performance.md for the figures and the
//! machine they were measured on).
#![allow(clippy::expect_used)] // a benchmark that cannot run its model should stop loudly

use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;
use vbs_model::actuator::{Actuator, Input};
use vbs_model::ode::Options;
use vbs_model::params::Params;
use vbs_model::tank::{CORE_STATES, Output, STATES, TankRun};

fn fill<const N: usize>(act: Actuator) -> f64 {
    let mut run = TankRun::<N>::new(
        act,
        0.0,
        Input {
            voltage: 18.0,
            vent_ratio: 0.0,
        },
    );
    run.stop_on.stall = true;
    let r = run
        .run([0.0; 3], 200.0, &[], Options::with_rtol(1e-8), Output::None)
        .expect("the notional fill integrates");
    r.last.t
}

fn benches(c: &mut Criterion) {
    let act = Actuator::from_params(&Params::notional().expect("built-in params load"));
    let mut g = c.benchmark_group("fill_to_stall_rtol_1e-8");
    g.bench_function("actuator_states", |b| {
        b.iter(|| fill::<CORE_STATES>(black_box(act)))
    });
    g.bench_function("with_energy_bookkeeping", |b| {
        b.iter(|| fill::<STATES>(black_box(act)))
    });
    g.finish();
}

criterion_group!(actuator, benches);
criterion_main!(actuator);
