//! The five runs of the speed bench (model/benches/maneuvers.rs), each integrated by vbs
//! (`maneuver::run`, what `vbs simulate` calls) and by CVODE ([`crate::driver`]); the error
//! measure of the SciPy comparison (tests/bench/compare.py) with the event times added; the
//! tolerance grid and the rule that picks a tolerance from it for an accuracy.

use crate::driver::{DriverError, run_plan};
use crate::sundials::{Cvode, CvodeError};
use vbs_model::events::{EventKind, EventRecord};
use vbs_model::maneuver::{
    Plan, Q, SLOTS, STATES, THETA, U, VOLUME0, Vehicle, W, X, Z, run, tank_index,
};
use vbs_model::ode::{Dynamics, Options, Vector};
use vbs_model::params::{Params, Tank};
use vbs_model::scenario::Scenario;

/// CVODE on the vehicle.
pub type VehicleCvode = Cvode<Vehicle, STATES, SLOTS>;

/// The runs: Fig. 14's three maneuvers of the notional vehicle (60 s each), and the pool
/// prototype's dive from floating and ascent that surfaces (data/demo_platform.toml).
pub const NAMES: [&str; 5] = ["pitch", "pitch_depth", "depth", "dive", "ascent"];

/// The reference's relative tolerance (compare.py's).
pub const REFERENCE_RTOL: f64 = 1e-10;

/// The tolerance grid: from 1e-3 to 1e-10, four a decade (compare.py's): [`grid_rtol`] of
/// `k` = 12 … 40.
pub fn grid() -> Vec<f64> {
    (12..=40).map(grid_rtol).collect()
}

/// The grid's tolerance `10^(−k/4)`.
pub fn grid_rtol(k: u32) -> f64 {
    10f64.powf(-f64::from(k) / 4.0)
}

/// One run: the vehicle and its plan.
#[derive(Debug, Clone)]
pub struct Case {
    /// The scenario's name.
    pub name: &'static str,
    /// The vehicle, inputs off, modes not yet resolved.
    pub vehicle: Vehicle,
    /// What it does.
    pub plan: Plan,
}

/// A run's outcome, from either integrator.
#[derive(Debug, Clone)]
pub struct Solution {
    /// The end time [s].
    pub t: f64,
    /// The final state.
    pub y: Vector<STATES>,
    /// Every event.
    pub events: Vec<EventRecord>,
    /// The integrator's work.
    pub work: Work,
}

/// An integrator's work on one run, in counts both report.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Work {
    /// Accepted steps (vbs: steps redone to end at an event counted once).
    pub steps: u64,
    /// Attempts that failed (vbs: rejected; CVODE: error-test and Newton convergence failures).
    pub failed: u64,
    /// Right-hand-side evaluations.
    pub rhs_evaluations: u64,
    /// Jacobian evaluations (the model's analytic Jacobian for both).
    pub jacobians: u64,
    /// LU decompositions (vbs: of `I/(γh) − J`, sparse; CVODE: of `I − γJ`, dense).
    pub factorizations: u64,
    /// Solves with an LU (vbs: 8 an attempt; CVODE: one per Newton iteration).
    pub solves: u64,
    /// Evaluations of the event functions, all slots at once (both ends of the steps and the
    /// location of the roots).
    pub event_evaluations: u64,
    /// Events located (reported or not: a tank's surface crossing and a sphere's wet/dry kink
    /// are located but not reported).
    pub events_located: u64,
}

/// How far a solution is from the reference: the SciPy comparison's measure of the final state
/// (the largest over depth, pitch, fills, x, u, w and q of |value − reference| / (scale +
/// |reference|), the scales those of the absolute tolerances: 1 m, 1 rad, a whole tank,
/// 0.1 m/s, 0.1 rad/s), and the same measure of the event times (scale 1 s); infinite when the
/// events differ in number, kind or tank.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Accuracy {
    /// The final state's error.
    pub state: f64,
    /// The event times' error.
    pub events: f64,
}

impl Accuracy {
    /// The larger of the two: what equal accuracy compares.
    pub fn error(&self) -> f64 {
        self.state.max(self.events)
    }
}

impl Case {
    /// The five runs of [`NAMES`].
    pub fn all() -> Result<Vec<Case>, String> {
        NAMES.iter().map(|n| Self::named(n)).collect()
    }

    /// One of [`NAMES`].
    pub fn named(name: &str) -> Result<Case, String> {
        let name = NAMES
            .into_iter()
            .find(|n| *n == name)
            .ok_or_else(|| format!("no run {name} (the runs: {})", NAMES.join(", ")))?;
        let params = if ["dive", "ascent"].contains(&name) {
            Params::demo_platform()
        } else {
            Params::notional()
        }
        .map_err(|e| format!("{name}: {e}"))?;
        let vehicle = Vehicle::from_params(&params).map_err(|e| format!("{name}: {e}"))?;
        let plan = Scenario::named(&params, name)
            .map_err(|e| format!("{name}: {e}"))?
            .plan;
        Ok(Case {
            name,
            vehicle,
            plan,
        })
    }

    /// vbs: `maneuver::run` at `rtol`, no output (as the speed bench runs it).
    pub fn vbs(&self, rtol: f64) -> Result<Solution, String> {
        let r = run(
            self.vehicle.clone(),
            &self.plan,
            Options::with_rtol(rtol),
            None,
            |_| {},
        )
        .map_err(|e| format!("{}: vbs at rtol {rtol:e}: {e}", self.name))?;
        let s = r.stats;
        Ok(Solution {
            t: r.last.t,
            y: r.last.y,
            events: r.events,
            work: Work {
                steps: s.steps,
                failed: s.rejected,
                rhs_evaluations: s.rhs_evaluations,
                jacobians: s.jacobians,
                factorizations: s.factorizations,
                solves: 8 * s.factorizations,
                event_evaluations: s.event_evaluations,
                events_located: s.events,
            },
        })
    }

    /// CVODE for this run at `rtol`, the absolute tolerance of state `i` `rtol × scale_i` (the
    /// vehicle's scales, as vbs uses them).
    pub fn cvode_solver(&self, rtol: f64) -> Result<VehicleCvode, CvodeError> {
        let y0 = self.vehicle.start_state(&self.plan.start);
        Cvode::new(0.0, &y0, rtol, &(self.vehicle.scales() * rtol))
    }

    /// CVODE: the run on `solver` (made by [`Case::cvode_solver`]).
    pub fn cvode(&self, solver: &mut VehicleCvode) -> Result<Solution, String> {
        let mut vehicle = self.vehicle.clone();
        vehicle.inputs = self.plan.initial;
        let y0 = vehicle.start_state(&self.plan.start);
        let changes = self.plan.changes.iter().map(|c| (c.t, c.inputs));
        let f = run_plan(solver, vehicle, 0.0, y0, changes, self.plan.duration)
            .map_err(|e: DriverError| format!("{}: {e}", self.name))?;
        let c = f.counters;
        Ok(Solution {
            t: f.t,
            y: f.y,
            events: f.system.events,
            work: Work {
                steps: c.steps,
                failed: c.error_test_failures + c.convergence_failures,
                rhs_evaluations: c.rhs_evaluations,
                jacobians: c.jacobians,
                factorizations: c.factorizations,
                solves: c.solves,
                event_evaluations: c.event_evaluations,
                events_located: f.roots,
            },
        })
    }

    /// `sol` against `reference` (see [`Accuracy`]).
    pub fn accuracy(&self, sol: &Solution, reference: &Solution) -> Accuracy {
        let vt = self.vehicle.tank_volumes();
        let fill = |y: &Vector<STATES>, t: Tank| {
            let k = tank_index(t);
            y[VOLUME0 + 3 * k] / vt[k]
        };
        let (y, r) = (&sol.y, &reference.y);
        let mut state = 0.0_f64;
        for (i, scale) in [
            (Z, 1.0),
            (THETA, 1.0),
            (X, 1.0),
            (U, 0.1),
            (W, 0.1),
            (Q, 0.1),
        ] {
            state = state.max(relative(y[i], r[i], scale));
        }
        for t in [Tank::Fore, Tank::Aft] {
            state = state.max(relative(fill(y, t), fill(r, t), 1.0));
        }
        if sol.t != reference.t {
            state = f64::INFINITY;
        }
        Accuracy {
            state,
            events: event_error(&sol.events, &reference.events),
        }
    }
}

fn relative(v: f64, reference: f64, scale: f64) -> f64 {
    let e = (v - reference).abs() / (scale + reference.abs());
    if e.is_nan() { f64::INFINITY } else { e }
}

/// The largest |t − t_ref| / (1 s + t_ref) over the events, matched in order; infinite when
/// the lists differ in length, kind or tank.
pub fn event_error(events: &[EventRecord], reference: &[EventRecord]) -> f64 {
    let key = |e: &EventRecord| -> (EventKind, Option<Tank>) { (e.kind, e.tank) };
    if events.len() != reference.len() || events.iter().map(key).ne(reference.iter().map(key)) {
        return f64::INFINITY;
    }
    events
        .iter()
        .zip(reference)
        .map(|(e, r)| relative(e.t, r.t, 1.0))
        .fold(0.0, f64::max)
}

/// The index of the loosest tolerance of `errors` (the errors along the grid, loosest first)
/// from which on every tighter one is at most `target` (so that a lucky loose tolerance does
/// not count: compare.py's rule); `None` if even the tightest misses it.
pub fn choose(errors: &[f64], target: f64) -> Option<usize> {
    let mut chosen = None;
    for (i, e) in errors.iter().enumerate().rev() {
        if *e <= target {
            chosen = Some(i);
        } else {
            break;
        }
    }
    chosen
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_rule_takes_the_loosest_tolerance_from_which_on_all_are_accurate() {
        // Loosest first: 1e-3 lucky, 1e-4 not, then all good from the third on.
        assert_eq!(choose(&[1e-9, 1e-3, 1e-7, 1e-8, 1e-9], 1e-6), Some(2));
        assert_eq!(choose(&[1e-9, 1e-8], 1e-6), Some(0));
        assert_eq!(choose(&[1e-9, 1e-5], 1e-6), None);
        assert_eq!(choose(&[], 1e-6), None);
    }

    #[test]
    fn events_that_differ_in_kind_or_number_are_infinitely_far() {
        let e = |t, kind| EventRecord {
            t,
            kind,
            tank: Some(Tank::Fore),
        };
        let r = [e(1.0, EventKind::PumpStart), e(9.0, EventKind::Stall)];
        let close = [
            e(1.0 + 2e-6, EventKind::PumpStart),
            e(9.0, EventKind::Stall),
        ];
        // 2e-6 s at t = 1 s: 2e-6 / (1 + 1).
        assert!((event_error(&close, &r) - 1e-6).abs() < 1e-15);
        assert_eq!(event_error(&r[..1], &r), f64::INFINITY);
        let other = [e(1.0, EventKind::PumpStart), e(9.0, EventKind::PumpStop)];
        assert_eq!(event_error(&other, &r), f64::INFINITY);
    }
}
