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
pub mod md3;
pub mod models;
pub mod snapshot;
pub mod start;
pub mod state;
pub mod vars;

pub use models::Kind;

#[cfg(test)]
mod tests {
    use super::*;

    /// The committed modelDescription.xml files, FMI 2.0 (`modelDescription/NAME.xml`) and
    /// FMI 3.0 (`modelDescription/fmi3/NAME.xml`), are the ones the binary describes.
    #[test]
    fn committed_model_descriptions_are_current() {
        for kind in Kind::ALL {
            let name = kind.info().name;
            for (dir, md) in [
                ("", kind.model_description().unwrap()),
                ("fmi3/", kind.model_description3().unwrap()),
            ] {
                let path = format!(
                    "{}/../modelDescription/{dir}{name}.xml",
                    env!("CARGO_MANIFEST_DIR")
                );
                let committed = std::fs::read_to_string(&path)
                    .unwrap_or_else(|e| panic!("{path}: {e} (run `cargo xtask fmu`)"));
                assert!(
                    committed == md,
                    "{path} differs from what the binary exports: run `cargo xtask fmu` and commit"
                );
            }
        }
    }

    /// One table, two descriptions: every variable of the FMI 2.0 description is in the FMI
    /// 3.0 one under the same name and value reference, with the same causality,
    /// variability, unit, start, min and max, as the FMI 3.0 type of its FMI 2.0 type.
    #[test]
    fn the_two_model_descriptions_describe_the_same_variables() {
        /// `(type, attributes)` of each variable, by value reference, parsed from the XML.
        fn parse(md: &str, fmi3: bool) -> Vec<(String, Vec<(String, String)>)> {
            let mut out = Vec::new();
            let lines: Vec<&str> = md.lines().collect();
            for (i, l) in lines.iter().enumerate() {
                let l = l.trim();
                let (ty, mut text) = if fmi3 {
                    let Some(ty) = ["Float64", "Boolean", "Int32"]
                        .into_iter()
                        .find(|t| l.starts_with(&format!("<{t} name=")))
                    else {
                        continue;
                    };
                    (ty.to_string(), l.to_string())
                } else {
                    if !l.starts_with("<ScalarVariable ") {
                        continue;
                    }
                    let inner = lines[i + 1].trim();
                    let ty = inner[1..].split([' ', '/']).next().unwrap().to_string();
                    (ty, format!("{l} {inner}"))
                };
                text = text.replace("<ScalarVariable", "");
                let mut attrs: Vec<(String, String)> = text
                    .split('"')
                    .collect::<Vec<_>>()
                    .chunks(2)
                    .filter_map(|c| {
                        let key = c[0].trim().trim_start_matches(['<', '>', '/']);
                        let key = key.rsplit(' ').next()?.trim_end_matches('=');
                        (c.len() == 2 && !key.is_empty())
                            .then(|| (key.to_string(), c[1].to_string()))
                    })
                    .collect();
                attrs.sort();
                out.push((ty, attrs));
            }
            out
        }
        for kind in Kind::ALL {
            let two = parse(&kind.model_description().unwrap(), false);
            let three = parse(&kind.model_description3().unwrap(), true);
            // FMI 3.0's independent variable, last in the table, is not in FMI 2.0's.
            assert_eq!(two.len() + 1, kind.variables().unwrap().len(), "{kind:?}");
            assert_eq!(two.len() + 1, three.len(), "{kind:?}");
            let time = &three[three.len() - 1].1;
            assert!(
                time.contains(&("causality".into(), "independent".into())),
                "{time:?}"
            );
            for ((t2, a2), (t3, a3)) in two.iter().zip(&three) {
                let as3 = match t2.as_str() {
                    "Real" => "Float64",
                    "Integer" => "Int32",
                    other => other,
                };
                assert_eq!(as3, t3, "{kind:?} {a2:?}");
                assert_eq!(a2, a3, "{kind:?}: the same attributes");
            }
        }
        // The FMI 3.0 names and header.
        let md = Kind::Vehicle.model_description3().unwrap();
        assert!(md.contains(r#"fmiVersion="3.0""#));
        assert!(md.contains(&format!(
            r#"instantiationToken="{}""#,
            Kind::Vehicle.guid().unwrap()
        )));
        assert!(md.contains(r#"<Float64 name="fore.voltage" valueReference="0" causality="input" variability="continuous""#));
        assert!(md.contains(r#"<Boolean name="fore.stalled""#));
        assert!(md.contains(r#"mightReturnEarlyFromDoStep="true""#));
        assert!(md.contains(r#"hasEventMode="true""#));
    }

    /// The declared min and max say the truth: each is accepted when set, and the double
    /// just beyond it refused (before: `vent_ratio` declared max 1.0 but 1.0 refused; every
    /// positive parameter declared min 0.0 but 0 refused).
    #[test]
    fn declared_bounds_are_exactly_what_a_set_accepts() {
        for kind in Kind::ALL {
            for v in kind.variables().unwrap() {
                if v.causality == vars::Causality::Output || v.ty != vars::Type::Real {
                    continue;
                }
                if let Some(lo) = v.min {
                    assert!(v.check(lo).is_ok(), "{kind:?} {} min {lo}", v.name);
                    assert!(v.check(lo.next_down()).is_err(), "{kind:?} {}", v.name);
                }
                if let Some(hi) = v.max {
                    assert!(v.check(hi).is_ok(), "{kind:?} {} max {hi}", v.name);
                    assert!(v.check(hi.next_up()).is_err(), "{kind:?} {}", v.name);
                }
                for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
                    assert!(v.check(x).is_err(), "{kind:?} {} = {x}", v.name);
                }
            }
        }
    }

    /// Every start value is written with at most 15 significant digits and is the very value
    /// the binary starts at (before: the precharge by eq. 3 as 435187.50000000006).
    #[test]
    fn start_values_are_written_as_the_values_they_mean() {
        for kind in Kind::ALL {
            let md = kind.model_description().unwrap();
            let vars = kind.variables().unwrap();
            let inst = instance::Instance::new("s", &kind.guid().unwrap(), false, None).unwrap();
            let snap = inst.snapshot();
            for (vr, v) in vars.iter().enumerate() {
                let Some(start) = v.start else { continue };
                if v.ty != vars::Type::Real {
                    continue;
                }
                let attr = format!(r#"name="{}" valueReference="{vr}""#, v.name);
                let at = md.find(&attr).unwrap_or_else(|| panic!("{attr}"));
                let text = md[at..]
                    .split("start=\"")
                    .nth(1)
                    .and_then(|t| t.split('"').next())
                    .unwrap();
                let mantissa = text.split(['e', 'E']).next().unwrap();
                let digits = mantissa
                    .chars()
                    .filter(char::is_ascii_digit)
                    .collect::<String>();
                let significant = digits.trim_start_matches('0').trim_end_matches('0').len();
                assert!(significant <= 15, "{kind:?} {}: start {text}", v.name);
                let written: f64 = text.parse().unwrap();
                assert_eq!(written.to_bits(), start.to_bits(), "{kind:?} {}", v.name);
                assert_eq!(snap.values[vr].to_bits(), start.to_bits(), "{}", v.name);
            }
        }
        // The precharge by eq. 3: 1.1 × (101325 + 1000 × 9.81 × 30) = 435187.5 Pa.
        let md = Kind::Actuator.model_description().unwrap();
        assert!(md.contains(r#"displayUnit="bar" min="5e-324" start="435187.5"/>"#));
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
            "fore.supply_voltage",
            "hull.length",
            "hull.crossflow_drag_coefficient",
            "vehicle.electronics.buoyancy",
            "vehicle.keel.x",
            "vehicle.tank_fore.mass",
        ] {
            assert!(v.iter().any(|x| x == n), "VbsVehicle lacks {n}");
        }
        assert!(
            a.iter().any(|x| x == "supply_voltage"),
            "VbsActuator lacks it"
        );
        assert!(
            h.iter().any(|x| x == "vehicle.pump_aft.z"),
            "VbsHull lacks it"
        );
    }
}
