//! The floor (docs/model.md §7.9): the pool prototype rests on the 3.35 m pool's floor.
//!
//! Checked: at rest on the floor the normal force is the excess weight, the penetration at
//! most a millimetre, the pitch the moment balance's (on both corners and on one), each
//! against an independent solution of the statics; it lifts off when it becomes light, at the
//! time the vent flow of eqs. 4–5 makes it neutral plus the damper's lag; a touchdown at the
//! terminal velocity neither bounces nor chatters; the contact's spring conserves energy and
//! its damper only takes it out, by exactly `∫ c δ̇² dt`; the rest is held with large steps;
//! open water (no floor, or one never touched) is the model as it was, bit for bit; a start
//! in the floor is refused naming the deepest allowed.
#![allow(clippy::unwrap_used, clippy::expect_used)] // tests: a failed unwrap is a failed test

use vbs_model::actuator::EventKind;
use vbs_model::maneuver::{
    Change, Inputs, Plan, Q, RunResult, STATES, Start, Stepper, THETA, U, VOLUME0, Vehicle, W, Z,
    run,
};
use vbs_model::ode::{Options, Vector};
use vbs_model::params::Params;
use vbs_model::scenario::Scenario;
use vbs_model::vehicle::{FLOOR_PENETRATION_M, Floor};

fn demo() -> (Params, Vehicle) {
    let p = Params::demo_platform().unwrap();
    let v = Vehicle::from_params(&p).unwrap();
    (p, v)
}

fn floor(v: &Vehicle) -> Floor {
    v.body.floor.expect("the demo platform has a floor")
}

/// At rest at fills `fill`, at the static pitch, the lowest corner `clearance` above the floor.
fn above_the_floor(v: &Vehicle, fill: [f64; 2], clearance: f64) -> Start {
    let mut start = Start {
        depth: 0.0,
        pitch: None,
        fill,
    };
    let c = v.floor_clearance(&start).unwrap();
    start.depth = c - clearance;
    start
}

/// The state after `t` s from `start` with no inputs, and the run.
fn settle(v: &Vehicle, start: Start, t: f64) -> RunResult {
    let plan = Plan {
        start,
        initial: Inputs::default(),
        changes: vec![],
        duration: t,
    };
    run(
        v.clone(),
        &plan,
        Options::with_rtol(1e-10),
        Some(0.01),
        |_| {},
    )
    .unwrap()
}

/// The corners as the params place them, independently of `Floor::new`: the hull's ends
/// (centre ± l/2) on its keel line (d/2 below the axis), from the CB.
fn corners(p: &Params, v: &Vehicle) -> [(f64, f64); 2] {
    let h = p.hull.unwrap();
    let (xcb, zcb) = v.body.cb;
    let z = h.width / 2.0 - zcb;
    [
        (h.centre_x + h.length / 2.0 - xcb, z),
        (h.centre_x - h.length / 2.0 - xcb, z),
    ]
}

/// The corner stiffness of docs/model.md §7.9, from the params: the weight less the
/// buoyancy with both tanks full, on one corner, sinks it 1 mm.
fn stiffness(p: &Params, v: &Vehicle) -> f64 {
    let full = v.body.mass_properties([p.actuator.tank_volume; 2]);
    (full.weight - v.body.buoyancy) / 1e-3
}

/// The statics on the floor solved independently (Newton on both equations at once): the
/// corners `active` carry `k δ` each, vertically; their sum is the excess weight `W − B` and
/// their moment about the CB balances the weight's, `Σ k δ_j ℓ_j = W (zg sin θ + xg cos θ)`
/// (the buoyancy acts at the CB). Returns `(Z, θ)`.
fn statics(
    p: &Params,
    v: &Vehicle,
    vw: [f64; 2],
    active: [bool; 2],
    guess: (f64, f64),
) -> (f64, f64) {
    let k = stiffness(p, v);
    let cs = corners(p, v);
    let mp = v.body.mass_properties(vw);
    let zf = p.environment.floor_depth.unwrap();
    let residual = |z: f64, th: f64| {
        let (s, c) = th.sin_cos();
        let (mut f, mut m) = (0.0, 0.0);
        for (j, &(x, zc)) in cs.iter().enumerate() {
            if active[j] {
                let d = z - x * s + zc * c - zf;
                f += k * d;
                m += k * d * (x * c + zc * s);
            }
        }
        [
            f - (mp.weight - v.body.buoyancy),
            m - mp.weight * (mp.zg * s + mp.xg * c),
        ]
    };
    let (mut z, mut th) = guess;
    for _ in 0..100 {
        let r = residual(z, th);
        let h = 1e-7;
        let rz = residual(z + h, th);
        let rt = residual(z, th + h);
        let j = [
            [(rz[0] - r[0]) / h, (rt[0] - r[0]) / h],
            [(rz[1] - r[1]) / h, (rt[1] - r[1]) / h],
        ];
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        let dz = (r[0] * j[1][1] - r[1] * j[0][1]) / det;
        let dt = (j[0][0] * r[1] - j[1][0] * r[0]) / det;
        z -= dz;
        th -= dt;
        if dz.abs() < 1e-15 && dt.abs() < 1e-15 {
            break;
        }
    }
    let r = residual(z, th);
    assert!(r[0].abs() < 1e-9 && r[1].abs() < 1e-9, "statics: {r:?}");
    (z, th)
}

fn water(y: &Vector<STATES>) -> [f64; 2] {
    [y[VOLUME0], y[VOLUME0 + 3]]
}

#[test]
fn the_demo_platform_has_the_pool_s_floor_and_the_stiffness_of_the_rule() {
    let (p, v) = demo();
    assert_eq!(p.environment.floor_depth, Some(3.35));
    let f = floor(&v);
    assert_eq!(f.depth, 3.35);
    assert_eq!(f.corners, corners(&p, &v));
    assert!((f.stiffness - stiffness(&p, &v)).abs() < 1e-9 * f.stiffness);
    // The largest excess weight: 500 ml of water on 1.3 kg dry against 16.7 N, 0.958 N.
    assert!((f.stiffness * FLOOR_PENETRATION_M - 0.958).abs() < 1e-4);
    // Critically damped heave on both corners at the heaviest: c = 2 √(k (m + A33)/2).
    let full = v.body.mass_properties([250e-6; 2]);
    let m = full.mass - v.body.added.z_wdot;
    assert!((f.damping - 2.0 * (f.stiffness * m / 2.0).sqrt()).abs() < 1e-9 * f.damping);
    // The notional vehicle has none: open water.
    let n = Vehicle::from_params(&Params::notional().unwrap()).unwrap();
    assert!(n.body.floor.is_none());
}

/// Level and heavy (both tanks at 0.9, 0.468 N heavy): it rests on both corners, the normal
/// force the excess weight, each corner a quarter of a millimetre in, level (the layout is
/// symmetric); with more water fore than aft the load shifts forward and it pitches by the
/// difference of the penetrations, as the statics say.
#[test]
fn at_rest_on_both_corners_the_floor_carries_the_excess_weight() {
    let (p, v) = demo();
    for fill in [[0.9, 0.9], [0.95, 0.85]] {
        let r = settle(&v, above_the_floor(&v, fill, 1e-3), 30.0);
        let y = r.last.y;
        let vw = water(&y);
        let excess = v.body.mass_properties(vw).weight - v.body.buoyancy;
        assert!(excess > 0.4, "heavy: {excess}");
        assert!(
            (r.last.out.floor_force - excess).abs() < 1e-9,
            "{fill:?}: {} N against W − B = {excess} N",
            r.last.out.floor_force
        );
        let (z, th) = statics(&p, &v, vw, [true, true], (y[Z], y[THETA]));
        assert!((y[Z] - z).abs() < 1e-9, "{fill:?}: Z {} vs {z}", y[Z]);
        assert!(
            (y[THETA] - th).abs() < 1e-8,
            "{fill:?}: θ {} vs {th}",
            y[THETA]
        );
        let f = floor(&v);
        let (s, c) = y[THETA].sin_cos();
        let d = f.penetrations(y[Z], s, c);
        assert!(d.iter().all(|d| *d > 0.0 && *d < 1e-3), "{d:?}");
        if fill[0] == fill[1] {
            assert!(y[THETA].abs() < 1e-9, "level: {}", y[THETA]);
            let each = excess / (2.0 * stiffness(&p, &v));
            assert!((d[0] - each).abs() < 1e-12 && (d[1] - each).abs() < 1e-12);
        } else {
            assert!(d[0] > d[1], "the load shifts to the heavier end: {d:?}");
            assert!(y[THETA] < 0.0, "nose down: {}", y[THETA]);
        }
        assert!(
            r.events.iter().all(|e| e.kind == EventKind::Floor) && r.events.len() == 1,
            "it touches down once: {:?}",
            r.events
        );
    }
}

/// Nose heavy past what both corners can hold (fore 0.99, aft 0.70: 0.2 N heavy, its moment
/// 0.17 N m against 0.06 N m the excess weight has on the half-length): it comes to rest on
/// its fore corner alone, at the pitch where that corner's moment balances the weight's.
#[test]
fn nose_heavy_it_rests_on_its_fore_corner_at_the_moment_balance() {
    let (p, v) = demo();
    let fill = [0.99, 0.70];
    let r = settle(&v, above_the_floor(&v, fill, 1e-3), 60.0);
    let y = r.last.y;
    let vw = water(&y);
    let excess = v.body.mass_properties(vw).weight - v.body.buoyancy;
    let (z, th) = statics(&p, &v, vw, [true, false], (y[Z], y[THETA]));
    assert!((y[Z] - z).abs() < 1e-9, "Z {} vs {z}", y[Z]);
    assert!((y[THETA] - th).abs() < 1e-8, "θ {} vs {th}", y[THETA]);
    assert!((r.last.out.floor_force - excess).abs() < 1e-9);
    let f = floor(&v);
    let (s, c) = th.sin_cos();
    let d = f.penetrations(z, s, c);
    assert!(d[0] > 0.0 && d[0] < 1e-3 && d[1] < -0.1, "{d:?}");
    // Nose down, less than in open water (where it would hang at its static pitch).
    let free = v.body.static_pitch(vw);
    eprintln!(
        "on the fore corner: {:.2}° (free in the water {:.2}°), {:.4} mm in, {excess:.4} N",
        th.to_degrees(),
        free.to_degrees(),
        d[0] * 1e3
    );
    assert!(
        th < 0.0 && th > free,
        "{}° vs {}°",
        th.to_degrees(),
        free.to_degrees()
    );
}

/// 5-point Gauss–Legendre nodes and weights on [−1, 1].
const GAUSS_X: [f64; 5] = [
    -0.906_179_845_938_664,
    -0.538_469_310_105_683,
    0.0,
    0.538_469_310_105_683,
    0.906_179_845_938_664,
];
const GAUSS_W: [f64; 5] = [
    0.236_926_885_056_189,
    0.478_628_670_499_366,
    0.568_888_888_888_889,
    0.478_628_670_499_366,
    0.236_926_885_056_189,
];

/// Eq. 4 written out again with Boyle's law: the vent flow of one tank at depth `zt`.
fn vent_flow(p: &Params, kappa: f64, vw: f64, zt: f64) -> f64 {
    let a = &p.actuator;
    let e = &p.environment;
    let pg = a.precharge_given.unwrap() * a.tank_volume / (a.tank_volume - vw);
    let pz = e.p_atm + e.rho * e.g * zt;
    kappa
        * a.tank_area
        * (2.0 * a.nozzle_efficiency * (pg - pz) / (e.rho * (1.0 - kappa * kappa))).sqrt()
}

/// Resting level at fills 0.85 (0.221 N heavy), both vents opened fully at 20 s: it lifts
/// off when the water left makes it neutral — the time `∫ dV / Qv` (eqs. 4–5, 5-point
/// Gauss–Legendre on 200 panels, each tank at its resting depth) — plus the damper's lag
/// `c/k` (with the excess falling at a steady rate, `k δ + c δ̇ = (W − B)/2` reaches δ = 0 that
/// long after W = B), and rises.
#[test]
fn it_lifts_off_when_the_vents_make_it_light() {
    let (p, v) = demo();
    let fill = [0.85, 0.85];
    let kappa = p.actuator.vent_ratio_max;
    let open = Inputs {
        vent_ratio: [kappa; 2],
        ..Inputs::default()
    };
    let plan = Plan {
        start: above_the_floor(&v, fill, 1e-3),
        initial: Inputs::default(),
        changes: vec![Change {
            t: 20.0,
            inputs: open,
        }],
        duration: 30.0,
    };
    let r = run(
        v.clone(),
        &plan,
        Options::with_rtol(1e-10),
        Some(0.1),
        |_| {},
    )
    .unwrap();
    let floors: Vec<f64> = r
        .events
        .iter()
        .filter(|e| e.kind == EventKind::Floor)
        .map(|e| e.t)
        .collect();
    assert_eq!(floors.len(), 2, "touch down, lift off: {:?}", r.events);
    // The resting depth of each tank at 20 s (level: the tanks at the CB's depth + z_k).
    let rest = r.samples.iter().find(|s| s.t >= 20.0 - 1e-9).unwrap();
    assert!(rest.y[THETA].abs() < 1e-9 && rest.y[W].abs() < 1e-9);
    let zt = rest.out.tank_depth[0];
    let neutral = v.body.neutral_water_volume() / 2.0;
    let (v0, v1) = (fill[0] * p.actuator.tank_volume, neutral);
    let (x, wts) = (GAUSS_X, GAUSS_W);
    let n = 200;
    let mut t_neutral = 0.0;
    for i in 0..n {
        let (a, b) = (
            v1 + (v0 - v1) * i as f64 / n as f64,
            v1 + (v0 - v1) * (i + 1) as f64 / n as f64,
        );
        for k in 0..5 {
            let vw = 0.5 * (a + b) + 0.5 * (b - a) * x[k];
            t_neutral += 0.5 * (b - a) * wts[k] / vent_flow(&p, kappa, vw, zt);
        }
    }
    let f = floor(&v);
    let lag = f.damping / f.stiffness;
    let expected = 20.0 + t_neutral + lag;
    eprintln!(
        "neutral {t_neutral:.4} s after the vents open, lag {lag:.4} s: lift-off expected at {expected:.4} s, found {:.4} s",
        floors[1]
    );
    assert!(
        (floors[1] - expected).abs() < 2e-3,
        "lift-off at {} s, expected {expected} s",
        floors[1]
    );
    assert!(r.last.out.heave_velocity < -0.05, "it rises");
    assert!(r.last.out.floor_force == 0.0);
}

/// The heaviest dive the tanks make from 1 m at the neutral fills (the pump at full throttle
/// 6 s into either tank: both at their 0.995 stall fill, 0.93 N heavy): it reaches the floor
/// at its terminal velocity, 0.18 m/s, and stops there without a bounce — one `floor` event,
/// the penetration rising once to its peak (a few millimetres) and then falling monotonically
/// to the static millimetre, never back to 0; its pitch settles without a swing.
#[test]
fn a_touchdown_at_the_terminal_velocity_neither_bounces_nor_chatters() {
    let (_, v) = demo();
    let h = v.body.neutral_water_volume() / (v.tank_volumes()[0] + v.tank_volumes()[1]);
    let pump = |tank| Inputs {
        voltage: [11.1, 0.0],
        selector: tank,
        ..Inputs::default()
    };
    use vbs_model::params::Tank;
    let plan = Plan {
        start: Start {
            depth: 1.0,
            pitch: None,
            fill: [h, h],
        },
        initial: pump(Tank::Fore),
        changes: vec![
            Change {
                t: 6.0,
                inputs: pump(Tank::Aft),
            },
            Change {
                t: 12.0,
                inputs: Inputs::default(),
            },
        ],
        duration: 40.0,
    };
    let r = run(
        v.clone(),
        &plan,
        Options::with_rtol(1e-8),
        Some(0.001),
        |_| {},
    )
    .unwrap();
    let floors: Vec<f64> = r
        .events
        .iter()
        .filter(|e| e.kind == EventKind::Floor)
        .map(|e| e.t)
        .collect();
    assert_eq!(floors.len(), 1, "{:?}", r.events);
    let f = floor(&v);
    // The penetration of the hull's middle (its corners' mean): the heave on the floor.
    let depth = |s: &vbs_model::maneuver::Sample| {
        let (sn, c) = s.y[THETA].sin_cos();
        let d = f.penetrations(s.y[Z], sn, c);
        0.5 * (d[0] + d[1])
    };
    let before = r.samples.iter().rev().find(|s| s.t < floors[0]).unwrap();
    assert!(
        before.out.heave_velocity > 0.17,
        "at the terminal velocity: {}",
        before.out.heave_velocity
    );
    let after: Vec<f64> = r
        .samples
        .iter()
        .filter(|s| s.t > floors[0])
        .map(depth)
        .collect();
    let peak = after.iter().cloned().fold(0.0, f64::max);
    let k = after.iter().position(|d| *d == peak).unwrap();
    assert!(
        after[..=k].windows(2).all(|w| w[1] >= w[0]),
        "rising to the peak"
    );
    assert!(
        // (to the integrator's absolute tolerance on the depth, rtol × 1 m)
        after[k..].windows(2).all(|w| w[1] <= w[0] + 1e-8),
        "then falling monotonically"
    );
    let last = *after.last().unwrap();
    assert!(last > 0.0 && last < 1e-3, "at rest {last} m in");
    assert!(peak < 5e-3, "peak {peak} m");
    eprintln!(
        "touchdown at {:.3} s at {:.3} m/s: peak penetration {:.2} mm, at rest {:.3} mm",
        floors[0],
        before.out.heave_velocity,
        peak * 1e3,
        last * 1e3
    );
    assert!(r.last.y[W].abs() < 1e-9 && r.last.y[Q].abs() < 1e-9);
    // The normal force never pulls (its dip after the impact stays well above 0), and the
    // pitch settles without a swing larger than a thousandth of a degree.
    let forces: Vec<f64> = r
        .samples
        .iter()
        .filter(|s| s.t > floors[0])
        .map(|s| s.out.floor_force)
        .collect();
    let least = forces.iter().cloned().fold(f64::MAX, f64::min);
    assert!(least > 0.1, "least normal force {least} N");
    let swing = r
        .samples
        .iter()
        .filter(|s| s.t > floors[0] + 0.5)
        .map(|s| s.y[THETA].abs())
        .fold(0.0, f64::max);
    assert!(swing < 1e-3f64.to_radians(), "{swing} rad");
}

/// Energy `½ νᵀ M ν + U` (U with the contact springs' `½ k δ²`) of a heavy vehicle dropped
/// 0.2 m onto the floor, pitched 3°, without the hydrodynamic damping: with a lossless contact (no damper,
/// no friction) it bounces and the energy is conserved; with them the energy only falls, by
/// exactly their `∫ (c δ̇² + μ_v k δ v²) dt`, and it comes to rest.
#[test]
fn the_contact_s_spring_conserves_energy_and_its_damper_only_takes_it_out() {
    let (_, mut v) = demo();
    v.body.damping = false;
    let fill = [0.9, 0.9];
    for lossless in [true, false] {
        let mut v = v.clone();
        if lossless {
            let f = v.body.floor.as_mut().unwrap();
            f.damping = 0.0;
            f.friction = 0.0;
        }
        // Pitched 3° nose up off its static pitch (level): the aft corner lands first and the
        // hull rotates onto the fore one, sliding (the friction works too).
        let mut start = above_the_floor(&v, fill, 0.2);
        start.pitch = Some(3f64.to_radians());
        let y0 = v.start_state(&start);
        let mut st = Stepper::start(v.clone(), 0.0, y0, Options::with_rtol(1e-11)).unwrap();
        let energy = |s: &Vehicle, y: &Vector<STATES>| {
            let vw = water(y);
            let nu = [y[U], y[W], y[Q]];
            s.body.kinetic_energy(vw, nu) + s.body.potential_energy(vw, y[Z], y[THETA])
        };
        let power = |s: &Vehicle, y: &Vector<STATES>| {
            let (sn, c) = y[THETA].sin_cos();
            floor(s).dissipation(y[Z], sn, c, [y[U], y[W], y[Q]], s.modes.floor)
        };
        let e0 = energy(&st.system, &y0);
        let mut lost = 0.0;
        let (mut drift, mut k_max, mut prev) = (0.0f64, 0.0f64, e0);
        let mut rose = 0.0f64;
        // Each step: the power taken out integrated on it by 5-point Gauss–Legendre on its
        // dense output (the steps end at the events, where the damper's power jumps), then
        // the energy at its end checked against what is left.
        st.advance(12.0, |integ, s| {
            let (a, b) = (integ.t_prev(), integ.t());
            for k in 0..5 {
                let t = 0.5 * (a + b) + 0.5 * (b - a) * GAUSS_X[k];
                lost += 0.5 * (b - a) * GAUSS_W[k] * power(s, &integ.interpolate(t));
            }
            let y = *integ.y();
            let e = energy(s, &y);
            k_max = k_max.max(s.body.kinetic_energy(water(&y), [y[U], y[W], y[Q]]));
            drift = drift.max((e + lost - e0).abs());
            rose = rose.max(e - prev);
            prev = e;
        })
        .unwrap();
        let touches = st
            .system
            .events
            .iter()
            .filter(|e| e.kind == EventKind::Floor)
            .count();
        eprintln!(
            "lossless {lossless}: {touches} floor events, largest kinetic energy {k_max:e} J, lost {lost:e} J, drift {drift:e} J"
        );
        assert!(k_max > 1e-3, "it falls: {k_max} J");
        assert!(drift < 1e-6 * k_max, "drift {drift:e} J of {k_max:e} J");
        if lossless {
            assert_eq!(lost, 0.0);
            assert!(touches > 2, "it bounces: {touches}");
        } else {
            assert!(rose <= 1e-9 * k_max, "the energy rose by {rose:e} J");
            assert!(
                lost > 0.99 * k_max,
                "the damper took the fall's energy: {lost:e} J"
            );
            assert_eq!(touches, 1, "it stays down");
            let y = st.state_at(12.0);
            assert!(y[W].abs() < 1e-9, "at rest: {}", y[W]);
        }
    }
}

/// Resting on the floor is an equilibrium the integrator holds with large steps: 10 minutes
/// at rest take fewer steps than a neutral vehicle hanging at rest mid-water (the baseline:
/// the fastest the integrator's step growth allows), within a few steps.
#[test]
fn the_rest_on_the_floor_is_held_with_large_steps() {
    let (_, v) = demo();
    let settled = settle(&v, above_the_floor(&v, [0.9, 0.9], 1e-3), 30.0)
        .last
        .y;
    let steps = |y: Vector<STATES>| {
        let mut st = Stepper::start(v.clone(), 0.0, y, Options::with_rtol(1e-8)).unwrap();
        st.cover(600.0).unwrap();
        let y1 = st.state_at(600.0);
        (st.stats().steps, y1)
    };
    let (on_floor, y1) = steps(settled);
    assert!(
        (y1[Z] - settled[Z]).abs() < 1e-9 && y1[W].abs() < 1e-9,
        "it stays"
    );
    let h = v.body.neutral_water_volume() / 500e-6;
    let (mid_water, _) = steps(v.rest_state(1.5, 0.0, [h, h]));
    eprintln!(
        "at rest 600 s: {on_floor} steps on the floor ({:.3} /s), {mid_water} neutral mid-water ({:.3} /s)",
        on_floor as f64 / 600.0,
        mid_water as f64 / 600.0
    );
    assert!(on_floor as f64 / 600.0 < 0.2, "{on_floor} steps in 600 s");
    assert!(on_floor <= mid_water + 10, "{on_floor} vs {mid_water}");
}

/// Open water is the model as it was: the pool maneuvers that never reach the floor give,
/// bit for bit, the same samples, events and steps with the floor as without it.
#[test]
fn a_floor_never_touched_changes_nothing_bit_for_bit() {
    let (p, v) = demo();
    let mut open = v.clone();
    open.body.floor = None;
    let ident = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../data/identification_scenario.toml"
    ))
    .unwrap();
    let scenarios = [
        Scenario::named(&p, "dive").unwrap(),
        Scenario::named(&p, "ascent").unwrap(),
        Scenario::parse(&ident, "identification", &p).unwrap(),
    ];
    for s in &scenarios {
        let a = run(
            v.clone(),
            &s.plan,
            Options::with_rtol(1e-8),
            Some(0.05),
            |_| {},
        )
        .unwrap();
        let b = run(
            open.clone(),
            &s.plan,
            Options::with_rtol(1e-8),
            Some(0.05),
            |_| {},
        )
        .unwrap();
        assert!(a.samples.iter().all(|s| s.out.floor_force == 0.0));
        assert_eq!(a.samples.len(), b.samples.len());
        for (x, y) in a.samples.iter().zip(&b.samples) {
            let bits = |v: &Vector<STATES>| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&x.y), bits(&y.y), "{}: t {}", s.name, x.t);
        }
        assert_eq!(a.events, b.events, "{}", s.name);
        assert_eq!(a.stats, b.stats, "{}", s.name);
    }
}

/// A start with the hull in the floor is refused, naming the floor and the deepest start.
#[test]
fn a_start_in_the_floor_is_refused() {
    let (p, v) = demo();
    let text = "initial_depth = 3.32\nduration = 1.0\n";
    let err = Scenario::parse(text, "deep", &p).unwrap_err().to_string();
    assert!(err.contains("floor") && err.contains("3.35"), "{err}");
    // The deepest start at the neutral... at the params' fills: the corners at the floor.
    let h = p.actuator.initial_fill;
    let deepest = above_the_floor(&v, [h, h], 0.0).depth;
    assert!(
        err.contains(&format!("{deepest:.4}")),
        "{err} (deepest {deepest})"
    );
    let ok = format!("initial_depth = {}\nduration = 1.0\n", deepest - 1e-6);
    Scenario::parse(&ok, "deep", &p).unwrap();
    let s = Scenario::named(&p, "ascent").unwrap();
    let err = s
        .with_initial_depth(&p, vbs_model::scenario::InitialDepth::At(3.4))
        .unwrap_err()
        .to_string();
    assert!(err.contains("floor"), "{err}");
}
