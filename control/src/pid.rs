//! The plain PID baseline (docs/model.md §13.6): one PID on depth for the total water, one on
//! pitch for the split, around the params' neutral water and the split of the static pitch;
//! derivatives from the measurements (depth differenced and low-passed, the pitch rate as
//! measured); anti-windup by conditional integration (the integral stops while the water
//! target is clamped at a tank's limits) and a bound on each integral. No observer of the
//! vehicle's buoyancy or trim: the water it moves is dead-reckoned by the same water servo.

use crate::law::{Demand, clamp_split};
use crate::observer::Observer;
use crate::plant::Plant;
use crate::types::{Measurement, Setpoint};
use serde::{Deserialize, Serialize};

/// The PID gains (documented in docs/model.md §13.6 with how they were chosen).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PidGains {
    /// Depth: water per metre of error [m³/m].
    pub kp_depth: f64,
    /// Depth: water per metre-second of integrated error [m³/(m s)].
    pub ki_depth: f64,
    /// Depth: water per metre per second of descent [m³ s/m].
    pub kd_depth: f64,
    /// The depth integral's bound, as water [m³].
    pub depth_integral_max_m3: f64,
    /// The depth error integrates only within this of the setpoint [m] (an integral zone:
    /// a move of a metre does not wind it up).
    pub integral_zone_m: f64,
    /// The total water's offset from neutral is at most this [m³].
    pub depth_output_max_m3: f64,
    /// Pitch: water moved aft→fore per radian of error [m³/rad] (negative: nose up needs
    /// water aft).
    pub kp_pitch: f64,
    /// Pitch: per radian-second [m³/(rad s)].
    pub ki_pitch: f64,
    /// Pitch: per rad/s of pitch rate [m³ s/rad].
    pub kd_pitch: f64,
    /// The pitch integral's bound, as water [m³].
    pub pitch_integral_max_m3: f64,
    /// The depth derivative's low-pass time constant [s].
    pub derivative_filter_s: f64,
}

impl PidGains {
    /// The gains for a plant: the depth PD placed at ω = 0.12 rad/s, ζ = 1 on the heave mass
    /// (`kp = m_h ω²/(ρ g)`, `kd = 2 ζ ω m_h/(ρ g)`), the integral at ω/8; the pitch PD doubling
    /// the pendulum's stiffness with ζ = 0.7, its integral at 1/(4 periods).
    pub fn for_plant(p: &Plant) -> Self {
        let w = 0.25;
        let mh = p.heave_mass;
        let kp = mh * w * w / p.rho_g;
        let kd = 2.0 * 0.5 * mh * w / p.rho_g;
        // Pitch: moving d from aft to fore adds the moment split_moment·d (nose down).
        let k_add = p.pitch_stiffness;
        let kp_pitch = -k_add / p.split_moment;
        let stiff = p.pitch_stiffness + k_add;
        let kd_pitch = -2.0 * 0.7 * (stiff * p.pitch_inertia).sqrt() / p.split_moment;
        Self {
            kp_depth: kp,
            ki_depth: kp * w / 8.0,
            kd_depth: kd,
            depth_integral_max_m3: 10e-6,
            integral_zone_m: 0.2,
            depth_output_max_m3: 15e-6,
            kp_pitch,
            ki_pitch: kp_pitch / (4.0 * p.pitch_period()),
            kd_pitch,
            pitch_integral_max_m3: 40e-6,
            derivative_filter_s: 0.2,
        }
    }
}

/// The PID's state (serialisable).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pid {
    /// ∫ depth error dt [m s].
    pub depth_integral: f64,
    /// ∫ pitch error dt [rad s].
    pub pitch_integral: f64,
    /// The filtered depth [m].
    pub depth_filtered: f64,
    /// The filtered descent rate [m/s].
    pub rate_filtered: f64,
    /// The last pitch rate measured [rad/s].
    pub pitch_rate: f64,
    /// The last pitch measured [rad].
    pub pitch: f64,
    /// Whether the first depth has been seen.
    pub started: bool,
}

impl Default for Pid {
    fn default() -> Self {
        Self::new()
    }
}

impl Pid {
    /// At rest.
    pub fn new() -> Self {
        Self {
            depth_integral: 0.0,
            pitch_integral: 0.0,
            depth_filtered: 0.0,
            rate_filtered: 0.0,
            pitch_rate: 0.0,
            pitch: 0.0,
            started: false,
        }
    }

    /// The water targets for setpoint `sp` from measurement `m`, `dt` after the last step.
    pub fn demand(
        &mut self,
        plant: &Plant,
        g: &PidGains,
        obs: &Observer,
        m: &Measurement,
        sp: &Setpoint,
        dt: f64,
    ) -> Demand {
        if let Some(z) = m.depth_m {
            if !self.started {
                self.depth_filtered = z;
                self.started = true;
            }
            let a = (dt / g.derivative_filter_s).min(1.0);
            let previous = self.depth_filtered;
            self.depth_filtered += a * (z - self.depth_filtered);
            let rate = (self.depth_filtered - previous) / dt;
            self.rate_filtered += a * (rate - self.rate_filtered);
        }
        if let Some(t) = m.pitch_rad {
            self.pitch = t;
        }
        if let Some(q) = m.pitch_rate_rad_s {
            self.pitch_rate = q;
        }
        let e = sp.depth_m - self.depth_filtered;
        let p_d = g.kp_depth * e - g.kd_depth * self.rate_filtered;
        let out =
            |i: f64| (p_d + g.ki_depth * i).clamp(-g.depth_output_max_m3, g.depth_output_max_m3);
        let total = plant.neutral_water + out(self.depth_integral);
        let ep = sp.pitch_rad - self.pitch;
        let split_of = |i: f64| g.kp_pitch * ep + g.ki_pitch * i - g.kd_pitch * self.pitch_rate;
        let base = plant.split_for_pitch(sp.pitch_rad, total, 0.0);
        let d = split_of(self.pitch_integral);
        let raw = [base[0] + d, base[1] - d];
        let water = clamp_split(plant, raw);
        // Conditional integration: not while the output is clamped in the error's direction.
        let depth_clamped = (p_d + g.ki_depth * self.depth_integral).abs() >= g.depth_output_max_m3
            && (p_d + g.ki_depth * self.depth_integral) * e > 0.0;
        if !depth_clamped && e.abs() < g.integral_zone_m {
            let bound = g.depth_integral_max_m3 / g.ki_depth.max(1e-300);
            self.depth_integral = (self.depth_integral + e * dt).clamp(-bound, bound);
        }
        if water == raw {
            let bound = g.pitch_integral_max_m3 / g.ki_pitch.abs().max(1e-300);
            self.pitch_integral = (self.pitch_integral + ep * dt).clamp(-bound, bound);
        }
        let _ = obs;
        Demand {
            water,
            force_n: plant.rho_g * (total - plant.neutral_water),
        }
    }
}
