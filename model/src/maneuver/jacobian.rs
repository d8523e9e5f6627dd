//! The vehicle's Jacobian `∂f/∂y`, analytic, block by block: each motor and pump
//! ([`Actuator::motor_slopes`]), each tank's net flow ([`Actuator::tank_slope`]), both through
//! the pressures of the tank they feed (its water, and its depth `Z_k = Z − x_k sin θ +
//! z_k cos θ`); the body's accelerations ([`Body::acceleration_slopes`]); the kinematics; the
//! energy quadratures' rows. It replaces 12 right-hand-side evaluations of forward
//! differences a step with about one evaluation's work, and has no truncation error.
//!
//! [`Actuator::motor_slopes`]: crate::actuator::Actuator::motor_slopes
//! [`Actuator::tank_slope`]: crate::actuator::Actuator::tank_slope
//! [`Body::acceleration_slopes`]: crate::vehicle::Body::acceleration_slopes

use super::{CURRENT0, ENERGY0, OMEGA0, Q, STATES, THETA, U, VOLUME0, Vehicle, W, X, Z};
use crate::ode::{Matrix, Vector};

impl Vehicle {
    /// The Jacobian at `y`, where `f0 = f(y)` (the body's block reads the accelerations off it).
    pub(super) fn analytic_jacobian(
        &self,
        y: &Vector<STATES>,
        f0: &Vector<STATES>,
        jac: &mut Matrix<STATES>,
    ) {
        *jac = Matrix::zeros();
        let (s, c) = y[THETA].sin_cos();
        let zt = self.body.tank_depths(y[Z], y[THETA]);
        let vw = Self::water(y);
        let mut pg = [0.0; 2];
        let mut pz = [0.0; 2];
        let mut dpg_dv = [0.0; 2];
        // ∂Pz_k/∂Z and ∂Pz_k/∂θ.
        let mut dpz = [[0.0; 2]; 2];
        for k in 0..2 {
            let a = self.actuator(k);
            let (xk, zk) = self.body.tanks[k];
            let feed = a.feed(vw[k], zt[k]);
            pg[k] = feed.pg;
            pz[k] = feed.pz;
            dpg_dv[k] = a.gas_pressure_slope(feed.pg);
            let dpz_dz = a.ambient_pressure_slope(zt[k]);
            dpz[k] = [dpz_dz, dpz_dz * (-xk * c - zk * s)];
        }
        for p in 0..2 {
            let ri = CURRENT0 + 3 * p;
            jac[(ENERGY0 + p, ri)] = self.inputs.voltage[p];
            let Some(k) = self.destination(p) else {
                continue;
            };
            let ro = OMEGA0 + 3 * p;
            let m = self.actuator(p).motor_slopes(&self.modes.pumps[p], y[ro]);
            jac[(ro, ro)] = m.domega_domega;
            jac[(ro, ri)] = m.domega_di;
            jac[(ro, VOLUME0 + 3 * k)] = m.domega_dpg * dpg_dv[k];
            jac[(ro, Z)] = -m.domega_dpg * dpz[k][0];
            jac[(ro, THETA)] = -m.domega_dpg * dpz[k][1];
            jac[(ri, ro)] = m.di_domega;
            jac[(ri, ri)] = m.di_di;
            if !self.modes.tanks[k].empty {
                jac[(VOLUME0 + 3 * k, ro)] += m.flow_domega;
            }
        }
        for k in 0..2 {
            let rv = VOLUME0 + 3 * k;
            let slope = self.actuator(k).tank_slope(
                &self.modes.tanks[k],
                self.inputs.vent_ratio[k],
                pg[k],
                pz[k],
            );
            jac[(rv, rv)] = slope * dpg_dv[k];
            jac[(rv, Z)] = -slope * dpz[k][0];
            jac[(rv, THETA)] = -slope * dpz[k][1];
        }
        let (u, w) = (y[U], y[W]);
        let nu = [u, w, y[Q]];
        let acc = [f0[U], f0[W], f0[Q]];
        let b = self
            .body
            .acceleration_slopes(vw, y[Z], y[THETA], nu, acc, self.modes.floor);
        for i in 0..3 {
            jac[(U + i, Z)] = b.depth[i];
            jac[(U + i, THETA)] = b.pitch[i];
            for j in 0..3 {
                jac[(U + i, U + j)] = b.velocity[j][i];
            }
            jac[(U + i, VOLUME0)] = b.water[0][i];
            jac[(U + i, VOLUME0 + 3)] = b.water[1][i];
        }
        // Eqs. 44–46.
        jac[(X, THETA)] = -u * s + w * c;
        jac[(X, U)] = c;
        jac[(X, W)] = s;
        jac[(Z, THETA)] = -u * c - w * s;
        jac[(Z, U)] = -s;
        jac[(Z, W)] = c;
        jac[(THETA, Q)] = 1.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::actuator::{PumpModes, Rotor, TankModes};
    use crate::events::EventRecord;
    use crate::maneuver::{FEEDBACK, Inputs, Modes, SLOTS, run};
    use crate::ode::{Dynamics, Options};
    use crate::params::{Params, Tank, Topology};
    use crate::scenario::Scenario;
    use crate::sim::{Flow, Hybrid};

    /// A small deterministic generator (xorshift64*), uniform in [0, 1).
    struct Draw(u64);
    impl Draw {
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 / (1u64 << 53) as f64
        }
        fn range(&mut self, lo: f64, hi: f64) -> f64 {
            lo + (hi - lo) * self.next()
        }
    }

    /// Whether `y` lies at least `margin` (relative to each kink's own scale) from every kink
    /// of the right-hand side in fixed modes: a sphere just wetting or drying, a tank at the
    /// surface, the vent's `Pg = Pz`, a velocity through zero (`u|u|`). Central differences
    /// straddling one would measure the kink, not the derivative.
    fn clear_of_kinks(v: &Vehicle, y: &Vector<STATES>, margin: f64) -> bool {
        let (s, c) = y[THETA].sin_cos();
        let spheres = v.body.spheres.iter().all(|sp| {
            let d = sp.depth(y[Z], s, c) / sp.r;
            (d - 1.0).abs() > margin && (d + 1.0).abs() > margin
        });
        let zt = v.body.tank_depths(y[Z], y[THETA]);
        let tanks = (0..2).all(|k| {
            let f = v.actuator(k).feed(y[VOLUME0 + 3 * k], zt[k]);
            zt[k].abs() > margin && (f.pg - f.pz).abs() > 1e3
        });
        spheres && tanks && y[U].abs() > 1e-3
    }

    /// `∂f/∂y` by central differences over the feedback states, steps 1e-6 of each state's
    /// scale (truncation ~1e-12, round-off ~1e-10 of a row's size).
    fn central_differences(v: &Vehicle, y: &Vector<STATES>) -> Matrix<STATES> {
        let scales = v.scales();
        let mut jac = Matrix::<STATES>::zeros();
        let (mut fp, mut fm) = (Vector::<STATES>::zeros(), Vector::<STATES>::zeros());
        for j in 0..FEEDBACK {
            let h = 1e-6 * scales[j];
            let (mut yp, mut ym) = (*y, *y);
            yp[j] += h;
            ym[j] -= h;
            v.rhs(&yp, &mut fp);
            v.rhs(&ym, &mut fm);
            for i in 0..STATES {
                jac[(i, j)] = (fp[i] - fm[i]) / (yp[j] - ym[j]);
            }
        }
        jac
    }

    /// Compare in the integrator's units (entry `J_ij s_j / s_i` [1/s], s the state scales):
    /// every entry within 1e-6 of its row's largest entry, and within 1e-5 of itself or 1e-9
    /// of its row, each plus 1e-6 /s for the differences' round-off where a row is nothing
    /// but cancellation (out of the water the body is ballistic and `∂q̇/∂θ` is 0 to
    /// ε |G| / h ≈ 1e-8). Central differences are that good here; a missing or wrong term is
    /// not (the smallest couplings, the tank depth in a pump's load, are 5e-3 of their row;
    /// the body's entries are of order 1 to 100 /s).
    fn assert_matches(v: &Vehicle, y: &Vector<STATES>, what: &str) -> f64 {
        let mut f0 = Vector::<STATES>::zeros();
        v.rhs(y, &mut f0);
        let mut ja = Matrix::<STATES>::zeros();
        assert_eq!(v.jacobian(y, &f0, &mut ja), 0, "analytic: no evaluations");
        let jf = central_differences(v, y);
        let s = v.scales();
        let mut worst: f64 = 0.0;
        for i in 0..STATES {
            let row = (0..STATES)
                .map(|j| (jf[(i, j)] * s[j] / s[i]).abs())
                .fold(0.0, f64::max);
            for j in 0..STATES {
                let (a, f) = (ja[(i, j)] * s[j] / s[i], jf[(i, j)] * s[j] / s[i]);
                let err = (a - f).abs();
                worst = worst.max(err / (row + 1.0));
                assert!(
                    err <= 1e-6 * row + 1e-6 && err <= 1e-5 * f.abs() + 1e-9 * row + 1e-6,
                    "{what}: J[{i}][{j}] analytic {} vs differences {} (row {row:e}), y = {:?}",
                    ja[(i, j)],
                    jf[(i, j)],
                    y.as_slice()
                );
            }
        }
        worst
    }

    fn vehicles() -> Vec<(&'static str, Vehicle)> {
        let notional = Vehicle::from_params(&Params::notional().unwrap()).unwrap();
        let demo = Vehicle::from_params(&Params::demo_platform().unwrap()).unwrap();
        assert_eq!(notional.topology, Topology::PumpPerTank);
        assert_eq!(demo.topology, Topology::SharedPump);
        let mut demo_fore = demo.clone();
        demo_fore.inputs.selector = Tank::Fore;
        let mut demo_aft = demo;
        demo_aft.inputs.selector = Tank::Aft;
        vec![
            ("notional", notional),
            ("demo, selector fore", demo_fore),
            ("demo, selector aft", demo_aft),
        ]
    }

    /// The analytic Jacobian against central differences at 2000 random states of each
    /// vehicle: submerged and across the surface (spheres cut by it, tanks in the air), every
    /// rotor and bladder mode of each pump and tank, pumps powered or not, vents shut or
    /// open, with and without damping and added mass.
    #[test]
    fn the_analytic_jacobian_matches_central_differences() {
        let mut draw = Draw(0x9e37_79b9_7f4a_7c15);
        let mut counted = [0usize; 4];
        let mut worst: f64 = 0.0;
        for (name, base) in vehicles() {
            let mut tested = 0;
            while tested < 2000 {
                let mut v = base.clone();
                v.inputs.voltage = [0.0, 0.0];
                for p in 0..2 {
                    if draw.next() < 0.7 {
                        v.inputs.voltage[p] = draw.range(1.0, 20.0);
                    }
                    v.modes.pumps[p] = PumpModes {
                        rotor: if draw.next() < 0.5 {
                            Rotor::Free
                        } else {
                            Rotor::Held
                        },
                        ..PumpModes::default()
                    };
                }
                for k in 0..2 {
                    v.inputs.vent_ratio[k] = if draw.next() < 0.5 {
                        0.0
                    } else {
                        draw.range(1e-5, 3e-4)
                    };
                    v.modes.tanks[k] = TankModes {
                        empty: draw.next() < 0.25,
                        ..TankModes::default()
                    };
                }
                v.body.damping = draw.next() < 0.8;
                v.body.added_mass = draw.next() < 0.8;
                let mut y = Vector::<STATES>::zeros();
                let across = draw.next() < 0.5;
                y[X] = draw.range(-2.0, 2.0);
                y[Z] = if across {
                    draw.range(-0.15, 0.15)
                } else {
                    draw.range(0.5, 30.0)
                };
                y[THETA] = draw.range(-1.5, 1.5);
                y[U] = draw.range(-0.5, 0.5);
                y[W] = draw.range(-0.5, 0.5);
                y[Q] = draw.range(-1.0, 1.0);
                for p in 0..2 {
                    y[OMEGA0 + 3 * p] = draw.range(0.0, 2000.0);
                    y[CURRENT0 + 3 * p] = draw.range(-1.0, 3.0);
                }
                for k in 0..2 {
                    y[VOLUME0 + 3 * k] = draw.range(0.0, 0.9) * v.actuator(k).tank_volume;
                }
                if !clear_of_kinks(&v, &y, 1e-3) {
                    continue;
                }
                let im = v.body.immersion(y[Z], y[THETA]);
                counted[usize::from(across && !im.submerged) * 2
                    + usize::from(v.modes.tanks[0].empty)] += 1;
                worst = worst.max(assert_matches(&v, &y, name));
                tested += 1;
            }
        }
        // Every combination drawn: submerged and cut by the surface, a tank empty or not.
        assert!(counted.iter().all(|n| *n > 200), "{counted:?}");
        eprintln!("worst difference: {worst:e} of a row (plus 1 /s)");
    }

    /// On the floor (docs/model.md §7.9): the analytic Jacobian against central differences
    /// at 2000 random states of the pool prototype with its hull's corners within a few
    /// millimetres of the 3.35 m floor, either corner in contact or not (the modes fixed, as
    /// between events), moving and pitched, the pumps and vents as above, with the floor's
    /// damper and friction and without them.
    #[test]
    fn on_the_floor_the_analytic_jacobian_matches_central_differences() {
        let mut draw = Draw(0x2545_f491_4f6c_dd1d);
        let mut counted = [0usize; 4];
        for (name, base) in vehicles().into_iter().skip(1) {
            let floor = base.body.floor.expect("the demo platform has a floor");
            let mut tested = 0;
            while tested < 1000 {
                let mut v = base.clone();
                for p in 0..2 {
                    v.inputs.voltage[p] = if draw.next() < 0.5 {
                        draw.range(1.0, 11.1)
                    } else {
                        0.0
                    };
                    v.modes.pumps[p] = PumpModes {
                        rotor: if draw.next() < 0.5 {
                            Rotor::Free
                        } else {
                            Rotor::Held
                        },
                        ..PumpModes::default()
                    };
                }
                for k in 0..2 {
                    v.inputs.vent_ratio[k] = if draw.next() < 0.5 {
                        0.0
                    } else {
                        draw.range(1e-5, 3e-4)
                    };
                }
                v.modes.floor = [draw.next() < 0.7, draw.next() < 0.7];
                if draw.next() < 0.2 {
                    let f = v.body.floor.as_mut().unwrap();
                    f.damping = 0.0;
                    f.friction = 0.0;
                }
                v.body.damping = draw.next() < 0.8;
                let mut y = Vector::<STATES>::zeros();
                y[X] = draw.range(-2.0, 2.0);
                y[THETA] = draw.range(-0.8, 0.8);
                // The CB where the lower corner is within ±5 mm of the floor.
                let (s, c) = y[THETA].sin_cos();
                let d = floor.penetrations(0.0, s, c);
                y[Z] = -d[0].max(d[1]) + draw.range(-5e-3, 5e-3);
                y[U] = draw.range(-0.3, 0.3);
                y[W] = draw.range(-0.3, 0.3);
                y[Q] = draw.range(-0.5, 0.5);
                for p in 0..2 {
                    y[OMEGA0 + 3 * p] = draw.range(0.0, 2000.0);
                    y[CURRENT0 + 3 * p] = draw.range(-1.0, 3.0);
                }
                for k in 0..2 {
                    y[VOLUME0 + 3 * k] = draw.range(0.1, 0.9) * v.actuator(k).tank_volume;
                }
                if !clear_of_kinks(&v, &y, 1e-3) {
                    continue;
                }
                counted[usize::from(v.modes.floor[0]) * 2 + usize::from(v.modes.floor[1])] += 1;
                assert_matches(&v, &y, name);
                tested += 1;
            }
        }
        assert!(counted.iter().all(|n| *n > 100), "{counted:?}");
    }

    /// The vehicle with the default Jacobian (forward differences), as before.
    #[derive(Debug, Clone)]
    struct Differenced(Vehicle);
    impl Dynamics<STATES, SLOTS> for Differenced {
        fn rhs(&self, y: &Vector<STATES>, dy: &mut Vector<STATES>) {
            self.0.rhs(y, dy)
        }
        fn scales(&self) -> Vector<STATES> {
            self.0.scales()
        }
        fn feedback_states(&self) -> usize {
            FEEDBACK
        }
        fn event_functions(&self, y: &Vector<STATES>, g: &mut [f64; SLOTS]) {
            self.0.event_functions(y, g)
        }
    }
    impl Hybrid<STATES, SLOTS> for Differenced {
        type Inputs = Inputs;
        type Modes = Modes;
        fn inputs(&self) -> Inputs {
            self.0.inputs()
        }
        fn modes(&self) -> Modes {
            self.0.modes()
        }
        fn restore(&mut self, modes: Modes, inputs: Inputs) {
            self.0.restore(modes, inputs)
        }
        fn resolve(&mut self, t: f64, previous: Option<(Modes, Inputs)>, y: &mut Vector<STATES>) {
            self.0.resolve(t, previous, y)
        }
        fn on_event(&mut self, slot: usize, t: f64, y: &mut Vector<STATES>) -> Flow {
            self.0.on_event(slot, t, y)
        }
        fn events(&self) -> &[EventRecord] {
            self.0.events()
        }
        fn events_mut(&mut self) -> &mut Vec<EventRecord> {
            self.0.events_mut()
        }
    }

    /// Along a maneuver's trajectory (the pitch maneuver of Fig. 14, every mode it passes
    /// through) and the pool prototype's dive from floating (across the surface), the
    /// analytic Jacobian is the forward-difference one the integrator used before, to the
    /// latter's own error (about √ε of a row).
    #[test]
    fn along_trajectories_the_jacobian_is_the_forward_difference_one() {
        for (params, scenario) in [
            (Params::notional().unwrap(), "pitch"),
            (Params::demo_platform().unwrap(), "dive"),
        ] {
            let v = Vehicle::from_params(&params).unwrap();
            let plan = Scenario::named(&params, scenario).unwrap().plan;
            let mut st = crate::maneuver::Stepper::new(
                v,
                plan.start,
                plan.initial,
                Options::with_rtol(1e-8),
            )
            .unwrap();
            let changes = plan.changes.iter().map(|c| (c.t, c.inputs));
            let mut states = Vec::new();
            st.run_plan(changes, plan.duration, |integ, sys| {
                states.push((sys.clone(), *integ.y()));
            })
            .unwrap();
            let mut checked = 0;
            for (sys, y) in states.iter().step_by(7) {
                let mut f0 = Vector::<STATES>::zeros();
                sys.rhs(y, &mut f0);
                let (mut ja, mut jf) = (Matrix::<STATES>::zeros(), Matrix::<STATES>::zeros());
                sys.jacobian(y, &f0, &mut ja);
                let d = Differenced(sys.clone());
                assert_eq!(d.jacobian(y, &f0, &mut jf), FEEDBACK as u64);
                let s = sys.scales();
                for i in 0..STATES {
                    let row = (0..STATES)
                        .map(|j| (jf[(i, j)] * s[j] / s[i]).abs())
                        .fold(0.0, f64::max);
                    for j in 0..STATES {
                        let err = ((ja[(i, j)] - jf[(i, j)]) * s[j] / s[i]).abs();
                        assert!(
                            err <= 1e-5 * row,
                            "{scenario}: J[{i}][{j}] {} vs {} (row {row:e})",
                            ja[(i, j)],
                            jf[(i, j)]
                        );
                    }
                }
                checked += 1;
            }
            assert!(checked > 50, "{scenario}: {checked} states");
        }
    }

    /// The maneuvers of Fig. 14 and the pool prototype's dive from floating, integrated with the
    /// analytic Jacobian, end where they end with forward differences, to a small multiple of
    /// the tolerance (each is within it of the truth), with the same events, in about as many
    /// steps and far fewer right-hand-side evaluations.
    #[test]
    fn runs_with_the_analytic_jacobian_match_runs_with_differences() {
        let notional = Params::notional().unwrap();
        let demo = Params::demo_platform().unwrap();
        for (p, name) in [
            (&notional, "pitch"),
            (&notional, "pitch_depth"),
            (&notional, "depth"),
            (&demo, "dive"),
        ] {
            let plan = Scenario::named(p, name).unwrap().plan;
            let v = Vehicle::from_params(p).unwrap();
            let opts = Options::with_rtol(1e-8);
            let analytic = run(v.clone(), &plan, opts, None, |_| {}).unwrap();
            let mut d = Differenced(v.clone());
            d.0.inputs = plan.initial;
            let mut st =
                crate::sim::Stepper::start(d, 0.0, v.start_state(&plan.start), opts).unwrap();
            let changes = plan.changes.iter().map(|c| (c.t, c.inputs));
            st.run_plan(changes, plan.duration, |_, _| {}).unwrap();
            let y = st.state_at(plan.duration);
            let s = v.scales();
            for i in 0..FEEDBACK {
                let err = (analytic.last.y[i] - y[i]).abs() / (s[i] + y[i].abs());
                assert!(
                    err < 20.0 * 1e-8,
                    "{name}: state {i}: {} vs {}",
                    analytic.last.y[i],
                    y[i]
                );
            }
            let kinds = |e: &[EventRecord]| e.iter().map(|e| (e.kind, e.tank)).collect::<Vec<_>>();
            assert_eq!(
                kinds(&analytic.events),
                kinds(&st.system.0.events),
                "{name}"
            );
            let (a, f) = (analytic.stats, st.stats());
            assert!(
                (a.steps as f64 - f.steps as f64).abs() <= 0.1 * f.steps as f64,
                "{name}: {a:?} vs {f:?}"
            );
            assert!(
                a.rhs_evaluations * 2 < f.rhs_evaluations,
                "{name}: {a:?} vs {f:?}"
            );
            eprintln!("{name}: analytic {a:?}, differences {f:?}");
        }
    }
}
