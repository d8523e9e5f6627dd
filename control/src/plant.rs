//! The controller's model of its vehicle, derived once from a parameter set: what the law is
//! designed from (docs/model.md §13.2). Everything here is computed from the params with the
//! model's own equations (`vbs_model::vehicle::Body`, `vbs_model::actuator::Actuator`), so a
//! fitted parameter file gives the plant of that vehicle.

use vbs_model::actuator::Actuator;
use vbs_model::params::{Params, Tank, Topology};
use vbs_model::vehicle::{Body, VehicleError};

/// The two tanks, in `[fore, aft]` order.
pub const TANKS: [Tank; 2] = [Tank::Fore, Tank::Aft];

/// The plant: body, actuator and the numbers the law is designed from.
#[derive(Debug, Clone)]
pub struct Plant {
    /// The body (components, hull, added mass, damping, free surface).
    pub body: Body,
    /// Each tank's actuator `[fore, aft]` (one motor and pump when shared).
    pub act: Actuator,
    /// Pump per tank or shared.
    pub topology: Topology,
    /// The pump's supply voltage at full throttle [V].
    pub supply_v: f64,
    /// The vent ratio of a fully open valve [1].
    pub vent_ratio_max: f64,
    /// One tank's volume [m³].
    pub tank_volume: f64,
    /// The total water at which the vehicle is neutral, W = B [m³].
    pub neutral_water: f64,
    /// The heave mass at neutral, `m + A33` [kg].
    pub heave_mass: f64,
    /// The heave drag coefficient `½ ρ Cdn π l d / 4` [N s²/m²] (docs/model.md §7.3 at q = 0).
    pub heave_drag: f64,
    /// The pitch inertia at neutral, `Iy + A55` [kg m²].
    pub pitch_inertia: f64,
    /// The pitch restoring stiffness at neutral, level: `W zg` [N m/rad].
    pub pitch_stiffness: f64,
    /// The moment of 1 m³ of water moved from the aft tank to the fore tank, level:
    /// `ρ g (x_fore − x_aft)` [N m/m³].
    pub split_moment: f64,
    /// ρ g [N/m³].
    pub rho_g: f64,
}

impl Plant {
    /// The plant of a parameter set.
    pub fn from_params(p: &Params) -> Result<Self, VehicleError> {
        let body = Body::from_params(p)?;
        let act = Actuator::from_params(p);
        let neutral_water = body.neutral_water_volume();
        let half = 0.5 * neutral_water;
        let mp = body.mass_properties([half, half]);
        let (l, d) = (body.length, body.width);
        let heave_drag = 0.5 * body.rho * body.crossflow_drag * std::f64::consts::PI * l * d / 4.0;
        let rho_g = body.rho * body.g;
        Ok(Self {
            heave_mass: mp.mass - body.added.z_wdot,
            heave_drag,
            pitch_inertia: mp.iy - body.added.m_qdot,
            pitch_stiffness: mp.weight * mp.zg,
            split_moment: rho_g * (body.tanks[0].0 - body.tanks[1].0),
            rho_g,
            body,
            act,
            topology: p.actuator.topology,
            supply_v: p.supply_voltage(),
            vent_ratio_max: p.actuator.vent_ratio_max,
            tank_volume: p.actuator.tank_volume,
            neutral_water,
        })
    }

    /// The natural pitch period at neutral, `2π √(I / (W zg))` [s] (∞ if not pitch-stable).
    pub fn pitch_period(&self) -> f64 {
        if self.pitch_stiffness > 0.0 {
            2.0 * std::f64::consts::PI * (self.pitch_inertia / self.pitch_stiffness).sqrt()
        } else {
            f64::INFINITY
        }
    }

    /// The water `[fore, aft]` [m³] that holds pitch `theta` [rad] with `total` water, given an
    /// extra nose-down moment `bias` [N m] the model does not know (the pitch observer's
    /// estimate): the static moment `g (m zg sin θ + m xg cos θ) + bias` set to 0, with the
    /// water split as `total/2 ± d`.
    pub fn split_for_pitch(&self, theta: f64, total: f64, bias: f64) -> [f64; 2] {
        let dry = self.body.mass_properties([0.0, 0.0]);
        let (mx0, mz0) = (dry.mass * dry.xg, dry.mass * dry.zg);
        let rho = self.body.rho;
        let [(xf, zf), (xa, za)] = self.body.tanks;
        let (s, c) = theta.sin_cos();
        // m xg and m zg with Vf = total/2 + d, Va = total/2 − d.
        let mx = mx0 + rho * total * 0.5 * (xf + xa);
        let mz = mz0 + rho * total * 0.5 * (zf + za);
        let (dx, dz) = (rho * (xf - xa), rho * (zf - za));
        let den = s * dz + c * dx;
        let d = if den.abs() > 1e-12 {
            -(s * mz + c * mx + bias / self.body.g) / den
        } else {
            0.0
        };
        [0.5 * total + d, 0.5 * total - d]
    }

    /// The steady flow [m³/s] of the pump at `voltage` into a tank at pressure `pg` with the
    /// ambient `pz` (the motor at rest after its spin-up: `E = R i + Kb ω`,
    /// `Ke i = Bv ω + τ(ω)`); 0 where it cannot start.
    pub fn pump_flow(&self, voltage: f64, pg: f64, pz: f64) -> f64 {
        let a = &self.act;
        let net = |w: f64| a.ke * (voltage - a.kb * w) / a.r - a.bv * w - a.pump_torque(w, pg, pz);
        if voltage <= 0.0 || net(0.0) <= 0.0 {
            return 0.0;
        }
        let (mut lo, mut hi) = (0.0, voltage / a.kb);
        for _ in 0..48 {
            let mid = 0.5 * (lo + hi);
            if net(mid) > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        a.pump_flow(0.5 * (lo + hi))
    }

    /// The steady current [A] of the pump at `voltage` delivering `flow` (its speed from the
    /// flow): `i = (E − Kb ω)/R`.
    pub fn pump_current(&self, voltage: f64, flow: f64) -> f64 {
        let a = &self.act;
        let omega = flow / (a.pump_displacement * a.volumetric_efficiency / std::f64::consts::TAU);
        (voltage - a.kb * omega) / a.r
    }

    /// The least voltage at which the pump starts against `pg − pz`: the stall balance
    /// `Ke E / R = δ (Pg − Pz) / 2π` (docs/model.md §4.1).
    pub fn start_voltage(&self, pg: f64, pz: f64) -> f64 {
        let a = &self.act;
        (a.r * a.pump_torque(0.0, pg, pz) / a.ke).max(0.0)
    }

    /// The voltage [V] that gives `flow` [m³/s] into a tank at `pg` with ambient `pz`
    /// (bisection on [`Plant::pump_flow`]), at most the supply.
    pub fn voltage_for_flow(&self, flow: f64, pg: f64, pz: f64) -> f64 {
        let e0 = self.start_voltage(pg, pz);
        if self.pump_flow(self.supply_v, pg, pz) <= flow {
            return self.supply_v;
        }
        let (mut lo, mut hi) = (e0, self.supply_v);
        for _ in 0..40 {
            let mid = 0.5 * (lo + hi);
            if self.pump_flow(mid, pg, pz) < flow {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        hi
    }

    /// The vent ratio κ [1] that lets `flow` [m³/s] out of a tank at `pg` into `pz`
    /// (eqs. 4–5 inverted: `κ/√(1−κ²) = Q / (At √(2 η Δp / ρ))`); 0 where nothing flows out.
    pub fn vent_ratio_for_flow(&self, flow: f64, pg: f64, pz: f64) -> f64 {
        let dp = pg - pz;
        if flow <= 0.0 || dp <= 0.0 {
            return 0.0;
        }
        let a = &self.act;
        let c = a.tank_area * (2.0 * a.nozzle_efficiency * dp / a.rho).sqrt();
        let r = flow / c;
        r / (1.0 + r * r).sqrt()
    }

    /// The fill [1] above which the pump at `voltage` cannot go at tank depth `z` (its stall
    /// limit, eq. 14) or the tank's rating allows.
    pub fn fill_limit(&self, voltage: f64, z: f64) -> f64 {
        self.act
            .stall_fill_limit(voltage, z)
            .min(self.act.pressure_fill_limit())
    }

    /// Each tank's depth `[fore, aft]` at CB depth `z` and pitch `theta`.
    pub fn tank_depths(&self, z: f64, theta: f64) -> [f64; 2] {
        self.body.tank_depths(z, theta)
    }

    /// The buoyancy [N] the free surface leaves immersed at CB depth `z`, pitch `theta`, and its
    /// slope in depth [N/m].
    pub fn immersed_buoyancy(&self, z: f64, theta: f64) -> (f64, f64) {
        let b = self.body.immersion(z, theta).buoyancy;
        let h = 1e-4;
        let b1 = self.body.immersion(z + h, theta).buoyancy;
        (b, (b1 - b) / h)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn demo() -> Plant {
        Plant::from_params(&Params::demo_platform().unwrap()).unwrap()
    }

    #[test]
    fn the_split_for_a_pitch_gives_that_static_pitch() {
        // Body::static_pitch (tan θ0 = −xg/zg, docs/model.md §7.1) of the split found.
        let p = demo();
        for deg in [-20.0_f64, -5.0, 0.0, 10.0, 25.0] {
            let vw = p.split_for_pitch(deg.to_radians(), p.neutral_water, 0.0);
            assert!((vw[0] + vw[1] - p.neutral_water).abs() < 1e-15);
            let back = p.body.static_pitch(vw).to_degrees();
            assert!((back - deg).abs() < 1e-9, "{deg}: {back}");
        }
    }

    #[test]
    fn pump_flow_and_its_inverses_agree() {
        let p = demo();
        let (pg, pz) = (
            p.act.gas_pressure(0.8 * p.tank_volume),
            p.act.ambient_pressure(1.5),
        );
        // At the start voltage the pump is at its stall balance: no flow.
        let e0 = p.start_voltage(pg, pz);
        assert!(p.pump_flow(e0 * 0.999, pg, pz) == 0.0);
        assert!(p.pump_flow(e0 * 1.01, pg, pz) > 0.0);
        for e in [1.0, 3.0, 11.1] {
            let q = p.pump_flow(e, pg, pz);
            let back = p.voltage_for_flow(q, pg, pz);
            assert!((back - e).abs() < 1e-6, "{e}: {back}");
            // The steady current balances the load torque: Ke i = Bv ω + τ(ω).
            let i = p.pump_current(e, q);
            let a = &p.act;
            let omega = (e - a.r * i) / a.kb;
            let tau = a.pump_torque(omega, pg, pz);
            assert!((a.ke * i - a.bv * omega - tau).abs() < 1e-9);
        }
        let k = p.vent_ratio_for_flow(2e-6, pg, pz);
        assert!((p.act.vent_flow(k, pg, pz) - 2e-6).abs() < 1e-15);
    }
}
