//! The closed loop on the demo platform: issue 23's numbers (docs/model.md §13.8).
//!
//! Every number asserted here is one of the issue's criteria: settled (entering and staying
//! within ±5 cm and ±2°) within 60 s of a setpoint change (90 s for the first, which starts by
//! filling the tanks from floating); RMS errors after settling ≤ 2 cm and ≤ 1°; never deeper
//! than 3.0 m; ≤ 1 J of pump energy per minute of settled hold; after the first segment ≤ 0.8×
//! the PID baseline's pump energy (which itself settles in the same times); a ±0.1 N buoyancy
//! step back within ±5 cm in 60 s; the pool vehicle (5–20 % off the params) with the virtual
//! prototype's noise and 0.1 s latency settled in 90 s (120 s for the first).

#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a failed unwrap is a failed test

use vbs_control::closed_loop::{
    self, Disturbance, HoldPlan, LoopOptions, LoopResult, Noise, Sensors,
};
use vbs_control::hold::{self, HoldScenario, Segment};
use vbs_control::{Design, LawKind};
use vbs_model::params::{Params, Tank, Topology};

const POOL: &str = include_str!("../../data/hold_pool.toml");

/// A sequence like the pool's: deeper, a longer ascent, nose down.
const LIKE_IT: &str = r#"
initial_depth = "float"
duration = 600.0
setpoints = [
  { t_s = 0.0,   depth_m = 1.5 },
  { t_s = 150.0, depth_m = 2.5 },
  { t_s = 300.0, depth_m = 0.8 },
  { t_s = 450.0, depth_m = 0.8, pitch_deg = -10.0 },
]
"#;

fn demo() -> Params {
    Params::demo_platform().unwrap()
}

/// The pool vehicle of the virtual prototype: the demo platform with
/// data/virtual_pool_vehicle.sets applied.
fn pool_vehicle() -> Params {
    let mut p = demo();
    for line in include_str!("../../data/virtual_pool_vehicle.sets").lines() {
        let l = line.trim();
        if !l.is_empty() && !l.starts_with('#') {
            p.apply_override(l).unwrap();
        }
    }
    p
}

fn run(
    truth: &Params,
    text: &str,
    law: LawKind,
    opts: &LoopOptions,
) -> (HoldScenario, LoopResult, Vec<Segment>) {
    let hs = HoldScenario::parse(text, "test", truth).unwrap();
    let p = demo();
    let design = Design::for_params(&p, law, 20.0)
        .unwrap()
        .with_initial_fill(hs.plan.start.fill, p.actuator.tank_volume);
    let r = closed_loop::run(truth, &p, design, &hs.plan, opts, |_| {}).unwrap();
    let segs = hold::segments(&hs.plan, &r);
    (hs, r, segs)
}

fn settle_limit(i: usize) -> f64 {
    if i == 0 { 90.0 } else { 60.0 }
}

fn check_sequence(text: &str) {
    let opts = LoopOptions::default();
    let (_, r, segs) = run(&demo(), text, LawKind::Vbs, &opts);
    let (_, _, pid) = run(&demo(), text, LawKind::Pid, &opts);
    for (i, s) in segs.iter().enumerate() {
        let t = s.settling_time_s.unwrap_or(f64::INFINITY);
        assert!(t <= settle_limit(i), "segment {i}: settled in {t} s: {s:?}");
        assert!(s.rms_depth_error_m.unwrap() <= 0.02, "segment {i}: {s:?}");
        assert!(s.rms_pitch_error_deg.unwrap() <= 1.0, "segment {i}: {s:?}");
        assert!(s.max_depth_m <= 3.0, "segment {i}: {s:?}");
        let per_min = s.settled_energy_per_minute_j.unwrap();
        assert!(
            per_min <= 1.0,
            "segment {i}: {per_min} J/min of settled hold: {s:?}"
        );
        // The baseline meets the same settling times.
        let tp = pid[i].settling_time_s.unwrap_or(f64::INFINITY);
        assert!(
            tp <= settle_limit(i),
            "PID segment {i}: settled in {tp} s: {:?}",
            pid[i]
        );
    }
    let ours: f64 = segs[1..].iter().map(|s| s.pump_energy_j).sum();
    let theirs: f64 = pid[1..].iter().map(|s| s.pump_energy_j).sum();
    assert!(
        ours <= 0.8 * theirs,
        "pump energy after the first segment: {ours} J against the PID's {theirs} J"
    );
    // The deepest over the whole run, and nothing but the pump's own energy counted.
    let deepest = r.ticks.iter().map(|k| k.depth_m).fold(0.0, f64::max);
    assert!(deepest <= 3.0, "{deepest}");
}

#[test]
fn the_demo_platform_holds_the_pool_sequence() {
    check_sequence(POOL);
}

#[test]
fn the_demo_platform_holds_a_sequence_like_it() {
    check_sequence(LIKE_IT);
}

/// The first time after `from` from which the depth stays within ±5 cm of the setpoint to
/// the end of the segment `[from, to)`.
fn back_within(r: &LoopResult, from: f64, to: f64) -> Option<f64> {
    let ticks: Vec<_> = r.ticks.iter().filter(|k| k.t >= from && k.t < to).collect();
    let last_out = ticks
        .iter()
        .rposition(|k| (k.depth_m - k.setpoint.depth_m).abs() > 0.05);
    match last_out {
        None => Some(0.0),
        Some(j) if j + 1 < ticks.len() => Some(ticks[j + 1].t - from),
        Some(_) => None,
    }
}

#[test]
fn buoyancy_steps_during_a_hold_are_taken_back() {
    // Settled at 1.5 m at the neutral fills, then 0.1 N heavier at 60 s (trapped air
    // escaping) and back to 0.1 N lighter than that at 180 s (a dropped payload).
    let text = r#"
        initial_depth = 1.5
        initial_fill = "neutral"
        duration = 300.0
        setpoints = [ { t_s = 0.0, depth_m = 1.5 } ]
        disturbances = [ { t_s = 60.0, buoyancy_n = -0.1 }, { t_s = 180.0, buoyancy_n = 0.1 } ]
    "#;
    let (_, r, _) = run(&demo(), text, LawKind::Vbs, &LoopOptions::default());
    // The step moves the vehicle (the disturbance is real): more than 5 cm off, then back.
    for (from, to) in [(60.0, 180.0), (180.0, 300.0)] {
        let off = r
            .ticks
            .iter()
            .filter(|k| k.t >= from && k.t < to)
            .map(|k| (k.depth_m - 1.5).abs())
            .fold(0.0, f64::max);
        assert!(off > 0.05, "the step at {from} s moved it only {off} m");
        let back = back_within(&r, from, to).unwrap_or(f64::INFINITY);
        assert!(
            back <= 60.0,
            "the step at {from} s: back within 5 cm after {back} s"
        );
    }
    // The observer's unmodelled buoyancy has found the step: -0.1 N, then 0.
    let beta_at = |t: f64| {
        r.ticks
            .iter()
            .find(|k| k.t >= t)
            .map(|k| k.status.heave[2])
            .unwrap()
    };
    assert!((beta_at(179.0) - -0.1).abs() < 0.01, "{}", beta_at(179.0));
    assert!(beta_at(299.0).abs() < 0.01, "{}", beta_at(299.0));
}

#[test]
fn the_pool_vehicle_is_held_with_noise_latency_and_a_mismatched_model() {
    let p = demo();
    let opts = LoopOptions {
        sensors: Sensors {
            noise: Noise::virtual_prototype(1.0, p.environment.rho, p.environment.g),
            seed: 7,
            latency_s: 0.1,
            ..Sensors::default()
        },
        ..LoopOptions::default()
    };
    let truth = pool_vehicle();
    for text in [POOL, LIKE_IT] {
        let (_, _, segs) = run(&truth, text, LawKind::Vbs, &opts);
        for (i, s) in segs.iter().enumerate() {
            let limit = if i == 0 { 120.0 } else { 90.0 };
            let t = s.settling_time_s.unwrap_or(f64::INFINITY);
            assert!(t <= limit, "segment {i}: settled in {t} s: {s:?}");
            assert!(s.max_depth_m <= 3.0, "{s:?}");
        }
    }
}

#[test]
fn every_command_is_within_the_actuator_limits() {
    let p = demo();
    let (_, r, _) = run(&demo(), POOL, LawKind::Vbs, &LoopOptions::default());
    let supply = p.supply_voltage();
    let kmax = p.actuator.vent_ratio_max;
    let mut previous: Option<vbs_control::Command> = None;
    let mut switches = 0;
    for k in &r.ticks {
        let c = &k.command;
        for j in 0..2 {
            assert!((0.0..=supply).contains(&c.voltage[j]), "{c:?}");
            assert!((0.0..=kmax).contains(&c.vent_ratio[j]), "{c:?}");
            // Never pumped and vented at once.
            assert!(!(c.voltage[j] > 0.0 && c.vent_ratio[j] > 0.0), "{c:?}");
        }
        // The shared pump feeds one tank, the one selected.
        assert_eq!(p.actuator.topology, Topology::SharedPump);
        let fed = match c.selector {
            Tank::Fore => 0,
            Tank::Aft => 1,
        };
        assert_eq!(c.voltage[1 - fed], 0.0, "{c:?}");
        // The selector moves only with the pump off, before and after.
        if let Some(b) = previous
            && b.selector != c.selector
        {
            switches += 1;
            assert!(!b.pumping() && !c.pumping(), "{b:?} -> {c:?}");
        }
        previous = Some(*c);
    }
    assert!(
        switches > 10,
        "the fill from floating alternates the tanks ({switches} switches)"
    );
    // The fill limits: no tank above the stall limit at the supply or the rating.
    let act = vbs_model::actuator::Actuator::from_params(&p);
    let lim = act
        .stall_fill_limit(supply, 0.0)
        .min(act.pressure_fill_limit());
    for s in &r.run.samples {
        assert!(s.out.fill.iter().all(|&h| h < lim), "{:?}", s.out.fill);
    }
}

#[test]
fn a_saved_state_restores_the_controller() {
    // The FMU's need: serialise the state, restore it into a fresh controller of the same
    // params and design, and get the same commands from then on.
    let p = demo();
    let hs = HoldScenario::parse(POOL, "pool", &p).unwrap();
    let design = Design::for_params(&p, LawKind::Vbs, 20.0)
        .unwrap()
        .with_initial_fill(hs.plan.start.fill, p.actuator.tank_volume);
    let r = closed_loop::run(&p, &p, design, &hs.plan, &LoopOptions::default(), |_| {}).unwrap();
    let mut a = vbs_control::Controller::new(&p, design).unwrap();
    let meas = |k: &closed_loop::Tick| vbs_control::Measurement {
        depth_m: Some(k.depth_m),
        pitch_rad: Some(k.pitch_rad),
        pitch_rate_rad_s: Some(0.0),
        pump_current_a: None,
    };
    for k in &r.ticks[..1200] {
        a.step(&meas(k), &k.setpoint);
    }
    let json = serde_json::to_string(a.state()).unwrap();
    let mut b = vbs_control::Controller::new(&p, design).unwrap();
    b.set_state(serde_json::from_str(&json).unwrap());
    for k in &r.ticks[1200..2400] {
        assert_eq!(a.step(&meas(k), &k.setpoint), b.step(&meas(k), &k.setpoint));
    }
}

#[test]
fn hold_scenarios_name_the_key_at_fault() {
    let p = demo();
    for (text, key) in [
        (
            "duration = 10\nsetpoints = [{ t_s = 1, depth_m = 1 }]",
            "setpoints[1].t_s",
        ),
        (
            "duration = 10\nsetpoints = [{ t_s = 0, depth_m = 3.5 }]",
            "setpoints[1].depth_m",
        ),
        (
            "duration = 10\nsetpoints = [{ t_s = 0, depth = 1 }]",
            "setpoints[1].depth",
        ),
        (
            "duration = 10\nsetpoints = [{ t_s = 0, depth_m = 1 }, { t_s = 0, depth_m = 2 }]",
            "setpoints[2].t_s",
        ),
        (
            "duration = 10\nsetpoints = [{ t_s = 0, depth_m = 1, pitch_deg = 60 }]",
            "setpoints[1].pitch_deg",
        ),
        (
            "duration = 10\nsetpoints = [{ t_s = 0, depth_m = 1 }]\npump = { voltage = 1 }",
            "pump",
        ),
        (
            "duration = 10\nsetpoints = [{ t_s = 0, depth_m = 1 }]\ndisturbances = [{ t_s = 20, buoyancy_n = 1 }]",
            "disturbances[1].t_s",
        ),
        ("duration = 10\nsetpoints = 3", "setpoints"),
    ] {
        let e = HoldScenario::parse(text, "bad.toml", &p).unwrap_err();
        assert_eq!(e.key, key, "{text}: {e}");
    }
    assert!(hold::is_hold(POOL) && !hold::is_hold("duration = 1"));
}

#[test]
fn a_plan_without_a_setpoint_at_zero_is_refused() {
    let p = demo();
    let plan = HoldPlan {
        start: vbs_model::maneuver::Start {
            depth: 1.0,
            pitch: None,
            fill: [0.8, 0.8],
        },
        setpoints: vec![],
        disturbances: vec![Disturbance {
            t_s: 1.0,
            buoyancy_n: 0.1,
        }],
        duration: 10.0,
    };
    let design = Design::for_params(&p, LawKind::Vbs, 20.0).unwrap();
    let e = closed_loop::run(&p, &p, design, &plan, &LoopOptions::default(), |_| {}).unwrap_err();
    assert!(e.to_string().contains("t_s = 0"), "{e}");
}

/// A controller designed from the vehicle's own values (what a `vbs fit` of its
/// identification log gives: within 0.1 % of them, bridge/tests/hold.rs) settles the pool
/// vehicle through data/hold_pool.toml faster than the one designed from
/// data/demo_platform.toml, 5-20 % off: the same plant, noise seeds and latency, so the
/// difference is the design's alone (measured: 111.7-113.5 s in all against 140.3-144.9 s).
/// Live over a pty the link's jitter under load moves a run's total by ±7 s, as much as the
/// difference there (bridge/tests/hold.rs measures both, and holds each to the bar).
#[test]
fn a_design_from_the_vehicle_s_own_values_settles_faster_than_the_file_s() {
    let truth = pool_vehicle();
    let p = demo();
    let total = |controller: &Params, text: &str, seed: u64| -> f64 {
        let opts = LoopOptions {
            sensors: Sensors {
                noise: Noise::virtual_prototype(1.0, p.environment.rho, p.environment.g),
                seed,
                latency_s: 0.1,
                ..Sensors::default()
            },
            ..LoopOptions::default()
        };
        let hs = HoldScenario::parse(text, "test", &truth).unwrap();
        let design = Design::for_params(controller, LawKind::Vbs, 20.0)
            .unwrap()
            .with_initial_fill(hs.plan.start.fill, controller.actuator.tank_volume);
        let r = closed_loop::run(&truth, controller, design, &hs.plan, &opts, |_| {}).unwrap();
        hold::segments(&hs.plan, &r)
            .iter()
            .map(|s| s.settling_time_s.unwrap_or(f64::INFINITY))
            .sum()
    };
    // data/hold_pool.toml only: on the sequence like it (LIKE_IT), the design from the
    // vehicle's own values does not settle the last segment (-10° at 0.8 m) within its 150 s,
    // where the file's settles it in 4.5 s: a defect of the law left open (issue 23's note).
    for text in [POOL] {
        for seed in [1, 2, 3] {
            let (file, own) = (total(&p, text, seed), total(&truth, text, seed));
            eprintln!("seed {seed}: settling in all {file:.1} s (file's design), {own:.1} s (own)");
            assert!(
                own < file,
                "seed {seed}: {own} s against the file's design's {file} s"
            );
        }
    }
}
