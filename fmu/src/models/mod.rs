//! The three models: each one file with its variable table, how it is built from its
//! parameters, how inputs reach it, and its outputs. The physics is `vbs-model`'s.

pub mod actuator;
pub mod hull;
pub mod vehicle;

use crate::info::ModelInfo;
use crate::vars::Var;
use vbs_model::ode::Options;
use vbs_model::params::{NOTIONAL_VEHICLE_TOML, Params};
use vbs_model::words::Reader;

/// Relative tolerance of the FMUs' integrators.
pub const RTOL: f64 = 1e-8;

/// Integrator options of the FMUs.
pub fn options() -> Options {
    Options::with_rtol(RTOL)
}

/// Which FMU.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// `VbsActuator`: one tank with its motor, pump and vent.
    Actuator,
    /// `VbsHull`: the vehicle body alone.
    Hull,
    /// `VbsVehicle`: both actuators and the hull in one.
    Vehicle,
}

impl Kind {
    /// Every FMU.
    pub const ALL: [Kind; 3] = [Kind::Actuator, Kind::Hull, Kind::Vehicle];

    /// Its model name and description.
    pub fn info(self) -> ModelInfo {
        match self {
            Kind::Actuator => ModelInfo {
                name: "VbsActuator",
                description: "One VBS ballast tank: DC motor, pump, captive air and vent valve (MacLeod 2015; MODEL.md section 1). Input the tank's depth from a vehicle simulator; outputs include the water mass and the buoyancy change.",
                stop_time: 60.0,
                step_size: 0.01,
            },
            Kind::Hull => ModelInfo {
                name: "VbsHull",
                description: "The notional VBS vehicle's body alone: longitudinal 3-DOF dynamics (MODEL.md section 5) with the two tanks' water masses as inputs and each tank's depth as outputs.",
                stop_time: 60.0,
                step_size: 0.01,
            },
            Kind::Vehicle => ModelInfo {
                name: "VbsVehicle",
                description: "The notional VBS vehicle: fore and aft actuators and the 3-DOF longitudinal dynamics, integrated monolithically (MODEL.md sections 1 and 5).",
                stop_time: 60.0,
                step_size: 0.01,
            },
        }
    }

    /// A code for serialised states.
    pub fn code(self) -> u32 {
        match self {
            Kind::Actuator => 1,
            Kind::Hull => 2,
            Kind::Vehicle => 3,
        }
    }

    /// The variable table (start values: the notional vehicle).
    pub fn variables(self) -> Result<Vec<Var>, String> {
        let p = notional()?;
        Ok(match self {
            Kind::Actuator => actuator::variables(&p),
            Kind::Hull => hull::variables(&p),
            Kind::Vehicle => vehicle::variables(&p),
        })
    }

    /// The GUID (a hash of the variable table).
    pub fn guid(self) -> Result<String, String> {
        Ok(crate::vars::guid(self.info().name, &self.variables()?))
    }

    /// The modelDescription.xml text.
    pub fn model_description(self) -> Result<String, String> {
        let vars = self.variables()?;
        Ok(crate::md::model_description(
            &self.info(),
            &vars,
            &crate::vars::guid(self.info().name, &vars),
        ))
    }
}

/// The built-in notional vehicle (its file ships in the binary and is tested to load).
pub fn notional() -> Result<Params, String> {
    Params::parse(NOTIONAL_VEHICLE_TOML, "built-in notional vehicle").map_err(|e| e.to_string())
}

/// The value of the variable named `name`.
pub fn value(vars: &[Var], values: &[f64], name: &str) -> Result<f64, String> {
    vars.iter()
        .position(|v| v.name == name)
        .and_then(|i| values.get(i).copied())
        .ok_or_else(|| format!("internal: no variable {name}"))
}

/// The notional params with the actuator parameters `prefix*` and the environment taken
/// from the FMU's values, validated (the message names the FMU variable).
pub fn actuator_params(vars: &[Var], values: &[f64], prefix: &str) -> Result<Params, String> {
    let mut p = notional()?;
    for (v, x) in vars.iter().zip(values) {
        if let Some(key) = v.key
            && v.name.strip_prefix(prefix) == Some(key)
        {
            p.set(&format!("actuator.{key}"), *x)
                .map_err(|e| e.to_string())?;
        }
    }
    for key in ["rho", "g", "p_atm"] {
        if let Ok(x) = value(vars, values, key) {
            p.set(&format!("environment.{key}"), x)
                .map_err(|e| e.to_string())?;
        }
    }
    p.validate().map_err(|e| {
        let side = prefix.trim_end_matches('.');
        if side.is_empty() {
            format!("parameters: {e}")
        } else {
            format!("{side} parameters: {e}")
        }
    })?;
    Ok(p)
}

/// An event to log.
#[derive(Debug, Clone, PartialEq)]
pub struct LoggedEvent {
    /// Model time [s].
    pub t: f64,
    /// What.
    pub text: String,
    /// Whether it is a warning.
    pub warning: bool,
}

/// A built model. (The variants differ in size; an instance holds one model, so boxing
/// them would only add an indirection to every step.)
#[derive(Debug, Clone)]
#[allow(clippy::large_enum_variant)]
pub enum Model {
    /// VbsActuator.
    Actuator(actuator::ActuatorFmu),
    /// VbsHull.
    Hull(hull::HullFmu),
    /// VbsVehicle.
    Vehicle(vehicle::VehicleFmu),
}

impl Model {
    /// Build a model of `kind` from the values (parameters and inputs) at model time 0.
    /// `set`: which variables the master has set (inputs left unset may default).
    pub fn build(kind: Kind, vars: &[Var], values: &[f64], set: &[bool]) -> Result<Self, String> {
        Ok(match kind {
            Kind::Actuator => Model::Actuator(actuator::ActuatorFmu::build(vars, values)?),
            Kind::Hull => Model::Hull(hull::HullFmu::build(vars, values, set)?),
            Kind::Vehicle => Model::Vehicle(vehicle::VehicleFmu::build(vars, values)?),
        })
    }

    /// Read the inputs from `values`, in force from model time `t`.
    pub fn set_inputs(&mut self, t: f64, vars: &[Var], values: &[f64]) -> Result<(), String> {
        match self {
            Model::Actuator(m) => m.set_inputs(t, vars, values),
            Model::Hull(m) => m.set_inputs(t, values),
            Model::Vehicle(m) => m.set_inputs(t, vars, values),
        }
    }

    /// Integrate to model time `t`; the events up to it.
    pub fn advance(&mut self, t: f64) -> Result<Vec<LoggedEvent>, String> {
        match self {
            Model::Actuator(m) => m.advance(t),
            Model::Hull(m) => m.advance(t),
            Model::Vehicle(m) => m.advance(t),
        }
    }

    /// Write the outputs at model time `t` into `values`.
    pub fn outputs(&self, t: f64, values: &mut [f64]) {
        match self {
            Model::Actuator(m) => m.outputs(t, values),
            Model::Hull(m) => m.outputs(t, values),
            Model::Vehicle(m) => m.outputs(t, values),
        }
    }

    /// The dynamic state as words.
    pub fn put_words(&self, out: &mut Vec<f64>) {
        match self {
            Model::Actuator(m) => m.stepper.put_words(out),
            Model::Hull(m) => m.stepper.put_words(out),
            Model::Vehicle(m) => m.stepper.put_words(out),
        }
    }

    /// Restore the dynamic state from words (the model built from the same parameters).
    pub fn take_words(&mut self, r: &mut Reader<'_>) -> Option<()> {
        match self {
            Model::Actuator(m) => m.stepper.take_words(r),
            Model::Hull(m) => m.stepper.take_words(r),
            Model::Vehicle(m) => m.stepper.take_words(r),
        }
    }
}

/// Events of `events` up to `t`, as log lines; they are removed from the list.
pub fn drain_events(events: &mut Vec<vbs_model::tank::EventRecord>, t: f64) -> Vec<LoggedEvent> {
    let n = events.iter().take_while(|e| e.t <= t).count();
    events
        .drain(..n)
        .map(|e| LoggedEvent {
            t: e.t,
            text: match e.tank {
                Some(k) => format!("{} ({k})", e.kind.name()),
                None => e.kind.name().to_string(),
            },
            warning: e.kind.is_warning(),
        })
        .collect()
}
