//! The schema: the one table of what a parameter is. [`KEYS`] describes each key of the
//! `[environment]`, `[actuator]` and `[hull]` sections, [`FIELDS`] each field of a vehicle
//! component: its name in the file, unit, admissible range, description, how the FMUs expose
//! it (variable name, FMI unit, display unit), its MAVLink parameter name, the logged signal
//! it shows in, and how it is read from and written to a [`Params`]. Every other place — the
//! loader, `--set`, the writer, the FMUs, the fit, the virtual prototype's parameter protocol —
//! reads this table.
//!
//! A key is parsed once into a [`ParamKey`] (a [`Key`] of the table, or a component's
//! [`Field`] with the component's name); from then on it is typed.

use super::components::Component;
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
    /// Every section with keys of the table, in the file's order.
    pub const ALL: [Section; 3] = [Section::Environment, Section::Actuator, Section::Hull];

    /// The section's name in the file.
    pub fn name(self) -> &'static str {
        match self {
            Section::Environment => "environment",
            Section::Actuator => "actuator",
            Section::Hull => "hull",
        }
    }

    /// The section named `name`.
    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|s| s.name() == name)
    }
}

/// The logged signal a parameter shows in — what the fit's excitation check asks: a log in
/// which that signal never moves cannot determine it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Channel {
    /// The pump current, and the water the pump moves: seen only while the pump runs.
    Pump,
    /// The vent flow: seen only while a vent is open.
    Vent,
    /// The trim (depth and pitch at rest): seen whenever the vehicle is in the water.
    Trim,
    /// The motion (drag, added mass): seen only while the vehicle moves.
    Motion,
    /// Every signal: the water, the air, the tank and its start.
    Always,
    /// No logged signal: the voltages are logged as applied (the analyses' default voltage,
    /// the supply behind a throttle).
    Never,
}

/// How the FMUs expose a parameter: its variable name (without the side's `fore.`/`aft.`
/// prefix of VbsVehicle), its FMI unit (one of the FMUs' unit definitions; none for a
/// dimensionless value) and its display unit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Fmi {
    /// The variable name, e.g. `tank_volume`, `hull.length`.
    pub name: &'static str,
    /// The FMI unit, e.g. `m3`.
    pub unit: Option<&'static str>,
    /// The display unit, e.g. `ml`.
    pub display: Option<&'static str>,
}

impl Fmi {
    /// A variable of a unit.
    const fn unit(name: &'static str, unit: &'static str) -> Self {
        Self {
            name,
            unit: Some(unit),
            display: None,
        }
    }
    /// A dimensionless variable.
    const fn plain(name: &'static str) -> Self {
        Self {
            name,
            unit: None,
            display: None,
        }
    }
    /// With a display unit.
    const fn display(self, display: &'static str) -> Self {
        Self {
            display: Some(display),
            ..self
        }
    }
}

/// A key of the table, typed: one variant per entry of [`KEYS`], in the table's order.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Key {
    /// Water density ρ.
    Rho,
    /// Gravitational acceleration g.
    G,
    /// Atmospheric pressure at the surface.
    PAtm,
    /// Depth of the floor (a pool's).
    FloorDepth,
    /// Tank volume Vt.
    TankVolume,
    /// Tank cross-section At.
    TankArea,
    /// Safety factor σ of eq. 3.
    SafetyFactor,
    /// Design depth limit Zmax of eq. 3.
    DepthLimit,
    /// Captive-air precharge Pg0.
    Precharge,
    /// Tank pressure rating Pg,f.
    PressureLimit,
    /// Initial fill fraction.
    InitialFill,
    /// Default voltage of the analyses.
    NominalVoltage,
    /// Tubing cross-section Ap.
    TubingArea,
    /// Vent nozzle efficiency η.
    NozzleEfficiency,
    /// Vent area ratio of the fully open valve.
    VentRatioMax,
    /// Pump displacement δ.
    PumpDisplacement,
    /// Volumetric efficiency μ.
    VolumetricEfficiency,
    /// Motor torque constant Ke.
    MotorTorqueConstant,
    /// Motor speed constant Kb.
    MotorSpeedConstant,
    /// Motor resistance R.
    MotorResistance,
    /// Motor inductance L.
    MotorInductance,
    /// Motor and pump inertia J.
    Inertia,
    /// Viscous damping Bv.
    ViscousDamping,
    /// Pump supply voltage at full throttle.
    SupplyVoltage,
    /// Hull length l.
    Length,
    /// Hull width d.
    Width,
    /// Hull centre from the aft end.
    CentreX,
    /// Axial drag coefficient CA0.
    AxialDragCoefficient,
    /// Crossflow drag coefficient Cdn.
    CrossflowDragCoefficient,
    /// Pump topology (the one key whose value is not a number).
    Topology,
}

impl Key {
    /// Its entry of the table.
    pub fn spec(self) -> &'static KeySpec {
        &KEYS[self as usize]
    }

    /// Whether its value is a number (every key but `actuator.topology`).
    pub fn is_number(self) -> bool {
        self != Key::Topology
    }

    /// `section.key`.
    pub fn full_key(self) -> String {
        self.to_string()
    }

    /// The key written `section.key`, if the table has it.
    pub fn parse(full_key: &str) -> Option<Self> {
        let (section, key) = full_key.split_once('.')?;
        KEYS.iter()
            .find(|k| k.section.name() == section && k.key == key)
            .map(|k| k.id)
    }
}

impl fmt::Display for Key {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let s = self.spec();
        write!(f, "{}.{}", s.section.name(), s.key)
    }
}

/// One parameter: key, unit, range, description, FMU variable, MAVLink name, channel, and
/// accessors.
pub struct KeySpec {
    /// Its typed key.
    pub id: Key,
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
    /// How the FMUs expose it (None: not an FMU parameter).
    pub fmi: Option<Fmi>,
    /// Its name in the MAVLink parameter protocol (at most 16 characters).
    pub mavlink: &'static str,
    /// The logged signal it shows in.
    pub channel: Channel,
    get: fn(&Params) -> Option<f64>,
    pub(super) set: fn(&mut Params, f64),
}

impl KeySpec {
    /// `section.key`.
    pub fn full_key(&self) -> String {
        self.id.to_string()
    }
    /// The value in `p`, if set (the precharge as given: see [`Params::precharge`]).
    pub fn get(&self, p: &Params) -> Option<f64> {
        (self.get)(p)
    }
}

impl fmt::Debug for KeySpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "KeySpec({} [{}])", self.id, self.unit)
    }
}

macro_rules! key {
    ($id:ident, Hull, $key:literal, $unit:literal, $rule:ident, req, $desc:literal,
     $fmi:expr, $mav:literal, $chan:ident, hull . $field:ident) => {
        KeySpec {
            id: Key::$id,
            section: Section::Hull,
            key: $key,
            unit: $unit,
            rule: Rule::$rule,
            required: true,
            description: $desc,
            fmi: $fmi,
            mavlink: $mav,
            channel: Channel::$chan,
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
    ($id:ident, $sec:ident, $key:literal, $unit:literal, $rule:ident, req, $desc:literal,
     $fmi:expr, $mav:literal, $chan:ident, $($field:ident).+) => {
        KeySpec {
            id: Key::$id,
            section: Section::$sec,
            key: $key,
            unit: $unit,
            rule: Rule::$rule,
            required: true,
            description: $desc,
            fmi: $fmi,
            mavlink: $mav,
            channel: Channel::$chan,
            get: |p| Some(p.$($field).+),
            set: |p, v| p.$($field).+ = v,
        }
    };
    ($id:ident, $sec:ident, $key:literal, $unit:literal, $rule:ident, opt, $desc:literal,
     $fmi:expr, $mav:literal, $chan:ident, $($field:ident).+) => {
        KeySpec {
            id: Key::$id,
            section: Section::$sec,
            key: $key,
            unit: $unit,
            rule: Rule::$rule,
            required: false,
            description: $desc,
            fmi: $fmi,
            mavlink: $mav,
            channel: Channel::$chan,
            get: |p| p.$($field).+,
            set: |p, v| p.$($field).+ = Some(v),
        }
    };
}

/// The FMU variable of a row: `-` none; `"name"` dimensionless; `"name" "unit"`; `"name"
/// "unit" "display unit"`.
macro_rules! fmi {
    (-) => {
        None
    };
    ($name:literal) => {
        Some(Fmi::plain($name))
    };
    ($name:literal $unit:literal) => {
        Some(Fmi::unit($name, $unit))
    };
    ($name:literal $unit:literal $display:literal) => {
        Some(Fmi::unit($name, $unit).display($display))
    };
}

/// The table's rows, each `Key = Section "key" "unit" Rule req|opt => field of Params;` then
/// `[FMU variable] "MAVLink name" Channel "description";`, and the topology last.
macro_rules! table {
    ($($id:ident = $sec:ident $key:literal $unit:literal $rule:ident $req:ident
        => $($field:ident).+ ; [$($fmi:tt)*] $mav:literal $chan:ident $desc:literal ;)*) => {
        [
            $(key!($id, $sec, $key, $unit, $rule, $req, $desc, fmi!($($fmi)*), $mav, $chan,
                $($field).+),)*
            TOPOLOGY,
        ]
    };
}

/// The one key whose value is a plain string, `actuator.topology`.
const TOPOLOGY: KeySpec = KeySpec {
    id: Key::Topology,
    section: Section::Actuator,
    key: "topology",
    unit: "",
    rule: Rule::Finite,
    required: false,
    description: "Pump topology: \"pump_per_tank\" or \"shared_pump\" (a plain string)",
    fmi: None,
    mavlink: "",
    channel: Channel::Always,
    get: |_| None,
    set: |_, _| {},
};

/// Every parameter of the `[environment]`, `[actuator]` and `[hull]` sections, in the order
/// of [`Key`]. The precharge rule's safety factor and depth limit are no FMU parameters (the
/// FMUs take the precharge itself).
#[rustfmt::skip]
pub static KEYS: [KeySpec; 30] = table! {
    Rho = Environment "rho" "kg/m^3" Positive req => environment.rho;
        ["rho" "kg/m3"] "ENV_RHO" Always "Water density";
    G = Environment "g" "m/s^2" Positive req => environment.g;
        ["g" "m/s2"] "ENV_G" Always "Gravitational acceleration";
    PAtm = Environment "p_atm" "Pa" Positive req => environment.p_atm;
        ["p_atm" "Pa" "bar"] "ENV_P_ATM" Always "Atmospheric pressure at the surface";
    FloorDepth = Environment "floor_depth" "m" Positive opt => environment.floor_depth;
        [-] "ENV_FLOOR_DEPTH" Always "Depth of the floor the hull rests on (absent: open water)";
    TankVolume = Actuator "tank_volume" "m^3" Positive req => actuator.tank_volume;
        ["tank_volume" "m3" "ml"] "ACT_TANK_VOL" Always "Tank volume Vt";
    TankArea = Actuator "tank_area" "m^2" Positive req => actuator.tank_area;
        ["tank_area" "m2"] "ACT_TANK_AREA" Vent "Tank cross-section At (vent nozzle inlet)";
    SafetyFactor = Actuator "safety_factor" "1" AtLeastOne opt => actuator.safety_factor;
        [-] "ACT_SAFETY_F" Always "Safety factor sigma of the precharge rule (eq. 3)";
    DepthLimit = Actuator "depth_limit" "m" NonNegative opt => actuator.depth_limit;
        [-] "ACT_DEPTH_LIM" Always "Design depth limit Zmax of the precharge rule (eq. 3)";
    Precharge = Actuator "precharge" "Pa" Positive opt => actuator.precharge_given;
        ["precharge" "Pa" "bar"] "ACT_PRECHARGE" Always
        "Captive-air precharge Pg0 (absolute); wins over eq. 3";
    PressureLimit = Actuator "pressure_limit" "Pa" Positive req => actuator.pressure_limit;
        ["pressure_limit" "Pa" "bar"] "ACT_P_LIMIT" Always "Tank pressure rating Pg,f (absolute)";
    InitialFill = Actuator "initial_fill" "1" UnitInterval req => actuator.initial_fill;
        ["initial_fill"] "ACT_INIT_FILL" Always "Initial fill fraction Vw/Vt";
    NominalVoltage = Actuator "nominal_voltage" "V" Positive req => actuator.nominal_voltage;
        ["nominal_voltage" "V"] "ACT_NOMINAL_V" Never
        "Nominal motor voltage (default of the analyses)";
    TubingArea = Actuator "tubing_area" "m^2" Positive req => actuator.tubing_area;
        ["tubing_area" "m2"] "ACT_TUBE_AREA" Pump "Tubing cross-section Ap (pump outlet)";
    NozzleEfficiency = Actuator "nozzle_efficiency" "1" Efficiency req => actuator.nozzle_efficiency;
        ["nozzle_efficiency"] "ACT_NOZZLE_EFF" Vent "Vent nozzle efficiency eta";
    VentRatioMax = Actuator "vent_ratio_max" "1" UnitInterval req => actuator.vent_ratio_max;
        ["vent_ratio_max"] "ACT_VENT_MAX" Vent "Vent area ratio Av/At of the fully open valve";
    PumpDisplacement = Actuator "pump_displacement" "m^3/rev" Positive req => actuator.pump_displacement;
        ["pump_displacement" "m3/rev" "ml/rev"] "ACT_PUMP_DISP" Pump
        "Pump displacement delta per revolution";
    VolumetricEfficiency = Actuator "volumetric_efficiency" "1" Efficiency req => actuator.volumetric_efficiency;
        ["volumetric_efficiency"] "ACT_VOL_EFF" Pump "Pump volumetric efficiency mu";
    MotorTorqueConstant = Actuator "motor_torque_constant" "N m/A" Positive req => actuator.motor_torque_constant;
        ["motor_torque_constant" "N.m/A"] "ACT_MOTOR_KT" Pump "Motor torque constant Ke";
    MotorSpeedConstant = Actuator "motor_speed_constant" "V s/rad" Positive req => actuator.motor_speed_constant;
        ["motor_speed_constant" "V.s/rad"] "ACT_MOTOR_KE" Pump "Motor speed (back-EMF) constant Kb";
    MotorResistance = Actuator "motor_resistance" "ohm" Positive req => actuator.motor_resistance;
        ["motor_resistance" "Ohm"] "ACT_MOTOR_R" Pump "Motor resistance R";
    MotorInductance = Actuator "motor_inductance" "H" Positive req => actuator.motor_inductance;
        ["motor_inductance" "H"] "ACT_MOTOR_L" Pump "Motor inductance L";
    Inertia = Actuator "inertia" "kg m^2" Positive req => actuator.inertia;
        ["inertia" "kg.m2"] "ACT_INERTIA" Pump "Motor and pump inertia J";
    ViscousDamping = Actuator "viscous_damping" "N m s/rad" NonNegative req => actuator.viscous_damping;
        ["viscous_damping" "N.m.s/rad"] "ACT_VISC_DAMP" Pump "Motor viscous damping Bv";
    SupplyVoltage = Actuator "supply_voltage" "V" Positive opt => actuator.supply_voltage;
        ["supply_voltage" "V"] "ACT_SUPPLY_V" Never "Pump supply voltage at full throttle";
    Length = Hull "length" "m" Positive req => hull.length;
        ["hull.length" "m"] "HULL_LENGTH" Motion "Hull length l";
    Width = Hull "width" "m" Positive req => hull.width;
        ["hull.width" "m"] "HULL_WIDTH" Motion "Hull width d";
    CentreX = Hull "centre_x" "m" Finite req => hull.centre_x;
        ["hull.centre_x" "m"] "HULL_CENTRE_X" Trim "Hull centre from the aft end";
    AxialDragCoefficient = Hull "axial_drag_coefficient" "1" NonNegative req => hull.axial_drag_coefficient;
        ["hull.axial_drag_coefficient"] "HULL_CD_AXIAL" Motion "Axial drag coefficient CA0";
    CrossflowDragCoefficient = Hull "crossflow_drag_coefficient" "1" NonNegative req => hull.crossflow_drag_coefficient;
        ["hull.crossflow_drag_coefficient"] "HULL_CD_CROSS" Motion
        "Crossflow drag coefficient Cdn = CDq";
};

/// The spec of `section.key` among [`KEYS`] (numeric keys only).
pub fn key_spec(full_key: &str) -> Option<&'static KeySpec> {
    Key::parse(full_key)
        .filter(|k| k.is_number())
        .map(Key::spec)
}

/// A field of a vehicle component.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Field {
    /// Dry mass [kg].
    Mass,
    /// Buoyancy [N].
    Buoyancy,
    /// Position forward from the aft end of the hull [m].
    X,
    /// Position down from the hull axis [m].
    Z,
}

impl Field {
    /// Every field, in the table's order.
    pub const ALL: [Field; 4] = [Field::Mass, Field::Buoyancy, Field::X, Field::Z];

    /// Its entry of the table.
    pub fn spec(self) -> &'static FieldSpec {
        &FIELDS[self as usize]
    }

    /// Its name in the file (`mass`, `buoyancy`, `x`, `z`).
    pub fn name(self) -> &'static str {
        self.spec().name
    }

    /// The field named `name`.
    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|f| f.name() == name)
    }
}

/// One field of a vehicle component (`[[vehicle.component]]`), as [`KeySpec`] is one key:
/// the FMU variable of component `NAME` is `vehicle.NAME.FIELD`, its MAVLink name
/// `C_NAME_{mavlink}` (the name cut to fit).
pub struct FieldSpec {
    /// Its typed field.
    pub id: Field,
    /// Its name in the file.
    pub name: &'static str,
    /// Its unit.
    pub unit: &'static str,
    /// Its admissible range.
    pub rule: Rule,
    /// What it is.
    pub description: &'static str,
    /// Its FMI unit.
    pub fmi_unit: &'static str,
    /// Its short name in the MAVLink parameter name.
    pub mavlink: &'static str,
    /// The logged signal it shows in.
    pub channel: Channel,
    get: fn(&Component) -> f64,
    set: fn(&mut Component, f64),
}

impl FieldSpec {
    /// The value of component `c`.
    pub fn get(&self, c: &Component) -> f64 {
        (self.get)(c)
    }
    /// Set it in component `c` (no validation).
    pub fn set(&self, c: &mut Component, v: f64) {
        (self.set)(c, v)
    }
}

impl fmt::Debug for FieldSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "FieldSpec({} [{}])", self.name, self.unit)
    }
}

const FIELD_TABLE: [FieldSpec; 4] = [
    FieldSpec {
        id: Field::Mass,
        name: "mass",
        unit: "kg",
        rule: Rule::NonNegative,
        description: "dry mass",
        fmi_unit: "kg",
        mavlink: "M",
        channel: Channel::Trim,
        get: |c| c.mass,
        set: |c, v| c.mass = v,
    },
    FieldSpec {
        id: Field::Buoyancy,
        name: "buoyancy",
        unit: "N",
        rule: Rule::NonNegative,
        description: "buoyancy",
        fmi_unit: "N",
        mavlink: "B",
        channel: Channel::Trim,
        get: |c| c.buoyancy,
        set: |c, v| c.buoyancy = v,
    },
    FieldSpec {
        id: Field::X,
        name: "x",
        unit: "m",
        rule: Rule::Finite,
        description: "position forward from the aft end of the hull",
        fmi_unit: "m",
        mavlink: "X",
        channel: Channel::Trim,
        get: |c| c.x,
        set: |c, v| c.x = v,
    },
    FieldSpec {
        id: Field::Z,
        name: "z",
        unit: "m",
        rule: Rule::Finite,
        description: "position down from the hull axis",
        fmi_unit: "m",
        mavlink: "Z",
        channel: Channel::Trim,
        get: |c| c.z,
        set: |c, v| c.z = v,
    },
];

/// Every field of a vehicle component, in the order of [`Field`].
pub static FIELDS: [FieldSpec; 4] = FIELD_TABLE;

/// The fields of a vehicle component as (name, unit), from [`FIELDS`].
pub const COMPONENT_FIELDS: [(&str, &str); 4] = {
    let mut out = [("", ""); 4];
    let mut i = 0;
    while i < out.len() {
        out[i] = (FIELD_TABLE[i].name, FIELD_TABLE[i].unit);
        i += 1;
    }
    out
};

/// A parameter, named once: a key of the table, or a field of a vehicle component. Written
/// (`Display`) as its key in the file's syntax; parsed from it by [`Params::key`].
#[derive(Debug, Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum ParamKey {
    /// A key of [`KEYS`] (`actuator.nozzle_efficiency`).
    Table(Key),
    /// A field of the vehicle's component `name` (`vehicle.enclosure.buoyancy`).
    Component {
        /// The component's name.
        name: String,
        /// The field.
        field: Field,
    },
}

impl From<Key> for ParamKey {
    fn from(k: Key) -> Self {
        ParamKey::Table(k)
    }
}

impl ParamKey {
    /// The key written `section.key` or `vehicle.COMPONENT.FIELD`, whatever the components
    /// of a set are ([`Params::key`] checks the component, and says what is wrong).
    pub fn parse(key: &str) -> Option<Self> {
        if let Some(k) = Key::parse(key) {
            return Some(ParamKey::Table(k));
        }
        let (name, field) = key
            .strip_prefix(VEHICLE)?
            .strip_prefix('.')?
            .rsplit_once('.')?;
        Some(ParamKey::Component {
            name: name.to_string(),
            field: Field::parse(field)?,
        })
    }

    /// Its unit, as the files write it.
    pub fn unit(&self) -> &'static str {
        match self {
            ParamKey::Table(k) => k.spec().unit,
            ParamKey::Component { field, .. } => field.spec().unit,
        }
    }

    /// Its admissible range.
    pub fn rule(&self) -> Rule {
        match self {
            ParamKey::Table(k) => k.spec().rule,
            ParamKey::Component { field, .. } => field.spec().rule,
        }
    }

    /// The logged signal it shows in.
    pub fn channel(&self) -> Channel {
        match self {
            ParamKey::Table(k) => k.spec().channel,
            ParamKey::Component { field, .. } => field.spec().channel,
        }
    }

    /// Its MAVLink parameter name: the table's, or `C_NAME_F` for a component's field (the
    /// name upper case, cut so that the whole is at most 16 characters).
    pub fn mavlink_name(&self) -> String {
        match self {
            ParamKey::Table(k) => k.spec().mavlink.to_string(),
            ParamKey::Component { name, field } => {
                let field = field.spec().mavlink;
                let room = MAVLINK_NAME_LEN - 3 - field.len();
                let c: String = name.to_ascii_uppercase().chars().take(room).collect();
                format!("C_{c}_{field}")
            }
        }
    }

    /// Its FMU variable name (without a side's prefix), if the FMUs have it: the table's, or
    /// `vehicle.NAME.FIELD` for a component's field.
    pub fn fmi_name(&self) -> Option<String> {
        match self {
            ParamKey::Table(k) => k.spec().fmi.map(|f| f.name.to_string()),
            ParamKey::Component { .. } => Some(self.to_string()),
        }
    }
}

/// The longest parameter name MAVLink carries.
pub const MAVLINK_NAME_LEN: usize = 16;

impl fmt::Display for ParamKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParamKey::Table(k) => k.fmt(f),
            ParamKey::Component { name, field } => {
                write!(f, "{VEHICLE}.{name}.{}", field.name())
            }
        }
    }
}

/// The `[vehicle]` section's name, the first word of a component's key.
pub(super) const VEHICLE: &str = "vehicle";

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

#[cfg(test)]
mod tests {
    use super::*;

    /// The table is in the order of its typed keys (each key's spec is its own row), and each
    /// row's names are what the others are built from: unique keys, MAVLink names legal and
    /// unique, FMU names unique.
    #[test]
    fn the_table_is_indexed_by_its_keys_and_its_names_are_unique() {
        for (i, k) in KEYS.iter().enumerate() {
            assert_eq!(k.id as usize, i, "{k:?}");
            assert_eq!(k.id.spec().key, k.key);
            assert_eq!(Key::parse(&k.full_key()), Some(k.id));
            assert!(k.mavlink.len() <= MAVLINK_NAME_LEN && k.mavlink.is_ascii());
        }
        for (i, f) in FIELDS.iter().enumerate() {
            assert_eq!(f.id as usize, i, "{f:?}");
            assert_eq!(Field::parse(f.name), Some(f.id));
        }
        let numeric = || KEYS.iter().filter(|k| k.id.is_number());
        for (a, b) in [
            (numeric().map(|k| k.mavlink).collect::<Vec<_>>(), "MAVLink"),
            (
                numeric()
                    .filter_map(|k| k.fmi.map(|f| f.name))
                    .collect::<Vec<_>>(),
                "FMU",
            ),
        ] {
            let mut sorted = a.clone();
            sorted.sort();
            sorted.dedup();
            assert_eq!(sorted.len(), a.len(), "{b} names must be unique: {a:?}");
        }
        assert_eq!(
            Key::parse("actuator.nozzle_efficiency"),
            Some(Key::NozzleEfficiency)
        );
        assert_eq!(Key::parse("hull.nozzle_efficiency"), None);
        assert_eq!(Key::parse("actuator"), None);
        assert!(key_spec("actuator.topology").is_none());
    }

    #[test]
    fn a_component_key_is_written_and_named_from_its_field() {
        let k = ParamKey::Component {
            name: "pump_valves".into(),
            field: Field::Buoyancy,
        };
        assert_eq!(k.to_string(), "vehicle.pump_valves.buoyancy");
        assert_eq!(ParamKey::parse(&k.to_string()), Some(k.clone()));
        assert_eq!(ParamKey::parse("vehicle.pump_valves.volume"), None);
        assert_eq!(ParamKey::parse("vehicle.x"), None);
        assert_eq!(
            ParamKey::parse("hull.length"),
            Some(ParamKey::Table(Key::Length))
        );
        assert_eq!(k.mavlink_name(), "C_PUMP_VALVES_B");
        assert_eq!(k.unit(), "N");
        assert_eq!(
            k.fmi_name().as_deref(),
            Some("vehicle.pump_valves.buoyancy")
        );
        let long = ParamKey::Component {
            name: "a_very_long_component".into(),
            field: Field::Mass,
        };
        assert_eq!(long.mavlink_name(), "C_A_VERY_LONG__M");
        assert_eq!(long.mavlink_name().len(), MAVLINK_NAME_LEN);
        assert_eq!(
            COMPONENT_FIELDS,
            [("mass", "kg"), ("buoyancy", "N"), ("x", "m"), ("z", "m")]
        );
    }
}
