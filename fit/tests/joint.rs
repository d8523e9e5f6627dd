//! Several logs fitted together (issue 24): what no run excites is reported not identifiable
//! with the reason, never a number with a narrow interval.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::{log_of, plan, truth};
use vbs_fit::{
    CHI2_95, InitialFill, JointOptions, Run, RunOptions, extract, fit_runs, profile_intervals,
};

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

/// The profile likelihood's 95 % interval of the nozzle efficiency from one short vent pulse
/// (0.15 s of the fore vent in a 20 s log, depth noise 5 mm: a strongly nonlinear case)
/// against a brute-force profile: the cost on a grid of efficiencies, the trim re-optimised
/// at each (a fit with the efficiency fixed), Δχ² = 2 ΔC / s² crossing 3.84 found by
/// interpolation of √Δχ² between grid points. The endpoints agree within 5 % of the
/// half-widths.
#[test]
fn profile_intervals_agree_with_a_brute_force_profile() {
    let t = truth();
    let mut plan = plan(&t);
    plan.duration = 20.0;
    plan.changes.retain(|c| c.t <= 20.0);
    // The first vent pulse (18.0-19.4 s) cut to 0.15 s.
    for c in &mut plan.changes {
        if (c.t - 19.4).abs() < 1e-9 {
            c.t = 18.15;
        }
    }
    plan.changes.sort_by(|a, b| a.t.total_cmp(&b.t));
    let log = log_of(&t, &plan, 20.0, [0.005, 0.3f64.to_radians(), 0.01], 9);
    let mut base = t.clone();
    base.set("actuator.nozzle_efficiency", 0.10).unwrap();
    let data = extract(&log, &base).unwrap();
    let options = RunOptions {
        initial_fill: InitialFill::Params,
        search_fills: false,
        ..RunOptions::default()
    };
    let run = || Run {
        label: "short".into(),
        data: &data,
        options: options.clone(),
    };
    let eta = "actuator.nozzle_efficiency".to_string();
    let trim = "vehicle.enclosure.buoyancy".to_string();
    let free = [eta.clone(), trim.clone()];
    let mut r = fit_runs(&base, &free, &[run()], &JointOptions::default(), &|_| {}).unwrap();
    let (cost, s2) = (r.cost, r.reduced_chi_square());
    profile_intervals(&base, &[run()], &mut r, &|_| {});
    let e = r.shared[0].1.clone();
    let [lo, hi] = e.ci95.expect("an interval");
    let linear = e.profile.as_ref().unwrap().linear_ci95.unwrap();
    // Brute force: the efficiency fixed on a grid, the trim fitted.
    let chi2 = |v: f64| {
        let mut p = base.clone();
        p.set(eta.as_str(), v).unwrap();
        let fixed = fit_runs(
            &p,
            std::slice::from_ref(&trim),
            &[run()],
            &JointOptions::default(),
            &|_| {},
        )
        .unwrap();
        (2.0 * (fixed.cost - cost) / s2).max(0.0)
    };
    let crossing = |from: f64, to: f64| {
        let n = 24;
        let (mut v_prev, mut q_prev) = (from, 0.0);
        for k in 1..=n {
            let v = from + (to - from) * k as f64 / n as f64;
            let q = chi2(v).sqrt();
            if q >= CHI2_95.sqrt() {
                return v_prev + (v - v_prev) * (CHI2_95.sqrt() - q_prev) / (q - q_prev);
            }
            (v_prev, q_prev) = (v, q);
        }
        panic!("no crossing between {from} and {to}");
    };
    let v = e.value;
    let lo_b = crossing(v, v - 1.6 * (v - lo));
    let hi_b = crossing(v, v + 1.6 * (hi - v));
    eprintln!(
        "nozzle efficiency {v:.5}: profile [{lo:.5}, {hi:.5}], brute force [{lo_b:.5}, {hi_b:.5}], linear [{:.5}, {:.5}]",
        linear[0], linear[1]
    );
    assert!(
        ((lo - lo_b) / (v - lo_b)).abs() < 0.05,
        "low end {lo} (brute force {lo_b})"
    );
    assert!(
        ((hi - hi_b) / (hi_b - v)).abs() < 0.05,
        "high end {hi} (brute force {hi_b})"
    );
}

/// Three noisy runs of the pool vehicle with three trims fitted jointly from the file's values,
/// 20 seeds (issue 24; `cargo test --release -p vbs-fit --test joint -- --ignored`, about 5
/// minutes on 2 cores): each shared parameter's truth inside its 95 % interval at least 17
/// times in 20 (for correct intervals fewer happens with probability 1.6 %), each run's trim
/// likewise, the buoyancy always within 0.5 %. Prints the counts.
#[test]
#[ignore = "a study: 20 joint fits"]
fn twenty_seeds_of_three_runs_give_honest_intervals() {
    let trims = [(10.45, 0.335), (10.43, 0.331), (10.47, 0.338)];
    let mut base = truth();
    for (k, v) in [
        ("actuator.nozzle_efficiency", 0.10),
        ("vehicle.enclosure.buoyancy", 10.5),
        ("vehicle.enclosure.x", 0.32),
        ("actuator.motor_torque_constant", 0.0095),
        ("actuator.motor_resistance", 0.35),
        ("actuator.pump_displacement", 1.0e-7),
    ] {
        base.set(k, v).unwrap();
    }
    let free = vbs_fit::default_free(&base);
    let mut inside: std::collections::BTreeMap<String, usize> = Default::default();
    let sigma = [0.002, 0.1f64.to_radians(), 0.01];
    for seed in 0..20u64 {
        let mut truths = Vec::new();
        let mut logs = Vec::new();
        for (k, (b, x)) in trims.iter().enumerate() {
            let mut t = truth();
            t.set("vehicle.enclosure.buoyancy", *b).unwrap();
            t.set("vehicle.enclosure.x", *x).unwrap();
            logs.push(log_of(
                &t,
                &plan(&t),
                20.0,
                sigma,
                100 * seed + k as u64 + 1,
            ));
            truths.push(t);
        }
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
        let opts = JointOptions {
            per_run: vbs_fit::default_per_run(&base),
            ..JointOptions::default()
        };
        let r = fit_runs(&base, &free, &runs, &opts, &|_| {}).unwrap();
        let hit = |e: &vbs_fit::Estimate, t: f64| e.ci95.is_some_and(|[lo, hi]| lo <= t && t <= hi);
        for (key, e) in &r.shared {
            let t = truths[0].get(key.as_str()).unwrap();
            *inside.entry(key.clone()).or_default() += usize::from(hit(e, t));
        }
        for (run, t) in r.runs.iter().zip(&truths) {
            for (key, e) in &run.per_run {
                let tv = t.get(key.as_str()).unwrap();
                *inside.entry(format!("{key} ({})", run.label)).or_default() +=
                    usize::from(hit(e, tv));
                if key == "vehicle.enclosure.buoyancy" {
                    assert!(
                        ((e.value - tv) / tv).abs() < 0.005,
                        "seed {seed}: {e:?} (true {tv})"
                    );
                }
            }
        }
        eprintln!("seed {seed}: {inside:?}");
    }
    for (key, n) in &inside {
        assert!(
            *n >= 17,
            "{key}: the truth inside its interval {n} times in 20"
        );
    }
}
