//! One ballast tank actuator: DC motor, pump, captive air and vent valve (docs/model.md §2).
//!
//! Continuous state `x = [ω, i, Vw]`: pump shaft speed [rad/s], motor current [A], water
//! volume in the tank [m³]. Inputs: motor voltage `E ≥ 0` [V], vent area ratio `0 ≤ κ < 1`,
//! and the depth `Z` of the tank [m].
//!
//! The constraints of docs/model.md §3 are modes with state events:
//! - the rotor turns one way only: once `ω` reaches 0 it is *held* (by the check valve or
//!   stalled) while `Ke i − τ(ω = 0) < 0`, and released when the motor torque exceeds the load;
//! - the bladder cannot hold less than nothing: at `Vw = 0` venting stops (*empty*) until the
//!   net flow turns inward;
//! - the practical *stall* of a powered pump: its speed falls below 1 % of the no-load speed
//!   `E/Kb` after having exceeded 10 % of it (docs/model.md §3; both fractions are parameters of
//!   [`StallCriterion`]);
//! - warnings: the tank pressure reaching its rating `Pg,f`, and the ambient exceeding the
//!   tank pressure (reverse vent flow, and water driving the pump forward).

pub use crate::events::EventKind;
use crate::params::{Environment, Params};
use crate::words::{Reader, Words};
use std::f64::consts::PI;

mod modes;
mod slopes;
pub use slopes::MotorSlopes;

/// Index of the pump speed ω in the state.
pub const OMEGA: usize = 0;
/// Index of the motor current i in the state.
pub const CURRENT: usize = 1;
/// Index of the water volume Vw in the state.
pub const VOLUME: usize = 2;

/// Event slots of a pump (its rotor and its stall), in [`Actuator::pump_event_functions`].
pub const PUMP_SLOTS: usize = 2;
/// Pump slot: rotor stops (free) / is released (held).
pub const PUMP_SLOT_ROTOR: usize = 0;
/// Pump slot: powered pump arms (speed above the run fraction) / stalls (below the stall fraction).
pub const PUMP_SLOT_STALL: usize = 1;
/// Event slots of a tank (bladder, rating, ambient), in [`Actuator::tank_event_functions`].
pub const TANK_SLOTS: usize = 3;
/// Tank slot: bladder empties (normal) / refills (empty).
pub const TANK_SLOT_BLADDER: usize = 0;
/// Tank slot: tank pressure crosses its rating.
pub const TANK_SLOT_PRESSURE: usize = 1;
/// Tank slot: ambient pressure crosses the tank pressure.
pub const TANK_SLOT_AMBIENT: usize = 2;

/// Number of event slots of one actuator (its pump's, then its tank's).
pub const EVENT_SLOTS: usize = PUMP_SLOTS + TANK_SLOTS;
/// Actuator slot of the rotor.
pub const SLOT_ROTOR: usize = PUMP_SLOT_ROTOR;
/// Actuator slot of the stall.
pub const SLOT_STALL: usize = PUMP_SLOT_STALL;
/// Actuator slot of the bladder.
pub const SLOT_BLADDER: usize = PUMP_SLOTS + TANK_SLOT_BLADDER;
/// Actuator slot of the tank rating.
pub const SLOT_PRESSURE: usize = PUMP_SLOTS + TANK_SLOT_PRESSURE;
/// Actuator slot of the ambient pressure.
pub const SLOT_AMBIENT: usize = PUMP_SLOTS + TANK_SLOT_AMBIENT;

/// When a powered pump counts as stalled (docs/model.md §3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StallCriterion {
    /// The pump must first exceed this fraction of its no-load speed `E/Kb` (default 0.10).
    pub run_fraction: f64,
    /// It has stalled when its speed then falls below this fraction (default 0.01).
    pub stall_fraction: f64,
}

impl Default for StallCriterion {
    fn default() -> Self {
        Self {
            run_fraction: 0.10,
            stall_fraction: 0.01,
        }
    }
}

/// The actuator's constants, resolved to SI (precharge derived, environment included).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Constants {
    /// Water density ρ [kg/m³].
    pub rho: f64,
    /// Gravitational acceleration g [m/s²].
    pub g: f64,
    /// Atmospheric pressure [Pa].
    pub p_atm: f64,
    /// Tank volume Vt [m³].
    pub tank_volume: f64,
    /// Tank cross-section At [m²].
    pub tank_area: f64,
    /// Precharge Pg0 [Pa].
    pub precharge: f64,
    /// Tank pressure rating Pg,f [Pa].
    pub pressure_limit: f64,
    /// Tubing cross-section Ap [m²].
    pub tubing_area: f64,
    /// Vent nozzle efficiency η [1].
    pub nozzle_efficiency: f64,
    /// Vent ratio of the fully open valve [1].
    pub vent_ratio_max: f64,
    /// Pump displacement δ [m³/rev].
    pub pump_displacement: f64,
    /// Volumetric efficiency μ [1].
    pub volumetric_efficiency: f64,
    /// Torque constant Ke [N m/A].
    pub ke: f64,
    /// Speed constant Kb [V s/rad].
    pub kb: f64,
    /// Resistance R [Ω].
    pub r: f64,
    /// Inductance L [H].
    pub l: f64,
    /// Inertia J [kg m²].
    pub j: f64,
    /// Viscous damping Bv [N m s/rad].
    pub bv: f64,
    /// Initial fill fraction [1].
    pub initial_fill: f64,
    /// Nominal voltage [V].
    pub nominal_voltage: f64,
    /// The stall criterion.
    pub stall: StallCriterion,
}

/// Coefficients derived once from the constants, for the right-hand side.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Derived {
    /// Pg0 Vt [Pa m³].
    pg0_vt: f64,
    /// δ μ / 2π [m³/rad].
    k_flow: f64,
    /// δ / 2π [m³/rad].
    k_tau: f64,
    /// ρ / (2 Ap²) [kg/m⁷].
    dyn_coef: f64,
    /// ρ g [Pa/m].
    rho_g: f64,
    /// 1/J, 1/L.
    inv_j: f64,
    inv_l: f64,
    /// At sqrt(2 η / ρ) [m³/s/√Pa].
    vent_coef: f64,
}

/// One actuator: its [`Constants`] (readable through `Deref`) and the coefficients derived
/// from them. Build it with [`Actuator::new`]; change a constant by building a new one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Actuator {
    c: Constants,
    d: Derived,
}

impl std::ops::Deref for Actuator {
    type Target = Constants;
    fn deref(&self) -> &Constants {
        &self.c
    }
}

/// The actuator's inputs.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Input {
    /// Motor voltage E [V], ≥ 0.
    pub voltage: f64,
    /// Vent area ratio κ = Av/At [1], in `[0, 1)`.
    pub vent_ratio: f64,
}

/// The rotor's mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Rotor {
    /// Turning (or free to turn): `J dω/dt = Ke i − Bv ω − τ`.
    Free,
    /// Held at ω = 0 by the check valve (or stalled): `dω/dt = 0`.
    #[default]
    Held,
}

/// The discrete state of a motor and pump.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PumpModes {
    /// Rotor free or held.
    pub rotor: Rotor,
    /// The powered pump has exceeded the run fraction of its no-load speed.
    pub armed: bool,
    /// The powered pump has stalled (until re-armed or re-powered).
    pub stalled: bool,
}

/// The discrete state of a tank.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct TankModes {
    /// Bladder empty (Vw held at 0 while the net flow is outward).
    pub empty: bool,
    /// The tank pressure is above its rating.
    pub over_pressure: bool,
    /// The ambient pressure is above the tank pressure.
    pub ambient_above: bool,
}

/// The discrete state of one actuator: its pump and its tank.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Modes {
    /// The pump.
    pub pump: PumpModes,
    /// The tank.
    pub tank: TankModes,
}

/// The pressures of the tank a pump feeds, as its load sees them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Feed {
    /// Tank pressure Pg [Pa].
    pub pg: f64,
    /// Ambient pressure at the tank Pz [Pa].
    pub pz: f64,
}

/// The motor and pump's right-hand side and intermediates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotorEval {
    /// dω/dt [rad/s²].
    pub domega: f64,
    /// di/dt [A/s].
    pub di: f64,
    /// Pump flow Qp [m³/s].
    pub flow: f64,
    /// Load torque τ [N m].
    pub torque: f64,
}

/// The right-hand side and its intermediates at one state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Evaluation {
    /// `d[ω, i, Vw]/dt`.
    pub dx: [f64; 3],
    /// Pg [Pa].
    pub tank_pressure: f64,
    /// Pz [Pa].
    pub ambient_pressure: f64,
    /// Qp [m³/s].
    pub pump_flow: f64,
    /// Qv [m³/s] (0 while empty).
    pub vent_flow: f64,
    /// Pump load torque τ [N m].
    pub torque: f64,
}

/// Instantaneous derived quantities.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outputs {
    /// Water volume Vw [m³].
    pub water_volume: f64,
    /// Fill fraction h = Vw/Vt [1].
    pub fill_fraction: f64,
    /// Net water flow into the tank dVw/dt [m³/s].
    pub flow_rate: f64,
    /// Pump flow Qp [m³/s].
    pub pump_flow: f64,
    /// Vent flow out of the tank Qv [m³/s] (negative: backwards into the tank).
    pub vent_flow: f64,
    /// Captive-air pressure Pg [Pa].
    pub tank_pressure: f64,
    /// Ambient pressure Pz [Pa].
    pub ambient_pressure: f64,
    /// Motor current i [A].
    pub current: f64,
    /// Pump speed ω [rad/s].
    pub pump_speed: f64,
    /// Pump load torque τ [N m].
    pub pump_torque: f64,
    /// Water mass ρ Vw [kg].
    pub water_mass: f64,
    /// Electrical power E i [W].
    pub power: f64,
    /// Fluid power Qp (Pg − Patm) [W].
    pub fluid_power: f64,
    /// Instantaneous efficiency β = dVw/dt (Pg − Patm)/(E i) (eq. 15), 0 when E i ≤ 0.
    pub efficiency: f64,
    /// Whether the pump is stalled (held while powered, or past the stall criterion).
    pub stalled: bool,
}

impl Actuator {
    /// An actuator with these constants.
    pub fn new(c: Constants) -> Self {
        let d = Derived {
            pg0_vt: c.precharge * c.tank_volume,
            k_flow: c.pump_displacement * c.volumetric_efficiency / (2.0 * PI),
            k_tau: c.pump_displacement / (2.0 * PI),
            dyn_coef: 0.5 * c.rho / (c.tubing_area * c.tubing_area),
            rho_g: c.rho * c.g,
            inv_j: 1.0 / c.j,
            inv_l: 1.0 / c.l,
            vent_coef: c.tank_area * (2.0 * c.nozzle_efficiency / c.rho).sqrt(),
        };
        Self { c, d }
    }

    /// The constants.
    pub fn constants(&self) -> &Constants {
        &self.c
    }

    /// The actuator of a parameter set (its precharge resolved by eq. 3 where not given).
    pub fn from_params(p: &Params) -> Self {
        Self::new(Self::constants_of(p, &p.environment))
    }

    fn constants_of(p: &Params, env: &Environment) -> Constants {
        let a = &p.actuator;
        Constants {
            rho: env.rho,
            g: env.g,
            p_atm: env.p_atm,
            tank_volume: a.tank_volume,
            tank_area: a.tank_area,
            precharge: p.precharge(),
            pressure_limit: a.pressure_limit,
            tubing_area: a.tubing_area,
            nozzle_efficiency: a.nozzle_efficiency,
            vent_ratio_max: a.vent_ratio_max,
            pump_displacement: a.pump_displacement,
            volumetric_efficiency: a.volumetric_efficiency,
            ke: a.motor_torque_constant,
            kb: a.motor_speed_constant,
            r: a.motor_resistance,
            l: a.motor_inductance,
            j: a.inertia,
            bv: a.viscous_damping,
            initial_fill: a.initial_fill,
            nominal_voltage: a.nominal_voltage,
            stall: StallCriterion::default(),
        }
    }

    /// Ambient pressure at depth `z`: `Patm + ρ g max(Z, 0)`.
    #[inline]
    pub fn ambient_pressure(&self, z: f64) -> f64 {
        self.p_atm + self.d.rho_g * z.max(0.0)
    }

    /// Eq. 2: captive-air pressure `Pg0 Vt / (Vt − Vw)`; infinite at and beyond a full tank.
    #[inline]
    pub fn gas_pressure(&self, vw: f64) -> f64 {
        let air = self.tank_volume - vw;
        if air > 0.0 {
            self.d.pg0_vt / air
        } else {
            f64::INFINITY
        }
    }

    /// Eq. 8: pump flow `δ ω μ / 2π`.
    #[inline]
    pub fn pump_flow(&self, omega: f64) -> f64 {
        self.d.k_flow * omega
    }

    /// Eqs. 6–7: pump load torque `δ (Pg − ρ/2 (Qp/Ap)² − Pz) / 2π`.
    #[inline]
    pub fn pump_torque(&self, omega: f64, pg: f64, pz: f64) -> f64 {
        let q = self.pump_flow(omega);
        self.d.k_tau * (pg - self.d.dyn_coef * q * q - pz)
    }

    /// Eqs. 4–5: vent flow out of the tank,
    /// `κ At sign(Pg − Pz) sqrt(2 η |Pg − Pz| / (ρ (1 − κ²)))`.
    #[inline]
    pub fn vent_flow(&self, kappa: f64, pg: f64, pz: f64) -> f64 {
        if kappa <= 0.0 {
            return 0.0;
        }
        let dp = pg - pz;
        let q = kappa * self.d.vent_coef * (dp.abs() / (1.0 - kappa * kappa)).sqrt();
        q.copysign(dp)
    }

    /// The pressures a pump feeding a tank with `vw` at depth `z` works against.
    #[inline]
    pub fn feed(&self, vw: f64, z: f64) -> Feed {
        Feed {
            pg: self.gas_pressure(vw),
            pz: self.ambient_pressure(z),
        }
    }

    /// Eqs. 6–10 for a motor and pump at `(ω, i)` feeding a tank at `feed`.
    #[inline]
    pub fn motor(&self, pm: &PumpModes, voltage: f64, omega: f64, i: f64, feed: Feed) -> MotorEval {
        let qp = self.pump_flow(omega);
        let torque = self.d.k_tau * (feed.pg - self.d.dyn_coef * qp * qp - feed.pz);
        let domega = match pm.rotor {
            Rotor::Held => 0.0,
            Rotor::Free => (self.ke * i - self.bv * omega - torque) * self.d.inv_j,
        };
        MotorEval {
            domega,
            di: (voltage - self.r * i - self.kb * omega) * self.d.inv_l,
            flow: qp,
            torque,
        }
    }

    /// Eq. 11 for a tank receiving pump flow `inflow`: `(dVw/dt, Qv)`.
    #[inline]
    pub fn tank(&self, tm: &TankModes, kappa: f64, feed: Feed, inflow: f64) -> (f64, f64) {
        if tm.empty {
            (0.0, 0.0)
        } else {
            let qv = self.vent_flow(kappa, feed.pg, feed.pz);
            (inflow - qv, qv)
        }
    }

    /// Everything the right-hand side of one actuator computes (its pump feeding its tank).
    #[inline]
    pub fn evaluate(&self, m: &Modes, u: &Input, z: f64, x: &[f64; 3]) -> Evaluation {
        let feed = self.feed(x[VOLUME], z);
        let me = self.motor(&m.pump, u.voltage, x[OMEGA], x[CURRENT], feed);
        let (dvw, qv) = self.tank(&m.tank, u.vent_ratio, feed, me.flow);
        Evaluation {
            dx: [me.domega, me.di, dvw],
            tank_pressure: feed.pg,
            ambient_pressure: feed.pz,
            pump_flow: me.flow,
            vent_flow: qv,
            torque: me.torque,
        }
    }

    /// The no-load speed `E/Kb` [rad/s].
    #[inline]
    pub fn no_load_speed(&self, voltage: f64) -> f64 {
        voltage / self.kb
    }

    /// Eq. 14: the stall fill-fraction limit at voltage `E` and depth `Z`,
    /// `1 − Pg0 / (2π Ke E / (R δ) + Patm + ρ g Z)`. Negative: the pump cannot start.
    pub fn stall_fill_limit(&self, voltage: f64, z: f64) -> f64 {
        1.0 - self.precharge
            / (self.stall_pressure(voltage) + self.ambient_pressure(z) - self.p_atm)
    }

    /// The highest tank pressure the stalled pump holds at the surface,
    /// `2π Ke E / (R δ) + Patm` [Pa].
    pub fn stall_pressure(&self, voltage: f64) -> f64 {
        2.0 * PI * self.ke * voltage / (self.r * self.pump_displacement) + self.p_atm
    }

    /// The tank-rating fill limit `1 − Pg0 / Pg,f`.
    pub fn pressure_fill_limit(&self) -> f64 {
        1.0 - self.precharge / self.pressure_limit
    }

    /// Eq. 18: isothermal compression work `Pg0 Vt ln(Vt / (Vt − Vw))` [J].
    pub fn compression_work(&self, vw: f64) -> f64 {
        self.precharge * self.tank_volume * (self.tank_volume / (self.tank_volume - vw)).ln()
    }

    /// Characteristic magnitudes of `[ω, i, Vw]` for error control at voltage scale `e`.
    pub fn scales(&self) -> [f64; 3] {
        let e = self.nominal_voltage.max(1e-3);
        [e / self.kb, e / self.r, self.tank_volume]
    }

    /// Load torque at rest, τ(ω = 0) [N m].
    #[inline]
    fn rest_torque(&self, feed: Feed) -> f64 {
        self.d.k_tau * (feed.pg - feed.pz)
    }

    /// The right-hand side of eqs. 9–11 in the given modes.
    #[inline]
    pub fn derivatives(&self, m: &Modes, u: &Input, z: f64, x: &[f64; 3]) -> [f64; 3] {
        self.evaluate(m, u, z, x).dx
    }

    /// The Jacobian `∂f/∂x` of [`Actuator::derivatives`] (rows and columns `[ω, i, Vw]`).
    pub fn jacobian(&self, m: &Modes, u: &Input, z: f64, x: &[f64; 3]) -> [[f64; 3]; 3] {
        let (omega, vw) = (x[OMEGA], x[VOLUME]);
        let pz = self.ambient_pressure(z);
        let pg = self.gas_pressure(vw);
        let dpg_dvw = pg * pg / self.d.pg0_vt;
        let dqp_domega = self.d.k_flow;
        let qp = dqp_domega * omega;
        let k_tau = self.d.k_tau;
        let dtau_domega = -k_tau * 2.0 * self.d.dyn_coef * qp * dqp_domega;
        let dtau_dvw = k_tau * dpg_dvw;
        let mut jac = [[0.0; 3]; 3];
        if m.pump.rotor == Rotor::Free {
            jac[OMEGA][OMEGA] = (-self.bv - dtau_domega) / self.j;
            jac[OMEGA][CURRENT] = self.ke / self.j;
            jac[OMEGA][VOLUME] = -dtau_dvw / self.j;
        }
        jac[CURRENT][OMEGA] = -self.kb / self.l;
        jac[CURRENT][CURRENT] = -self.r / self.l;
        if !m.tank.empty {
            jac[VOLUME][OMEGA] = dqp_domega;
            jac[VOLUME][VOLUME] = -self.vent_flow_slope(u.vent_ratio, pg, pz) * dpg_dvw;
        }
        jac
    }

    /// `∂Qv/∂Pg` (the slope is unbounded where Pg = Pz: it is capped at a 1 Pa difference).
    #[inline]
    fn vent_flow_slope(&self, kappa: f64, pg: f64, pz: f64) -> f64 {
        if kappa <= 0.0 {
            return 0.0;
        }
        let c = kappa * self.d.vent_coef / (1.0 - kappa * kappa).sqrt();
        c / (2.0 * (pg - pz).abs().max(1.0).sqrt())
    }

    /// The state at rest with fill fraction `h`.
    pub fn rest_state(&self, h: f64) -> [f64; 3] {
        [0.0, 0.0, h * self.tank_volume]
    }

    /// Derived outputs.
    pub fn outputs(&self, m: &Modes, u: &Input, z: f64, x: &[f64; 3]) -> Outputs {
        let (omega, i, vw) = (x[OMEGA], x[CURRENT], x[VOLUME]);
        let pz = self.ambient_pressure(z);
        let pg = self.gas_pressure(vw);
        let qp = self.pump_flow(omega);
        let qv = if m.tank.empty {
            0.0
        } else {
            self.vent_flow(u.vent_ratio, pg, pz)
        };
        let flow = if m.tank.empty { 0.0 } else { qp - qv };
        let power = u.voltage * i;
        let efficiency = if power > 0.0 && u.voltage > 0.0 {
            flow * (pg - self.p_atm) / power
        } else {
            0.0
        };
        Outputs {
            water_volume: vw,
            fill_fraction: vw / self.tank_volume,
            flow_rate: flow,
            pump_flow: qp,
            vent_flow: qv,
            tank_pressure: pg,
            ambient_pressure: pz,
            current: i,
            pump_speed: omega,
            pump_torque: self.pump_torque(omega, pg, pz),
            water_mass: self.rho * vw,
            power,
            fluid_power: qp * (pg - self.p_atm),
            efficiency,
            stalled: m.pump.stalled || (m.pump.rotor == Rotor::Held && u.voltage > 0.0),
        }
    }

    /// A copy with another pump displacement (for the displacement studies).
    pub fn with_displacement(&self, delta: f64) -> Self {
        Self::new(Constants {
            pump_displacement: delta,
            ..self.c
        })
    }

    /// A copy with another precharge.
    pub fn with_precharge(&self, pg0: f64) -> Self {
        Self::new(Constants {
            precharge: pg0,
            ..self.c
        })
    }
}

impl Words for PumpModes {
    fn put(&self, out: &mut Vec<f64>) {
        (self.rotor == Rotor::Held).put(out);
        self.armed.put(out);
        self.stalled.put(out);
    }
    fn take(r: &mut Reader<'_>) -> Option<Self> {
        let held = r.bool()?;
        Some(Self {
            rotor: if held { Rotor::Held } else { Rotor::Free },
            armed: r.bool()?,
            stalled: r.bool()?,
        })
    }
}

impl Words for TankModes {
    fn put(&self, out: &mut Vec<f64>) {
        [self.empty, self.over_pressure, self.ambient_above].put(out);
    }
    fn take(r: &mut Reader<'_>) -> Option<Self> {
        let [empty, over_pressure, ambient_above] = <[bool; 3]>::take(r)?;
        Some(Self {
            empty,
            over_pressure,
            ambient_above,
        })
    }
}

impl Words for Modes {
    fn put(&self, out: &mut Vec<f64>) {
        self.pump.put(out);
        self.tank.put(out);
    }
    fn take(r: &mut Reader<'_>) -> Option<Self> {
        Some(Self {
            pump: Words::take(r)?,
            tank: Words::take(r)?,
        })
    }
}

impl Words for Input {
    fn put(&self, out: &mut Vec<f64>) {
        out.extend([self.voltage, self.vent_ratio]);
    }
    fn take(r: &mut Reader<'_>) -> Option<Self> {
        let voltage = r.finite().filter(|v| *v >= 0.0)?;
        let vent_ratio = r.finite().filter(|k| (0.0..1.0).contains(k))?;
        Some(Self {
            voltage,
            vent_ratio,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn notional() -> Actuator {
        Actuator::from_params(&Params::notional().unwrap())
    }

    #[test]
    fn eq14_fill_limit_is_0_800_at_18v_surface() {
        // docs/model.md §10.1: Ke = 17.72 mN m/A makes the stall limit 0.80 at 18 V, 4.35 bar, surface.
        let a = notional();
        let h = a.stall_fill_limit(18.0, 0.0);
        assert!((h - 0.800).abs() < 5e-4, "h_lim = {h}");
    }

    #[test]
    fn stall_limit_is_the_static_balance_of_the_model() {
        // At h_lim the rest torque equals Ke E/R exactly: the derivative of ω at rest with
        // i = E/R vanishes there (the dynamic-pressure term is zero at ω = 0).
        let a = notional();
        for (e, z) in [(12.0, 0.0), (18.0, 10.0), (28.0, 30.0)] {
            let h = a.stall_fill_limit(e, z);
            let x = [0.0, e / a.r, h * a.tank_volume];
            let mut m = Modes::default();
            m.pump.rotor = Rotor::Free;
            let d = a.derivatives(
                &m,
                &Input {
                    voltage: e,
                    vent_ratio: 0.0,
                },
                z,
                &x,
            );
            let torque_scale = a.ke * e / a.r;
            assert!(
                (d[OMEGA] * a.j / torque_scale).abs() < 1e-12,
                "{e} V {z} m: {}",
                d[OMEGA]
            );
        }
    }

    /// The analytic Jacobian against central differences of the right-hand side, in every
    /// mode, venting and pumping, at the surface and at depth.
    #[test]
    fn analytic_jacobian_matches_finite_differences() {
        let a = notional();
        let states = [
            [800.0, 0.3, 1.2e-4],
            [50.0, 1.1, 1.9e-4],
            [0.0, 0.0, 0.5e-4],
        ];
        let inputs = [
            Input {
                voltage: 18.0,
                vent_ratio: 0.0,
            },
            Input {
                voltage: 0.0,
                vent_ratio: 2e-4,
            },
            Input {
                voltage: 12.0,
                vent_ratio: 1e-4,
            },
        ];
        for x in states {
            for u in inputs {
                for rotor in [Rotor::Free, Rotor::Held] {
                    for z in [0.0, 20.0] {
                        let mut m = Modes::default();
                        m.pump.rotor = rotor;
                        let jac = a.jacobian(&m, &u, z, &x);
                        let scales = a.scales();
                        for j in 0..3 {
                            let d = 1e-6 * scales[j];
                            let (mut xp, mut xm) = (x, x);
                            xp[j] += d;
                            xm[j] -= d;
                            let fp = a.derivatives(&m, &u, z, &xp);
                            let fm = a.derivatives(&m, &u, z, &xm);
                            for i in 0..3 {
                                let fd = (fp[i] - fm[i]) / (2.0 * d);
                                let tol = 1e-6 * fd.abs().max(jac[i][j].abs()) + 1e-9;
                                assert!(
                                    (fd - jac[i][j]).abs() <= tol,
                                    "x {x:?} u {u:?} {rotor:?} z {z}: J[{i}][{j}] = {} vs {fd}",
                                    jac[i][j]
                                );
                            }
                        }
                    }
                }
            }
        }
    }

    #[test]
    fn vent_flow_is_signed_and_zero_when_closed() {
        let a = notional();
        assert_eq!(a.vent_flow(0.0, 5e5, 1e5), 0.0);
        let out = a.vent_flow(1e-4, 5e5, 1e5);
        let back = a.vent_flow(1e-4, 1e5, 5e5);
        assert!(out > 0.0);
        assert_eq!(back, -out);
        // Eq. 4 by hand: κ At sqrt(2 η ΔP / (ρ (1 − κ²))).
        let expect = 1e-4 * 3.02e-3 * (2.0f64 * 0.9 * 4e5 / (1000.0 * (1.0 - 1e-8))).sqrt();
        assert!((out - expect).abs() < 1e-15);
    }

    #[test]
    fn modes_at_rest() {
        let a = notional();
        let mut x = a.rest_state(0.4);
        let (m, w) = a.resolve_modes(None, &Input::default(), 5.0, &mut x);
        assert_eq!(
            m.pump.rotor,
            Rotor::Held,
            "the check valve holds the rotor against 7 bar"
        );
        assert!(!m.tank.empty && !m.tank.over_pressure && !m.tank.ambient_above);
        assert!(w.is_empty());
        // Empty and venting: the bladder is held empty.
        let mut x0 = a.rest_state(0.0);
        let (m, _) = a.resolve_modes(
            None,
            &Input {
                voltage: 0.0,
                vent_ratio: 1e-4,
            },
            0.0,
            &mut x0,
        );
        assert!(m.tank.empty);
        // Below the design depth (precharge 4.35 bar, ambient 6 bar at 50 m) at a low fill.
        let mut x1 = a.rest_state(0.1);
        let (m, _) = a.resolve_modes(None, &Input::default(), 50.0, &mut x1);
        assert!(m.tank.ambient_above);
        assert_eq!(m.pump.rotor, Rotor::Free, "water drives the pump forward");
    }
}
