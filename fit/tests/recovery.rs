//! Identification on logs made from the model itself (in memory, the schema of the pool
//! logs): noise-free recovery to 0.1 %, noisy recovery with honest intervals, and an
//! unidentifiable pair reported as such.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use vbs_fit::{FitOptions, InitialFill, default_free, extract, fit};
use vbs_model::maneuver::{Inputs, Plan, Q, THETA, Vehicle, Z, run};
use vbs_model::ode::Options;
use vbs_model::params::{Params, Tank};
use vbs_model::scenario::Scenario;
use vbs_telemetry::{Log, Record};

/// The shipped identification maneuver (data/identification_scenario.toml, the same as the
/// bridge plan data/identification_plan.toml), from rest at the fills given.
fn plan(fill: f64) -> Plan {
    let text = include_str!("../../data/identification_scenario.toml");
    let params = Params::demo_platform().unwrap();
    let mut plan = Scenario::parse(text, "identification_scenario.toml", &params)
        .unwrap()
        .plan;
    plan.start.fill = [fill, fill];
    plan
}

struct Noise {
    state: u64,
}
impl Noise {
    fn gauss(&mut self) -> f64 {
        let mut u = || {
            self.state ^= self.state << 13;
            self.state ^= self.state >> 7;
            self.state ^= self.state << 17;
            ((self.state >> 11) as f64 + 0.5) / (1u64 << 53) as f64
        };
        let (a, b) = (u(), u());
        (-2.0 * a.ln()).sqrt() * (2.0 * std::f64::consts::PI * b).cos()
    }
}

/// The log the recorder would write of a run of `truth` at `rate` Hz, with white noise of
/// `sigma` [m, rad, A] (seeded).
fn log_of(truth: &Params, plan: &Plan, rate: f64, sigma: [f64; 3], seed: u64) -> Log {
    let v = Vehicle::from_params(truth).unwrap();
    let r = run(v, plan, Options::with_rtol(1e-10), Some(1.0 / rate), |_| {}).unwrap();
    let mut noise = Noise {
        state: seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1,
    };
    let epoch = 1_700_000_000_000_000_000u64;
    let mut log = Log::default();
    let rec = |topic: &str, t: f64, json: serde_json::Value| Record {
        topic: topic.into(),
        log_time: epoch + (t * 1e9).round() as u64,
        publish_time: epoch + (t * 1e9).round() as u64,
        json: Some(json),
        data: Vec::new(),
    };
    let actuators = |u: &Inputs| {
        let (vf, va) = if u.selector == Tank::Fore {
            (u.voltage[0], 0.0)
        } else {
            (0.0, u.voltage[0])
        };
        serde_json::json!({"voltage_fore_v": vf, "voltage_aft_v": va, "vent_ratio_fore": u.vent_ratio[0], "vent_ratio_aft": u.vent_ratio[1]})
    };
    // The echo of the inputs carries the vehicle's time (SERVO_OUTPUT_RAW's time_usec).
    let echo = |t: f64, u: &Inputs| {
        let mut r = rec("/vbs/actuators", t, actuators(u));
        r.publish_time = (t * 1e9).round() as u64;
        r
    };
    let mut changes = plan.changes.iter().peekable();
    for s in &r.samples {
        // An input change between samples is echoed at its own time; one at a sample's
        // instant after that sample (which still shows the inputs before it).
        while let Some(c) = changes.next_if(|c| c.t < s.t) {
            log.records.push(echo(c.t, &c.inputs));
        }
        let ms = (s.t * 1e3).round() as u64;
        let mut depth = rec(
            "/vbs/depth",
            s.t,
            serde_json::json!({"time_boot_ms": ms, "pressure_pa": 0.0, "depth_m": s.y[Z] + sigma[0] * noise.gauss()}),
        );
        depth.publish_time = ms * 1_000_000;
        log.records.push(depth);
        let mut att = rec(
            "/vbs/attitude",
            s.t,
            serde_json::json!({"time_boot_ms": ms, "roll_rad": 0.0, "pitch_rad": s.y[THETA] + sigma[1] * noise.gauss(), "yaw_rad": 0.0, "pitch_rate_rad_s": s.y[Q]}),
        );
        att.publish_time = ms * 1_000_000;
        log.records.push(att);
        let i = s.out.current[0] + s.out.current[1] + sigma[2] * noise.gauss();
        log.records.push(rec(
            "/vbs/pump",
            s.t,
            serde_json::json!({"current_a": i, "voltage_v": 11.1}),
        ));
        log.records.push(echo(s.t, &s.inputs));
        while let Some(c) = changes.next_if(|c| c.t == s.t) {
            log.records.push(echo(c.t, &c.inputs));
        }
    }
    log
}

/// The demo platform with "true" values off the file's by a few to 20 %.
fn truth() -> Params {
    let mut p = Params::demo_platform().unwrap();
    for (k, v) in [
        ("actuator.nozzle_efficiency", 0.12),
        ("vehicle.enclosure.buoyancy", 10.45),
        ("vehicle.enclosure.x", 0.335),
        ("actuator.motor_torque_constant", 0.0100),
        ("actuator.motor_resistance", 0.40),
        ("actuator.pump_displacement", 1.1e-7),
    ] {
        p.set(k, v).unwrap();
    }
    p.validate().unwrap();
    p
}

fn neutral_fill(p: &Params) -> f64 {
    let v = Vehicle::from_params(p).unwrap();
    v.body.neutral_water_volume() / (2.0 * v.act.tank_volume)
}

/// Fit options for a log that starts at rest: both tanks at the neutral fill of the
/// parameters tried (the log does not carry the fills).
fn at_rest() -> FitOptions {
    FitOptions {
        initial_fill: InitialFill::Neutral,
        ..FitOptions::default()
    }
}

#[test]
fn noise_free_logs_give_the_parameters_back_to_0_1_percent() {
    let truth = truth();
    let base = Params::demo_platform().unwrap();
    let plan = plan(neutral_fill(&truth));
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
    let plan = plan(neutral_fill(&truth));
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
    let mut plan = plan(neutral_fill(&truth));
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
    let plan = plan(neutral_fill(&truth));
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
