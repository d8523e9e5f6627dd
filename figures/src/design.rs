//! Design points shared by `vbs analyze` and its plots: the parameter set of a VBS whose
//! precharge follows eq. 3 at a design depth limit, under a given tank pressure limit.
//!
//! Both the command (`commands::analyze`) and the figures (`figures::analysis_plots`) use this;
//! it depends on neither.

use crate::FigureError;
use vbs_model::params::{Environment, Params, precharge_rule};

/// The params with the precharge of eq. 3 at `depth_limit` and the given tank pressure limit.
///
/// Errors name the command-line values: a depth limit that is negative or not finite, or a
/// design the params refuse (above all a precharge above the pressure limit).
pub fn force_params(
    params: &Params,
    depth_limit: f64,
    pressure_limit: f64,
    safety_factor: Option<f64>,
) -> Result<Params, FigureError> {
    if !depth_limit.is_finite() || depth_limit < 0.0 {
        return Err(FigureError::BadInput(format!(
            "--depth-limit {depth_limit}: a design depth must be a finite number of metres (allowed: >= 0)"
        )));
    }
    let mut p = params.clone();
    p.actuator.pressure_limit = pressure_limit;
    p.with_depth_limit(depth_limit, safety_factor).map_err(|e| {
        FigureError::BadInput(format!(
            "--depth-limit {depth_limit} --pressure-limit {pressure_limit}: {e}"
        ))
    })
}

/// The deepest design depth limit whose eq.-3 precharge `sigma (Patm + rho g Zmax)` stays
/// within `pressure_limit`: `Zmax = (Pg,f / sigma - Patm) / (rho g)`, nudged down by a relative
/// 1e-12 so that the precharge computed from it does not exceed the limit by rounding.
/// `None` when not even the surface qualifies (or the inputs are not finite and positive).
pub fn deepest_design_depth(sigma: f64, pressure_limit: f64, env: &Environment) -> Option<f64> {
    let z = (pressure_limit / sigma - env.p_atm) / (env.rho * env.g);
    if !(z.is_finite() && z >= 0.0) {
        return None;
    }
    let z = z * (1.0 - 1e-12);
    (precharge_rule(sigma, z, env) <= pressure_limit).then_some(z)
}

#[cfg(test)]
mod tests {
    use super::*;
    use vbs_model::params::NOTIONAL_VEHICLE_TOML;

    fn notional() -> Params {
        Params::parse_with_overrides(NOTIONAL_VEHICLE_TOML, "notional", &[]).unwrap()
    }

    #[test]
    fn deepest_design_depth_is_where_the_precharge_meets_the_limit() {
        let p = notional();
        let env = &p.environment;
        let sigma = 1.1;
        // 25 bar absolute, sigma 1.1: Zmax = (25e5 / 1.1 - Patm) / (rho g).
        let expected = (25e5 / 1.1 - env.p_atm) / (env.rho * env.g);
        let z = deepest_design_depth(sigma, 25e5, env).unwrap();
        assert!((z - expected).abs() <= 1e-9 * expected, "{z} vs {expected}");
        // The design at that depth is accepted, a metre deeper is refused.
        assert!(force_params(&p, z, 25e5, Some(sigma)).is_ok());
        let err = force_params(&p, z + 1.0, 25e5, Some(sigma)).unwrap_err();
        assert!(err.to_string().contains("pressure_limit"), "{err}");
        // A rating below sigma * Patm admits no depth at all.
        assert_eq!(deepest_design_depth(sigma, 1.0e5, env), None);
        assert_eq!(deepest_design_depth(f64::NAN, 25e5, env), None);
    }

    #[test]
    fn a_bad_depth_limit_is_named() {
        let err = force_params(&notional(), -1.0, 25e5, Some(1.1)).unwrap_err();
        assert!(err.is_bad_input(), "{err}");
        assert!(err.to_string().contains("--depth-limit -1"), "{err}");
    }
}
