//! The schema: what a parameter is (section, key, unit, admissible range, description) and how
//! it is read from and written to a [`Params`]. The table [`KEYS`] is the one source of truth.

use super::rule::Rule;
use super::set::Params;
use std::fmt;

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
    pub(super) set: fn(&mut Params, f64),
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
            // `Params::set` refuses a hull key where there is no hull; the `if let` keeps the
            // accessor total all the same.
            set: |p, v| {
                if let Some(h) = p.hull.as_mut() {
                    h.$field = v;
                }
            },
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
pub static KEYS: [KeySpec; 30] = [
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
        Environment,
        "floor_depth",
        "m",
        Positive,
        opt,
        "Depth of the floor the hull rests on (absent: open water)",
        environment.floor_depth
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

/// The spec of `section.key` among [`KEYS`] (numeric keys only).
pub fn key_spec(full_key: &str) -> Option<&'static KeySpec> {
    KEYS.iter()
        .find(|k| k.key != "topology" && k.full_key() == full_key)
}

pub(super) fn allowed_keys(section: Section) -> String {
    KEYS.iter()
        .filter(|k| k.section == section)
        .map(|k| k.key)
        .collect::<Vec<_>>()
        .join(", ")
}

pub(super) const SECTIONS: &str = "environment, actuator, hull, vehicle, scenario";

pub(super) fn allowed_required(section: Section) -> String {
    KEYS.iter()
        .filter(|k| k.section == section && k.required)
        .map(|k| k.key)
        .collect::<Vec<_>>()
        .join(", ")
}
