//! The virtual prototype drives the vehicle piecewise: it covers the telemetry instants
//! (the integrator may step past them), and an input that changes at a time the integrator has
//! already passed rewinds it there. Driven so, a run must be the batch run of the same inputs.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use vbs_model::maneuver::{Plan, Stepper, THETA, Vehicle, Z};
use vbs_model::ode::Options;
use vbs_model::params::Params;
use vbs_model::scenario::Scenario;

/// The identification maneuver (data/identification_scenario.toml) of the file's vehicle, or
/// of the pool vehicle of the identification tests (which dives from the surface and rises).
fn identification(pool: bool) -> (Vehicle, Plan) {
    let mut p = Params::demo_platform().unwrap();
    if pool {
        let sets = include_str!(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../data/virtual_pool_vehicle.sets"
        ));
        for line in sets
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty() && !l.starts_with('#'))
        {
            let (k, v) = line.split_once('=').unwrap();
            p.set(k.trim(), v.trim().parse().unwrap()).unwrap();
        }
    }
    let text = include_str!(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../data/identification_scenario.toml"
    ));
    let s = Scenario::parse(text, "identification_scenario.toml", &p).unwrap();
    (Vehicle::from_params(&p).unwrap(), s.plan)
}

/// Batch and piecewise runs of the maneuver, each change delayed by `delay(k)` [s] (a
/// recorder's command latency), compared every 0.1 s.
fn compare(pool: bool, delay: impl Fn(usize) -> f64) {
    let (v, plan) = identification(pool);
    let opts = Options::with_rtol(1e-8);
    let t_end = plan.duration;
    let changes: Vec<_> = plan
        .changes
        .iter()
        .enumerate()
        .map(|(k, c)| (c.t + delay(k), c.inputs))
        .collect();
    let probe: Vec<f64> = (1..=600)
        .map(|k| k as f64 * 0.1)
        .filter(|t| *t < t_end)
        .collect();
    let mut batch = Stepper::new(v.clone(), plan.start, plan.initial, opts).unwrap();
    let mut want = Vec::new();
    batch
        .run_plan(changes.clone(), t_end, |integ, _| {
            while want.len() < probe.len() && probe[want.len()] <= integ.t() {
                want.push(integ.interpolate(probe[want.len()]));
            }
        })
        .unwrap();
    // Piecewise, as the virtual prototype runs: its instants in time order — telemetry every
    // 50 ms and the probes, each covered (the integrator free to step beyond it) and read off
    // the step that covers it; each input applied at its time, the integrator brought to (or
    // past) that time first (a rewind when it is past).
    let mut piece = Stepper::new(v, plan.start, plan.initial, opts).unwrap();
    let mut instants: Vec<(f64, Option<usize>)> = (1..=(t_end / 0.05) as usize)
        .map(|k| (k as f64 * 0.05, None))
        .chain(probe.iter().enumerate().map(|(k, t)| (*t, Some(k))))
        .collect();
    instants.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (mut next, mut got) = (0, vec![None; probe.len()]);
    for (t, which) in instants {
        while next < changes.len() && changes[next].0 <= t {
            let (tc, inputs) = changes[next];
            piece.cover(tc).unwrap();
            piece.set_inputs(tc, inputs).unwrap();
            next += 1;
        }
        piece.cover(t).unwrap();
        if let Some(k) = which {
            got[k] = Some(piece.state_at(t));
        }
    }
    assert_eq!(want.len(), probe.len());
    for ((tp, a), b) in probe.iter().zip(&want).zip(&got) {
        let b = b.unwrap();
        let dz = (a[Z] - b[Z]).abs();
        let dth = (a[THETA] - b[THETA]).abs().to_degrees();
        assert!(
            dz < 1e-6 && dth < 1e-5,
            "pool {pool}, t = {tp} s: depth {} vs {} m, pitch {} vs {} deg",
            a[Z],
            b[Z],
            a[THETA].to_degrees(),
            b[THETA].to_degrees()
        );
    }
}

#[test]
fn covering_telemetry_instants_and_rewinding_for_late_inputs_is_the_batch_run() {
    for pool in [false, true] {
        compare(pool, |_| 0.0);
        // Delays of 3 to 57 ms, scattered (a fixed sequence).
        compare(pool, |k| 0.003 + 0.054 * ((k * 7919) % 101) as f64 / 100.0);
    }
}
