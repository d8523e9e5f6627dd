//! The vehicle of docs/model.md §7 in motion: energy, dissipation, tolerance convergence, both
//! topologies, and the thesis' claims for Fig. 14 (docs/model.md §9) — checked, not forced.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a failed unwrap is a failed test

use vbs_model::actuator::EventKind;
use vbs_model::maneuver::{
    Change, Inputs, Plan, Q, RunResult, Start, Stepper, THETA, U, Vehicle, W, Z, run,
};
use vbs_model::ode::Options;
use vbs_model::params::{Params, Tank};
use vbs_model::scenario::Scenario;

fn notional() -> Params {
    Params::notional().unwrap()
}

fn maneuver(name: &str, rtol: f64, duration: Option<f64>) -> RunResult {
    let p = notional();
    let mut s = Scenario::named(&p, name).unwrap();
    if let Some(d) = duration {
        s = s.with_duration(d).unwrap();
    }
    run(
        Vehicle::from_params(&p).unwrap(),
        &s.plan,
        Options::with_rtol(rtol),
        Some(0.5),
        |_| {},
    )
    .unwrap()
}

fn event_time(r: &RunResult, kind: EventKind, tank: Tank) -> Option<f64> {
    r.events
        .iter()
        .find(|e| e.kind == kind && e.tank == Some(tank))
        .map(|e| e.t)
}

/// A free glide with no actuation from a disturbed state: fills 0.5 / 0.3 (neutral in total,
/// pitched), and initial velocities.
fn glide(damping: bool) -> (Vehicle, Vec<(f64, f64, f64)>) {
    let p = notional();
    let mut v = Vehicle::from_params(&p).unwrap();
    v.body.damping = damping;
    let plan = Plan {
        start: Start {
            depth: 40.0,
            pitch: Some(0.3),
            fill: [0.5, 0.3],
        },
        initial: Inputs::default(),
        changes: vec![],
        duration: 60.0,
    };
    // Start moving: run() starts at rest, so give the velocities through a custom start.
    let mut y = v.rest_state(40.0, 0.3, [0.5, 0.3]);
    y[U] = 0.3;
    y[W] = -0.1;
    y[Q] = 0.4;
    let mut st = Stepper::start(v.clone(), 0.0, y, Options::with_rtol(1e-11)).unwrap();
    let y = st.state_at(0.0);
    let mut out = Vec::new();
    let energy = |sys: &Vehicle, y: &vbs_model::ode::Vector<14>| {
        let vw = [y[8], y[11]];
        let nu = [y[U], y[W], y[Q]];
        (
            sys.body.kinetic_energy(vw, nu),
            sys.body.potential_energy(vw, y[Z], y[THETA]),
        )
    };
    let mut grid = vbs_model::sim::Grid::new(0.25);
    let (t0, u0) = energy(&st.system, &y);
    out.push((0.0, t0, u0));
    st.advance(plan.duration, |integ, s| {
        grid.take_until(integ.t(), |t| {
            let (k, u) = energy(s, &integ.interpolate(t));
            out.push((t, k, u));
        });
    })
    .unwrap();
    let sys = st.system;
    assert!(
        sys.events.is_empty(),
        "no events in a free glide: {:?}",
        sys.events
    );
    (sys, out)
}

#[test]
fn mechanical_energy_is_conserved_without_damping() {
    let (_, e) = glide(false);
    let total0 = e[0].1 + e[0].2;
    let t_max = e.iter().map(|x| x.1).fold(0.0, f64::max);
    let drift = e
        .iter()
        .map(|x| (x.1 + x.2 - total0).abs())
        .fold(0.0, f64::max);
    // Relative to the largest kinetic energy of the glide (the potential's zero is arbitrary).
    assert!(drift / t_max < 1e-8, "drift {drift:e} J of {t_max:e} J");
    // And energy really moves between the two forms.
    let t_min = e.iter().map(|x| x.1).fold(f64::INFINITY, f64::min);
    assert!(t_min < 0.8 * t_max, "kinetic {t_min} … {t_max}");
}

#[test]
fn damping_only_ever_removes_energy() {
    let (_, e) = glide(true);
    for w in e.windows(2) {
        let (a, b) = (w[0].1 + w[0].2, w[1].1 + w[1].2);
        assert!(
            b <= a + 1e-12 * a.abs().max(1.0),
            "energy rose at t = {}: {a} → {b}",
            w[1].0
        );
    }
    let (first, last) = (e[0].1 + e[0].2, e.last().unwrap().1 + e.last().unwrap().2);
    assert!(last < first);
}

#[test]
fn maneuver_1_pitch_only() {
    // Thesis: the fore tank ends at its stall limit (0.8), the aft tank empty, the vehicle
    // neutral with near-zero heave velocity. docs/model.md §9 (an independent implementation):
    // the aft tank empties (≈ 16 s) before the fore pump stalls (cut ≈ 29 s), so the vehicle
    // is light for a while and rises about 3 m tail-first at about −74°.
    let r = maneuver("pitch", 1e-8, None);
    let empty = event_time(&r, EventKind::Empty, Tank::Aft).unwrap();
    let cut = event_time(&r, EventKind::VoltageCut, Tank::Fore).unwrap();
    assert!((empty - 16.0).abs() < 0.5, "aft empty at {empty} s");
    assert!((cut - 29.0).abs() < 0.5, "fore cut at {cut} s");
    let last = &r.last;
    assert!(
        (last.out.fill[0] - 0.8).abs() < 0.01,
        "fore {}",
        last.out.fill[0]
    );
    assert_eq!(last.out.fill[1], 0.0);
    let pitch = last.y[THETA].to_degrees();
    assert!((pitch - -74.0).abs() < 1.0, "nose-down pitch {pitch}°");
    let rise = 5.0
        - r.samples
            .iter()
            .map(|s| s.y[Z])
            .fold(f64::INFINITY, f64::min);
    assert!((rise - 3.0).abs() < 0.5, "rises {rise} m");
    // Near-zero heave at 60 s (−0.0074 m/s found) but not yet terminal. The claim "neutrally
    // buoyant at steady state" holds only nearly: the fore pump stalls at 0.8015 (its stall
    // limit at about 4 m depth), 0.4 ml heavy, so the vehicle then sinks nose first at a
    // terminal 0.0586 m/s (reached after about 200 s).
    assert!(
        last.out.heave_velocity.abs() < 0.02,
        "heave {}",
        last.out.heave_velocity
    );
    let long = maneuver("pitch", 1e-8, Some(300.0));
    let at = |t: f64| {
        long.samples
            .iter()
            .find(|s| s.t >= t)
            .unwrap()
            .out
            .heave_velocity
    };
    let (h250, h300) = (at(250.0), at(300.0));
    assert!(
        ((h300 - h250) / h300).abs() < 1e-3,
        "terminal: {h250} → {h300}"
    );
    assert!((h300 - 0.0586).abs() < 0.001, "terminal heave {h300}");
}

#[test]
fn maneuver_3_fills_both_tanks_at_equal_rates_and_descends_level() {
    let r = maneuver("depth", 1e-8, None);
    let worst = r
        .samples
        .iter()
        .map(|s| (s.out.fill[0] - s.out.fill[1]).abs())
        .fold(0.0, f64::max);
    assert!(worst < 2e-3, "fills differ by up to {worst}");
    assert!(
        r.last.y[THETA].to_degrees().abs() < 1.0,
        "small steady pitch"
    );
    assert!(r.last.y[Z] > 15.0, "descends");
}

#[test]
fn maneuvers_2_and_3_reach_terminal_velocity_and_2_uses_less_energy() {
    let r2 = maneuver("pitch_depth", 1e-8, None);
    let r3 = maneuver("depth", 1e-8, None);
    for r in [&r2, &r3] {
        // Terminal: the heave velocity changes by under 2 % over the last 10 s.
        let at = |t: f64| {
            r.samples
                .iter()
                .find(|s| s.t >= t)
                .unwrap()
                .out
                .heave_velocity
        };
        let (a, b) = (at(50.0), at(60.0));
        assert!(((b - a) / b).abs() < 0.02, "heave {a} → {b}");
    }
    // docs/model.md §9: in 2 the pump never stalls within 60 s (descending raises its limit).
    assert!(event_time(&r2, EventKind::Stall, Tank::Fore).is_none());
    assert!(
        r2.last.out.energy < r3.last.out.energy,
        "2 uses less energy"
    );
    // The thesis says 2 heaves faster than 3. With docs/model.md §10's parameters it does not:
    // 0.227 against 0.236 m/s (the added-mass moment keeps 2 near −11°, not streamlined).
    let (h2, h3) = (r2.last.out.heave_velocity, r3.last.out.heave_velocity);
    assert!(
        (h2 - 0.227).abs() < 0.002 && (h3 - 0.236).abs() < 0.002,
        "{h2} {h3}"
    );
    assert!(h2 < h3, "the thesis' claim does not hold here: {h2} < {h3}");
    assert!((r2.last.y[THETA].to_degrees() - -11.0).abs() < 1.0);
}

#[test]
fn tolerance_convergence_of_the_maneuvers() {
    for name in ["pitch", "pitch_depth", "depth"] {
        let a = maneuver(name, 1e-8, None);
        let b = maneuver(name, 1e-10, None);
        for (sa, sb) in a.samples.iter().zip(&b.samples) {
            assert_eq!(sa.t, sb.t);
            let dz = (sa.y[Z] - sb.y[Z]).abs();
            let dth = (sa.y[THETA] - sb.y[THETA]).abs();
            assert!(
                dz < 1e-6 * sb.y[Z].abs().max(1.0),
                "{name} t {}: depth {dz:e}",
                sa.t
            );
            assert!(
                dth < 1e-6 * sb.y[THETA].abs().max(1.0),
                "{name} t {}: pitch {dth:e}",
                sa.t
            );
        }
    }
}

#[test]
fn shared_pump_feeds_only_the_selected_tank() {
    let p = Params::demo_platform().unwrap();
    let v = Vehicle::from_params(&p).unwrap();
    let mut first = Inputs {
        voltage: [11.1, 0.0],
        selector: Tank::Fore,
        ..Inputs::default()
    };
    first.cut_at_stall = [false, false];
    let second = Inputs {
        selector: Tank::Aft,
        ..first
    };
    let plan = Plan {
        start: Start {
            depth: 1.0,
            pitch: None,
            fill: [0.3, 0.3],
        },
        initial: first,
        changes: vec![Change {
            t: 5.0,
            inputs: second,
        }],
        duration: 10.0,
    };
    let r = run(v, &plan, Options::with_rtol(1e-8), Some(0.5), |_| {}).unwrap();
    let at = |t: f64| r.samples.iter().find(|s| s.t >= t).unwrap();
    let (s0, s5, s10) = (at(0.0), at(5.0), at(10.0));
    assert!(s5.out.fill[0] > s0.out.fill[0] + 0.05, "fore filled first");
    assert!(
        (s5.out.fill[1] - s0.out.fill[1]).abs() < 1e-12,
        "aft untouched while fore is fed"
    );
    assert!(
        (s10.out.fill[0] - s5.out.fill[0]).abs() < 1e-12,
        "fore untouched while aft is fed"
    );
    assert!(s10.out.fill[1] > s5.out.fill[1] + 0.05);
    // The pump's current is attributed to the tank it feeds.
    assert!(at(2.0).out.current[0] > 0.0 && at(2.0).out.current[1] == 0.0);
    assert!(at(8.0).out.current[1] > 0.0 && at(8.0).out.current[0] == 0.0);
}

/// A held rotor re-checked at an input change is no event: through the identification
/// maneuver (vents opened and closed while the pump rests) each pump's `pump_start` and
/// `pump_stop` alternate, starting with a start. (Round-off used to leave a held rotor at
/// 1e-87 rad/s, release it silently at a vent change and stop it again at once.)
#[test]
fn pump_starts_and_stops_alternate_through_vent_changes() {
    let p = Params::demo_platform().unwrap();
    let s = Scenario::parse(
        include_str!("../../data/identification_scenario.toml"),
        "identification_scenario.toml",
        &p,
    )
    .unwrap();
    let r = run(
        Vehicle::from_params(&p).unwrap(),
        &s.plan,
        Options::with_rtol(1e-8),
        None,
        |_| {},
    )
    .unwrap();
    // One pump (shared): its events are attributed to the tank it feeds; take them all.
    let mut running = false;
    let mut n = 0;
    for e in &r.events {
        match e.kind {
            EventKind::PumpStart => {
                assert!(!running, "pump_start at {} while running", e.t);
                running = true;
                n += 1;
            }
            EventKind::PumpStop => {
                assert!(
                    running,
                    "pump_stop at {} without a start: {:?}",
                    e.t, r.events
                );
                running = false;
            }
            _ => {}
        }
    }
    assert!(n >= 5, "the maneuver runs the pump several times: {n}");
}
