//! Sizing the tank (thesis §5, docs/model.md §6, eqs. 24–29, Fig. 11).
//!
//! With equal force up and down (neutral at `Vw = Vw,max/2`) and negligible external VBS
//! volume, any two of `Fmax`, `Vt` and `V0,NB` give the third by eq. 29,
//! `Fmax = ρ g (Vt − V0,NB)`, and the pressure ratio the tank must hold,
//! `Pg,f/Pg0 = Vt / (2 V0,NB − Vt)`, valid for `V0,NB < Vt < 2 V0,NB`.

use super::{AnalysisError, in_range};
use crate::actuator::Actuator;
use crate::params::Environment;
use serde::Serialize;

/// Which two quantities are given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SizeInput {
    /// V0,NB [m³]: the water displacement that makes the vehicle without VBS neutral (eq. 24).
    pub neutral_volume: Option<f64>,
    /// Fmax [N].
    pub max_force: Option<f64>,
    /// Vt [m³].
    pub tank_volume: Option<f64>,
}

/// The sized tank.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Size {
    /// Vt [m³].
    pub tank_volume_m3: f64,
    /// V0,NB [m³].
    pub neutral_volume_m3: f64,
    /// Fmax [N].
    pub max_force_n: f64,
    /// Pg,f / Pg0 [1].
    pub pressure_ratio: f64,
    /// Vw,max = 2 Fmax/(ρ g) [m³].
    pub water_volume_max_m3: f64,
    /// The tank rating needed with the actuator's precharge, `ratio × Pg0` [Pa].
    pub required_pressure_limit_pa: f64,
    /// What the pump holds at stall at the surface at the nominal voltage,
    /// `2π Ke E/(R δ) + Patm` [Pa].
    pub pump_stall_pressure_pa: f64,
    /// Whether the motor and pump can reach the rating at the surface.
    pub pump_reaches_pressure_limit: bool,
}

/// Eq. 24: `V0,NB = (W0 + W_VBS − B0)/(ρ g) + V_VBS`.
pub fn neutral_volume(env: &Environment, weight: f64, buoyancy: f64, external_volume: f64) -> f64 {
    (weight - buoyancy) / (env.rho * env.g) + external_volume
}

/// Size the tank from two of the three quantities, with the actuator's precharge and motor.
pub fn size(act: &Actuator, voltage: f64, input: &SizeInput) -> Result<Size, AnalysisError> {
    let rho_g = act.rho * act.g;
    let pos = |name: &str, v: Option<f64>| -> Result<Option<f64>, AnalysisError> {
        v.map(|x| in_range(name, x, |x| x > 0.0, "> 0")).transpose()
    };
    let v0 = pos("--neutral-volume", input.neutral_volume)?;
    let f = pos("--max-force", input.max_force)?;
    let vt = pos("--tank-volume", input.tank_volume)?;
    let (v0, vt) = match (v0, f, vt) {
        (Some(v0), Some(f), None) => (v0, v0 + f / rho_g),
        (Some(v0), None, Some(vt)) => (v0, vt),
        (None, Some(f), Some(vt)) => (vt - f / rho_g, vt),
        _ => {
            return Err(AnalysisError::Inconsistent(
                "give exactly two of --neutral-volume, --max-force, --tank-volume (eq. 29 gives the third)".to_string(),
            ));
        }
    };
    if vt <= v0 {
        return Err(AnalysisError::Inconsistent(format!(
            "the tank volume Vt = {vt:e} m^3 must exceed the neutral volume V0,NB = {v0:e} m^3 \
             (eq. 29: Fmax = rho g (Vt - V0,NB) > 0; the bound V0,NB < Vt is violated)"
        )));
    }
    if vt >= 2.0 * v0 {
        return Err(AnalysisError::Inconsistent(format!(
            "the tank volume Vt = {vt:e} m^3 must be below 2 V0,NB = {:e} m^3 \
             (equal force up and down needs neutral buoyancy at half the water limit; the bound Vt < 2 V0,NB is violated)",
            2.0 * v0
        )));
    }
    let ratio = vt / (2.0 * v0 - vt);
    let required = ratio * act.precharge;
    let stall = act.stall_pressure(voltage);
    Ok(Size {
        tank_volume_m3: vt,
        neutral_volume_m3: v0,
        max_force_n: rho_g * (vt - v0),
        pressure_ratio: ratio,
        water_volume_max_m3: 2.0 * (vt - v0),
        required_pressure_limit_pa: required,
        pump_stall_pressure_pa: stall,
        pump_reaches_pressure_limit: stall >= required,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Params;

    fn act() -> Actuator {
        Actuator::from_params(&Params::notional().unwrap())
    }

    fn given(v0: Option<f64>, f: Option<f64>, vt: Option<f64>) -> SizeInput {
        SizeInput {
            neutral_volume: v0,
            max_force: f,
            tank_volume: vt,
        }
    }

    #[test]
    fn eq29_pairs_give_the_same_answer() {
        // V0,NB = 200 ml, Vt = 250 ml: Fmax = 9810 · 50e-6 = 0.4905 N, ratio = 250/150 = 5/3.
        for inp in [
            given(Some(200e-6), None, Some(250e-6)),
            given(Some(200e-6), Some(0.4905), None),
            given(None, Some(0.4905), Some(250e-6)),
        ] {
            let s = size(&act(), 18.0, &inp).unwrap();
            assert!((s.max_force_n - 0.4905).abs() < 1e-12, "{s:?}");
            assert!((s.tank_volume_m3 - 250e-6).abs() < 1e-15);
            assert!((s.neutral_volume_m3 - 200e-6).abs() < 1e-15);
            assert!((s.pressure_ratio - 5.0 / 3.0).abs() < 1e-9);
        }
        // Eqs. 26–27 hold with the result: Vt = Vw,max + Pg0 Vt/Pg,f, V0 = Vw,max/2 + Pg0 Vt/Pg,f.
        for (v0, vt) in [(100e-6, 120e-6), (1e-3, 1.9e-3), (5e-4, 5.01e-4)] {
            let s = size(&act(), 18.0, &given(Some(v0), None, Some(vt))).unwrap();
            let vgf = vt / s.pressure_ratio;
            assert!((vt - (s.water_volume_max_m3 + vgf)).abs() < 1e-15 * vt.max(1.0) * 1e3);
            assert!((v0 - (s.water_volume_max_m3 / 2.0 + vgf)).abs() < 1e-15 * 1e3);
        }
    }

    #[test]
    fn ratio_grows_without_bound_towards_twice_the_neutral_volume() {
        let r = |vt: f64| {
            size(&act(), 18.0, &given(Some(1e-3), None, Some(vt)))
                .unwrap()
                .pressure_ratio
        };
        assert!(r(1.001e-3) < 1.01);
        assert!(r(1.99e-3) > 100.0);
    }

    #[test]
    fn bounds_are_named() {
        let e = size(&act(), 18.0, &given(Some(200e-6), None, Some(150e-6))).unwrap_err();
        assert!(e.to_string().contains("V0,NB < Vt"), "{e}");
        let e = size(&act(), 18.0, &given(Some(200e-6), None, Some(400e-6))).unwrap_err();
        assert!(e.to_string().contains("Vt < 2 V0,NB"), "{e}");
        let e = size(&act(), 18.0, &given(Some(200e-6), Some(0.1), Some(400e-6))).unwrap_err();
        assert!(e.to_string().contains("exactly two"), "{e}");
        let e = size(&act(), 18.0, &given(Some(-1.0), None, Some(400e-6))).unwrap_err();
        assert!(e.to_string().contains("--neutral-volume"), "{e}");
    }

    #[test]
    fn pump_requirement() {
        // Ratio 5/3 at 4.35 bar needs a 7.25 bar rating; the 18 V stall pressure is 21.8 bar.
        let s = size(&act(), 18.0, &given(Some(200e-6), None, Some(250e-6))).unwrap();
        assert!((s.required_pressure_limit_pa - 435_187.5 * 5.0 / 3.0).abs() < 1e-6);
        assert!(s.pump_reaches_pressure_limit);
        let s = size(&act(), 1.0, &given(Some(200e-6), None, Some(250e-6))).unwrap();
        assert!(!s.pump_reaches_pressure_limit);
    }
}
