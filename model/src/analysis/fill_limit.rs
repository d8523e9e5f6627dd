//! Eq. 14: the fill fraction at which the pump stalls.

use super::{AnalysisError, finite, in_range};
use crate::actuator::Actuator;
use serde::Serialize;

/// The stall fill-fraction limit at one voltage and depth.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FillLimit {
    /// `1 − Pg0 / (2π Ke E/(R δ) + Patm + ρ g Z)`; negative where the pump cannot start.
    pub fill_fraction_limit: f64,
    /// Whether the pump can move any water at all (limit > 0).
    pub can_pump: bool,
    /// The tank pressure at which the pump stalls at this depth [Pa].
    pub stall_pressure_pa: f64,
    /// The precharge used [Pa].
    pub precharge_pa: f64,
}

/// Eq. 14 at voltage `voltage` [V] and depth `depth` [m].
pub fn fill_limit(act: &Actuator, voltage: f64, depth: f64) -> Result<FillLimit, AnalysisError> {
    let voltage = in_range("--voltage", voltage, |v| v >= 0.0, ">= 0 V")?;
    let depth = finite("--depth", depth)?;
    let h = act.stall_fill_limit(voltage, depth);
    Ok(FillLimit {
        fill_fraction_limit: h,
        can_pump: h > 0.0,
        stall_pressure_pa: act.stall_pressure(voltage) + act.ambient_pressure(depth) - act.p_atm,
        precharge_pa: act.precharge,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Params;

    fn act() -> Actuator {
        Actuator::from_params(&Params::notional().unwrap())
    }

    #[test]
    fn notional_limit_at_18v_is_0_800() {
        // docs/model.md §4.1, §10.1: 0.800 at 18 V, 4.35 bar, surface.
        let r = fill_limit(&act(), 18.0, 0.0).unwrap();
        assert!((r.fill_fraction_limit - 0.800).abs() < 5e-4, "{r:?}");
        assert!(r.can_pump);
        // By hand: 2π·0.01772·18/(13.8·7e-8) + 101325 = 2 176 055 Pa; 1 − 435187.5/that.
        let stall = 2.0 * std::f64::consts::PI * 0.01772 * 18.0 / (13.8 * 7e-8) + 101_325.0;
        assert!((r.fill_fraction_limit - (1.0 - 435_187.5 / stall)).abs() < 1e-12);
    }

    #[test]
    fn depth_helps_the_pump() {
        // The ambient pressure adds to the stall pressure (Fig. 3): the limit rises with depth.
        let a = act();
        let h0 = fill_limit(&a, 12.0, 0.0).unwrap().fill_fraction_limit;
        let h30 = fill_limit(&a, 12.0, 30.0).unwrap().fill_fraction_limit;
        assert!(h30 > h0);
    }

    #[test]
    fn a_weak_pump_cannot_start_and_says_so() {
        // Ten times the displacement: the stall pressure at 2 V is below the precharge.
        let a = act().with_displacement(7e-7);
        let r = fill_limit(&a, 2.0, 0.0).unwrap();
        assert!(
            r.fill_fraction_limit < 0.0,
            "reported as negative, not clipped: {r:?}"
        );
        assert!(!r.can_pump);
    }

    #[test]
    fn bad_inputs_are_named() {
        let e = fill_limit(&act(), -1.0, 0.0).unwrap_err();
        assert!(e.to_string().contains("--voltage"), "{e}");
        let e = fill_limit(&act(), 18.0, f64::NAN).unwrap_err();
        assert!(e.to_string().contains("--depth"), "{e}");
    }
}
