//! Parameter files: TOML where every value is `[value, "unit", "provenance"]`.
//!
//! The table [`KEYS`] is the one source of truth for what a parameter is: its key, its unit
//! (exactly as the shipped files write it; no conversion is ever done), the range physics
//! allows, and a description. The loader, `--set` overrides, the FMUs' parameter variables and
//! the fit's free parameters all go through it.
//!
//! Loading refuses, with a message naming the key, the value and what is allowed: unknown
//! sections and keys, a malformed entry, a unit other than the expected one, NaN and infinities,
//! non-positive volumes and areas, vent ratios outside `[0, 1)`, efficiencies outside `(0, 1]`,
//! a precharge below atmospheric, a tank pressure limit below the precharge, and more. It never
//! panics on bad input.

use std::collections::{BTreeMap, BTreeSet};
use std::fmt;

/// The notional vehicle shipped in `data/` (thesis Tables 1 and 3, §6–7).
pub const NOTIONAL_VEHICLE_TOML: &str = include_str!("../../data/notional_vehicle.toml");
/// The pool prototype shipped in `data/` (thesis §8).
pub const DEMO_PLATFORM_TOML: &str = include_str!("../../data/demo_platform.toml");

/// What is wrong with a parameter file or override.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParamError {
    /// The text is not TOML.
    #[error("{source_name}: not valid TOML: {message}")]
    Toml {
        /// File name (or "built-in").
        source_name: String,
        /// The parser's message (with line and column).
        message: String,
    },
    /// A section that no parameter file has.
    #[error("[{section}]: unknown section (allowed: {allowed})")]
    UnknownSection {
        /// The section found.
        section: String,
        /// The sections allowed.
        allowed: String,
    },
    /// A key that the section does not have.
    #[error("{key}: unknown key (allowed here: {allowed})")]
    UnknownKey {
        /// The key found, with its section.
        key: String,
        /// The keys allowed there.
        allowed: String,
    },
    /// An entry not of the form `[value, "unit", "provenance"]` (or a bad plain value).
    #[error("{key}: {message}")]
    Form {
        /// The key.
        key: String,
        /// What is wrong with it.
        message: String,
    },
    /// A unit other than the one the shipped files use.
    #[error("{key}: unit \"{found}\" where \"{expected}\" is expected (units are never converted)")]
    Unit {
        /// The key.
        key: String,
        /// The unit found.
        found: String,
        /// The unit expected.
        expected: String,
    },
    /// A required key is absent.
    #[error("{key}: missing ({why})")]
    Missing {
        /// The key.
        key: String,
        /// Why it is needed.
        why: String,
    },
    /// A value outside what physics allows.
    #[error("{key} = {value} {unit}: {why} (allowed: {allowed})")]
    OutOfRange {
        /// The key.
        key: String,
        /// The value found.
        value: f64,
        /// Its unit.
        unit: String,
        /// Why it is refused.
        why: String,
        /// What is allowed.
        allowed: String,
    },
    /// A `--set` argument that is not `section.key=value`.
    #[error("--set {arg}: {message}")]
    BadOverride {
        /// The argument as given.
        arg: String,
        /// What is wrong with it.
        message: String,
    },
}

/// Where a parameter lives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Section {
    /// `[environment]`: water and air.
    Environment,
    /// `[actuator]`: one tank with its motor, pump and vent (identical fore and aft).
    Actuator,
    /// `[hull]`: the hull's shape and drag.
    Hull,
}

impl Section {
    /// The section's name in the file.
    pub fn name(self) -> &'static str {
        match self {
            Section::Environment => "environment",
            Section::Actuator => "actuator",
            Section::Hull => "hull",
        }
    }
}

/// The admissible range of a parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Rule {
    /// `x > 0`.
    Positive,
    /// `x ≥ 0`.
    NonNegative,
    /// `0 ≤ x < 1` (fill fractions, vent area ratios).
    UnitInterval,
    /// `0 < x ≤ 1` (efficiencies).
    Efficiency,
    /// `x ≥ 1` (safety factors).
    AtLeastOne,
    /// Any finite number (positions).
    Finite,
}

impl Rule {
    /// Whether `x` satisfies the rule; if not, why not and what is allowed.
    pub fn check(self, x: f64) -> Result<(), (&'static str, &'static str)> {
        if !x.is_finite() {
            return Err(("not a finite number", "a finite number"));
        }
        let ok = match self {
            Rule::Positive => x > 0.0,
            Rule::NonNegative => x >= 0.0,
            Rule::UnitInterval => (0.0..1.0).contains(&x),
            Rule::Efficiency => x > 0.0 && x <= 1.0,
            Rule::AtLeastOne => x >= 1.0,
            Rule::Finite => true,
        };
        if ok {
            Ok(())
        } else {
            Err(match self {
                Rule::Positive => ("must be positive", "> 0"),
                Rule::NonNegative => ("must not be negative", ">= 0"),
                Rule::UnitInterval => ("must lie in [0, 1)", "0 <= x < 1"),
                Rule::Efficiency => ("an efficiency must lie in (0, 1]", "0 < x <= 1"),
                Rule::AtLeastOne => (
                    "a safety factor below 1 puts the precharge below the ambient pressure at the design depth",
                    ">= 1",
                ),
                Rule::Finite => ("not a finite number", "a finite number"),
            })
        }
    }

    /// The range as text, e.g. `"> 0"`.
    pub fn describe(self) -> &'static str {
        match self {
            Rule::Positive => "> 0",
            Rule::NonNegative => ">= 0",
            Rule::UnitInterval => "0 <= x < 1",
            Rule::Efficiency => "0 < x <= 1",
            Rule::AtLeastOne => ">= 1",
            Rule::Finite => "any finite number",
        }
    }

    /// Lower and upper bounds for a machine-readable description (e.g. FMU min/max).
    pub fn bounds(self) -> (Option<f64>, Option<f64>) {
        match self {
            Rule::Positive | Rule::NonNegative => (Some(0.0), None),
            Rule::UnitInterval | Rule::Efficiency => (Some(0.0), Some(1.0)),
            Rule::AtLeastOne => (Some(1.0), None),
            Rule::Finite => (None, None),
        }
    }
}

/// How the pump(s) feed the tanks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Topology {
    /// One motor and pump per tank (the notional vehicle).
    #[default]
    PumpPerTank,
    /// One motor and pump whose flow a selector valve directs to one tank (the pool prototype).
    SharedPump,
}

impl Topology {
    /// The name used in parameter files.
    pub fn name(self) -> &'static str {
        match self {
            Topology::PumpPerTank => "pump_per_tank",
            Topology::SharedPump => "shared_pump",
        }
    }

    fn parse(s: &str) -> Option<Self> {
        match s {
            "pump_per_tank" => Some(Topology::PumpPerTank),
            "shared_pump" => Some(Topology::SharedPump),
            _ => None,
        }
    }
}

/// Water and air.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Environment {
    /// Water density ρ [kg/m³].
    pub rho: f64,
    /// Gravitational acceleration g [m/s²].
    pub g: f64,
    /// Atmospheric pressure at the surface [Pa].
    pub p_atm: f64,
}

/// One ballast tank actuator (identical fore and aft).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ActuatorParams {
    /// Pump topology of the vehicle.
    pub topology: Topology,
    /// Tank volume Vt [m³].
    pub tank_volume: f64,
    /// Tank cross-section At [m²] (the vent nozzle's inlet).
    pub tank_area: f64,
    /// Safety factor σ of eq. 3 [1], if given.
    pub safety_factor: Option<f64>,
    /// Design depth limit Zmax of eq. 3 [m], if given.
    pub depth_limit: Option<f64>,
    /// Precharge Pg0 [Pa] as given; when absent it is derived by eq. 3.
    pub precharge_given: Option<f64>,
    /// Tank pressure rating Pg,f [Pa].
    pub pressure_limit: f64,
    /// Initial fill fraction h0 [1].
    pub initial_fill: f64,
    /// Default voltage of the analyses [V].
    pub nominal_voltage: f64,
    /// Tubing cross-section Ap [m²].
    pub tubing_area: f64,
    /// Vent nozzle efficiency η [1].
    pub nozzle_efficiency: f64,
    /// Vent area ratio of the fully open valve [1].
    pub vent_ratio_max: f64,
    /// Pump displacement δ [m³/rev].
    pub pump_displacement: f64,
    /// Volumetric efficiency μ [1].
    pub volumetric_efficiency: f64,
    /// Motor torque constant Ke [N m/A].
    pub motor_torque_constant: f64,
    /// Motor speed (back-EMF) constant Kb [V s/rad].
    pub motor_speed_constant: f64,
    /// Motor resistance R [Ω].
    pub motor_resistance: f64,
    /// Motor inductance L [H].
    pub motor_inductance: f64,
    /// Motor and pump inertia J [kg m²].
    pub inertia: f64,
    /// Viscous damping Bv [N m s/rad].
    pub viscous_damping: f64,
    /// Pump supply voltage (full throttle) [V], if given.
    pub supply_voltage: Option<f64>,
}

/// The hull (a prolate ellipsoid for added mass and drag).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HullParams {
    /// Length l [m].
    pub length: f64,
    /// Width d [m].
    pub width: f64,
    /// Hull centre from the aft end [m].
    pub centre_x: f64,
    /// Axial drag coefficient CA0 [1].
    pub axial_drag_coefficient: f64,
    /// Crossflow drag coefficient Cdn = CDq [1].
    pub crossflow_drag_coefficient: f64,
}

/// Which tank a component is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Tank {
    /// The forward tank.
    Fore,
    /// The aft tank.
    Aft,
}

impl Tank {
    /// `"fore"` or `"aft"`.
    pub fn name(self) -> &'static str {
        match self {
            Tank::Fore => "fore",
            Tank::Aft => "aft",
        }
    }
}

impl fmt::Display for Tank {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A point mass with a point buoyancy (thesis Table 3).
#[derive(Debug, Clone, PartialEq)]
pub struct Component {
    /// Name, unique in the vehicle.
    pub name: String,
    /// Dry mass [kg].
    pub mass: f64,
    /// Buoyancy [N].
    pub buoyancy: f64,
    /// Position forward from the aft end of the hull [m].
    pub x: f64,
    /// Position down from the hull axis [m].
    pub z: f64,
    /// The tank this component is, if any (its water sits at its position).
    pub tank: Option<Tank>,
}

/// The fields of a vehicle component: (name, unit).
pub const COMPONENT_FIELDS: [(&str, &str); 4] =
    [("mass", "kg"), ("buoyancy", "N"), ("x", "m"), ("z", "m")];

/// A validated parameter set, SI units throughout.
#[derive(Debug, Clone, PartialEq)]
pub struct Params {
    /// Water and air.
    pub environment: Environment,
    /// The actuator (both tanks).
    pub actuator: ActuatorParams,
    /// The hull, if the file has one.
    pub hull: Option<HullParams>,
    /// The vehicle's point masses and buoyancies (empty for an actuator-only file).
    pub components: Vec<Component>,
    /// The `[scenario.NAME]` tables, kept as TOML for the scenario reader.
    pub scenarios: BTreeMap<String, toml::Table>,
    /// Provenance of each value, by key.
    pub provenance: BTreeMap<String, String>,
    /// Where the set came from (a file name, "built-in notional vehicle", …).
    pub source: String,
}

/// One parameter: key, unit, range, description and accessors.
pub struct KeySpec {
    /// Its section.
    pub section: Section,
    /// Its key in the section.
    pub key: &'static str,
    /// Its unit, exactly as the shipped files write it.
    pub unit: &'static str,
    /// Its admissible range.
    pub rule: Rule,
    /// Whether a file must give it.
    pub required: bool,
    /// What it is.
    pub description: &'static str,
    get: fn(&Params) -> Option<f64>,
    set: fn(&mut Params, f64),
}

impl KeySpec {
    /// `section.key`.
    pub fn full_key(&self) -> String {
        format!("{}.{}", self.section.name(), self.key)
    }
    /// The value in `p`, if set.
    pub fn get(&self, p: &Params) -> Option<f64> {
        (self.get)(p)
    }
}

impl fmt::Debug for KeySpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "KeySpec({}.{} [{}])",
            self.section.name(),
            self.key,
            self.unit
        )
    }
}

macro_rules! key {
    (Hull, $key:literal, $unit:literal, $rule:ident, req, $desc:literal, $field:ident) => {
        KeySpec {
            section: Section::Hull,
            key: $key,
            unit: $unit,
            rule: Rule::$rule,
            required: true,
            description: $desc,
            get: |p| p.hull.map(|h| h.$field),
            set: |p, v| p.hull_mut().$field = v,
        }
    };
    ($sec:ident, $key:literal, $unit:literal, $rule:ident, req, $desc:literal, $($field:ident).+) => {
        KeySpec {
            section: Section::$sec,
            key: $key,
            unit: $unit,
            rule: Rule::$rule,
            required: true,
            description: $desc,
            get: |p| Some(p.$($field).+),
            set: |p, v| p.$($field).+ = v,
        }
    };
    ($sec:ident, $key:literal, $unit:literal, $rule:ident, opt, $desc:literal, $($field:ident).+) => {
        KeySpec {
            section: Section::$sec,
            key: $key,
            unit: $unit,
            rule: Rule::$rule,
            required: false,
            description: $desc,
            get: |p| p.$($field).+,
            set: |p, v| p.$($field).+ = Some(v),
        }
    };
}

/// Every numeric parameter of the `[environment]`, `[actuator]` and `[hull]` sections.
pub static KEYS: [KeySpec; 29] = [
    key!(
        Environment,
        "rho",
        "kg/m^3",
        Positive,
        req,
        "Water density",
        environment.rho
    ),
    key!(
        Environment,
        "g",
        "m/s^2",
        Positive,
        req,
        "Gravitational acceleration",
        environment.g
    ),
    key!(
        Environment,
        "p_atm",
        "Pa",
        Positive,
        req,
        "Atmospheric pressure at the surface",
        environment.p_atm
    ),
    key!(
        Actuator,
        "tank_volume",
        "m^3",
        Positive,
        req,
        "Tank volume Vt",
        actuator.tank_volume
    ),
    key!(
        Actuator,
        "tank_area",
        "m^2",
        Positive,
        req,
        "Tank cross-section At (vent nozzle inlet)",
        actuator.tank_area
    ),
    key!(
        Actuator,
        "safety_factor",
        "1",
        AtLeastOne,
        opt,
        "Safety factor sigma of the precharge rule (eq. 3)",
        actuator.safety_factor
    ),
    key!(
        Actuator,
        "depth_limit",
        "m",
        NonNegative,
        opt,
        "Design depth limit Zmax of the precharge rule (eq. 3)",
        actuator.depth_limit
    ),
    key!(
        Actuator,
        "precharge",
        "Pa",
        Positive,
        opt,
        "Captive-air precharge Pg0 (absolute); wins over eq. 3",
        actuator.precharge_given
    ),
    key!(
        Actuator,
        "pressure_limit",
        "Pa",
        Positive,
        req,
        "Tank pressure rating Pg,f (absolute)",
        actuator.pressure_limit
    ),
    key!(
        Actuator,
        "initial_fill",
        "1",
        UnitInterval,
        req,
        "Initial fill fraction Vw/Vt",
        actuator.initial_fill
    ),
    key!(
        Actuator,
        "nominal_voltage",
        "V",
        Positive,
        req,
        "Nominal motor voltage (default of the analyses)",
        actuator.nominal_voltage
    ),
    key!(
        Actuator,
        "tubing_area",
        "m^2",
        Positive,
        req,
        "Tubing cross-section Ap (pump outlet)",
        actuator.tubing_area
    ),
    key!(
        Actuator,
        "nozzle_efficiency",
        "1",
        Efficiency,
        req,
        "Vent nozzle efficiency eta",
        actuator.nozzle_efficiency
    ),
    key!(
        Actuator,
        "vent_ratio_max",
        "1",
        UnitInterval,
        req,
        "Vent area ratio Av/At of the fully open valve",
        actuator.vent_ratio_max
    ),
    key!(
        Actuator,
        "pump_displacement",
        "m^3/rev",
        Positive,
        req,
        "Pump displacement delta per revolution",
        actuator.pump_displacement
    ),
    key!(
        Actuator,
        "volumetric_efficiency",
        "1",
        Efficiency,
        req,
        "Pump volumetric efficiency mu",
        actuator.volumetric_efficiency
    ),
    key!(
        Actuator,
        "motor_torque_constant",
        "N m/A",
        Positive,
        req,
        "Motor torque constant Ke",
        actuator.motor_torque_constant
    ),
    key!(
        Actuator,
        "motor_speed_constant",
        "V s/rad",
        Positive,
        req,
        "Motor speed (back-EMF) constant Kb",
        actuator.motor_speed_constant
    ),
    key!(
        Actuator,
        "motor_resistance",
        "ohm",
        Positive,
        req,
        "Motor resistance R",
        actuator.motor_resistance
    ),
    key!(
        Actuator,
        "motor_inductance",
        "H",
        Positive,
        req,
        "Motor inductance L",
        actuator.motor_inductance
    ),
    key!(
        Actuator,
        "inertia",
        "kg m^2",
        Positive,
        req,
        "Motor and pump inertia J",
        actuator.inertia
    ),
    key!(
        Actuator,
        "viscous_damping",
        "N m s/rad",
        NonNegative,
        req,
        "Motor viscous damping Bv",
        actuator.viscous_damping
    ),
    key!(
        Actuator,
        "supply_voltage",
        "V",
        Positive,
        opt,
        "Pump supply voltage at full throttle",
        actuator.supply_voltage
    ),
    key!(Hull, "length", "m", Positive, req, "Hull length l", length),
    key!(Hull, "width", "m", Positive, req, "Hull width d", width),
    key!(
        Hull,
        "centre_x",
        "m",
        Finite,
        req,
        "Hull centre from the aft end",
        centre_x
    ),
    key!(
        Hull,
        "axial_drag_coefficient",
        "1",
        NonNegative,
        req,
        "Axial drag coefficient CA0",
        axial_drag_coefficient
    ),
    key!(
        Hull,
        "crossflow_drag_coefficient",
        "1",
        NonNegative,
        req,
        "Crossflow drag coefficient Cdn = CDq",
        crossflow_drag_coefficient
    ),
    KeySpec {
        section: Section::Actuator,
        key: "topology",
        unit: "",
        rule: Rule::Finite,
        required: false,
        description: "Pump topology: \"pump_per_tank\" or \"shared_pump\" (a plain string)",
        get: |_| None,
        set: |_, _| {},
    },
];

// The hull is optional in a file but its keys live in one table: accessors go through a
// hull that exists once a `[hull]` section was seen (the loader creates it before setting).
impl Params {
    fn hull_mut(&mut self) -> &mut HullParams {
        self.hull.get_or_insert(HullParams {
            length: f64::NAN,
            width: f64::NAN,
            centre_x: f64::NAN,
            axial_drag_coefficient: f64::NAN,
            crossflow_drag_coefficient: f64::NAN,
        })
    }
}

/// The spec of `section.key` among [`KEYS`] (numeric keys only).
pub fn key_spec(full_key: &str) -> Option<&'static KeySpec> {
    KEYS.iter()
        .find(|k| k.key != "topology" && k.full_key() == full_key)
}

fn allowed_keys(section: Section) -> String {
    KEYS.iter()
        .filter(|k| k.section == section)
        .map(|k| k.key)
        .collect::<Vec<_>>()
        .join(", ")
}

const SECTIONS: &str = "environment, actuator, hull, vehicle, scenario";

/// Top-level keys a `[scenario.NAME]` table may hold (the scenario reader checks the rest).
pub const SCENARIO_KEYS: [&str; 8] = [
    "initial_depth",
    "duration",
    "fore",
    "aft",
    "pump",
    "initial_pitch",
    "initial_fill",
    "step",
];

fn describe_toml_type(v: &toml::Value) -> &'static str {
    match v {
        toml::Value::String(_) => "a string",
        toml::Value::Integer(_) => "an integer",
        toml::Value::Float(_) => "a number",
        toml::Value::Boolean(_) => "a boolean",
        toml::Value::Datetime(_) => "a date",
        toml::Value::Array(_) => "an array",
        toml::Value::Table(_) => "a table",
    }
}

fn as_number(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(x) => Some(*x),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

impl Params {
    /// The built-in notional vehicle (`data/notional_vehicle.toml`).
    pub fn notional() -> Result<Self, ParamError> {
        Self::parse(
            NOTIONAL_VEHICLE_TOML,
            "built-in notional vehicle (data/notional_vehicle.toml)",
        )
    }

    /// The built-in pool prototype (`data/demo_platform.toml`).
    pub fn demo_platform() -> Result<Self, ParamError> {
        Self::parse(
            DEMO_PLATFORM_TOML,
            "built-in demo platform (data/demo_platform.toml)",
        )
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
        let mut p = Params {
            environment: Environment {
                rho: f64::NAN,
                g: f64::NAN,
                p_atm: f64::NAN,
            },
            actuator: ActuatorParams {
                topology: Topology::PumpPerTank,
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
            hull: None,
            components: Vec::new(),
            scenarios: BTreeMap::new(),
            provenance: BTreeMap::new(),
            source: source_name.to_string(),
        };
        let mut seen: BTreeSet<String> = BTreeSet::new();
        for (section_name, content) in &doc {
            let section = match section_name.as_str() {
                "environment" => Section::Environment,
                "actuator" => Section::Actuator,
                "hull" => Section::Hull,
                "vehicle" => {
                    p.components = parse_vehicle(content)?;
                    continue;
                }
                "scenario" => {
                    p.scenarios = parse_scenarios(content)?;
                    continue;
                }
                other => {
                    return Err(ParamError::UnknownSection {
                        section: other.to_string(),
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
                p.hull_mut();
            }
            for (key, value) in table {
                let full = format!("{section_name}.{key}");
                if section == Section::Actuator && key == "topology" {
                    let toml::Value::String(s) = value else {
                        return Err(ParamError::Form {
                            key: full,
                            message: format!(
                                "must be the string \"pump_per_tank\" or \"shared_pump\", found {}",
                                describe_toml_type(value)
                            ),
                        });
                    };
                    p.actuator.topology = Topology::parse(s).ok_or_else(|| ParamError::Form {
                        key: full.clone(),
                        message: format!(
                            "\"{s}\" is not a topology (allowed: \"pump_per_tank\", \"shared_pump\")"
                        ),
                    })?;
                    continue;
                }
                let spec = key_spec(&full).ok_or_else(|| ParamError::UnknownKey {
                    key: full.clone(),
                    allowed: allowed_keys(section),
                })?;
                let (number, provenance) = parse_entry(&full, spec.unit, value)?;
                (spec.set)(&mut p, number);
                p.provenance.insert(full.clone(), provenance);
                seen.insert(full);
            }
        }
        // Required keys.
        for spec in KEYS.iter().filter(|k| k.required) {
            if spec.section == Section::Hull && p.hull.is_none() {
                continue;
            }
            let full = spec.full_key();
            if !seen.contains(&full) {
                return Err(ParamError::Missing {
                    key: full,
                    why: format!(
                        "[{}] needs every one of: {}",
                        spec.section.name(),
                        allowed_required(spec.section)
                    ),
                });
            }
        }
        for o in overrides {
            p.apply_override(o)?;
        }
        p.validate()?;
        Ok(p)
    }

    /// Apply one `section.key=value` override (the `--set` syntax), without validating.
    pub fn apply_override(&mut self, arg: &str) -> Result<(), ParamError> {
        let Some((key, value)) = arg.split_once('=') else {
            return Err(ParamError::BadOverride {
                arg: arg.to_string(),
                message: "expected section.key=value, e.g. actuator.initial_fill=0.5".to_string(),
            });
        };
        let key = key.trim();
        let value = value.trim();
        if key == "actuator.topology" {
            self.actuator.topology =
                Topology::parse(value).ok_or_else(|| ParamError::BadOverride {
                    arg: arg.to_string(),
                    message: format!(
                        "\"{value}\" is not a topology (allowed: pump_per_tank, shared_pump)"
                    ),
                })?;
            self.provenance
                .insert(key.to_string(), "set on the command line".to_string());
            return Ok(());
        }
        let number: f64 = value.parse().map_err(|_| ParamError::BadOverride {
            arg: arg.to_string(),
            message: format!("\"{value}\" is not a number"),
        })?;
        self.set(key, number)?;
        self.provenance
            .insert(key.to_string(), "set on the command line".to_string());
        Ok(())
    }

    /// The value of a parameter by key: `section.key`, or `vehicle.COMPONENT.FIELD`.
    pub fn get(&self, key: &str) -> Result<f64, ParamError> {
        if let Some(rest) = key.strip_prefix("vehicle.") {
            let (ci, field) = self.component_field(key, rest)?;
            let c = &self.components[ci];
            return Ok(match field {
                "mass" => c.mass,
                "buoyancy" => c.buoyancy,
                "x" => c.x,
                _ => c.z,
            });
        }
        let spec = self.numeric_spec(key)?;
        if spec.section == Section::Hull && self.hull.is_none() {
            return Err(ParamError::Missing {
                key: key.to_string(),
                why: "this parameter set has no [hull]".to_string(),
            });
        }
        if key == "actuator.precharge" {
            return Ok(self.precharge());
        }
        spec.get(self).ok_or_else(|| ParamError::Missing {
            key: key.to_string(),
            why: "not given in this parameter set".to_string(),
        })
    }

    /// Set a parameter by key (no validation: call [`Params::validate`] after a batch).
    pub fn set(&mut self, key: &str, value: f64) -> Result<(), ParamError> {
        if let Some(rest) = key.strip_prefix("vehicle.") {
            let (ci, field) = self.component_field(key, rest)?;
            let c = &mut self.components[ci];
            match field {
                "mass" => c.mass = value,
                "buoyancy" => c.buoyancy = value,
                "x" => c.x = value,
                _ => c.z = value,
            }
            return Ok(());
        }
        let spec = self.numeric_spec(key)?;
        if spec.section == Section::Hull && self.hull.is_none() {
            return Err(ParamError::Missing {
                key: key.to_string(),
                why: "this parameter set has no [hull] to set it in".to_string(),
            });
        }
        (spec.set)(self, value);
        Ok(())
    }

    fn numeric_spec(&self, key: &str) -> Result<&'static KeySpec, ParamError> {
        if let Some(spec) = key_spec(key) {
            return Ok(spec);
        }
        let (section, _) = key.split_once('.').unwrap_or((key, ""));
        let allowed = match section {
            "environment" => allowed_keys(Section::Environment),
            "actuator" => allowed_keys(Section::Actuator),
            "hull" => allowed_keys(Section::Hull),
            _ => format!(
                "section.key with a section among {SECTIONS} (scenarios are set in a scenario file)"
            ),
        };
        Err(ParamError::UnknownKey {
            key: key.to_string(),
            allowed,
        })
    }

    fn component_field<'k>(
        &self,
        key: &str,
        rest: &'k str,
    ) -> Result<(usize, &'k str), ParamError> {
        let names = || {
            self.components
                .iter()
                .map(|c| c.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        };
        let Some((name, field)) = rest.rsplit_once('.') else {
            return Err(ParamError::UnknownKey {
                key: key.to_string(),
                allowed: format!("vehicle.COMPONENT.FIELD with COMPONENT among: {}", names()),
            });
        };
        let Some(ci) = self.components.iter().position(|c| c.name == name) else {
            return Err(ParamError::UnknownKey {
                key: key.to_string(),
                allowed: format!("components: {}", names()),
            });
        };
        if !COMPONENT_FIELDS.iter().any(|(f, _)| *f == field) {
            return Err(ParamError::UnknownKey {
                key: key.to_string(),
                allowed: "fields: mass, buoyancy, x, z".to_string(),
            });
        }
        Ok((ci, field))
    }

    /// The effective precharge Pg0 [Pa]: as given, else eq. 3, `σ (Patm + ρ g Zmax)`.
    /// NaN when neither is available (refused by [`Params::validate`]).
    pub fn precharge(&self) -> f64 {
        if let Some(p) = self.actuator.precharge_given {
            return p;
        }
        match (self.actuator.safety_factor, self.actuator.depth_limit) {
            (Some(sigma), Some(z)) => precharge_rule(sigma, z, &self.environment),
            _ => f64::NAN,
        }
    }

    /// The pump supply voltage at full throttle: `supply_voltage`, else `nominal_voltage`.
    pub fn supply_voltage(&self) -> f64 {
        self.actuator
            .supply_voltage
            .unwrap_or(self.actuator.nominal_voltage)
    }

    /// A copy whose precharge is re-derived by eq. 3 at design depth limit `z` (and, if given,
    /// safety factor `sigma`), as the analyses' `--depth-limit` does.
    pub fn with_depth_limit(&self, z: f64, sigma: Option<f64>) -> Result<Self, ParamError> {
        let mut p = self.clone();
        if let Some(s) = sigma {
            p.actuator.safety_factor = Some(s);
        }
        if p.actuator.safety_factor.is_none() {
            return Err(ParamError::Missing {
                key: "actuator.safety_factor".to_string(),
                why: "a depth limit sets the precharge by eq. 3, which needs the safety factor; give it in the file, with --set or --safety-factor".to_string(),
            });
        }
        p.actuator.depth_limit = Some(z);
        p.actuator.precharge_given = None;
        p.validate()?;
        Ok(p)
    }

    /// Check every value against its rule and the rules between values.
    pub fn validate(&self) -> Result<(), ParamError> {
        for spec in KEYS.iter().filter(|k| k.key != "topology") {
            if spec.section == Section::Hull && self.hull.is_none() {
                continue;
            }
            let Some(v) = spec.get(self) else { continue };
            if let Err((why, allowed)) = spec.rule.check(v) {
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
                key: "actuator.precharge".to_string(),
                why: "give it, or both actuator.safety_factor and actuator.depth_limit (eq. 3)"
                    .to_string(),
            });
        }
        let precharge_key = if a.precharge_given.is_some() {
            "actuator.precharge"
        } else {
            "actuator.precharge (from safety_factor and depth_limit, eq. 3)"
        };
        if pg0 < env.p_atm {
            return Err(ParamError::OutOfRange {
                key: precharge_key.to_string(),
                value: pg0,
                unit: "Pa".to_string(),
                why: "the precharge is an absolute pressure and cannot be below atmospheric"
                    .to_string(),
                allowed: format!(">= environment.p_atm = {} Pa", env.p_atm),
            });
        }
        if a.pressure_limit < pg0 {
            return Err(ParamError::OutOfRange {
                key: "actuator.pressure_limit".to_string(),
                value: a.pressure_limit,
                unit: "Pa".to_string(),
                why:
                    "the tank pressure limit is below the precharge: no water could ever be pumped"
                        .to_string(),
                allowed: format!(">= the precharge, {pg0} Pa"),
            });
        }
        if let Some(h) = &self.hull
            && h.width >= h.length
        {
            return Err(ParamError::OutOfRange {
                key: "hull.width".to_string(),
                value: h.width,
                unit: "m".to_string(),
                why:
                    "the hull is modelled as a prolate ellipsoid, so it must be narrower than long"
                        .to_string(),
                allowed: format!("< hull.length = {} m", h.length),
            });
        }
        validate_components(&self.components)?;
        Ok(())
    }

    /// The component that is tank `t`.
    pub fn tank_component(&self, t: Tank) -> Option<&Component> {
        self.components.iter().find(|c| c.tank == Some(t))
    }

    /// Every numeric key this set has a value for, in table order, with the vehicle's
    /// component fields last.
    pub fn keys(&self) -> Vec<String> {
        let mut out: Vec<String> = KEYS
            .iter()
            .filter(|k| k.key != "topology")
            .filter(|k| !(k.section == Section::Hull && self.hull.is_none()))
            .filter(|k| self.get(&k.full_key()).is_ok())
            .map(|k| k.full_key())
            .collect();
        for c in &self.components {
            for (f, _) in COMPONENT_FIELDS {
                out.push(format!("vehicle.{}.{}", c.name, f));
            }
        }
        out
    }
}

/// Eq. 3: `Pg0 = σ (Patm + ρ g Zmax)`.
pub fn precharge_rule(sigma: f64, depth_limit: f64, env: &Environment) -> f64 {
    sigma * (env.p_atm + env.rho * env.g * depth_limit)
}

fn allowed_required(section: Section) -> String {
    KEYS.iter()
        .filter(|k| k.section == section && k.required)
        .map(|k| k.key)
        .collect::<Vec<_>>()
        .join(", ")
}

fn parse_entry(key: &str, unit: &str, value: &toml::Value) -> Result<(f64, String), ParamError> {
    let form = || ParamError::Form {
        key: key.to_string(),
        message: format!(
            "expected [value, \"{unit}\", \"provenance\"], found {}",
            describe_toml_type(value)
        ),
    };
    let toml::Value::Array(items) = value else {
        return Err(form());
    };
    if items.len() != 3 {
        return Err(ParamError::Form {
            key: key.to_string(),
            message: format!(
                "expected [value, \"{unit}\", \"provenance\"] (3 items), found {} items",
                items.len()
            ),
        });
    }
    let number = as_number(&items[0]).ok_or_else(|| ParamError::Form {
        key: key.to_string(),
        message: format!(
            "the value (first item) must be a number, found {}",
            describe_toml_type(&items[0])
        ),
    })?;
    let toml::Value::String(found_unit) = &items[1] else {
        return Err(ParamError::Form {
            key: key.to_string(),
            message: format!(
                "the unit (second item) must be the string \"{unit}\", found {}",
                describe_toml_type(&items[1])
            ),
        });
    };
    if found_unit != unit {
        return Err(ParamError::Unit {
            key: key.to_string(),
            found: found_unit.clone(),
            expected: unit.to_string(),
        });
    }
    let toml::Value::String(provenance) = &items[2] else {
        return Err(ParamError::Form {
            key: key.to_string(),
            message: format!(
                "the provenance (third item) must be a string, found {}",
                describe_toml_type(&items[2])
            ),
        });
    };
    Ok((number, provenance.clone()))
}

fn parse_vehicle(content: &toml::Value) -> Result<Vec<Component>, ParamError> {
    let toml::Value::Table(table) = content else {
        return Err(ParamError::Form {
            key: "vehicle".to_string(),
            message: "must be a table".to_string(),
        });
    };
    let mut out = Vec::new();
    for (key, value) in table {
        if key != "component" {
            return Err(ParamError::UnknownKey {
                key: format!("vehicle.{key}"),
                allowed: "component".to_string(),
            });
        }
        let toml::Value::Array(items) = value else {
            return Err(ParamError::Form {
                key: "vehicle.component".to_string(),
                message: "must be an array of tables { name, mass, buoyancy, x, z, tank }"
                    .to_string(),
            });
        };
        for (i, item) in items.iter().enumerate() {
            out.push(parse_component(i, item)?);
        }
    }
    Ok(out)
}

fn parse_component(index: usize, item: &toml::Value) -> Result<Component, ParamError> {
    let here = format!("vehicle.component[{index}]");
    let toml::Value::Table(t) = item else {
        return Err(ParamError::Form {
            key: here,
            message: "must be a table { name, mass, buoyancy, x, z, tank }".to_string(),
        });
    };
    let name = match t.get("name") {
        Some(toml::Value::String(s)) if !s.is_empty() && !s.contains('.') && !s.contains('=') => {
            s.clone()
        }
        Some(_) => {
            return Err(ParamError::Form {
                key: format!("{here}.name"),
                message: "must be a non-empty string without '.' or '='".to_string(),
            });
        }
        None => {
            return Err(ParamError::Missing {
                key: format!("{here}.name"),
                why: "every component needs a name".to_string(),
            });
        }
    };
    let mut c = Component {
        name: name.clone(),
        mass: f64::NAN,
        buoyancy: f64::NAN,
        x: f64::NAN,
        z: f64::NAN,
        tank: None,
    };
    for (k, v) in t {
        let key = format!("vehicle.{name}.{k}");
        match k.as_str() {
            "name" => {}
            "tank" => {
                c.tank = match v {
                    toml::Value::String(s) if s == "fore" => Some(Tank::Fore),
                    toml::Value::String(s) if s == "aft" => Some(Tank::Aft),
                    _ => {
                        return Err(ParamError::Form {
                            key,
                            message: "must be \"fore\" or \"aft\"".to_string(),
                        });
                    }
                }
            }
            "mass" | "buoyancy" | "x" | "z" => {
                let x = as_number(v).ok_or_else(|| ParamError::Form {
                    key: key.clone(),
                    message: format!("must be a number, found {}", describe_toml_type(v)),
                })?;
                match k.as_str() {
                    "mass" => c.mass = x,
                    "buoyancy" => c.buoyancy = x,
                    "x" => c.x = x,
                    _ => c.z = x,
                }
            }
            _ => {
                return Err(ParamError::UnknownKey {
                    key,
                    allowed: "name, mass [kg], buoyancy [N], x [m], z [m], tank".to_string(),
                });
            }
        }
    }
    for (field, unit) in COMPONENT_FIELDS {
        let v = match field {
            "mass" => c.mass,
            "buoyancy" => c.buoyancy,
            "x" => c.x,
            _ => c.z,
        };
        if v.is_nan() && !t.contains_key(field) {
            return Err(ParamError::Missing {
                key: format!("vehicle.{name}.{field}"),
                why: format!("every component needs {field} [{unit}]"),
            });
        }
    }
    Ok(c)
}

fn validate_components(components: &[Component]) -> Result<(), ParamError> {
    if components.is_empty() {
        return Ok(());
    }
    let mut names = BTreeSet::new();
    for c in components {
        if !names.insert(c.name.as_str()) {
            return Err(ParamError::Form {
                key: format!("vehicle.{}", c.name),
                message: "component names must be unique".to_string(),
            });
        }
        for (field, unit, v, rule) in [
            ("mass", "kg", c.mass, Rule::NonNegative),
            ("buoyancy", "N", c.buoyancy, Rule::NonNegative),
            ("x", "m", c.x, Rule::Finite),
            ("z", "m", c.z, Rule::Finite),
        ] {
            if let Err((why, allowed)) = rule.check(v) {
                return Err(ParamError::OutOfRange {
                    key: format!("vehicle.{}.{}", c.name, field),
                    value: v,
                    unit: unit.to_string(),
                    why: why.to_string(),
                    allowed: allowed.to_string(),
                });
            }
        }
    }
    for t in [Tank::Fore, Tank::Aft] {
        let n = components.iter().filter(|c| c.tank == Some(t)).count();
        if n != 1 {
            return Err(ParamError::Form {
                key: "vehicle.component".to_string(),
                message: format!("exactly one component must be tank = \"{t}\", found {n}"),
            });
        }
    }
    let mass: f64 = components.iter().map(|c| c.mass).sum();
    let buoyancy: f64 = components.iter().map(|c| c.buoyancy).sum();
    if mass <= 0.0 || buoyancy <= 0.0 {
        return Err(ParamError::Form {
            key: "vehicle.component".to_string(),
            message: format!(
                "the vehicle needs a positive total mass and buoyancy (found {mass} kg, {buoyancy} N)"
            ),
        });
    }
    Ok(())
}

fn parse_scenarios(content: &toml::Value) -> Result<BTreeMap<String, toml::Table>, ParamError> {
    let toml::Value::Table(table) = content else {
        return Err(ParamError::Form {
            key: "scenario".to_string(),
            message: "must hold [scenario.NAME] tables".to_string(),
        });
    };
    let mut out = BTreeMap::new();
    for (name, value) in table {
        let toml::Value::Table(t) = value else {
            return Err(ParamError::Form {
                key: format!("scenario.{name}"),
                message: "must be a table".to_string(),
            });
        };
        for k in t.keys() {
            if !SCENARIO_KEYS.contains(&k.as_str()) {
                return Err(ParamError::UnknownKey {
                    key: format!("scenario.{name}.{k}"),
                    allowed: SCENARIO_KEYS.join(", "),
                });
            }
        }
        out.insert(name.clone(), t.clone());
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn notional() -> Params {
        Params::notional().expect("the shipped notional vehicle must load")
    }

    /// The text of the notional file with one line replaced.
    fn edited(from: &str, to: &str) -> String {
        assert!(
            NOTIONAL_VEHICLE_TOML.contains(from),
            "fixture line not found: {from}"
        );
        NOTIONAL_VEHICLE_TOML.replacen(from, to, 1)
    }

    fn load(text: &str) -> Result<Params, ParamError> {
        Params::parse(text, "test.toml")
    }

    #[test]
    fn shipped_files_load_with_their_values() {
        let p = notional();
        // Values straight from data/notional_vehicle.toml.
        assert_eq!(p.actuator.tank_volume, 250e-6);
        assert_eq!(p.actuator.motor_torque_constant, 0.01772);
        assert_eq!(p.actuator.topology, Topology::PumpPerTank);
        assert_eq!(p.components.len(), 6);
        // Eq. 3: 1.1 × (101325 + 1000 × 9.81 × 30) = 435187.5 Pa (MODEL.md: "4.35 bar").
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

    #[test]
    fn precharge_rules() {
        // Without precharge and without safety factor there is no way to get it.
        let t = edited(
            "safety_factor    = [1.1,     \"1\",     \"assumed: reproduces 2.7/4.4/7.6 bar at 15/30/60 m (Fig. 3)\"]\n",
            "",
        );
        let e = load(&t).unwrap_err();
        assert!(
            matches!(&e, ParamError::Missing { key, .. } if key == "actuator.precharge"),
            "{e}"
        );
        // A given precharge wins over eq. 3.
        let p = Params::parse_with_overrides(
            NOTIONAL_VEHICLE_TOML,
            "t",
            &["actuator.precharge=5e5".to_string()],
        )
        .unwrap();
        assert_eq!(p.precharge(), 5e5);
        // --depth-limit re-derives it by eq. 3: 1.1 × (101325 + 9810 × 60) = 758917.5 Pa.
        let q = p.with_depth_limit(60.0, None).unwrap();
        assert!((q.precharge() - 758_917.5).abs() < 1e-6);
        // The demo platform has no safety factor: a depth limit alone cannot set a precharge.
        let d = Params::demo_platform().unwrap();
        assert!(matches!(
            d.with_depth_limit(10.0, None),
            Err(ParamError::Missing { .. })
        ));
        assert!(d.with_depth_limit(10.0, Some(1.1)).is_ok());
    }

    #[test]
    fn overrides_reach_every_kind_of_key() {
        let p = Params::parse_with_overrides(
            NOTIONAL_VEHICLE_TOML,
            "t",
            &[
                "actuator.initial_fill=0.5".to_string(),
                "vehicle.electronics.buoyancy = 10.4".to_string(),
                "hull.length=0.7".to_string(),
                "actuator.topology=shared_pump".to_string(),
            ],
        )
        .unwrap();
        assert_eq!(p.actuator.initial_fill, 0.5);
        assert_eq!(p.get("vehicle.electronics.buoyancy").unwrap(), 10.4);
        assert_eq!(p.hull.unwrap().length, 0.7);
        assert_eq!(p.actuator.topology, Topology::SharedPump);
        assert_eq!(
            p.provenance["actuator.initial_fill"],
            "set on the command line"
        );
        for (arg, needle) in [
            ("actuator.initial_fil=0.5", "unknown key"),
            ("actuator.initial_fill", "section.key=value"),
            ("actuator.initial_fill=abc", "not a number"),
            ("actuator.initial_fill=1.0", "[0, 1)"),
            ("vehicle.nothing.mass=1", "components:"),
            ("vehicle.keel.volume=1", "fields:"),
            ("scenario.pitch.duration=3", "scenario file"),
        ] {
            let e = Params::parse_with_overrides(NOTIONAL_VEHICLE_TOML, "t", &[arg.to_string()])
                .unwrap_err();
            assert!(e.to_string().contains(needle), "{arg}: {e}");
        }
    }

    #[test]
    fn vehicle_components_are_checked() {
        let e = load(&edited("tank = \"aft\"", "tank = \"fore\"")).unwrap_err();
        assert!(e.to_string().contains("exactly one component"), "{e}");
        let e = load(&edited("mass = 0.650", "mass = -0.650")).unwrap_err();
        assert!(
            matches!(&e, ParamError::OutOfRange { key, .. } if key == "vehicle.electronics.mass"),
            "{e}"
        );
        let e = load(&edited(
            "{ name = \"keel\",",
            "{ name = \"keel\", colour = 1,",
        ))
        .unwrap_err();
        assert!(
            matches!(&e, ParamError::UnknownKey { key, .. } if key == "vehicle.keel.colour"),
            "{e}"
        );
        let e = load(&edited(
            "width    = [0.10, \"m\"",
            "width    = [0.90, \"m\"",
        ))
        .unwrap_err();
        assert!(
            matches!(&e, ParamError::OutOfRange { key, .. } if key == "hull.width"),
            "{e}"
        );
    }

    #[test]
    fn scenario_tables_are_kept_and_their_keys_checked() {
        let p = notional();
        assert_eq!(
            p.scenarios.keys().cloned().collect::<Vec<_>>(),
            ["depth", "pitch", "pitch_depth"]
        );
        let e = load(&edited(
            "initial_depth = 5.0\nduration = 60.0\nfore = { voltage = 18.0",
            "initial_depht = 5.0\nduration = 60.0\nfore = { voltage = 18.0",
        ))
        .unwrap_err();
        assert!(
            matches!(&e, ParamError::UnknownKey { key, .. } if key == "scenario.pitch.initial_depht"),
            "{e}"
        );
    }

    #[test]
    fn get_and_set_round_trip_every_key() {
        let mut p = notional();
        for key in p.keys() {
            let v = p.get(&key).unwrap();
            p.set(&key, v * 1.0).unwrap();
            assert_eq!(p.get(&key).unwrap(), v, "{key}");
        }
        assert!(p.keys().contains(&"vehicle.keel.x".to_string()));
        assert!(p.validate().is_ok());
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
