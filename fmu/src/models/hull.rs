//! VbsHull: the vehicle body alone, water masses in, pose and each tank's depth out — the
//! stand-in for an external vehicle simulator in co-simulation with two VbsActuators.

use super::vehicle::{body_outputs, start_parameters};
use super::{LoggedEvent, drain_events, notional, options, value};
use crate::vars::{Var, environment_parameters};
use vbs_model::params::{Params, Rule};
use vbs_model::vehicle::{Body, HullRun};

/// First input (fore.water_mass, aft.water_mass).
pub const VR_INPUTS: usize = 0;
/// First output.
pub const VR_OUTPUTS: usize = 2;

/// The variable table.
pub fn variables(p: &Params) -> Vec<Var> {
    // Both tanks of the notional vehicle start at its initial fill: 0.1 kg each.
    let w0 = p.environment.rho * p.actuator.initial_fill * p.actuator.tank_volume;
    let (wf, wa) = (w0, w0);
    let mut v = vec![
        Var {
            start: Some(wf),
            ..Var::input(
                "fore.water_mass",
                Some("kg"),
                "Water mass in the fore tank (from its actuator)",
            )
            .range(Rule::NonNegative)
        },
        Var {
            start: Some(wa),
            ..Var::input(
                "aft.water_mass",
                Some("kg"),
                "Water mass in the aft tank (from its actuator)",
            )
            .range(Rule::NonNegative)
        },
    ];
    v.extend(body_outputs());
    v.push(Var::output(
        "fore.depth",
        Some("m"),
        "Depth of the fore tank (to its actuator)",
    ));
    v.push(Var::output(
        "aft.depth",
        Some("m"),
        "Depth of the aft tank (to its actuator)",
    ));
    v.extend(start_parameters(p));
    v.push(
        Var::parameter(
            "initial_fore_water_mass",
            Some("kg"),
            wf,
            "Water mass in the fore tank for the initial trim, and the input's value until set",
        )
        .range(Rule::NonNegative),
    );
    v.push(
        Var::parameter(
            "initial_aft_water_mass",
            Some("kg"),
            wa,
            "Water mass in the aft tank for the initial trim, and the input's value until set",
        )
        .range(Rule::NonNegative),
    );
    v.extend(environment_parameters(p, false));
    v
}

/// The built model.
#[derive(Debug, Clone)]
pub struct HullFmu {
    /// The body and its integrator.
    pub stepper: vbs_model::hull::HullStepper,
}

impl HullFmu {
    /// Build from the parameters and inputs (unset inputs take the initial water masses).
    pub fn build(vars: &[Var], values: &[f64], set: &[bool]) -> Result<Self, String> {
        let mut p = notional()?;
        for key in ["rho", "g"] {
            p.set(&format!("environment.{key}"), value(vars, values, key)?)
                .map_err(|e| e.to_string())?;
        }
        p.validate().map_err(|e| format!("parameters: {e}"))?;
        let body = Body::from_params(&p).map_err(|e| e.to_string())?;
        let initial = [
            value(vars, values, "initial_fore_water_mass")?,
            value(vars, values, "initial_aft_water_mass")?,
        ];
        let mut mass = [values[VR_INPUTS], values[VR_INPUTS + 1]];
        for k in 0..2 {
            if !set.get(VR_INPUTS + k).copied().unwrap_or(false) {
                mass[k] = initial[k];
            }
        }
        let trim = value(vars, values, "trim_initial_pitch")? != 0.0;
        let pitch = if trim {
            body.static_pitch([
                initial[0] / p.environment.rho,
                initial[1] / p.environment.rho,
            ])
        } else {
            value(vars, values, "initial_pitch")?
        };
        let depth = value(vars, values, "initial_depth")?;
        let stepper =
            HullRun::stepper(body, mass, depth, pitch, options()).map_err(|e| e.to_string())?;
        Ok(Self { stepper })
    }

    /// New inputs from model time `t`.
    pub fn set_inputs(&mut self, t: f64, values: &[f64]) -> Result<(), String> {
        self.stepper
            .set_inputs(t, [values[VR_INPUTS], values[VR_INPUTS + 1]]);
        Ok(())
    }

    /// Integrate to `t`.
    pub fn advance(&mut self, t: f64) -> Result<Vec<LoggedEvent>, String> {
        self.stepper.cover(t).map_err(|e| e.to_string())?;
        Ok(drain_events(&mut self.stepper.system.events, t))
    }

    /// Outputs at `t`.
    pub fn outputs(&self, t: f64, values: &mut [f64]) {
        let (y, mp, tanks) = self.stepper.at(t, |h, y| {
            (
                *y,
                h.body.mass_properties(h.water()),
                h.body.tank_depths(y[1], y[2]),
            )
        });
        let heave = Body::kinematics(y[2], [y[3], y[4], y[5]])[1];
        let out = [
            y[0], y[1], y[2], y[3], y[4], y[5], mp.xg, mp.zg, heave, tanks[0], tanks[1],
        ];
        values[VR_OUTPUTS..VR_OUTPUTS + out.len()].copy_from_slice(&out);
    }
}
