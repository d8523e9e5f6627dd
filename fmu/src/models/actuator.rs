//! VbsActuator: one tank with its motor, pump and vent, at the depth a vehicle simulator gives.

use super::model::{
    FmuModel, LoggedEvent, Model, Saturated, drain_events, options, stepper_methods,
};
use super::table::{Table, bit, group};
use crate::vars::{
    Causality, Var, actuator_outputs, actuator_parameters, environment_parameters, supply_parameter,
};
use vbs_model::actuator::{Actuator, Input, Outputs};
use vbs_model::params::{Params, Rule};
use vbs_model::sim::Stepper;
use vbs_model::tank::{Q_ELECTRICAL, SLOTS, STATES, TankInputs, TankRun};
use vbs_model::words::Reader;

/// The variable table.
pub fn variables(p: &Params) -> Vec<Var> {
    let mut v = vec![
        voltage_input("", "Motor voltage E"),
        vent_ratio_input("", "Vent valve area ratio Av/At"),
        Var::input(
            "depth",
            Some("m"),
            "Depth of the tank below the surface (from the vehicle simulator; below 0 the tank is in the air, at atmospheric pressure)",
        ),
    ];
    v.extend(actuator_outputs(""));
    v.extend(actuator_parameters(None, p));
    v.extend(environment_parameters(p, true));
    v.extend(supply_parameter(None, p));
    v
}

/// The motor voltage input `PREFIXvoltage`, `what` it is: at least 0; above the supply
/// voltage it is the supply's ([`Limits`]).
pub fn voltage_input(prefix: &str, what: &str) -> Var {
    Var::input(
        format!("{prefix}voltage"),
        Some("V"),
        format!(
            "{what} (>= 0; above {prefix}supply_voltage the motor gets the supply's full voltage: taken as {prefix}supply_voltage)"
        ),
    )
    .range(Rule::NonNegative)
}

/// The vent input `PREFIXvent_ratio`, `what` it is: an area ratio between 0 (closed) and 1;
/// above the fully open valve it is the valve fully open ([`Limits`]).
pub fn vent_ratio_input(prefix: &str, what: &str) -> Var {
    Var::input(
        format!("{prefix}vent_ratio"),
        None,
        format!(
            "{what} (0 closed; above {prefix}vent_ratio_max the valve is fully open: taken as {prefix}vent_ratio_max)"
        ),
    )
    .bounds(Some(0.0), Some(1.0))
}

/// What one actuator's hardware does with its inputs: the valve opens at most to its full
/// opening (`vent_ratio_max`), the motor gets at most the supply's voltage
/// (`supply_voltage`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// Vent area ratio of the fully open valve.
    pub vent_max: f64,
    /// The supply voltage.
    pub supply: f64,
}

impl Limits {
    /// The limits of the actuator of `p`.
    pub fn of(p: &Params) -> Self {
        Self {
            vent_max: p.actuator.vent_ratio_max,
            supply: p.supply_voltage(),
        }
    }

    /// What the hardware applies when commanded `voltage` and `vent_ratio`.
    #[inline]
    pub fn apply(&self, voltage: f64, vent_ratio: f64) -> Input {
        Input {
            voltage: voltage.min(self.supply),
            vent_ratio: vent_ratio.min(self.vent_max),
        }
    }

    /// The inputs `PREFIXvoltage`, `PREFIXvent_ratio` beyond the hardware.
    pub fn beyond(&self, prefix: &str, voltage: f64, vent_ratio: f64) -> Vec<Saturated> {
        let mut out = Vec::new();
        if voltage > self.supply {
            out.push(Saturated::beyond(
                format!("{prefix}voltage"),
                voltage,
                format!("{prefix}supply_voltage"),
                self.supply,
                "the motor gets the supply's full voltage",
            ));
        }
        if vent_ratio > self.vent_max {
            out.push(Saturated::beyond(
                format!("{prefix}vent_ratio"),
                vent_ratio,
                format!("{prefix}vent_ratio_max"),
                self.vent_max,
                "the valve is fully open",
            ));
        }
        out
    }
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

/// The built model.
#[derive(Debug, Clone)]
pub struct ActuatorFmu {
    /// The tank and its integrator.
    pub stepper: Stepper<TankRun<STATES>, STATES, SLOTS>,
    vw0: f64,
    limits: Limits,
    inputs: InputRefs,
    outputs: TankOutRefs,
}

fn read_inputs(refs: &InputRefs, values: &[f64], limits: Limits) -> TankInputs {
    let u = refs.read(values);
    TankInputs {
        input: limits.apply(u.voltage, u.vent_ratio),
        depth: u.depth,
    }
}

impl FmuModel for ActuatorFmu {
    fn build(table: &Table<'_>) -> Result<Self, String> {
        let p = table.params(None)?;
        table.check_start(&p, None)?;
        let act = Actuator::from_params(&p);
        let limits = Limits::of(&p);
        let inputs = InputRefs::resolve(table, "")?;
        let outputs = TankOutRefs::resolve(table, "")?;
        let u = read_inputs(&inputs, table.values(), limits);
        let fill = p.actuator.initial_fill;
        let stepper = TankRun::<STATES>::new(act, u.depth, u.input)
            .stepper(fill, options())
            .map_err(|e| e.to_string())?;
        Ok(Self {
            stepper,
            vw0: fill * act.tank_volume,
            limits,
            inputs,
            outputs,
        })
    }

    fn set_inputs(&mut self, t: f64, values: &[f64]) -> Result<(), String> {
        let u = read_inputs(&self.inputs, values, self.limits);
        self.stepper.set_inputs(t, u).map_err(|e| e.to_string())
    }

    fn saturated(&self, values: &[f64]) -> Vec<Saturated> {
        let u = self.inputs.read(values);
        self.limits.beyond("", u.voltage, u.vent_ratio)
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
