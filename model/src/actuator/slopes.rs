//! Partial derivatives of one actuator's right-hand side with respect to everything it reads
//! (its own state and the pressures of the tank it feeds), for the vehicle's analytic Jacobian
//! (`maneuver::jacobian`). They differentiate [`Actuator::motor`] and [`Actuator::tank`]
//! term by term.

use super::{Actuator, PumpModes, Rotor, TankModes};

/// The derivatives of [`Actuator::motor`]'s `dω/dt`, `di/dt` and pump flow.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MotorSlopes {
    /// `∂(dω/dt)/∂ω` [1/s] (0 while the rotor is held).
    pub domega_domega: f64,
    /// `∂(dω/dt)/∂i` [rad/(s² A)].
    pub domega_di: f64,
    /// `∂(dω/dt)/∂Pg` [rad/(s² Pa)]; `∂(dω/dt)/∂Pz` is its negative (the load is `Pg − Pz`).
    pub domega_dpg: f64,
    /// `∂(di/dt)/∂ω` [A/rad].
    pub di_domega: f64,
    /// `∂(di/dt)/∂i` [1/s].
    pub di_di: f64,
    /// `∂Qp/∂ω` [m³/rad].
    pub flow_domega: f64,
}

impl Actuator {
    /// The derivatives of the motor and pump at speed `omega` in modes `pm` (eqs. 6–10:
    /// `J dω/dt = Ke i − Bv ω − δ (Pg − ρ/2 (Qp/Ap)² − Pz)/2π`, `L di/dt = E − R i − Kb ω`).
    #[inline]
    pub fn motor_slopes(&self, pm: &PumpModes, omega: f64) -> MotorSlopes {
        let d = &self.d;
        let qp = d.k_flow * omega;
        let dtau_domega = -d.k_tau * 2.0 * d.dyn_coef * qp * d.k_flow;
        let free = pm.rotor == Rotor::Free;
        MotorSlopes {
            domega_domega: if free {
                (-self.bv - dtau_domega) * d.inv_j
            } else {
                0.0
            },
            domega_di: if free { self.ke * d.inv_j } else { 0.0 },
            domega_dpg: if free { -d.k_tau * d.inv_j } else { 0.0 },
            di_domega: -self.kb * d.inv_l,
            di_di: -self.r * d.inv_l,
            flow_domega: d.k_flow,
        }
    }

    /// `∂(dVw/dt)/∂Pg` of the tank's net flow (eq. 11: `Qp − Qv(Pg − Pz)`) in modes `tm` with
    /// vent ratio `kappa` at `pg`, `pz`; `∂/∂Pz` is its negative and `∂/∂Qp` is 1 (both 0
    /// while the bladder is empty). The vent's slope is unbounded where `Pg = Pz`: it is taken
    /// at a difference of at least 1 Pa there, as in [`Actuator::jacobian`].
    #[inline]
    pub fn tank_slope(&self, tm: &TankModes, kappa: f64, pg: f64, pz: f64) -> f64 {
        if tm.empty {
            0.0
        } else {
            -self.vent_flow_slope(kappa, pg, pz)
        }
    }

    /// `dPg/dVw = Pg² / (Pg0 Vt)` (eq. 2) at `pg` [Pa/m³].
    #[inline]
    pub fn gas_pressure_slope(&self, pg: f64) -> f64 {
        pg * pg / self.d.pg0_vt
    }

    /// `dPz/dZ`: `ρ g` under water, 0 above it [Pa/m].
    #[inline]
    pub fn ambient_pressure_slope(&self, z: f64) -> f64 {
        if z > 0.0 { self.d.rho_g } else { 0.0 }
    }
}
