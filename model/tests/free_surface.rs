//! The free surface: the vehicle floats, dives from the surface and surfaces again.
//!
//! Checked: a run started at the floating equilibrium stays there; a run that crosses the
//! surface converges with the tolerance (rtol 1e-8 against 1e-11); the energy of a bobbing
//! float is conserved without damping and never rises with it; `surface` events are reported
//! where the CB's depth changes sign, and only there; the tanks above the surface see the
//! atmosphere.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a failed unwrap is a failed test

use vbs_model::actuator::EventKind;
use vbs_model::maneuver::{
    Change, Inputs, Plan, Q, RunResult, Start, Stepper, THETA, U, VOLUME0, Vehicle, W, Z, run,
};
use vbs_model::ode::{Options, Vector};
use vbs_model::params::{Params, Tank};

fn demo() -> (Params, Vehicle) {
    let p = Params::demo_platform().unwrap();
    let v = Vehicle::from_params(&p).unwrap();
    (p, v)
}

fn simulate(v: &Vehicle, plan: &Plan, rtol: f64, dt: f64) -> RunResult {
    run(v.clone(), plan, Options::with_rtol(rtol), Some(dt), |_| {}).unwrap()
}

#[test]
fn a_float_left_alone_stays_where_it_floats() {
    let (_, v) = demo();
    let start = v.floating_start([0.6, 0.2]).unwrap();
    let plan = Plan {
        start,
        initial: Inputs::default(),
        changes: vec![],
        duration: 60.0,
    };
    let r = simulate(&v, &plan, 1e-10, 1.0);
    for s in &r.samples {
        assert!(
            (s.y[Z] - start.depth).abs() < 1e-9,
            "t {}: Z {} vs {}",
            s.t,
            s.y[Z],
            start.depth
        );
        assert!(
            (s.y[THETA] - start.pitch.unwrap()).abs() < 1e-8,
            "t {}",
            s.t
        );
    }
    assert!(r.events.is_empty(), "{:?}", r.events);
}

/// The pool vehicle light (both tanks at 0.2, 2 N light) from 0.5 m: it rises, breaks the
/// surface, bobs and settles afloat; then the pump fills the fore tank, then the aft one, and
/// it dives.
fn surfacing_and_diving() -> Plan {
    let fore = Inputs {
        voltage: [11.1, 0.0],
        selector: Tank::Fore,
        ..Inputs::default()
    };
    let aft = Inputs {
        selector: Tank::Aft,
        ..fore
    };
    Plan {
        start: Start {
            depth: 0.5,
            pitch: None,
            fill: [0.2, 0.2],
        },
        initial: Inputs::default(),
        changes: vec![
            Change {
                t: 10.0,
                inputs: fore,
            },
            Change {
                t: 25.0,
                inputs: aft,
            },
            Change {
                t: 45.0,
                inputs: Inputs::default(),
            },
        ],
        duration: 60.0,
    }
}

#[test]
fn a_run_across_the_surface_converges_with_the_tolerance() {
    let (_, v) = demo();
    let plan = surfacing_and_diving();
    let coarse = simulate(&v, &plan, 1e-8, 0.05);
    let fine = simulate(&v, &plan, 1e-11, 0.05);
    assert_eq!(coarse.samples.len(), fine.samples.len());
    let surfaced = coarse.samples.iter().filter(|s| s.y[Z] < 0.0).count();
    assert!(surfaced > 0, "the run must reach above the surface");
    let dived = coarse.samples.iter().any(|s| s.t > 40.0 && s.y[Z] > 0.3);
    assert!(dived, "and dive again");
    let mut worst = (0.0f64, 0.0f64);
    for (a, b) in coarse.samples.iter().zip(&fine.samples) {
        worst.0 = worst.0.max((a.y[Z] - b.y[Z]).abs());
        worst.1 = worst.1.max((a.y[THETA] - b.y[THETA]).abs());
    }
    // The submerged maneuvers agree to 1e-6 m and rad at rtol 1e-8 (vehicle_maneuvers.rs);
    // across the surface the same bound holds.
    assert!(
        worst.0 < 1e-6 && worst.1 < 1e-6,
        "worst |ΔZ|, |Δθ| = {worst:?}"
    );
    let kinds = |r: &RunResult| -> Vec<EventKind> { r.events.iter().map(|e| e.kind).collect() };
    assert_eq!(kinds(&coarse), kinds(&fine));
}

#[test]
fn surface_events_are_where_the_cb_crosses_zero_and_only_there() {
    let (_, v) = demo();
    let plan = surfacing_and_diving();
    let r = simulate(&v, &plan, 1e-10, 0.001);
    let events: Vec<f64> = r
        .events
        .iter()
        .filter(|e| e.kind == EventKind::Surface)
        .map(|e| e.t)
        .collect();
    assert!(events.len() >= 2, "out and back in: {:?}", r.events);
    assert!(
        r.events
            .iter()
            .all(|e| e.kind != EventKind::Surface || e.tank.is_none())
    );
    // Every sign change of Z between samples has an event within that interval, and no
    // event lies in an interval without one.
    let mut crossings = Vec::new();
    for w in r.samples.windows(2) {
        if (w[0].y[Z] < 0.0) != (w[1].y[Z] < 0.0) {
            crossings.push((w[0].t, w[1].t));
        }
    }
    assert_eq!(events.len(), crossings.len(), "{events:?} vs {crossings:?}");
    for (t, (a, b)) in events.iter().zip(&crossings) {
        assert!(
            *t >= *a - 1e-12 && *t <= *b + 1e-12,
            "event {t} outside [{a}, {b}]"
        );
    }
}

/// A float disturbed from its equilibrium (2 cm down, 3° nose up), with the demo vehicle's
/// body and no inputs; returns `(t, kinetic + potential)` every 10 ms and the largest
/// kinetic energy.
fn bobbing(damping: bool) -> (Vec<(f64, f64)>, f64) {
    let (_, mut v) = demo();
    v.body.damping = damping;
    // The neglected φ̇ M_A ν (the added mass taking part as the hull wets) moves energy in
    // and out of the water's share; without the added mass the restoring forces of the
    // free surface alone must conserve it.
    v.body.added_mass = false;
    let fill = [0.6, 0.2];
    let eq = v.floating_start(fill).unwrap();
    let y0 = v.rest_state(eq.depth + 0.02, eq.pitch.unwrap() + 3f64.to_radians(), fill);
    let mut st = Stepper::start(v, 0.0, y0, Options::with_rtol(1e-11)).unwrap();
    let energy = |v: &Vehicle, y: &Vector<14>| {
        let vw = [y[VOLUME0], y[VOLUME0 + 3]];
        (
            v.body.kinetic_energy(vw, [y[U], y[W], y[Q]]),
            v.body.potential_energy(vw, y[Z], y[THETA]),
        )
    };
    let mut grid = vbs_model::sim::Grid::new(0.01);
    let (k0, p0) = energy(&st.system, &st.state_at(0.0));
    let mut out = vec![(0.0, k0 + p0)];
    let mut k_max = k0;
    st.advance(60.0, |integ, s| {
        grid.take_until(integ.t(), |t| {
            let (k, p) = energy(s, &integ.interpolate(t));
            k_max = k_max.max(k);
            out.push((t, k + p));
        });
    })
    .unwrap();
    (out, k_max)
}

#[test]
fn a_bobbing_float_conserves_its_energy_without_damping() {
    let (e, k_max) = bobbing(false);
    let drift = e.iter().map(|x| (x.1 - e[0].1).abs()).fold(0.0, f64::max);
    assert!(
        k_max > 1e-4,
        "it must bob: largest kinetic energy {k_max} J"
    );
    assert!(drift < 1e-6 * k_max, "drift {drift:e} J of {k_max:e} J");
}

#[test]
fn with_damping_a_bobbing_float_only_loses_energy() {
    let (e, k_max) = bobbing(true);
    for w in e.windows(2) {
        assert!(
            w[1].1 <= w[0].1 + 1e-9 * k_max,
            "energy rose at t = {}: {} -> {}",
            w[1].0,
            w[0].1,
            w[1].1
        );
    }
    assert!(e.last().unwrap().1 < e[0].1 - 0.5 * k_max, "it settles");
}

/// With the added mass, the energy moves by the work of the neglected `φ̇ M_A ν` only:
/// `d/dt (½ νᵀ (M_RB + φ M_A) ν + U) = ½ φ̇ νᵀ M_A ν` without damping (the Coriolis terms do
/// no work), so kinetic plus potential energy less that work, integrated along the run, is
/// conserved.
#[test]
fn with_the_added_mass_the_energy_moves_by_the_neglected_terms_work_alone() {
    let (_, mut v) = demo();
    v.body.damping = false;
    let fill = [0.6, 0.2];
    let eq = v.floating_start(fill).unwrap();
    let y0 = v.rest_state(eq.depth + 0.02, eq.pitch.unwrap() + 3f64.to_radians(), fill);
    let mut st = Stepper::start(v, 0.0, y0, Options::with_rtol(1e-11)).unwrap();
    let b = st.system.body.clone();
    let a = [-b.added.x_udot, -b.added.z_wdot, -b.added.m_qdot];
    // Energy, and the neglected term's power ½ φ̇ νᵀ M_A ν, at a state.
    let at = |y: &Vector<14>| {
        let vw = [y[VOLUME0], y[VOLUME0 + 3]];
        let nu = [y[U], y[W], y[Q]];
        let phi = b.immersion(y[Z], y[THETA]).phi;
        let e = b.kinetic_energy_immersed(vw, phi, nu) + b.potential_energy(vw, y[Z], y[THETA]);
        let (s, c) = y[THETA].sin_cos();
        let [_, zdot, qdot] = vbs_model::vehicle::Body::kinematics(y[THETA], nu);
        let phi_dot: f64 = b
            .spheres
            .iter()
            .map(|sp| {
                let sn = sp.depth(y[Z], s, c) / sp.r;
                let zn_dot = zdot - (sp.x * c + sp.z * s) * qdot;
                sp.buoyancy * vbs_model::surface::immersed_fraction_slope(sn) * zn_dot / sp.r
            })
            .sum::<f64>()
            / b.buoyancy;
        let power =
            0.5 * phi_dot * (a[0] * nu[0] * nu[0] + a[1] * nu[1] * nu[1] + a[2] * nu[2] * nu[2]);
        (e, power, b.kinetic_energy_immersed(vw, phi, nu))
    };
    let dt = 1e-4;
    let mut grid = vbs_model::sim::Grid::new(dt);
    let (e0, p0, _) = at(&st.state_at(0.0));
    let (mut work, mut last_p) = (0.0, p0);
    let (mut drift, mut k_max, mut work_max) = (0.0f64, 0.0f64, 0.0f64);
    st.advance(60.0, |integ, _| {
        grid.take_until(integ.t(), |t| {
            let (e, p, k) = at(&integ.interpolate(t));
            work += 0.5 * dt * (p + last_p);
            last_p = p;
            k_max = k_max.max(k);
            work_max = work_max.max(work.abs());
            drift = drift.max((e - work - e0).abs());
        });
    })
    .unwrap();
    assert!(
        work_max > 0.01 * k_max,
        "the neglected term must matter here: {work_max:e} J of {k_max:e} J"
    );
    assert!(drift < 1e-6 * k_max, "drift {drift:e} J of {k_max:e} J");
}

#[test]
fn tanks_above_the_surface_see_the_atmosphere() {
    let (p, v) = demo();
    let plan = surfacing_and_diving();
    let r = simulate(&v, &plan, 1e-8, 0.05);
    let rho_g = p.environment.rho * p.environment.g;
    let mut above = 0;
    for s in &r.samples {
        for k in 0..2 {
            let z = s.out.tank_depth[k];
            let feed = v.actuator(k).feed(s.y[VOLUME0 + 3 * k], z);
            assert_eq!(feed.pz, p.environment.p_atm + rho_g * z.max(0.0));
            if z < 0.0 {
                above += 1;
                assert_eq!(feed.pz, p.environment.p_atm);
            }
        }
    }
    assert!(above > 0, "a tank must reach above the surface in this run");
}

/// The demo platform's pool maneuvers do what their descriptions say: the dive starts
/// floating, stays near level while the pump is switched between the tanks and then
/// descends level; the ascent pitches nose up, breaks the surface and ends afloat.
#[test]
fn the_pool_maneuvers_dive_from_and_surface_to_the_water_surface() {
    let (p, v) = demo();
    let dive = vbs_model::scenario::Scenario::named(&p, "dive").unwrap();
    assert!(dive.floating);
    let eq = v.floating_start([0.4, 0.4]).unwrap();
    assert_eq!(dive.plan.start, eq);
    let r = simulate(&v, &dive.plan, 1e-8, 0.1);
    let max_pitch = r
        .samples
        .iter()
        .map(|s| s.y[THETA].to_degrees().abs())
        .fold(0.0, f64::max);
    assert!(max_pitch < 10.0, "a nearly fixed pitch: up to {max_pitch}°");
    assert!(
        r.last.y[Z] > 2.0 && r.last.y[Z] < 3.35,
        "in the 3.35 m pool: {}",
        r.last.y[Z]
    );
    assert!(r.last.out.heave_velocity > 0.0, "still descending");
    let ascent = vbs_model::scenario::Scenario::named(&p, "ascent").unwrap();
    let r = simulate(&v, &ascent.plan, 1e-8, 0.1);
    let peak = r
        .samples
        .iter()
        .map(|s| s.y[THETA].to_degrees())
        .fold(f64::MIN, f64::max);
    assert!(peak > 20.0, "pitch-up: {peak}°");
    // Afloat at the end: at rest near its floating equilibrium with the fills it ended with.
    let end = v.floating_start(r.last.out.fill).unwrap();
    assert!(
        (r.last.y[Z] - end.depth).abs() < 0.02,
        "{} vs {}",
        r.last.y[Z],
        end.depth
    );
    assert!(r.last.y[Z] < 0.2 && r.last.y[Z] > -0.1);
}
