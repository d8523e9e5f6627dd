//! # vbs-fmu
//!
//! FMI 2.0 Co-Simulation FMUs of the variable buoyancy system, with our own FMI 2.0 glue
//! (fmi-export exports FMI 3.0 only):
//!
//! - `VbsActuator`: one tank with its motor, pump and vent, to plug into a vehicle simulator;
//! - `VbsHull`: the vehicle body alone (tank water masses in, pose and tank depths out);
//! - `VbsVehicle`: both actuators and the 3-DOF dynamics in one, integrated monolithically.
//!
//! One binary serves the three: `fmi2Instantiate` picks the model by its GUID. Layers, as in
//! rust-fmi's fmi-export: [`ffi`] (`extern "C"` shims: pointer checks, `catch_unwind`; the only
//! `unsafe`) → [`instance::Instance`] (safe: each call against the [`state`] machine, value
//! checks, [`logging`], its live state a [`snapshot::Snapshot`]) → [`models`] (the
//! [`models::FmuModel`] trait; each model one file: variable table, build, inputs, outputs) →
//! `vbs-model` (the physics, pure). modelDescription.xml is written by [`md`] from the same
//! variable tables ([`vars`]) the binary checks every call against, and from [`info`].
#![deny(missing_docs)]

pub mod ffi;
pub mod info;
pub mod instance;
pub mod logging;
pub mod md;
pub mod models;
pub mod snapshot;
pub mod state;
pub mod vars;

pub use models::Kind;

#[cfg(test)]
mod tests {
    use super::*;

    /// The committed modelDescription.xml files are the ones the binary describes.
    #[test]
    fn committed_model_descriptions_are_current() {
        for kind in Kind::ALL {
            let name = kind.info().name;
            let path = format!(
                "{}/../modelDescription/{name}.xml",
                env!("CARGO_MANIFEST_DIR")
            );
            let committed = std::fs::read_to_string(&path)
                .unwrap_or_else(|e| panic!("{path}: {e} (run `cargo xtask fmu`)"));
            assert!(
                committed == kind.model_description().unwrap(),
                "{path} differs from what the binary exports: run `cargo xtask fmu` and commit"
            );
        }
    }

    fn names(kind: Kind) -> Vec<String> {
        kind.variables()
            .unwrap()
            .into_iter()
            .map(|v| v.name)
            .collect()
    }

    #[test]
    fn variable_tables_are_sound() {
        for kind in Kind::ALL {
            let vars = kind.variables().unwrap();
            let mut names: Vec<&str> = vars.iter().map(|v| v.name.as_str()).collect();
            names.sort();
            let n = names.len();
            names.dedup();
            assert_eq!(names.len(), n, "{kind:?}: duplicate names");
            for v in &vars {
                assert!(!v.description.is_empty(), "{}: no description", v.name);
                if let Some(s) = v.start {
                    assert!(
                        v.check(s).is_ok(),
                        "{}: start {s} out of its own range",
                        v.name
                    );
                }
                if let Some(u) = v.unit {
                    assert!(
                        vars::UNITS.iter().any(|d| d.name == u),
                        "{}: unit {u} undefined",
                        v.name
                    );
                }
            }
        }
        // The names the FMUs promise to their users.
        let a = names(Kind::Actuator);
        for n in [
            "voltage",
            "vent_ratio",
            "depth",
            "water_volume",
            "fill_fraction",
            "flow_rate",
            "tank_pressure",
            "current",
            "pump_speed",
            "buoyancy_change",
            "water_mass",
            "power",
            "energy",
            "stalled",
            "tank_volume",
            "precharge",
            "pump_displacement",
            "motor_torque_constant",
            "initial_fill",
            "rho",
            "g",
            "p_atm",
        ] {
            assert!(a.iter().any(|x| x == n), "VbsActuator lacks {n}");
        }
        assert!(!a.iter().any(|x| x == "safety_factor" || x == "depth_limit"));
        let h = names(Kind::Hull);
        for n in [
            "fore.water_mass",
            "aft.water_mass",
            "x",
            "depth",
            "pitch",
            "u",
            "w",
            "q",
            "xg",
            "zg",
            "fore.depth",
            "aft.depth",
            "initial_depth",
            "initial_pitch",
            "trim_initial_pitch",
            "initial_fore_water_mass",
            "initial_aft_water_mass",
            "rho",
            "g",
        ] {
            assert!(h.iter().any(|x| x == n), "VbsHull lacks {n}");
        }
        let v = names(Kind::Vehicle);
        for n in [
            "fore.voltage",
            "fore.vent_ratio",
            "aft.voltage",
            "aft.vent_ratio",
            "x",
            "depth",
            "pitch",
            "fore.water_mass",
            "aft.stalled",
            "fore.precharge",
            "aft.initial_fill",
            "rho",
            "g",
            "p_atm",
            "trim_initial_pitch",
        ] {
            assert!(v.iter().any(|x| x == n), "VbsVehicle lacks {n}");
        }
    }
}
