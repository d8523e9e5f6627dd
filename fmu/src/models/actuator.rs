//! VbsActuator: one tank with its motor, pump and vent, at the depth a vehicle simulator gives.

use super::{LoggedEvent, actuator_params, drain_events, options, value};
use crate::vars::{Var, actuator_outputs, actuator_parameters, environment_parameters};
use vbs_model::actuator::{Actuator, Input};
use vbs_model::params::{Params, Rule};
use vbs_model::sim::Stepper;
use vbs_model::tank::{Q_ELECTRICAL, SLOTS, STATES, TankInputs, TankRun};

/// Value references of the inputs.
pub const VR_VOLTAGE: usize = 0;
/// Vent ratio input.
pub const VR_VENT: usize = 1;
/// Depth input.
pub const VR_DEPTH: usize = 2;
/// First output.
pub const VR_OUTPUTS: usize = 3;

/// The variable table.
pub fn variables(p: &Params) -> Vec<Var> {
    let mut v = vec![
        Var::input("voltage", Some("V"), "Motor voltage E (>= 0)").range(Rule::NonNegative),
        Var::input(
            "vent_ratio",
            None,
            "Vent valve area ratio Av/At (0 closed, at most vent_ratio_max)",
        )
        .range(Rule::UnitInterval),
        Var::input(
            "depth",
            Some("m"),
            "Depth of the tank below the surface (from the vehicle simulator)",
        ),
    ];
    v.extend(actuator_outputs(""));
    v.extend(actuator_parameters("", p));
    v.extend(environment_parameters(p, true));
    v
}

/// The built model.
#[derive(Debug, Clone)]
pub struct ActuatorFmu {
    /// The tank and its integrator.
    pub stepper: Stepper<TankRun<STATES>, STATES, SLOTS>,
    vw0: f64,
    vent_max: f64,
}

fn inputs(vars: &[Var], values: &[f64], vent_max: f64) -> Result<TankInputs, String> {
    let kappa = values[VR_VENT];
    if kappa > vent_max {
        return Err(format!(
            "vent_ratio = {kappa}: above the fully open valve (allowed: 0 <= vent_ratio <= vent_ratio_max = {vent_max})"
        ));
    }
    let _ = vars;
    Ok(TankInputs {
        input: Input {
            voltage: values[VR_VOLTAGE],
            vent_ratio: kappa,
        },
        depth: values[VR_DEPTH],
    })
}

impl ActuatorFmu {
    /// Build from the parameters and inputs.
    pub fn build(vars: &[Var], values: &[f64]) -> Result<Self, String> {
        let p = actuator_params(vars, values, "")?;
        let act = Actuator::from_params(&p);
        let vent_max = p.actuator.vent_ratio_max;
        let u = inputs(vars, values, vent_max)?;
        let fill = value(vars, values, "initial_fill")?;
        let stepper = TankRun::<STATES>::new(act, u.depth, u.input)
            .stepper(fill, options())
            .map_err(|e| e.to_string())?;
        Ok(Self {
            stepper,
            vw0: fill * act.tank_volume,
            vent_max,
        })
    }

    /// New inputs from model time `t`.
    pub fn set_inputs(&mut self, t: f64, vars: &[Var], values: &[f64]) -> Result<(), String> {
        let u = inputs(vars, values, self.vent_max)?;
        self.stepper.set_inputs(t, u);
        Ok(())
    }

    /// Integrate to `t`.
    pub fn advance(&mut self, t: f64) -> Result<Vec<LoggedEvent>, String> {
        self.stepper.cover(t).map_err(|e| e.to_string())?;
        Ok(drain_events(&mut self.stepper.system.events, t))
    }

    /// Outputs at `t`.
    pub fn outputs(&self, t: f64, values: &mut [f64]) {
        let (o, energy) = self
            .stepper
            .at(t, |sys, y| (sys.outputs(y), y[Q_ELECTRICAL]));
        let act = &self.stepper.system.act;
        let out = [
            o.water_volume,
            o.fill_fraction,
            o.flow_rate,
            o.tank_pressure,
            o.current,
            o.pump_speed,
            -act.rho * act.g * (o.water_volume - self.vw0),
            o.water_mass,
            o.power,
            energy,
            if o.stalled { 1.0 } else { 0.0 },
        ];
        values[VR_OUTPUTS..VR_OUTPUTS + out.len()].copy_from_slice(&out);
    }
}
