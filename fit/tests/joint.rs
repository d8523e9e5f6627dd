//! Several logs fitted together (issue 24): what no run excites is reported not identifiable
//! with the reason, never a number with a narrow interval.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::{log_of, plan, truth};
use vbs_fit::{InitialFill, JointOptions, Run, RunOptions, extract, fit_runs};

/// Two 20 s runs with two trims, neither opening a vent: the nozzle efficiency (shared) has no
/// interval and a warning saying no vent opens in any run, while the motor torque constant
/// (shared) and each run's buoyancy (its own) are found.
#[test]
fn what_no_run_excites_is_not_identifiable_with_the_reason() {
    let mut logs = Vec::new();
    let mut truths = Vec::new();
    for (k, b) in [10.45, 10.43].into_iter().enumerate() {
        let mut t = truth();
        t.set("vehicle.enclosure.buoyancy", b).unwrap();
        let mut plan = plan(&t);
        plan.duration = 20.0;
        plan.changes.retain(|c| c.t <= 20.0);
        for c in &mut plan.changes {
            c.inputs.vent_ratio = [0.0, 0.0];
        }
        let sigma = [0.002, 0.1f64.to_radians(), 0.01];
        logs.push(log_of(&t, &plan, 20.0, sigma, 5 + k as u64));
        truths.push(t);
    }
    let mut base = truth();
    base.set("actuator.nozzle_efficiency", 0.10).unwrap();
    base.set("actuator.motor_torque_constant", 0.0095).unwrap();
    let data: Vec<_> = logs.iter().map(|l| extract(l, &base).unwrap()).collect();
    let runs: Vec<Run<'_>> = data
        .iter()
        .enumerate()
        .map(|(k, d)| Run {
            label: format!("run{k}"),
            data: d,
            options: RunOptions {
                initial_fill: InitialFill::Params,
                ..RunOptions::default()
            },
        })
        .collect();
    let free = [
        "actuator.nozzle_efficiency",
        "actuator.motor_torque_constant",
    ]
    .map(String::from);
    let opts = JointOptions {
        per_run: vec!["vehicle.enclosure.buoyancy".into()],
        ..JointOptions::default()
    };
    let r = fit_runs(&base, &free, &runs, &opts, &|_| {}).unwrap();
    assert!(
        r.warnings.iter().any(
            |w| w.starts_with("actuator.nozzle_efficiency: no excitation")
                && w.contains("no vent opens")
        ),
        "{:?}",
        r.warnings
    );
    let (_, nozzle) = &r.shared[0];
    assert!(
        nozzle.std_error.is_none() && nozzle.ci95.is_none(),
        "{nozzle:?}"
    );
    let (_, kt) = &r.shared[1];
    let t = truths[0].get("actuator.motor_torque_constant").unwrap();
    assert!(
        kt.std_error.is_some() && ((kt.value - t) / t).abs() < 0.03,
        "{kt:?} (true {t})"
    );
    for (run, t) in r.runs.iter().zip(&truths) {
        let (key, b) = &run.per_run[0];
        assert_eq!(key, "vehicle.enclosure.buoyancy");
        let tb = t.get(key.as_str()).unwrap();
        assert!(
            ((b.value - tb) / tb).abs() < 0.005,
            "{}: {b:?} (true {tb})",
            run.label
        );
    }
}
