//! VbsVehicle: the notional vehicle, both actuators and the 3-DOF body, monolithic.

use super::{LoggedEvent, actuator_params, drain_events, options, value};
use crate::vars::{Var, actuator_outputs, actuator_parameters, environment_parameters};
use vbs_model::actuator::Actuator;
use vbs_model::maneuver::{
    ENERGY0, Inputs, Q, Start, Stepper, THETA, U, VOLUME0, Vehicle, W, X, Z,
};
use vbs_model::params::{Params, Rule, Tank};

/// First input (fore.voltage, fore.vent_ratio, aft.voltage, aft.vent_ratio).
pub const VR_INPUTS: usize = 0;
/// First output.
pub const VR_OUTPUTS: usize = 4;
/// Outputs of the body.
const BODY_OUTPUTS: usize = 9;
/// Outputs per tank.
const TANK_OUTPUTS: usize = 12;

/// The variable table.
pub fn variables(p: &Params) -> Vec<Var> {
    let mut v = Vec::new();
    for side in ["fore", "aft"] {
        v.push(
            Var::input(
                format!("{side}.voltage"),
                Some("V"),
                format!("Motor voltage of the {side} pump (>= 0)"),
            )
            .range(Rule::NonNegative),
        );
        v.push(
            Var::input(
                format!("{side}.vent_ratio"),
                None,
                format!(
                    "Vent area ratio of the {side} tank (0 closed, at most {side}.vent_ratio_max)"
                ),
            )
            .range(Rule::UnitInterval),
        );
    }
    v.extend(body_outputs());
    for side in ["fore", "aft"] {
        v.extend(actuator_outputs(&format!("{side}.")));
        v.push(Var::output(
            format!("{side}.depth"),
            Some("m"),
            format!("Depth of the {side} tank"),
        ));
    }
    v.extend(start_parameters(p));
    for side in ["fore", "aft"] {
        v.extend(actuator_parameters(&format!("{side}."), p));
    }
    v.extend(environment_parameters(p, true));
    v
}

/// The outputs of the body (shared with VbsHull).
pub fn body_outputs() -> Vec<Var> {
    vec![
        Var::output("x", Some("m"), "Horizontal position X (earth frame)"),
        Var::output(
            "depth",
            Some("m"),
            "Depth Z of the centre of buoyancy (earth frame, down)",
        ),
        Var::output("pitch", Some("rad"), "Pitch angle theta, nose up > 0").display("deg"),
        Var::output("u", Some("m/s"), "Surge velocity (body frame)"),
        Var::output("w", Some("m/s"), "Heave velocity (body frame, down)"),
        Var::output("q", Some("rad/s"), "Pitch rate").display("deg/s"),
        Var::output(
            "xg",
            Some("m"),
            "Centre of gravity forward of the centre of buoyancy",
        ),
        Var::output(
            "zg",
            Some("m"),
            "Centre of gravity below the centre of buoyancy",
        ),
        Var::output("heave_velocity", Some("m/s"), "dZ/dt in the earth frame"),
    ]
}

/// initial_depth, initial_pitch, trim_initial_pitch (shared with VbsHull).
pub fn start_parameters(p: &Params) -> Vec<Var> {
    let depth = p
        .scenarios
        .get("pitch")
        .and_then(|t| t.get("initial_depth"))
        .and_then(|v| v.as_float())
        .unwrap_or(5.0);
    vec![
        Var::parameter(
            "initial_depth",
            Some("m"),
            depth,
            "Initial depth of the centre of buoyancy",
        )
        .range(Rule::Finite),
        Var::parameter(
            "initial_pitch",
            Some("rad"),
            0.0,
            "Initial pitch (ignored while trim_initial_pitch is true)",
        )
        .display("deg")
        .range(Rule::Finite),
        Var::bool_parameter(
            "trim_initial_pitch",
            true,
            "Start at the static pitch of the initial water (initial_pitch ignored)",
        ),
    ]
}

/// The built model.
#[derive(Debug, Clone)]
pub struct VehicleFmu {
    /// The vehicle and its integrator.
    pub stepper: Stepper,
    vw0: [f64; 2],
    vent_max: [f64; 2],
}

fn inputs(values: &[f64], vent_max: [f64; 2]) -> Result<Inputs, String> {
    let mut u = Inputs::default();
    for (k, side) in ["fore", "aft"].iter().enumerate() {
        u.voltage[k] = values[VR_INPUTS + 2 * k];
        u.vent_ratio[k] = values[VR_INPUTS + 2 * k + 1];
        if u.vent_ratio[k] > vent_max[k] {
            return Err(format!(
                "{side}.vent_ratio = {}: above the fully open valve (allowed: 0 <= {side}.vent_ratio <= {side}.vent_ratio_max = {})",
                u.vent_ratio[k], vent_max[k]
            ));
        }
    }
    u.selector = Tank::Aft;
    Ok(u)
}

impl VehicleFmu {
    /// Build from the parameters and inputs.
    pub fn build(vars: &[Var], values: &[f64]) -> Result<Self, String> {
        let pf = actuator_params(vars, values, "fore.")?;
        let pa = actuator_params(vars, values, "aft.")?;
        let mut vehicle = Vehicle::from_params(&pf).map_err(|e| e.to_string())?;
        vehicle.act_aft = Actuator::from_params(&pa);
        let vent_max = [pf.actuator.vent_ratio_max, pa.actuator.vent_ratio_max];
        let fill = [pf.actuator.initial_fill, pa.actuator.initial_fill];
        let trim = value(vars, values, "trim_initial_pitch")? != 0.0;
        let start = Start {
            depth: value(vars, values, "initial_depth")?,
            pitch: if trim {
                None
            } else {
                Some(value(vars, values, "initial_pitch")?)
            },
            fill,
        };
        let vw0 = [
            fill[0] * vehicle.act.tank_volume,
            fill[1] * vehicle.act_aft.tank_volume,
        ];
        let stepper = Stepper::new(vehicle, start, inputs(values, vent_max)?, options())
            .map_err(|e| e.to_string())?;
        Ok(Self {
            stepper,
            vw0,
            vent_max,
        })
    }

    /// New inputs from model time `t`.
    pub fn set_inputs(&mut self, t: f64, _vars: &[Var], values: &[f64]) -> Result<(), String> {
        let u = inputs(values, self.vent_max)?;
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
        let (o, y) = self.stepper.at(t, |v, y| (v.outputs(y), *y));
        let body = [
            y[X],
            y[Z],
            y[THETA],
            y[U],
            y[W],
            y[Q],
            o.xg,
            o.zg,
            o.heave_velocity,
        ];
        values[VR_OUTPUTS..VR_OUTPUTS + BODY_OUTPUTS].copy_from_slice(&body);
        for k in 0..2 {
            let act = self.stepper.system.actuator(k);
            let vw = y[VOLUME0 + 3 * k];
            let tank = [
                vw,
                o.fill[k],
                o.flow[k],
                o.tank_pressure[k],
                o.current[k],
                o.pump_speed[k],
                -act.rho * act.g * (vw - self.vw0[k]),
                act.rho * vw,
                o.voltage[k] * o.current[k],
                y[ENERGY0 + k],
                if o.stalled[k] { 1.0 } else { 0.0 },
                o.tank_depth[k],
            ];
            let base = VR_OUTPUTS + BODY_OUTPUTS + k * TANK_OUTPUTS;
            values[base..base + TANK_OUTPUTS].copy_from_slice(&tank);
        }
    }
}
