//! Eq. 13: the maximum bidirectional actuation force, limited by the tank rating or the stall.

use super::{AnalysisError, finite, in_range};
use crate::actuator::Actuator;
use serde::Serialize;

/// What limits the water volume.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum LimitedBy {
    /// The tank pressure rating Pg,f.
    Pressure,
    /// The pump's stall (eq. 14).
    Stall,
}

/// The force analysis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Force {
    /// `Fmax = ρ g Vw,max / 2` [N].
    pub max_force_n: f64,
    /// `Vw,max = Vt min(h_lim, h_p)` (0 where the pump cannot start) [m³].
    pub water_volume_max_m3: f64,
    /// Which limit binds.
    pub limited_by: LimitedBy,
    /// The stall limit h_lim (eq. 14).
    pub stall_fill_limit: f64,
    /// The tank-rating limit `h_p = 1 − Pg0/Pg,f`.
    pub pressure_fill_limit: f64,
    /// The precharge used [Pa].
    pub precharge_pa: f64,
}

/// Eq. 13 with the actuator's precharge and pressure rating, at `voltage` and `depth`.
pub fn max_force(act: &Actuator, voltage: f64, depth: f64) -> Result<Force, AnalysisError> {
    let voltage = in_range("--voltage", voltage, |v| v >= 0.0, ">= 0 V")?;
    let depth = finite("--depth", depth)?;
    let h_lim = act.stall_fill_limit(voltage, depth);
    let h_p = act.pressure_fill_limit();
    let (h, limited_by) = if h_p <= h_lim {
        (h_p, LimitedBy::Pressure)
    } else {
        (h_lim, LimitedBy::Stall)
    };
    let vw_max = act.tank_volume * h.max(0.0);
    Ok(Force {
        max_force_n: act.rho * act.g * vw_max / 2.0,
        water_volume_max_m3: vw_max,
        limited_by,
        stall_fill_limit: h_lim,
        pressure_fill_limit: h_p,
        precharge_pa: act.precharge,
    })
}

/// The pressure-limited force of Fig. 2: `ρ g Vt (1 − Pg0/Pg,f) / 2`, 0 where Pg0 ≥ Pg,f.
pub fn pressure_limited_force(act: &Actuator, precharge: f64, pressure_limit: f64) -> f64 {
    act.rho * act.g * act.tank_volume * (1.0 - precharge / pressure_limit).max(0.0) / 2.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Params;

    fn with(zmax: f64, plim: f64) -> Actuator {
        let mut p = Params::notional()
            .unwrap()
            .with_depth_limit(zmax, None)
            .unwrap();
        p.actuator.pressure_limit = plim;
        p.validate().unwrap();
        Actuator::from_params(&p)
    }

    #[test]
    fn pressure_limited_case_by_hand() {
        // Zmax = 30 m: Pg0 = 435187.5 Pa. Pg,f = 9 bar: h_p = 1 − 0.48354 = 0.51646, below the
        // 18 V stall limit 0.800; Fmax = 1000 · 9.81 · 250e-6 · 0.51646 / 2 = 0.63331 N.
        let f = max_force(&with(30.0, 9e5), 18.0, 0.0).unwrap();
        assert_eq!(f.limited_by, LimitedBy::Pressure);
        let h_p = 1.0 - 435_187.5 / 9e5;
        assert!((f.max_force_n - 1000.0 * 9.81 * 250e-6 * h_p / 2.0).abs() < 1e-12);
        assert!((f.water_volume_max_m3 - 250e-6 * h_p).abs() < 1e-15);
    }

    #[test]
    fn stall_limited_case() {
        // A 25 bar tank at 18 V: the stall (0.800) binds before the rating (0.826).
        let f = max_force(&with(30.0, 25e5), 18.0, 0.0).unwrap();
        assert_eq!(f.limited_by, LimitedBy::Stall);
        assert!((f.water_volume_max_m3 / 250e-6 - f.stall_fill_limit).abs() < 1e-12);
    }

    #[test]
    fn deeper_design_depth_means_less_force() {
        // Fig. 2's statement: for a fixed tank and pressure limit, force falls as Zmax grows.
        let mut last = f64::INFINITY;
        for z in [0.0, 10.0, 20.0, 40.0] {
            let f = max_force(&with(z, 13e5), 28.0, 0.0).unwrap().max_force_n;
            assert!(f < last, "{z} m: {f}");
            last = f;
        }
    }

    #[test]
    fn no_force_when_the_pump_cannot_start() {
        let a = with(30.0, 25e5).with_displacement(7e-7);
        let f = max_force(&a, 2.0, 0.0).unwrap();
        assert_eq!(f.max_force_n, 0.0);
        assert_eq!(f.limited_by, LimitedBy::Stall);
        assert!(f.stall_fill_limit < 0.0);
    }
}
