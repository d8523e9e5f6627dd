//! VbsActuator: one tank with its motor, pump and vent, at the depth a vehicle simulator gives.

use super::model::{FmuModel, LoggedEvent, Model, drain_events, options, stepper_methods};
use super::table::{Table, bit, group};
use crate::vars::{Causality, Var, actuator_outputs, actuator_parameters, environment_parameters};
use vbs_model::actuator::{Actuator, Input, Outputs};
use vbs_model::params::{Params, Rule};
use vbs_model::sim::Stepper;
use vbs_model::tank::{Q_ELECTRICAL, SLOTS, STATES, TankInputs, TankRun};
use vbs_model::words::Reader;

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
            "Depth of the tank below the surface (from the vehicle simulator; below 0 the tank is in the air, at atmospheric pressure)",
        ),
    ];
    v.extend(actuator_outputs(""));
    v.extend(actuator_parameters(None, p));
    v.extend(environment_parameters(p, true));
    v
}

group!(
    /// VbsActuator's inputs.
    Inputs, InputRefs, Causality::Input; voltage, vent_ratio, depth
);

group!(
    /// The outputs of one tank (VbsActuator's, and each side's of VbsVehicle).
    TankOut, TankOutRefs, Causality::Output;
    water_volume, fill_fraction, flow_rate, tank_pressure, current, pump_speed,
    buoyancy_change, water_mass, power, energy, stalled,
);

impl TankOut {
    /// The outputs of a tank of `act` from its model outputs, the energy drawn and the water
    /// volume at the start (the buoyancy change is counted from it).
    pub fn new(act: &Actuator, o: &Outputs, energy: f64, vw0: f64) -> Self {
        Self {
            water_volume: o.water_volume,
            fill_fraction: o.fill_fraction,
            flow_rate: o.flow_rate,
            tank_pressure: o.tank_pressure,
            current: o.current,
            pump_speed: o.pump_speed,
            buoyancy_change: buoyancy_change(act, o.water_volume, vw0),
            water_mass: o.water_mass,
            power: o.power,
            energy,
            stalled: bit(o.stalled),
        }
    }
}

/// The buoyancy change of a tank of `act` holding `vw` of water, `vw0` at the start: positive
/// up.
#[inline]
pub fn buoyancy_change(act: &Actuator, vw: f64, vw0: f64) -> f64 {
    -act.rho * act.g * (vw - vw0)
}

/// The vent ratio `kappa` of the input `PREFIXvent_ratio`, refused above the fully open valve
/// `vent_max`.
pub fn vent_ratio(prefix: &str, kappa: f64, vent_max: f64) -> Result<f64, String> {
    if kappa > vent_max {
        let name = format!("{prefix}vent_ratio");
        return Err(format!(
            "{name} = {kappa}: above the fully open valve (allowed: 0 <= {name} <= {name}_max = {vent_max})"
        ));
    }
    Ok(kappa)
}

/// The built model.
#[derive(Debug, Clone)]
pub struct ActuatorFmu {
    /// The tank and its integrator.
    pub stepper: Stepper<TankRun<STATES>, STATES, SLOTS>,
    vw0: f64,
    vent_max: f64,
    inputs: InputRefs,
    outputs: TankOutRefs,
}

impl ActuatorFmu {
    fn inputs(&self, values: &[f64]) -> Result<TankInputs, String> {
        read_inputs(&self.inputs, values, self.vent_max)
    }
}

fn read_inputs(refs: &InputRefs, values: &[f64], vent_max: f64) -> Result<TankInputs, String> {
    let u = refs.read(values);
    Ok(TankInputs {
        input: Input {
            voltage: u.voltage,
            vent_ratio: vent_ratio("", u.vent_ratio, vent_max)?,
        },
        depth: u.depth,
    })
}

impl FmuModel for ActuatorFmu {
    fn build(table: &Table<'_>) -> Result<Self, String> {
        let p = table.params(None)?;
        let act = Actuator::from_params(&p);
        let vent_max = p.actuator.vent_ratio_max;
        let inputs = InputRefs::resolve(table, "")?;
        let outputs = TankOutRefs::resolve(table, "")?;
        let u = read_inputs(&inputs, table.values(), vent_max)?;
        let fill = p.actuator.initial_fill;
        let stepper = TankRun::<STATES>::new(act, u.depth, u.input)
            .stepper(fill, options())
            .map_err(|e| e.to_string())?;
        Ok(Self {
            stepper,
            vw0: fill * act.tank_volume,
            vent_max,
            inputs,
            outputs,
        })
    }

    fn set_inputs(&mut self, t: f64, values: &[f64]) -> Result<(), String> {
        let u = self.inputs(values)?;
        self.stepper.set_inputs(t, u).map_err(|e| e.to_string())
    }

    stepper_methods!();

    fn outputs(&self, t: f64, values: &mut [f64]) {
        let (o, energy) = self
            .stepper
            .at(t, |sys, y| (sys.outputs(y), y[Q_ELECTRICAL]));
        let out = TankOut::new(&self.stepper.system.act, &o, energy, self.vw0);
        self.outputs.write(&out, values);
    }
}
