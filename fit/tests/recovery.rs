//! Identification on logs made from the model itself (in memory, the schema of the pool
//! logs): noise-free recovery to 0.1 %, noisy recovery with honest intervals, and an
//! unidentifiable pair reported as such.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::{log_of, plan, truth};
use vbs_fit::{FitOptions, InitialFill, default_free, extract, fit};
use vbs_model::params::Params;

/// Fit options for the identification logs: they start floating at rest (found from the
/// log) with both tanks at the params' initial fill (the log does not carry the fills).
fn at_rest() -> FitOptions {
    FitOptions {
        initial_fill: InitialFill::Params,
        ..FitOptions::default()
    }
}

#[test]
fn noise_free_logs_give_the_parameters_back_to_0_1_percent() {
    let truth = truth();
    let base = Params::demo_platform().unwrap();
    let plan = plan(&truth);
    let log = log_of(&truth, &plan, 20.0, [0.0; 3], 1);
    let data = extract(&log, &base).unwrap();
    assert_eq!(
        data.inputs.len(),
        plan.changes.len() + 1,
        "{:?}",
        data.inputs
    );
    let free = default_free(&base);
    let t0 = std::time::Instant::now();
    let r = fit(&base, &free, &data, &at_rest(), &|_| {}).unwrap();
    eprintln!(
        "{} parameters: {} iterations, {} simulations, {:.2} s",
        free.len(),
        r.iterations,
        r.simulations,
        t0.elapsed().as_secs_f64()
    );
    assert!(r.converged, "{:?}", r.warnings);
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
    for (key, e) in &r.estimates {
        let t = truth.get(key).unwrap();
        assert!(
            ((e.value - t) / t).abs() < 1e-3,
            "{key}: {} (true {t}, from {})",
            e.value,
            e.initial
        );
    }
    // The start fitted alongside is the run's.
    let depth = &r.start.iter().find(|s| s.0 == "start.depth_m").unwrap().1;
    assert!((depth.value - plan.start.depth).abs() < 1e-4, "{depth:?}");
}

/// The virtual prototype's sensor noise (`vbs-bridge sim-vehicle`: depth 2 mm, attitude
/// 0.1°, current 10 mA) on 20 seeds, here without the link: every estimate within 3 % and the
/// reported 95 % intervals honest (the truth inside at least 17 times of 20 for each
/// parameter; for a correct interval the count is binomial(20, 0.95), below 17 with
/// probability 1.6 %). The same through the bridge: bridge/tests/identification.rs.
#[test]
fn noisy_logs_give_the_parameters_to_3_percent_with_honest_intervals() {
    let truth = truth();
    let plan = plan(&truth);
    let base = Params::demo_platform().unwrap();
    let free = default_free(&base);
    let mut inside = vec![0usize; free.len()];
    let t0 = std::time::Instant::now();
    let seeds = 20u64;
    // Two workers (the CI machine's cores), each fitting every other seed.
    let results: Vec<(u64, vbs_fit::FitResult)> = std::thread::scope(|scope| {
        let workers: Vec<_> = (0..2u64)
            .map(|w| {
                let (truth, plan, base, free) = (&truth, &plan, &base, &free);
                scope.spawn(move || {
                    (0..seeds)
                        .filter(|s| s % 2 == w)
                        .map(|seed| {
                            let log = log_of(
                                truth,
                                plan,
                                20.0,
                                [0.002, 0.1f64.to_radians(), 0.01],
                                seed + 100,
                            );
                            let data = extract(&log, base).unwrap();
                            (seed, fit(base, free, &data, &at_rest(), &|_| {}).unwrap())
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
    for (seed, r) in results {
        assert!(r.converged, "seed {seed}: {:?}", r.warnings);
        for (k, (key, e)) in r.estimates.iter().enumerate() {
            let t = truth.get(key).unwrap();
            assert!(
                ((e.value - t) / t).abs() < 0.03,
                "seed {seed}: {key} = {} (true {t}) ± {:?}",
                e.value,
                e.std_error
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
        "{seeds} noisy fits in {:.1} s; truth inside the 95 % interval: {:?}",
        t0.elapsed().as_secs_f64(),
        free.iter().zip(&inside).collect::<Vec<_>>()
    );
    for (key, n) in free.iter().zip(&inside) {
        assert!(*n >= 17, "{key}: inside the interval {n} of {seeds} times");
    }
}

/// A log in which no vent opens (the first 20 s of the maneuver with its vents kept shut:
/// three pump pulses) cannot show the nozzle efficiency: it is named, with the reason, and
/// given no interval; the pump's constants it does show.
#[test]
fn a_parameter_whose_channel_is_not_excited_is_named_with_the_reason() {
    let truth = truth();
    let mut plan = plan(&truth);
    plan.duration = 20.0;
    plan.changes.retain(|c| c.t <= 20.0);
    for c in &mut plan.changes {
        c.inputs.vent_ratio = [0.0, 0.0];
    }
    // Everything else known: the two start from the file's values.
    let mut base = truth.clone();
    base.set("actuator.nozzle_efficiency", 0.10).unwrap();
    base.set("actuator.motor_torque_constant", 0.0095).unwrap();
    let log = log_of(&truth, &plan, 20.0, [0.002, 0.1f64.to_radians(), 0.01], 3);
    let data = extract(&log, &base).unwrap();
    let free = vec![
        "actuator.nozzle_efficiency".to_string(),
        "actuator.motor_torque_constant".to_string(),
    ];
    let r = fit(&base, &free, &data, &at_rest(), &|_| {}).unwrap();
    assert!(
        r.warnings.iter().any(
            |w| w.starts_with("actuator.nozzle_efficiency: no excitation")
                && w.contains("no vent opens")
        ),
        "{:?}",
        r.warnings
    );
    let (_, nozzle) = &r.estimates[0];
    assert!(
        nozzle.std_error.is_none() && nozzle.ci95.is_none(),
        "{nozzle:?}"
    );
    let (_, kt) = &r.estimates[1];
    let t = truth.get("actuator.motor_torque_constant").unwrap();
    assert!(
        kt.std_error.is_some() && ((kt.value - t) / t).abs() < 0.03,
        "{kt:?} (true {t})"
    );
}

/// Two parameters that only appear as a product in the equations (the vent flow goes with
/// `At √η`): the fit says so and gives no confident numbers for them.
#[test]
fn an_unidentifiable_pair_is_reported_not_returned_confidently() {
    let truth = truth();
    let plan = plan(&truth);
    let base = Params::demo_platform().unwrap();
    let log = log_of(&truth, &plan, 20.0, [0.002, 0.1f64.to_radians(), 0.01], 7);
    let data = extract(&log, &base).unwrap();
    let free = vec![
        "actuator.nozzle_efficiency".to_string(),
        "actuator.tank_area".to_string(),
    ];
    let r = fit(&base, &free, &data, &at_rest(), &|_| {}).unwrap();
    assert!(
        r.warnings
            .iter()
            .any(|w| w.contains("actuator.nozzle_efficiency") && w.contains("actuator.tank_area")),
        "{:?}",
        r.warnings
    );
    for (key, e) in &r.estimates {
        assert!(e.std_error.is_none() && e.ci95.is_none(), "{key}: {e:?}");
    }
}

/// A writer that leaves the echo's publish time at its log time (no vehicle time on
/// `/vbs/actuators`) is read by the host clock, which for a simulated log is exact: the
/// parameters come back as from the stamped log.
#[test]
fn an_echo_without_a_vehicle_time_is_placed_by_the_host_clock() {
    let truth = truth();
    let plan = plan(&truth);
    let mut log = log_of(&truth, &plan, 20.0, [0.0; 3], 1);
    for r in log
        .records
        .iter_mut()
        .filter(|r| r.topic == "/vbs/actuators")
    {
        r.publish_time = r.log_time;
    }
    let mut base = truth.clone();
    base.set("actuator.nozzle_efficiency", 0.10).unwrap();
    base.set("vehicle.enclosure.buoyancy", 10.5).unwrap();
    let data = extract(&log, &base).unwrap();
    let changes: Vec<f64> = data.inputs.iter().skip(1).map(|c| c.0).collect();
    let planned: Vec<f64> = plan.changes.iter().map(|c| c.t).collect();
    assert_eq!(changes.len(), planned.len());
    for (a, b) in changes.iter().zip(&planned) {
        assert!((a - b).abs() < 1e-6, "change at {a} (planned {b})");
    }
    let free = vec![
        "actuator.nozzle_efficiency".to_string(),
        "vehicle.enclosure.buoyancy".to_string(),
    ];
    let r = fit(&base, &free, &data, &at_rest(), &|_| {}).unwrap();
    for (key, e) in &r.estimates {
        let t = truth.get(key).unwrap();
        assert!(
            ((e.value - t) / t).abs() < 1e-3,
            "{key}: {} (true {t})",
            e.value
        );
    }
}

/// The fills at the start are what a pool log cannot say: a log of the vehicle started at
/// 0.5 fitted from the params' 0.4 does not explain the log, and the fit then fits the fill
/// alongside (said in a warning) and gets everything back; told not to search, it reports
/// that the model does not explain the log rather than a confident wrong answer.
#[test]
fn unknown_initial_fills_are_searched_not_passed_off() {
    let mut truth = truth();
    truth.set("actuator.initial_fill", 0.5).unwrap();
    let plan = plan(&truth);
    let log = log_of(&truth, &plan, 20.0, [0.0; 3], 1);
    let mut base = truth.clone();
    base.set("actuator.initial_fill", 0.4).unwrap();
    base.set("actuator.nozzle_efficiency", 0.10).unwrap();
    let data = extract(&log, &base).unwrap();
    let free = vec!["actuator.nozzle_efficiency".to_string()];
    let no_search = FitOptions {
        search_fills: false,
        ..at_rest()
    };
    let r = fit(&base, &free, &data, &no_search, &|_| {}).unwrap();
    assert!(!r.explains_log(), "{:?}", r.noise_ratio);
    assert!(!r.unexplained().is_empty());
    let r = fit(&base, &free, &data, &at_rest(), &|_| {}).unwrap();
    assert!(r.explains_log(), "{:?} {:?}", r.noise_ratio, r.warnings);
    assert!(
        r.warnings
            .iter()
            .any(|w| w.starts_with("the fills at the start")),
        "{:?}",
        r.warnings
    );
    for (key, e) in &r.estimates {
        let t = truth.get(key).unwrap();
        assert!(
            ((e.value - t) / t).abs() < 1e-3,
            "{key}: {} (true {t})",
            e.value
        );
    }
}
