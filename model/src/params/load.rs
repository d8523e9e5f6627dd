//! Loading and validation: TOML text to a typed, validated [`Params`].

use super::components::Component;
use super::components::{parse_vehicle, validate_components};
use super::entry::{describe_toml_type, parse_entry};
use super::error::ParamError;
use super::rule::Violation;
use super::scenarios::parse_scenarios;
use super::schema::{KEYS, Key, SECTIONS, Section, VEHICLE, allowed_keys, allowed_required};
use super::set::HullParams;
use super::set::{ActuatorParams, Environment, Params, Topology};
use std::collections::BTreeMap;
use std::path::Path;

/// The notional vehicle shipped in `data/` (thesis Tables 1 and 3, §6–7).
pub const NOTIONAL_VEHICLE_TOML: &str = include_str!("../../../data/notional_vehicle.toml");
/// The pool prototype shipped in `data/` (thesis §8).
pub const DEMO_PLATFORM_TOML: &str = include_str!("../../../data/demo_platform.toml");

/// A parameter set shipped in `data/`, compiled into the crate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BuiltIn {
    /// The notional vehicle, `data/notional_vehicle.toml` (the `vbs` command's default).
    NotionalVehicle,
    /// The pool prototype, `data/demo_platform.toml` (the bridge's default).
    DemoPlatform,
}

impl BuiltIn {
    /// The file's text.
    pub fn text(self) -> &'static str {
        match self {
            BuiltIn::NotionalVehicle => NOTIONAL_VEHICLE_TOML,
            BuiltIn::DemoPlatform => DEMO_PLATFORM_TOML,
        }
    }

    /// The name a set loaded from it carries ([`Params::source`]).
    pub fn source_name(self) -> &'static str {
        match self {
            BuiltIn::NotionalVehicle => "built-in notional vehicle (data/notional_vehicle.toml)",
            BuiltIn::DemoPlatform => "built-in demo platform (data/demo_platform.toml)",
        }
    }
}

impl Params {
    /// The built-in notional vehicle (`data/notional_vehicle.toml`).
    pub fn notional() -> Result<Self, ParamError> {
        Self::built_in(BuiltIn::NotionalVehicle)
    }

    /// The built-in pool prototype (`data/demo_platform.toml`).
    pub fn demo_platform() -> Result<Self, ParamError> {
        Self::built_in(BuiltIn::DemoPlatform)
    }

    /// A built-in set.
    pub fn built_in(b: BuiltIn) -> Result<Self, ParamError> {
        Self::parse(b.text(), b.source_name())
    }

    /// The set a program runs on, as its `--params FILE` and `--set KEY=VALUE` options give
    /// it: the file at `path` (named by its path), else the built-in `default`; the overrides
    /// applied in order; validated. Returns the set and the text it was parsed from (for a
    /// log's metadata).
    ///
    /// This crate does no I/O: `read` reads the file — a program passes
    /// `|p| std::fs::read_to_string(p)` — and a file it cannot read is refused as
    /// [`ParamError::Read`] naming the path.
    pub fn load(
        path: Option<&Path>,
        default: BuiltIn,
        overrides: &[String],
        read: impl FnOnce(&Path) -> std::io::Result<String>,
    ) -> Result<(Self, String), ParamError> {
        let (text, source) = match path {
            Some(p) => {
                let text = read(p).map_err(|e| ParamError::Read {
                    path: p.display().to_string(),
                    message: e.to_string(),
                })?;
                (text, p.display().to_string())
            }
            None => (
                default.text().to_string(),
                default.source_name().to_string(),
            ),
        };
        let params = Self::parse_with_overrides(&text, &source, overrides)?;
        Ok((params, text))
    }

    /// Parse and validate a parameter file.
    pub fn parse(text: &str, source_name: &str) -> Result<Self, ParamError> {
        Self::parse_with_overrides(text, source_name, &[])
    }

    /// Parse a parameter file, apply `section.key=value` overrides in order, then validate.
    pub fn parse_with_overrides(
        text: &str,
        source_name: &str,
        overrides: &[String],
    ) -> Result<Self, ParamError> {
        let doc: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| ParamError::Toml {
                source_name: source_name.to_string(),
                message: e.to_string().trim().to_string(),
            })?;
        let found = Found::collect(&doc)?;
        found.check_required()?;
        let mut p = found.build(source_name);
        for o in overrides {
            p.apply_override(o)?;
        }
        p.validate()?;
        Ok(p)
    }

    /// Check every value against its rule and the rules between values (each refusal of
    /// two values naming both keys).
    pub fn validate(&self) -> Result<(), ParamError> {
        for spec in KEYS.iter().filter(|k| k.id.is_number()) {
            if spec.section == Section::Hull && self.hull.is_none() {
                continue;
            }
            let Some(v) = spec.get(self) else { continue };
            if let Err(Violation { why, allowed }) = spec.rule.check(v) {
                return Err(ParamError::OutOfRange {
                    key: spec.full_key(),
                    value: v,
                    unit: spec.unit.to_string(),
                    why: why.to_string(),
                    allowed: allowed.to_string(),
                });
            }
        }
        let a = &self.actuator;
        let env = &self.environment;
        let pg0 = self.precharge();
        if a.precharge_given.is_none() && !pg0.is_finite() {
            return Err(ParamError::Missing {
                key: Key::Precharge.full_key(),
                why: format!(
                    "give it, or both {} and {} (eq. 3)",
                    Key::SafetyFactor,
                    Key::DepthLimit
                ),
            });
        }
        let precharge_key = if a.precharge_given.is_some() {
            Key::Precharge.full_key()
        } else {
            format!(
                "{} (from {} and {}, eq. 3)",
                Key::Precharge,
                Key::SafetyFactor.spec().key,
                Key::DepthLimit.spec().key
            )
        };
        if pg0 < env.p_atm {
            return Err(ParamError::OutOfRange {
                key: precharge_key,
                value: pg0,
                unit: Key::Precharge.spec().unit.to_string(),
                why: "the precharge is an absolute pressure and cannot be below atmospheric"
                    .to_string(),
                allowed: format!(">= {} = {} Pa", Key::PAtm, env.p_atm),
            });
        }
        if a.pressure_limit < pg0 {
            return Err(ParamError::OutOfRange {
                key: Key::PressureLimit.full_key(),
                value: a.pressure_limit,
                unit: Key::PressureLimit.spec().unit.to_string(),
                why:
                    "the tank pressure limit is below the precharge: no water could ever be pumped"
                        .to_string(),
                allowed: format!(">= {precharge_key} = {pg0} Pa"),
            });
        }
        if let Some(h) = &self.hull
            && h.width >= h.length
        {
            return Err(ParamError::OutOfRange {
                key: Key::Width.full_key(),
                value: h.width,
                unit: Key::Width.spec().unit.to_string(),
                why:
                    "the hull is modelled as a prolate ellipsoid, so it must be narrower than long"
                        .to_string(),
                allowed: format!("< {} = {} m", Key::Length, h.length),
            });
        }
        validate_components(&self.components)?;
        Ok(())
    }
}

impl Params {
    /// The rules of a start, beyond [`Params::validate`]: the tanks at `initial_fill` hold
    /// their captive air within the tank's rating, `Pg0 / (1 − h) <= pressure_limit` (the
    /// refusal names both keys and the highest fill allowed). A model started beyond its
    /// rating is a tank that has burst (or vented through its relief valve) already.
    pub fn validate_start(&self) -> Result<(), ParamError> {
        let a = &self.actuator;
        let pg0 = self.precharge();
        let h_max = 1.0 - pg0 / a.pressure_limit;
        if a.initial_fill > h_max {
            return Err(ParamError::OutOfRange {
                key: Key::InitialFill.full_key(),
                value: a.initial_fill,
                unit: Key::InitialFill.spec().unit.to_string(),
                why: format!(
                    "the captive air would start at {:.6e} Pa, above the tank's rating {} = {} Pa",
                    pg0 / (1.0 - a.initial_fill),
                    Key::PressureLimit,
                    a.pressure_limit
                ),
                allowed: format!(
                    "<= 1 - {} / {} = {h_max}",
                    Key::Precharge,
                    Key::PressureLimit
                ),
            });
        }
        Ok(())
    }
}

/// What a file gives, collected before the set is built once from the table.
#[derive(Default)]
struct Found {
    /// The numeric entries, by key.
    numbers: BTreeMap<Key, f64>,
    /// Their provenance, by full key.
    provenance: BTreeMap<String, String>,
    /// `actuator.topology` (one pump per tank unless the file says otherwise).
    topology: Topology,
    /// Whether the file has a `[hull]` section.
    has_hull: bool,
    /// `[[vehicle.component]]`.
    components: Vec<Component>,
    /// `[scenario.NAME]`.
    scenarios: BTreeMap<String, toml::Table>,
}

impl Found {
    /// Every entry of the file's sections, each checked for its form and unit.
    fn collect(doc: &toml::Table) -> Result<Self, ParamError> {
        let mut found = Found::default();
        for (section_name, content) in doc {
            let section = match Section::parse(section_name) {
                Some(s) => s,
                None if section_name == VEHICLE => {
                    let (components, provenance) = parse_vehicle(content)?;
                    found.components = components;
                    found.provenance.extend(provenance);
                    continue;
                }
                None if section_name == "scenario" => {
                    found.scenarios = parse_scenarios(content)?;
                    continue;
                }
                None => {
                    return Err(ParamError::UnknownSection {
                        section: section_name.to_string(),
                        allowed: SECTIONS.to_string(),
                    });
                }
            };
            let toml::Value::Table(table) = content else {
                return Err(ParamError::Form {
                    key: section_name.clone(),
                    message: format!("must be a table, found {}", describe_toml_type(content)),
                });
            };
            if section == Section::Hull {
                found.has_hull = true;
            }
            for (key, value) in table {
                let full = format!("{section_name}.{key}");
                let spec =
                    Key::parse(&full)
                        .map(Key::spec)
                        .ok_or_else(|| ParamError::UnknownKey {
                            key: full.clone(),
                            allowed: allowed_keys(section),
                        })?;
                if !spec.id.is_number() {
                    found.topology = parse_topology(&full, value)?;
                    continue;
                }
                let (number, provenance) = parse_entry(&full, spec.unit, value)?;
                found.numbers.insert(spec.id, number);
                found.provenance.insert(full, provenance);
            }
        }
        Ok(found)
    }

    /// Every key the schema requires is given (those of `[hull]` only with a hull), checked
    /// in the schema's order.
    fn check_required(&self) -> Result<(), ParamError> {
        for spec in KEYS.iter().filter(|k| k.required) {
            if spec.section == Section::Hull && !self.has_hull {
                continue;
            }
            if !self.numbers.contains_key(&spec.id) {
                return Err(ParamError::Missing {
                    key: spec.full_key(),
                    why: format!(
                        "[{}] needs every one of: {}",
                        spec.section.name(),
                        allowed_required(spec.section)
                    ),
                });
            }
        }
        Ok(())
    }

    /// The set: blank (every required number NaN, every optional one absent), then every
    /// number the file gives set through its key's entry of the table. [`Found::check_required`]
    /// ran first, so no NaN is left (a test checks that every numeric field has its entry, and
    /// validation follows).
    fn build(self, source_name: &str) -> Params {
        let mut p = Params {
            environment: Environment {
                rho: f64::NAN,
                g: f64::NAN,
                p_atm: f64::NAN,
                floor_depth: None,
            },
            actuator: ActuatorParams {
                topology: self.topology,
                tank_volume: f64::NAN,
                tank_area: f64::NAN,
                safety_factor: None,
                depth_limit: None,
                precharge_given: None,
                pressure_limit: f64::NAN,
                initial_fill: f64::NAN,
                nominal_voltage: f64::NAN,
                tubing_area: f64::NAN,
                nozzle_efficiency: f64::NAN,
                vent_ratio_max: f64::NAN,
                pump_displacement: f64::NAN,
                volumetric_efficiency: f64::NAN,
                motor_torque_constant: f64::NAN,
                motor_speed_constant: f64::NAN,
                motor_resistance: f64::NAN,
                motor_inductance: f64::NAN,
                inertia: f64::NAN,
                viscous_damping: f64::NAN,
                supply_voltage: None,
            },
            hull: self.has_hull.then_some(HullParams {
                length: f64::NAN,
                width: f64::NAN,
                centre_x: f64::NAN,
                axial_drag_coefficient: f64::NAN,
                crossflow_drag_coefficient: f64::NAN,
            }),
            components: self.components,
            scenarios: self.scenarios,
            provenance: self.provenance,
            source: source_name.to_string(),
        };
        for (key, value) in &self.numbers {
            (key.spec().set)(&mut p, *value);
        }
        p
    }
}

/// `actuator.topology`: a plain string.
fn parse_topology(full: &str, value: &toml::Value) -> Result<Topology, ParamError> {
    let toml::Value::String(s) = value else {
        return Err(ParamError::Form {
            key: full.to_string(),
            message: format!(
                "must be the string \"pump_per_tank\" or \"shared_pump\", found {}",
                describe_toml_type(value)
            ),
        });
    };
    Topology::parse(s).ok_or_else(|| ParamError::Form {
        key: full.to_string(),
        message: format!("\"{s}\" is not a topology (allowed: \"pump_per_tank\", \"shared_pump\")"),
    })
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::{edited, load, notional};
    use super::super::*;
    use std::path::Path;

    #[test]
    fn shipped_files_load_with_their_values() {
        let p = notional();
        // Values straight from data/notional_vehicle.toml.
        assert_eq!(p.actuator.tank_volume, 250e-6);
        assert_eq!(p.actuator.motor_torque_constant, 0.01772);
        assert_eq!(p.actuator.topology, Topology::PumpPerTank);
        assert_eq!(p.components.len(), 6);
        // Eq. 3: 1.1 × (101325 + 1000 × 9.81 × 30) = 435187.5 Pa (docs/model.md §10.1: 4.35 bar).
        assert!((p.precharge() - 435_187.5).abs() < 1e-6);
        assert_eq!(
            p.provenance["actuator.nozzle_efficiency"],
            "thesis: Table 1"
        );
        let d = Params::demo_platform().expect("the shipped demo platform must load");
        assert_eq!(d.actuator.topology, Topology::SharedPump);
        assert_eq!(d.precharge(), 101_325.0);
        assert_eq!(d.supply_voltage(), 11.1);
        assert!(d.actuator.safety_factor.is_none());
    }

    /// The loader builds the set once, naming each field by its key; the schema's accessors
    /// name them a second time. Every number the shipped files give must come back through
    /// its own key's accessor (read here from the TOML independently of the loader), every
    /// key a file leaves out must read as absent, and between them the two files must give
    /// every numeric key.
    #[test]
    fn every_number_a_file_gives_is_read_back_by_its_key() {
        let mut covered = std::collections::BTreeSet::new();
        for text in [NOTIONAL_VEHICLE_TOML, DEMO_PLATFORM_TOML] {
            let p = Params::parse(text, "t").unwrap();
            let doc: toml::Table = text.parse().unwrap();
            for spec in KEYS.iter().filter(|k| k.key != "topology") {
                let given = doc
                    .get(spec.section.name())
                    .and_then(|s| s.get(spec.key))
                    .and_then(|e| e.get(0))
                    .and_then(|v| v.as_float().or(v.as_integer().map(|i| i as f64)));
                assert_eq!(spec.get(&p), given, "{}", spec.full_key());
                if given.is_some() {
                    covered.insert(spec.full_key());
                }
            }
        }
        assert_eq!(covered.len(), KEYS.len() - 1, "{covered:?}");
    }

    /// The set is built blank and filled through the table: every numeric field of a loaded
    /// set must have come from its key (a field without an entry would keep its NaN).
    #[test]
    fn a_loaded_set_has_no_field_left_blank() {
        for text in [NOTIONAL_VEHICLE_TOML, DEMO_PLATFORM_TOML] {
            let p = Params::parse(text, "t").unwrap();
            let shown = format!("{:?} {:?} {:?}", p.environment, p.actuator, p.hull);
            assert!(!shown.contains("NaN"), "{shown}");
        }
    }

    /// A start beyond the tank's rating is refused naming the fill, the rating and the
    /// precharge: the notional vehicle's highest fill is 1 − 435187.5 / 25e5 = 0.825925.
    #[test]
    fn a_start_beyond_the_tank_rating_is_refused_naming_both() {
        let mut p = notional();
        assert!(p.validate_start().is_ok());
        p.actuator.initial_fill = 0.8259;
        assert!(p.validate_start().is_ok());
        p.actuator.initial_fill = 0.83;
        let e = p.validate_start().unwrap_err();
        assert!(
            matches!(&e, ParamError::OutOfRange { key, .. } if key == "actuator.initial_fill"),
            "{e}"
        );
        let text = e.to_string();
        for needle in [
            "actuator.pressure_limit = 2500000 Pa",
            "actuator.precharge",
            "0.825925",
            "2.559926e6 Pa",
        ] {
            assert!(text.contains(needle), "{needle}: {text}");
        }
    }

    /// `Params::load` with a reader standing in for the file system.
    #[test]
    fn load_reads_the_file_named_else_the_default() {
        let path = Path::new("some/dir/pool.toml");
        // A file: parsed from what the reader returns, named by its path, overrides applied.
        let (p, text) = Params::load(
            Some(path),
            BuiltIn::NotionalVehicle,
            &["actuator.initial_fill=0.5".to_string()],
            |p| {
                assert_eq!(p, path);
                Ok(DEMO_PLATFORM_TOML.to_string())
            },
        )
        .unwrap();
        assert_eq!(p.source, "some/dir/pool.toml");
        assert_eq!(p.actuator.topology, Topology::SharedPump);
        assert_eq!(p.actuator.initial_fill, 0.5);
        assert_eq!(text, DEMO_PLATFORM_TOML);
        // No file: the default, never read.
        let (p, text) = Params::load(None, BuiltIn::DemoPlatform, &[], |_| {
            Err(std::io::Error::other("must not be read"))
        })
        .unwrap();
        assert_eq!(p, Params::demo_platform().unwrap());
        assert_eq!(p.source, "built-in demo platform (data/demo_platform.toml)");
        assert_eq!(text, DEMO_PLATFORM_TOML);
        // A file that cannot be read: named, with the reader's reason.
        let e = Params::load(Some(path), BuiltIn::NotionalVehicle, &[], |_| {
            Err(std::io::Error::new(
                std::io::ErrorKind::NotFound,
                "No such file or directory (os error 2)",
            ))
        })
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "--params some/dir/pool.toml: cannot read it: No such file or directory (os error 2)"
        );
        // A file that is read but refused: named by its path.
        let e = Params::load(Some(path), BuiltIn::NotionalVehicle, &[], |_| {
            Ok("x = [".to_string())
        })
        .unwrap_err();
        assert!(
            e.to_string()
                .starts_with("some/dir/pool.toml: not valid TOML"),
            "{e}"
        );
    }

    #[test]
    fn unknown_keys_and_sections_are_named() {
        let e = load(&edited("tank_area        =", "tank_aera        =")).unwrap_err();
        assert!(
            matches!(&e, ParamError::UnknownKey { key, .. } if key == "actuator.tank_aera"),
            "{e}"
        );
        assert!(
            e.to_string().contains("tank_area"),
            "the message lists what is allowed: {e}"
        );
        let e = load(&format!("{NOTIONAL_VEHICLE_TOML}\n[motor]\nx = 1\n")).unwrap_err();
        assert!(matches!(e, ParamError::UnknownSection { .. }), "{e}");
    }

    #[test]
    fn a_wrong_unit_is_refused_with_both_units() {
        let e = load(&edited("[250e-6,  \"m^3\"", "[250.0,  \"ml\"")).unwrap_err();
        let ParamError::Unit {
            key,
            found,
            expected,
        } = &e
        else {
            panic!("{e}")
        };
        assert_eq!(key, "actuator.tank_volume");
        assert_eq!(found, "ml");
        assert_eq!(expected, "m^3");
    }

    #[test]
    fn non_positive_volumes_and_areas_are_refused() {
        for (from, to, key) in [
            (
                "[250e-6,  \"m^3\"",
                "[0.0,  \"m^3\"",
                "actuator.tank_volume",
            ),
            (
                "[250e-6,  \"m^3\"",
                "[-1e-4,  \"m^3\"",
                "actuator.tank_volume",
            ),
            (
                "[3.02e-3, \"m^2\"",
                "[-3.02e-3, \"m^2\"",
                "actuator.tank_area",
            ),
            ("[5.7e-6,  \"m^2\"", "[0,  \"m^2\"", "actuator.tubing_area"),
            (
                "[7e-8,    \"m^3/rev\"",
                "[0.0, \"m^3/rev\"",
                "actuator.pump_displacement",
            ),
        ] {
            let e = load(&edited(from, to)).unwrap_err();
            assert!(
                matches!(&e, ParamError::OutOfRange { key: k, .. } if k == key),
                "{to}: {e}"
            );
            assert!(e.to_string().contains("> 0"), "{e}");
        }
    }

    #[test]
    fn vent_ratio_and_efficiencies_have_their_ranges() {
        for (from, to, key) in [
            (
                "[3e-4,    \"1\"",
                "[1.0,    \"1\"",
                "actuator.vent_ratio_max",
            ),
            (
                "[3e-4,    \"1\"",
                "[-1e-5,    \"1\"",
                "actuator.vent_ratio_max",
            ),
            (
                "[0.9,     \"1\",     \"thesis: Table 1\"]",
                "[0.0, \"1\", \"x\"]",
                "actuator.nozzle_efficiency",
            ),
            (
                "[0.9,     \"1\",     \"thesis: Table 1\"]",
                "[1.2, \"1\", \"x\"]",
                "actuator.nozzle_efficiency",
            ),
            (
                "[1.0,\"1\",",
                "[1.0001,\"1\",",
                "actuator.volumetric_efficiency",
            ),
        ] {
            let e = load(&edited(from, to)).unwrap_err();
            assert!(
                matches!(&e, ParamError::OutOfRange { key: k, .. } if k == key),
                "{to}: {e}"
            );
        }
        // The closed ends are allowed: κ = 0 (a vent that never opens), η = 1.
        assert!(load(&edited("[3e-4,    \"1\"", "[0.0,    \"1\"")).is_ok());
        assert!(
            load(&edited(
                "[0.9,     \"1\",     \"thesis: Table 1\"]",
                "[1.0, \"1\", \"x\"]"
            ))
            .is_ok()
        );
    }

    #[test]
    fn pressures_must_be_ordered() {
        // Precharge below atmospheric.
        let t = edited(
            "safety_factor    = [1.1,",
            "precharge = [9e4, \"Pa\", \"test\"]\nsafety_factor    = [1.1,",
        );
        let e = load(&t).unwrap_err();
        assert!(
            matches!(&e, ParamError::OutOfRange { key, .. } if key == "actuator.precharge"),
            "{e}"
        );
        // Pressure limit below the (derived) precharge of 4.35 bar.
        let e = load(&edited("[25e5,    \"Pa\"", "[4e5,    \"Pa\"")).unwrap_err();
        assert!(
            matches!(&e, ParamError::OutOfRange { key, .. } if key == "actuator.pressure_limit"),
            "{e}"
        );
        assert!(
            e.to_string().contains("435187.5"),
            "names the precharge: {e}"
        );
    }

    #[test]
    fn nan_and_infinity_are_refused() {
        for bad in ["nan", "inf", "-inf"] {
            let e = load(&edited("[13.8,   \"ohm\"", &format!("[{bad},   \"ohm\""))).unwrap_err();
            assert!(
                matches!(&e, ParamError::OutOfRange { key, .. } if key == "actuator.motor_resistance"),
                "{bad}: {e}"
            );
        }
    }

    #[test]
    fn malformed_entries_are_explained() {
        let e = load(&edited(
            "[13.8,   \"ohm\",     \"thesis: Table 1\"]",
            "13.8",
        ))
        .unwrap_err();
        assert!(
            matches!(&e, ParamError::Form { key, .. } if key == "actuator.motor_resistance"),
            "{e}"
        );
        let e = load(&edited(
            "[13.8,   \"ohm\",     \"thesis: Table 1\"]",
            "[13.8, \"ohm\"]",
        ))
        .unwrap_err();
        assert!(e.to_string().contains("3 items"), "{e}");
        let e = load(&edited("[13.8,   \"ohm\"", "[\"13.8\",   \"ohm\"")).unwrap_err();
        assert!(e.to_string().contains("must be a number"), "{e}");
        let e = load("this is = not [toml").unwrap_err();
        assert!(matches!(e, ParamError::Toml { .. }), "{e}");
        let e = load(&edited(
            "motor_inductance      = [0.89e-3,\"H\",       \"thesis: Table 1\"]\n",
            "",
        ))
        .unwrap_err();
        assert!(
            matches!(&e, ParamError::Missing { key, .. } if key == "actuator.motor_inductance"),
            "{e}"
        );
    }
}

#[cfg(test)]
mod robustness {
    use super::*;

    /// Every single-line deletion of the shipped file, and every line with its first number
    /// replaced by a hostile token, loads or is refused: never a panic. Refusals name a key
    /// or the file.
    #[test]
    fn mutated_files_never_panic() {
        let lines: Vec<&str> = NOTIONAL_VEHICLE_TOML.lines().collect();
        let tokens = [
            "nan", "-inf", "-1", "0", "1e308", "\"text\"", "[]", "{}", "true",
        ];
        let mut refused = 0;
        for i in 0..lines.len() {
            let mut variants = Vec::new();
            let mut without = lines.clone();
            without.remove(i);
            variants.push(without.join("\n"));
            if let Some(pos) = lines[i].find(|c: char| c.is_ascii_digit()) {
                let end = lines[i][pos..]
                    .find(|c: char| !(c.is_ascii_alphanumeric() || c == '.' || c == '-'))
                    .map_or(lines[i].len(), |e| pos + e);
                for t in tokens {
                    let mut changed = lines.clone();
                    let line = format!("{}{}{}", &lines[i][..pos], t, &lines[i][end..]);
                    changed[i] = &line;
                    variants.push(changed.join("\n"));
                }
            }
            for text in variants {
                match std::panic::catch_unwind(|| Params::parse(&text, "mutant.toml")) {
                    Ok(Ok(_)) => {}
                    Ok(Err(e)) => {
                        refused += 1;
                        assert!(!e.to_string().is_empty());
                    }
                    Err(_) => panic!("panicked on a mutant of line {}: {}", i + 1, lines[i]),
                }
            }
        }
        assert!(refused > 100, "most mutants must be refused ({refused})");
    }
}
