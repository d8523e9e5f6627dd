//! The observer: what the controller knows of the vehicle beyond its measurements
//! (docs/model.md §13.3).
//!
//! - The water in each tank, dead-reckoned from the commands it gave: the pump's steady flow at
//!   the commanded voltage against the estimated tank pressure, the vent flow of eqs. 4–5 at the
//!   commanded ratio (the model's own equations, [`Plant`]).
//! - Heave: an extended Kalman filter on `[Z, Ż, β]` with the model's vertical force
//!   `W(V̂) − B′(Z, θ) − β` (the free surface included) and heave drag, fed by the depth
//!   sensor; `β` [N] is the net buoyancy the model does not know (a mismatch of the vehicle's
//!   buoyancy, an error of the dead-reckoned water, a disturbance), a random walk whose
//!   variance grows with the water moved.
//! - Pitch: an extended Kalman filter on `[θ, q, μ]` with the model's restoring moment at the
//!   estimated water and the strip damping, fed by the pitch and pitch-rate sensors; `μ` [N m]
//!   is the nose-down moment the model does not know (a shifted CB or CG, the split's error).

use crate::plant::Plant;
use crate::types::{Command, Measurement};
use nalgebra::{Matrix2, Matrix3, Vector2, Vector3};
use serde::{Deserialize, Serialize};

/// The observer's noise model (standard deviations), from the sensors and the plant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ObserverTuning {
    /// Depth sensor noise [m].
    pub depth_sigma_m: f64,
    /// Pitch sensor noise [rad].
    pub pitch_sigma_rad: f64,
    /// Pitch-rate sensor noise [rad/s].
    pub rate_sigma_rad_s: f64,
    /// Unmodelled heave acceleration (pitch coupling, glide) [m/s² per √s].
    pub heave_accel_sigma: f64,
    /// The random walk of β with nothing moving [N per √s].
    pub buoyancy_walk_n: f64,
    /// β's uncertainty per unit of water moved (the flows' modelling error) [1]: moving ΔV
    /// adds `(fraction ρ g ΔV)²` to its variance.
    pub flow_error_fraction: f64,
    /// Unmodelled pitch acceleration [rad/s² per √s].
    pub pitch_accel_sigma: f64,
    /// The random walk of μ with nothing moving [N m per √s].
    pub moment_walk_nm: f64,
    /// β at the start, its standard deviation [N] (the vehicle's buoyancy as the params know
    /// it; the water at the start as assumed).
    pub initial_buoyancy_sigma_n: f64,
    /// μ at the start, its standard deviation [N m].
    pub initial_moment_sigma_nm: f64,
}

impl Default for ObserverTuning {
    fn default() -> Self {
        Self {
            depth_sigma_m: 0.003,
            pitch_sigma_rad: 0.2_f64.to_radians(),
            rate_sigma_rad_s: 0.01,
            heave_accel_sigma: 2e-4,
            buoyancy_walk_n: 2e-5,
            flow_error_fraction: 0.15,
            pitch_accel_sigma: 2e-3,
            moment_walk_nm: 2e-5,
            initial_buoyancy_sigma_n: 0.1,
            initial_moment_sigma_nm: 0.05,
        }
    }
}

/// The observer's state (serialisable: an FMU saves it).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Observer {
    /// Dead-reckoned water `[fore, aft]` [m³].
    pub water: [f64; 2],
    /// Heave estimate `[Z, Ż, β]` [m, m/s, N].
    pub heave: [f64; 3],
    /// Its covariance (row major).
    pub heave_cov: [f64; 9],
    /// Pitch estimate `[θ, q, μ]` [rad, rad/s, N m].
    pub pitch: [f64; 3],
    /// Its covariance (row major).
    pub pitch_cov: [f64; 9],
    /// The water moved in the last step `[fore, aft]` [m³] (pumped in > 0, vented < 0).
    pub moved: [f64; 2],
    /// The water moved since the actuators were last at rest [m³] (the present move's).
    pub move_volume: f64,
    /// The last pump current measured [A].
    pub pump_current_a: f64,
    /// Whether the first measurement has been taken (the filters start from it).
    pub started: bool,
}

fn m3(a: &[f64; 9]) -> Matrix3<f64> {
    Matrix3::from_row_slice(a)
}

fn a9(m: &Matrix3<f64>) -> [f64; 9] {
    let mut out = [0.0; 9];
    for r in 0..3 {
        for c in 0..3 {
            out[3 * r + c] = m[(r, c)];
        }
    }
    out
}

impl Observer {
    /// At the start: water `water` (the fills the run starts from), nothing else known yet.
    pub fn new(water: [f64; 2], tuning: &ObserverTuning) -> Self {
        let hv = Matrix3::from_diagonal(&Vector3::new(
            1.0,
            0.01,
            tuning.initial_buoyancy_sigma_n.powi(2),
        ));
        let pv = Matrix3::from_diagonal(&Vector3::new(
            0.1,
            0.01,
            tuning.initial_moment_sigma_nm.powi(2),
        ));
        Self {
            water,
            heave: [0.0; 3],
            heave_cov: a9(&hv),
            pitch: [0.0; 3],
            pitch_cov: a9(&pv),
            moved: [0.0; 2],
            move_volume: 0.0,
            pump_current_a: 0.0,
            started: false,
        }
    }

    /// The estimated net downward force [N] on the vehicle at depth `z`, pitch `theta`, with
    /// the unknown buoyancy `beta`, and its slope in depth.
    fn heave_force(&self, plant: &Plant, z: f64, theta: f64, beta: f64) -> (f64, f64) {
        let mp = plant.body.mass_properties(self.water);
        let (b, db) = plant.immersed_buoyancy(z, theta);
        (mp.weight - b - beta, -db)
    }

    /// The flows `[fore, aft]` [m³/s] of command `u` at the estimated water, depth and pitch.
    pub fn flows(&self, plant: &Plant, u: &Command) -> [f64; 2] {
        let zt = plant.tank_depths(self.heave[0], self.pitch[0]);
        let mut q = [0.0; 2];
        for k in 0..2 {
            let pg = plant.act.gas_pressure(self.water[k]);
            let pz = plant.act.ambient_pressure(zt[k]);
            let pump = plant.pump_flow(u.voltage[k], pg, pz);
            let vent = if self.water[k] > 0.0 {
                plant.act.vent_flow(u.vent_ratio[k], pg, pz)
            } else {
                0.0
            };
            q[k] = pump - vent;
        }
        q
    }

    /// Advance by `dt` [s] with command `u` in force over it, then take in measurement `m`.
    pub fn step(
        &mut self,
        plant: &Plant,
        tuning: &ObserverTuning,
        dt: f64,
        u: &Command,
        m: &Measurement,
    ) {
        if !self.started {
            // The filters start from the first depth (the water is dead-reckoned from the
            // start: nothing moves before the controller has seen the vehicle).
            if m.depth_m.is_none() {
                return;
            }
            self.start(m);
            return;
        }
        // Water: the modelled flows over the step.
        let q = self.flows(plant, u);
        for (k, qk) in q.iter().enumerate() {
            let before = self.water[k];
            self.water[k] = (self.water[k] + qk * dt).clamp(0.0, 0.999 * plant.tank_volume);
            self.moved[k] = self.water[k] - before;
        }
        if let Some(i) = m.pump_current_a {
            self.pump_current_a = i;
        }
        let delta = self.moved[0].abs() + self.moved[1].abs();
        let grown = 2.0 * self.move_volume * delta + delta * delta;
        self.predict_heave(plant, tuning, dt, grown);
        self.predict_pitch(plant, tuning, dt, grown);
        self.move_volume = if delta > 0.0 {
            self.move_volume + delta
        } else {
            0.0
        };
        if let Some(z) = m.depth_m {
            self.update_heave(tuning, z);
        }
        self.update_pitch(tuning, m.pitch_rad, m.pitch_rate_rad_s);
    }

    fn start(&mut self, m: &Measurement) {
        if let Some(z) = m.depth_m {
            self.heave[0] = z;
        }
        if let Some(t) = m.pitch_rad {
            self.pitch[0] = t;
        }
        if let Some(q) = m.pitch_rate_rad_s {
            self.pitch[1] = q;
        }
        self.started = true;
    }

    fn predict_heave(&mut self, plant: &Plant, tuning: &ObserverTuning, dt: f64, grown: f64) {
        let [z, v, beta] = self.heave;
        let theta = self.pitch[0];
        let im = plant.body.immersion(z, theta);
        let mass = plant.body.mass_properties(self.water).mass - im.phi * plant.body.added.z_wdot;
        let k = im.phi * plant.heave_drag;
        let (f, df_dz) = self.heave_force(plant, z, theta, beta);
        // Semi-implicit Euler (the waterplane makes the floating heave stiff for explicit Euler).
        let acc = (f - k * v * v.abs()) / mass;
        let v1 = v + acc * dt;
        let z1 = z + v1 * dt;
        self.heave = [z1, v1, beta];
        let a_v = 1.0 - 2.0 * k * v.abs() * dt / mass;
        let a_z = df_dz * dt / mass;
        let a_b = -dt / mass;
        let f_jac = Matrix3::new(
            1.0 + a_z * dt,
            a_v * dt,
            a_b * dt,
            a_z,
            a_v,
            a_b,
            0.0,
            0.0,
            1.0,
        );
        // A flow model's error is a bias: over a move of M it is `fraction ρ g M`; the
        // variance grows by `(fraction ρ g)² ((M + δ)² − M²)` as the move grows by δ.
        let flow_var = (tuning.flow_error_fraction * plant.rho_g).powi(2) * grown;
        let qn = Matrix3::from_diagonal(&Vector3::new(
            0.0,
            tuning.heave_accel_sigma.powi(2) * dt,
            tuning.buoyancy_walk_n.powi(2) * dt + flow_var,
        ));
        let p = m3(&self.heave_cov);
        self.heave_cov = a9(&(f_jac * p * f_jac.transpose() + qn));
    }

    fn update_heave(&mut self, tuning: &ObserverTuning, z_meas: f64) {
        let p = m3(&self.heave_cov);
        let r = tuning.depth_sigma_m.powi(2);
        // The sensor reads 0 above the surface.
        let predicted = self.heave[0].max(0.0);
        let h = Vector3::new(if self.heave[0] > 0.0 { 1.0 } else { 0.0 }, 0.0, 0.0);
        let s = (h.transpose() * p * h)[(0, 0)] + r;
        let k = p * h / s;
        let innov = z_meas - predicted;
        let x = Vector3::from(self.heave) + k * innov;
        self.heave = [x[0], x[1], x[2]];
        let i_kh = Matrix3::identity() - k * h.transpose();
        // Joseph form: stays symmetric positive definite.
        let pn = i_kh * p * i_kh.transpose() + k * r * k.transpose();
        self.heave_cov = a9(&pn);
    }

    /// The modelled pitch acceleration at `(θ, q)` with moment bias `mu`, the water and depth
    /// estimated.
    fn pitch_accel(&self, plant: &Plant, theta: f64, q: f64, mu: f64) -> f64 {
        let body = &plant.body;
        let z = self.heave[0];
        let mp = body.mass_properties(self.water);
        let (s, c) = theta.sin_cos();
        let im = body.immersion(z, theta);
        let g3 = body.restoring(&mp, &im, s, c)[2];
        let d3 = body.damping([0.0, 0.0, q])[2] * im.phi;
        let inertia = mp.iy - im.phi * body.added.m_qdot;
        -(g3 + mu + d3) / inertia
    }

    fn predict_pitch(&mut self, plant: &Plant, tuning: &ObserverTuning, dt: f64, grown: f64) {
        let [theta, q, mu] = self.pitch;
        let acc = self.pitch_accel(plant, theta, q, mu);
        let q1 = q + acc * dt;
        let theta1 = theta + q1 * dt;
        self.pitch = [theta1, q1, mu];
        let h = 1e-5;
        let da_dth = (self.pitch_accel(plant, theta + h, q, mu) - acc) / h;
        let da_dq = (self.pitch_accel(plant, theta, q + h, mu) - acc) / h;
        let da_dmu = (self.pitch_accel(plant, theta, q, mu + 1e-4) - acc) / 1e-4;
        let (aq, aa, am) = (da_dq * dt, da_dth * dt, da_dmu * dt);
        let f_jac = Matrix3::new(
            1.0 + aa * dt,
            (1.0 + aq) * dt,
            am * dt,
            aa,
            1.0 + aq,
            am,
            0.0,
            0.0,
            1.0,
        );
        let moved_var = (tuning.flow_error_fraction * 0.5 * plant.split_moment).powi(2) * grown;
        let qn = Matrix3::from_diagonal(&Vector3::new(
            0.0,
            tuning.pitch_accel_sigma.powi(2) * dt,
            tuning.moment_walk_nm.powi(2) * dt + moved_var,
        ));
        let p = m3(&self.pitch_cov);
        self.pitch_cov = a9(&(f_jac * p * f_jac.transpose() + qn));
    }

    fn update_pitch(&mut self, tuning: &ObserverTuning, theta: Option<f64>, rate: Option<f64>) {
        let p = m3(&self.pitch_cov);
        let x = Vector3::from(self.pitch);
        match (theta, rate) {
            (Some(th), Some(q)) => {
                let h = nalgebra::Matrix2x3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0);
                let r = Matrix2::from_diagonal(&Vector2::new(
                    tuning.pitch_sigma_rad.powi(2),
                    tuning.rate_sigma_rad_s.powi(2),
                ));
                let s = h * p * h.transpose() + r;
                let Some(s_inv) = s.try_inverse() else {
                    return;
                };
                let k = p * h.transpose() * s_inv;
                let innov = Vector2::new(th - x[0], q - x[1]);
                let xn = x + k * innov;
                let i_kh = Matrix3::identity() - k * h;
                let pn = i_kh * p * i_kh.transpose() + k * r * k.transpose();
                self.pitch = [xn[0], xn[1], xn[2]];
                self.pitch_cov = a9(&pn);
            }
            (Some(th), None) => self.scalar_pitch_update(0, th, tuning.pitch_sigma_rad),
            (None, Some(q)) => self.scalar_pitch_update(1, q, tuning.rate_sigma_rad_s),
            (None, None) => {}
        }
    }

    fn scalar_pitch_update(&mut self, idx: usize, value: f64, sigma: f64) {
        let p = m3(&self.pitch_cov);
        let mut h = Vector3::zeros();
        h[idx] = 1.0;
        let r = sigma * sigma;
        let s = (h.transpose() * p * h)[(0, 0)] + r;
        let k = p * h / s;
        let x = Vector3::from(self.pitch) + k * (value - self.pitch[idx]);
        let i_kh = Matrix3::identity() - k * h.transpose();
        self.pitch = [x[0], x[1], x[2]];
        self.pitch_cov = a9(&(i_kh * p * i_kh.transpose() + k * r * k.transpose()));
    }

    /// The standard deviation of β [N].
    pub fn buoyancy_sigma(&self) -> f64 {
        self.heave_cov[8].max(0.0).sqrt()
    }
}
