//! The three models: each one file with its variable table, how it is built from its
//! parameters, how inputs reach it, and its outputs, behind the [`FmuModel`] trait the
//! instance drives; [`Kind`] is the catalog of them. The physics is `vbs-model`'s.

pub mod actuator;
pub mod controller;
pub mod hull;
pub mod model;
pub mod table;
pub mod vehicle;

pub use model::{FmuModel, LoggedEvent, Model, Saturated};
pub use table::notional;

use crate::info::ModelInfo;
use crate::vars::Var;
use table::Table;

/// Which FMU.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// `VbsActuator`: one tank with its motor, pump and vent.
    Actuator,
    /// `VbsHull`: the vehicle body alone.
    Hull,
    /// `VbsVehicle`: both actuators and the hull in one.
    Vehicle,
    /// `VbsController`: the depth and pitch controller, sampled.
    Controller,
}

impl Kind {
    /// Every FMU.
    pub const ALL: [Kind; 4] = [Kind::Actuator, Kind::Hull, Kind::Vehicle, Kind::Controller];

    /// Its model name and description.
    pub fn info(self) -> ModelInfo {
        match self {
            Kind::Actuator => ModelInfo {
                name: "VbsActuator",
                description: "One VBS ballast tank: DC motor, pump, captive air and vent valve (MacLeod 2015; the VBS repository's docs/model.md, section 2). Input the tank's depth from a vehicle simulator; outputs include the water mass and the buoyancy change.",
                stop_time: 60.0,
                step_size: 0.01,
            },
            Kind::Hull => ModelInfo {
                name: "VbsHull",
                description: "The notional VBS vehicle's body alone: longitudinal 3-DOF dynamics (the VBS repository's docs/model.md, section 7) with the two tanks' water masses as inputs and each tank's depth as outputs.",
                stop_time: 60.0,
                step_size: 0.01,
            },
            Kind::Vehicle => ModelInfo {
                name: "VbsVehicle",
                description: "The notional VBS vehicle: fore and aft actuators and the 3-DOF longitudinal dynamics, integrated monolithically (the VBS repository's docs/model.md, sections 2 and 7).",
                stop_time: 60.0,
                step_size: 0.01,
            },
            Kind::Controller => ModelInfo {
                name: "VbsController",
                description: "Depth and pitch hold with the VBS alone (the VBS repository's docs/model.md, section 13): measured depth, pitch, pitch rate and pump current and the setpoints in; the pump voltages, vent ratios and selector out, each named as the VbsVehicle input it drives. Sampled every period; designed from its parameters.",
                stop_time: 60.0,
                step_size: controller::PERIOD_S,
            },
        }
    }

    /// A code for serialised states.
    pub fn code(self) -> u32 {
        match self {
            Kind::Actuator => 1,
            Kind::Hull => 2,
            Kind::Vehicle => 3,
            Kind::Controller => 4,
        }
    }

    /// The variable table (start values: the notional vehicle's, as written:
    /// [`crate::vars::as_written`]).
    pub fn variables(self) -> Result<Vec<Var>, String> {
        let p = notional()?;
        let mut vars = match self {
            Kind::Actuator => actuator::variables(&p),
            Kind::Hull => hull::variables(&p),
            Kind::Vehicle => vehicle::variables(&p),
            Kind::Controller => controller::variables(&p),
        };
        for v in &mut vars {
            v.start = v.start.map(crate::vars::as_written);
        }
        // Last, so that the value references of the others stay.
        vars.push(Var::time());
        Ok(vars)
    }

    /// The GUID (a hash of the variable table).
    pub fn guid(self) -> Result<String, String> {
        Ok(crate::vars::guid(self.info().name, &self.variables()?))
    }

    /// Build the model from the values (parameters and inputs) at model time 0.
    pub fn build(self, table: &Table<'_>) -> Result<Model, String> {
        Ok(match self {
            Kind::Actuator => Box::new(actuator::ActuatorFmu::build(table)?),
            Kind::Hull => Box::new(hull::HullFmu::build(table)?),
            Kind::Vehicle => Box::new(vehicle::VehicleFmu::build(table)?),
            Kind::Controller => Box::new(controller::ControllerFmu::build(table)?),
        })
    }

    /// The modelDescription.xml text of the FMI 2.0 FMU.
    pub fn model_description(self) -> Result<String, String> {
        let vars = self.variables()?;
        Ok(crate::md::model_description(
            &self.info(),
            &vars,
            &crate::vars::guid(self.info().name, &vars),
        ))
    }

    /// The modelDescription.xml text of the FMI 3.0 FMU: the same table, its instantiation
    /// token the FMI 2.0 GUID.
    pub fn model_description3(self) -> Result<String, String> {
        let vars = self.variables()?;
        Ok(crate::md3::model_description(
            &self.info(),
            &vars,
            &crate::vars::guid(self.info().name, &vars),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vars::Causality;
    use std::collections::HashMap;

    /// Every variable's value after a model of `kind` at its start values wrote its outputs
    /// at time 0 into values that were all NaN before.
    fn written_at_start(kind: Kind) -> (Vec<Var>, Vec<f64>) {
        let vars = kind.variables().unwrap();
        let values: Vec<f64> = vars.iter().map(|v| v.start.unwrap_or(0.0)).collect();
        let set = vec![false; vars.len()];
        let m = kind.build(&Table::new(&vars, &values, &set)).unwrap();
        let mut out = vec![f64::NAN; vars.len()];
        m.outputs(0.0, &mut out);
        (vars, out)
    }

    fn by_name(kind: Kind) -> HashMap<String, f64> {
        let (vars, out) = written_at_start(kind);
        let starts = vars.iter().filter_map(|v| Some((v.name.clone(), v.start?)));
        let outputs = vars
            .iter()
            .zip(out)
            .filter(|(v, _)| v.causality == Causality::Output)
            .map(|(v, x)| (v.name.clone(), x));
        starts.chain(outputs).collect()
    }

    #[test]
    fn every_output_is_written_and_nothing_else() {
        for kind in Kind::ALL {
            let (vars, out) = written_at_start(kind);
            for (v, x) in vars.iter().zip(&out) {
                assert_eq!(
                    v.causality == Causality::Output,
                    x.is_finite(),
                    "{kind:?} {} = {x}",
                    v.name
                );
            }
        }
    }

    /// Outputs land in the variables of their names: each start value checked against what
    /// the parameters make it (a value written under another name would fail one of these).
    #[test]
    fn outputs_at_the_start_are_those_of_their_names() {
        let a = by_name(Kind::Actuator);
        let vw = a["initial_fill"] * a["tank_volume"];
        assert_eq!(a["water_volume"], vw);
        assert_eq!(a["fill_fraction"], a["initial_fill"]);
        assert!((a["water_mass"] - a["rho"] * vw).abs() < 1e-15);
        for zero in [
            "flow_rate",
            "current",
            "pump_speed",
            "buoyancy_change",
            "power",
            "energy",
        ] {
            assert_eq!(a[zero], 0.0, "{zero}");
        }
        assert_eq!(a["stalled"], 0.0);
        assert!(a["tank_pressure"] > a["p_atm"], "{}", a["tank_pressure"]);

        let v = by_name(Kind::Vehicle);
        let h = by_name(Kind::Hull);
        for side in ["fore", "aft"] {
            let f = v[&format!("{side}.initial_fill")];
            let vw = f * v[&format!("{side}.tank_volume")];
            assert_eq!(v[&format!("{side}.fill_fraction")], f);
            assert_eq!(v[&format!("{side}.water_volume")], vw);
            assert!((v[&format!("{side}.water_mass")] - v["rho"] * vw).abs() < 1e-15);
            assert_eq!(v[&format!("{side}.buoyancy_change")], 0.0);
            assert_eq!(v[&format!("{side}.stalled")], 0.0);
        }
        // The same body trimmed at the same water: VbsHull and VbsVehicle agree.
        for m in [&v, &h] {
            assert_eq!(m["depth"], m["initial_depth"]);
            assert_eq!((m["x"], m["u"], m["w"], m["q"]), (0.0, 0.0, 0.0, 0.0));
            assert_eq!(m["heave_velocity"], 0.0);
        }
        for name in ["pitch", "xg", "zg", "fore.depth", "aft.depth"] {
            assert!(
                (v[name] - h[name]).abs() < 1e-12,
                "{name}: {} vs {}",
                v[name],
                h[name]
            );
        }
        // The fore tank sits ahead of the aft one: they differ in depth by their spacing
        // times the sine of the pitch, so the pitch alone decides which is deeper.
        assert_eq!(
            v["fore.depth"] < v["aft.depth"],
            v["pitch"] > 0.0,
            "pitch {} fore {} aft {}",
            v["pitch"],
            v["fore.depth"],
            v["aft.depth"]
        );
    }
}
