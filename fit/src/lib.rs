//! # vbs-fit
//!
//! Identification of the VBS model's unknown parameters from a log — a pool recording by
//! `vbs-bridge` or a `vbs simulate --out x.mcap` run, one schema: the input history is rebuilt
//! from `/vbs/actuators` (or `/vbs/command`), the model of a parameter set is driven with it
//! from the logged start, and the chosen free parameters are fitted by weighted nonlinear
//! least squares to depth, pitch and pump current, with standard errors, 95 % intervals and
//! correlations from the Jacobian at the optimum, and warnings for what the log cannot
//! determine. Pure: bytes in, numbers out.

pub mod fit;
pub mod log;
pub mod problem;
pub mod uncertainty;

pub use fit::{Estimate, FitOptions, FitResult, InitialFill, fit};
pub use log::{LogData, LogError, extract};

use vbs_model::params::{Field, Key, ParamKey, Params};

/// Check the keys to fit before any work: each a numeric parameter of `params`, named once.
pub fn check_free(params: &Params, keys: &[String]) -> Result<(), String> {
    if keys.is_empty() {
        return Err("--free: no parameter to fit".into());
    }
    for key in keys {
        if keys.iter().filter(|k| *k == key).count() > 1 {
            return Err(format!("--free {key}: named twice"));
        }
        let numeric = params
            .key(key)
            .and_then(|k| {
                if k == ParamKey::Table(Key::Topology) {
                    return Ok(None);
                }
                params.get(&k).map(Some)
            })
            .map_err(|e| {
                format!("--free {key}: {e} (the numeric keys are listed by `vbs params`)")
            })?;
        if numeric.is_none() {
            return Err(format!(
                "--free {key}: not a number, cannot be fitted (the topology is a choice: give it in the params file or with --params)"
            ));
        }
    }
    Ok(())
}

/// The default free parameters: the vent nozzle efficiency, the neutral-buoyancy trim (the
/// buoyancy of the largest non-tank component and its position along the hull), and the motor
/// and pump constants the current shows (torque constant, resistance, displacement).
pub fn default_free(params: &Params) -> Vec<String> {
    let mut keys = vec![ParamKey::Table(Key::NozzleEfficiency)];
    if let Some(c) = params
        .components
        .iter()
        .filter(|c| c.tank.is_none())
        .max_by(|a, b| a.buoyancy.total_cmp(&b.buoyancy))
    {
        for field in [Field::Buoyancy, Field::X] {
            keys.push(ParamKey::Component {
                name: c.name.clone(),
                field,
            });
        }
    }
    keys.extend(
        [
            Key::MotorTorqueConstant,
            Key::MotorResistance,
            Key::PumpDisplacement,
        ]
        .map(ParamKey::Table),
    );
    keys.iter().map(ToString::to_string).collect()
}
