//! The project's law: a model-based cascade (docs/model.md §13.5).
//!
//! 1. A reference for depth, velocity and acceleration that moves towards the setpoint with
//!    the cruise speed and acceleration the plant allows (`v_max` from the hull's heave drag at
//!    the cruise force, `a_max` from the heave mass at the acceleration force), never more than
//!    `max_lead_m` ahead of the vehicle (it waits for a vehicle that cannot follow: the
//!    reference does not wind up).
//! 2. The vertical force that tracks it: `F = m_h (a_r + k_v (v_r − v̂) + k_z (z_r − ẑ)) +
//!    k_drag v_r |v_r|`, with `k_z = ω²`, `k_v = 2 ζ ω`, and the total water that gives that
//!    force by the model, `W(V) − B′(ẑ, θ̂) − β̂ = F`: the observer's β̂ is the integral action
//!    (an estimate, so it does not wind up when the actuator saturates).
//! 3. The pitch reference moves towards its setpoint over one natural pitch period (a ramp of
//!    one period leaves no residual swing of the pendulum), and the split of the total that
//!    holds it with the observer's moment bias μ̂ ([`Plant::split_for_pitch`]).
//! 4. The water servo ([`crate::servo`]) moves the water to those targets.

use crate::observer::Observer;
use crate::plant::Plant;
use crate::types::Setpoint;
use serde::{Deserialize, Serialize};

/// The cascade's tuning (derived from the plant by [`CascadeTuning::for_plant`]).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CascadeTuning {
    /// Cruise speed [m/s].
    pub v_max: f64,
    /// Reference acceleration [m/s²].
    pub a_max: f64,
    /// Bandwidth ω of the depth tracking [rad/s].
    pub omega: f64,
    /// Its damping ratio ζ.
    pub zeta: f64,
    /// The reference leads the vehicle by at most this [m].
    pub max_lead_m: f64,
    /// The pitch reference's ramp lasts this long per setpoint change [s].
    pub pitch_ramp_s: f64,
    /// A vehicle this far from a reference at rest gets a new reference from where it is [m].
    pub replan_m: f64,
}

/// The force at which the cruise speed is the hull's terminal velocity [N].
pub const CRUISE_FORCE_N: f64 = 0.1;
/// The force that sets the reference's acceleration [N].
pub const ACCEL_FORCE_N: f64 = 0.02;

impl CascadeTuning {
    /// The tuning for a plant: cruise speed `√(F_c / k_drag)`, acceleration `F_a / m_h`, depth
    /// bandwidth 0.13 rad/s critically damped, the pitch ramp one natural period.
    pub fn for_plant(p: &Plant) -> Self {
        Self {
            v_max: (CRUISE_FORCE_N / p.heave_drag).sqrt(),
            a_max: ACCEL_FORCE_N / p.heave_mass,
            omega: 0.13,
            zeta: 1.0,
            max_lead_m: 0.15,
            pitch_ramp_s: p.pitch_period().min(30.0),
            replan_m: 0.15,
        }
    }
}

/// The cascade's state (serialisable).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Cascade {
    /// Depth reference [m].
    pub z_ref: f64,
    /// Its velocity [m/s].
    pub v_ref: f64,
    /// Its acceleration [m/s²].
    pub a_ref: f64,
    /// Pitch reference [rad].
    pub theta_ref: f64,
    /// The pitch reference's rate [rad/s].
    pub theta_rate: f64,
    /// The pitch setpoint last seen [rad].
    pub theta_goal: f64,
    /// Whether the references have been set from the vehicle.
    pub started: bool,
}

/// What the cascade asks for: the water targets and the force behind them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Demand {
    /// Water targets `[fore, aft]` [m³].
    pub water: [f64; 2],
    /// The vertical force asked for [N], down positive.
    pub force_n: f64,
}

impl Default for Cascade {
    fn default() -> Self {
        Self::new()
    }
}

impl Cascade {
    /// Not started: the references start at the vehicle's first estimate.
    pub fn new() -> Self {
        Self {
            z_ref: 0.0,
            v_ref: 0.0,
            a_ref: 0.0,
            theta_ref: 0.0,
            theta_rate: 0.0,
            theta_goal: f64::NAN,
            started: false,
        }
    }

    /// The demand `dt` after the last step for setpoint `sp`.
    pub fn demand(
        &mut self,
        plant: &Plant,
        tuning: &CascadeTuning,
        obs: &Observer,
        sp: &Setpoint,
        dt: f64,
    ) -> Demand {
        let [z, v, beta] = obs.heave;
        let [theta, _, mu] = obs.pitch;
        let _ = theta;
        if !self.started {
            self.z_ref = z;
            self.v_ref = 0.0;
            self.theta_ref = theta;
            self.started = true;
        }
        // A vehicle pushed off a reference that has stopped (a disturbance: it is moving away
        // from it, or at rest off it) gets a new reference from where it is: it comes back at
        // the cruise speed and brakes, instead of on the tracking's slow tail.
        let off = z - self.z_ref;
        if self.v_ref == 0.0
            && self.z_ref == sp.depth_m
            && off.abs() > tuning.replan_m
            && off * v >= 0.0
        {
            self.z_ref = z;
            self.v_ref = v.clamp(-tuning.v_max, tuning.v_max);
        }
        self.reference(tuning, z, sp.depth_m, dt);
        self.pitch_reference(tuning, sp.pitch_rad, dt);
        let (kz, kv) = (
            tuning.omega * tuning.omega,
            2.0 * tuning.zeta * tuning.omega,
        );
        let force = plant.heave_mass * (self.a_ref + kv * (self.v_ref - v) + kz * (self.z_ref - z))
            + plant.heave_drag * self.v_ref * self.v_ref.abs();
        // The water for that force submerged (at the surface too: a floating vehicle that is
        // to dive gets the water it needs below at once, not as it sinks).
        let dry = plant.body.mass_properties([0.0, 0.0]).weight;
        let total = (force + plant.body.buoyancy + beta - dry) / plant.rho_g;
        let water = clamp_split(plant, plant.split_for_pitch(self.theta_ref, total, mu));
        Demand {
            water,
            force_n: force,
        }
    }

    /// The depth reference: towards `goal` at most at `v_max`, accelerating at most at
    /// `a_max`, braking to stop there, never more than `max_lead_m` from the vehicle at `z`.
    fn reference(&mut self, t: &CascadeTuning, z: f64, goal: f64, dt: f64) {
        let e = goal - self.z_ref;
        if e.abs() < 1e-9 && self.v_ref.abs() <= t.a_max * dt {
            (self.z_ref, self.v_ref, self.a_ref) = (goal, 0.0, 0.0);
            return;
        }
        // The speed from which the reference can still stop at the goal.
        let v_stop = (2.0 * t.a_max * e.abs()).sqrt().min(t.v_max) * e.signum();
        let dv = (v_stop - self.v_ref).clamp(-t.a_max * dt, t.a_max * dt);
        let mut v_new = self.v_ref + dv;
        let mut z_new = self.z_ref + v_new * dt;
        if (goal - z_new) * e <= 0.0 {
            (z_new, v_new) = (goal, 0.0);
        }
        // Wait for a vehicle that lags (its speed kept: the cruise force still asked for);
        // a reference that has stopped at the goal stays there.
        let lead = z_new - z;
        if lead.abs() > t.max_lead_m && lead * v_new > 0.0 {
            z_new = z + t.max_lead_m * lead.signum();
        }
        self.a_ref = ((v_new - self.v_ref) / dt).clamp(-t.a_max, t.a_max);
        self.v_ref = v_new;
        self.z_ref = z_new;
    }

    fn pitch_reference(&mut self, t: &CascadeTuning, goal: f64, dt: f64) {
        if goal != self.theta_goal {
            self.theta_goal = goal;
            let ramp = t.pitch_ramp_s.max(dt);
            self.theta_rate = (goal - self.theta_ref).abs() / ramp;
        }
        let e = goal - self.theta_ref;
        let step = self.theta_rate * dt;
        self.theta_ref = if e.abs() <= step {
            goal
        } else {
            self.theta_ref + step * e.signum()
        };
    }
}

/// The split `[fore, aft]` kept within the tanks: each in `[0, Vt]`, the total kept where one
/// is clamped.
pub fn clamp_split(plant: &Plant, w: [f64; 2]) -> [f64; 2] {
    let vt = plant.tank_volume;
    let total = (w[0] + w[1]).clamp(0.0, 2.0 * vt);
    let f = w[0].clamp(0.0, vt);
    let a = (total - f).clamp(0.0, vt);
    let f = (total - a).clamp(0.0, vt);
    [f, a]
}
