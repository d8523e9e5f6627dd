//! Variable tables: the single description of each FMU's variables, from which the
//! modelDescription.xml is written and against which every get/set is checked.

use std::hash::Hasher as _;
use vbs_model::params::{FIELDS, KEYS, Key, KeySpec, ParamKey, Params, Rule, Section, Tank};

/// FMI causality.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    /// A parameter (fixed after initialisation).
    Parameter,
    /// An input.
    Input,
    /// An output.
    Output,
    /// The independent variable, time (FMI 3.0 requires it; FMI 2.0 allows it).
    Independent,
}

impl Causality {
    /// The modelDescription attribute value.
    pub fn name(self) -> &'static str {
        match self {
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Independent => "independent",
        }
    }
}

/// FMI type of a variable (FMI 2.0 name; FMI 3.0: [`Type::fmi3_name`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Type {
    /// fmi2Real, fmi3Float64.
    Real,
    /// fmi2Boolean, fmi3Boolean.
    Boolean,
    /// fmi2Integer, fmi3Int32.
    Integer,
}

impl Type {
    /// The element name in an FMI 2.0 modelDescription (`Real`, `Boolean`, `Integer`).
    pub fn fmi2_name(self) -> &'static str {
        match self {
            Type::Real => "Real",
            Type::Boolean => "Boolean",
            Type::Integer => "Integer",
        }
    }

    /// The element name in an FMI 3.0 modelDescription (`Float64`, `Boolean`, `Int32`).
    pub fn fmi3_name(self) -> &'static str {
        match self {
            Type::Real => "Float64",
            Type::Boolean => "Boolean",
            Type::Integer => "Int32",
        }
    }
}

/// One variable. Its value reference is its index in the table.
#[derive(Debug, Clone, PartialEq)]
pub struct Var {
    /// Structured name, e.g. `fore.voltage`.
    pub name: String,
    /// Type.
    pub ty: Type,
    /// Causality.
    pub causality: Causality,
    /// FMI unit name (see [`UNITS`]); None for dimensionless and Booleans.
    pub unit: Option<&'static str>,
    /// Display unit (bar, ml, deg), if natural.
    pub display_unit: Option<&'static str>,
    /// Description.
    pub description: String,
    /// Start value (parameters and inputs; Booleans as 0/1).
    pub start: Option<f64>,
    /// Lower bound, where physics has one.
    pub min: Option<f64>,
    /// Upper bound, where physics has one.
    pub max: Option<f64>,
    /// The range checked when the variable is set (exclusive ends included).
    pub rule: Option<Rule>,
    /// The parameter this variable stands for, if it is one of the parameter tables'.
    pub param: Option<Binding>,
}

/// The parameter a variable stands for: its key, and the side of VbsVehicle whose actuator it
/// belongs to (None: VbsActuator's one actuator, or a parameter of the whole vehicle).
#[derive(Debug, Clone, PartialEq)]
pub struct Binding {
    /// The parameter.
    pub key: ParamKey,
    /// The side whose actuator it is, if the FMU has two.
    pub side: Option<Tank>,
}

impl Var {
    fn new(
        name: impl Into<String>,
        ty: Type,
        causality: Causality,
        description: impl Into<String>,
    ) -> Self {
        Self {
            name: name.into(),
            ty,
            causality,
            unit: None,
            display_unit: None,
            description: description.into(),
            start: None,
            min: None,
            max: None,
            rule: None,
            param: None,
        }
    }

    /// A Real input.
    pub fn input(
        name: impl Into<String>,
        unit: Option<&'static str>,
        description: impl Into<String>,
    ) -> Self {
        Self {
            unit,
            start: Some(0.0),
            ..Self::new(name, Type::Real, Causality::Input, description)
        }
    }

    /// A Real output.
    pub fn output(
        name: impl Into<String>,
        unit: Option<&'static str>,
        description: impl Into<String>,
    ) -> Self {
        Self {
            unit,
            ..Self::new(name, Type::Real, Causality::Output, description)
        }
    }

    /// The independent variable `time` [s]: its value is the FMU's time; it cannot be set.
    pub fn time() -> Self {
        Self {
            unit: Some("s"),
            ..Self::new(
                "time",
                Type::Real,
                Causality::Independent,
                "Simulation time (the FMU's time: the end of the last step)",
            )
        }
    }

    /// A Boolean output.
    pub fn bool_output(name: impl Into<String>, description: impl Into<String>) -> Self {
        Self::new(name, Type::Boolean, Causality::Output, description)
    }

    /// A Real parameter.
    pub fn parameter(
        name: impl Into<String>,
        unit: Option<&'static str>,
        start: f64,
        description: impl Into<String>,
    ) -> Self {
        Self {
            unit,
            start: Some(start),
            ..Self::new(name, Type::Real, Causality::Parameter, description)
        }
    }

    /// An Integer (FMI 3: Int32) input between `min` and `max`, starting at `start`.
    pub fn int_input(
        name: impl Into<String>,
        (min, max): (i32, i32),
        start: i32,
        description: impl Into<String>,
    ) -> Self {
        Self {
            start: Some(f64::from(start)),
            min: Some(f64::from(min)),
            max: Some(f64::from(max)),
            ..Self::new(name, Type::Integer, Causality::Input, description)
        }
    }

    /// An Integer (FMI 3: Int32) output between `min` and `max`.
    pub fn int_output(
        name: impl Into<String>,
        (min, max): (i32, i32),
        description: impl Into<String>,
    ) -> Self {
        Self {
            min: Some(f64::from(min)),
            max: Some(f64::from(max)),
            ..Self::new(name, Type::Integer, Causality::Output, description)
        }
    }

    /// An Integer (FMI 3: Int32) parameter between `min` and `max`.
    pub fn int_parameter(
        name: impl Into<String>,
        (min, max): (i32, i32),
        start: i32,
        description: impl Into<String>,
    ) -> Self {
        Self {
            start: Some(f64::from(start)),
            min: Some(f64::from(min)),
            max: Some(f64::from(max)),
            ..Self::new(name, Type::Integer, Causality::Parameter, description)
        }
    }

    /// A Boolean parameter.
    pub fn bool_parameter(
        name: impl Into<String>,
        start: bool,
        description: impl Into<String>,
    ) -> Self {
        Self {
            start: Some(if start { 1.0 } else { 0.0 }),
            ..Self::new(name, Type::Boolean, Causality::Parameter, description)
        }
    }

    /// With a display unit.
    pub fn display(mut self, unit: &'static str) -> Self {
        self.display_unit = Some(unit);
        self
    }

    /// With the rule checked on set, and as bounds the least and greatest values it admits
    /// (an open end is the nearest admitted double: [`Rule::extremes`]), so that the declared
    /// min and max are exactly what a set accepts.
    pub fn range(mut self, rule: Rule) -> Self {
        let (lo, hi) = rule.extremes();
        self.min = lo;
        self.max = hi;
        self.rule = Some(rule);
        self
    }

    /// With explicit bounds (inclusive), checked on set.
    pub fn bounds(mut self, min: Option<f64>, max: Option<f64>) -> Self {
        self.min = min;
        self.max = max;
        self
    }

    /// Check a value for this variable: finite, in its rule and bounds.
    pub fn check(&self, v: f64) -> Result<(), String> {
        if !v.is_finite() {
            return Err(format!("{} = {v}: not a finite number", self.name));
        }
        if self.ty != Type::Real && v.fract() != 0.0 {
            return Err(format!("{} = {v}: not an integer", self.name));
        }
        if let Some(rule) = self.rule
            && rule.check(v).is_err()
        {
            return Err(format!(
                "{} = {v}: out of range (allowed: {})",
                self.name,
                rule.describe()
            ));
        }
        if self.min.is_some_and(|m| v < m) || self.max.is_some_and(|m| v > m) {
            return Err(format!(
                "{} = {v}: out of range (allowed: {} <= x <= {})",
                self.name,
                self.min.map_or("-inf".into(), |m| m.to_string()),
                self.max.map_or("inf".into(), |m| m.to_string())
            ));
        }
        Ok(())
    }
}

/// A start value as it is written: at most 15 significant digits (a derived value such as the
/// precharge by eq. 3, 435187.50000000006 in floating point, is the 435187.5 it means). The
/// variable tables hold their start values so, so the binary starts at the very value its
/// modelDescription.xml states.
pub fn as_written(x: f64) -> f64 {
    if !x.is_finite() {
        return x;
    }
    format!("{x:.14e}").parse().unwrap_or(x)
}

/// A unit definition: name, SI base-unit exponents `(kg, m, s, A, rad)`, factor, display units
/// `(name, factor)` (display = factor × value).
pub struct UnitDef {
    /// Name.
    pub name: &'static str,
    /// Exponents of kg, m, s, A, rad.
    pub exponents: [i32; 5],
    /// Factor to the base units.
    pub factor: f64,
    /// Display units.
    pub display: &'static [(&'static str, f64)],
}

/// A unit with factor 1.
const fn unit(
    name: &'static str,
    exponents: [i32; 5],
    display: &'static [(&'static str, f64)],
) -> UnitDef {
    UnitDef {
        name,
        exponents,
        factor: 1.0,
        display,
    }
}

/// Every unit the FMUs use: name, exponents of (kg, m, s, A, rad), display units.
pub const UNITS: &[UnitDef] = &[
    unit("m", [0, 1, 0, 0, 0], &[]),
    unit("m2", [0, 2, 0, 0, 0], &[]),
    unit("m3", [0, 3, 0, 0, 0], &[("ml", 1e6)]),
    unit("m3/s", [0, 3, -1, 0, 0], &[("ml/s", 1e6)]),
    UnitDef {
        factor: 1.0 / (2.0 * std::f64::consts::PI),
        ..unit("m3/rev", [0, 3, 0, 0, -1], &[("ml/rev", 1e6)])
    },
    unit("s", [0, 0, 1, 0, 0], &[]),
    unit("m/s", [0, 1, -1, 0, 0], &[]),
    unit("m/s2", [0, 1, -2, 0, 0], &[]),
    unit("rad", [0, 0, 0, 0, 1], &[("deg", 57.295_779_513_082_32)]),
    unit(
        "rad/s",
        [0, 0, -1, 0, 1],
        &[("deg/s", 57.295_779_513_082_32)],
    ),
    unit("kg", [1, 0, 0, 0, 0], &[]),
    unit("kg/m3", [1, -3, 0, 0, 0], &[]),
    unit("kg.m2", [1, 2, 0, 0, 0], &[]),
    unit("N", [1, 1, -2, 0, 0], &[]),
    unit("Pa", [1, -1, -2, 0, 0], &[("bar", 1e-5)]),
    unit("J", [1, 2, -2, 0, 0], &[]),
    unit("W", [1, 2, -3, 0, 0], &[]),
    unit("A", [0, 0, 0, 1, 0], &[]),
    unit("V", [1, 2, -3, -1, 0], &[]),
    unit("Ohm", [1, 2, -3, -2, 0], &[]),
    unit("H", [1, 2, -2, -2, 0], &[]),
    unit("N.m", [1, 2, -2, 0, 0], &[]),
    unit("N.m/A", [1, 2, -2, -1, 0], &[]),
    unit("V.s/rad", [1, 2, -2, -1, -1], &[]),
    unit("N.m.s/rad", [1, 2, -1, 0, -1], &[]),
];

/// The variable of the table's parameter `k` (which the FMUs have: [`KeySpec::fmi`]), named
/// `PREFIXname`, its start value from `p`, belonging to `side`.
fn table_parameter(k: &KeySpec, prefix: &str, p: &Params, side: Option<Tank>) -> Option<Var> {
    let fmi = k.fmi?;
    let start = p.effective(k.id).unwrap_or(f64::NAN);
    let mut v = Var::parameter(
        format!("{prefix}{}", fmi.name),
        fmi.unit,
        start,
        k.description,
    )
    .range(k.rule);
    v.display_unit = fmi.display;
    v.param = Some(Binding {
        key: ParamKey::Table(k.id),
        side,
    });
    Some(v)
}

/// The `[actuator]` keys that are FMU parameters (those of the table with an FMU variable):
/// every numeric one but the precharge rule's safety factor and depth limit (`precharge` is
/// the parameter). The supply voltage, added later, comes last in the variable tables
/// ([`supply_parameter`]), so that the value references of the others stay.
pub fn actuator_parameter_keys() -> impl Iterator<Item = &'static KeySpec> {
    KEYS.iter()
        .filter(|k| k.section == Section::Actuator && k.fmi.is_some() && k.id != Key::SupplyVoltage)
}

/// The prefix of a side's variables, `fore.` or `aft.` (none for VbsActuator's one actuator).
fn side_prefix(side: Option<Tank>) -> String {
    side.map_or(String::new(), |t| format!("{t}."))
}

/// The parameters of one actuator: VbsActuator's (`side` None, no prefix) or a side's of
/// VbsVehicle (prefixed `fore.`, `aft.`); start values from `p`.
pub fn actuator_parameters(side: Option<Tank>, p: &Params) -> Vec<Var> {
    let prefix = side_prefix(side);
    actuator_parameter_keys()
        .filter_map(|k| table_parameter(k, &prefix, p, side))
        .collect()
}

/// The supply voltage of one actuator (`PREFIXsupply_voltage`): the motor voltage input is
/// saturated at it. Its start is the params' supply voltage, else their nominal voltage.
pub fn supply_parameter(side: Option<Tank>, p: &Params) -> Vec<Var> {
    table_parameter(Key::SupplyVoltage.spec(), &side_prefix(side), p, side)
        .into_iter()
        .collect()
}

/// The body's parameters: the `[hull]` keys (`hull.length`, …) and each component's fields
/// (`vehicle.NAME.mass`, `buoyancy`, `x`, `z`), start values from `p`.
pub fn body_parameters(p: &Params) -> Vec<Var> {
    let mut out: Vec<Var> = KEYS
        .iter()
        .filter(|k| k.section == Section::Hull)
        .filter_map(|k| table_parameter(k, "", p, None))
        .collect();
    for c in &p.components {
        let tank = c.tank.map_or(String::new(), |t| {
            format!(" (the {t} tank, without its water)")
        });
        for f in &FIELDS {
            let key = ParamKey::Component {
                name: c.name.clone(),
                field: f.id,
            };
            let Some(name) = key.fmi_name() else { continue };
            let mut v = Var::parameter(
                name,
                Some(f.fmi_unit),
                f.get(c),
                format!("Component {}{tank}: {}", c.name, f.description),
            )
            .range(f.rule);
            v.param = Some(Binding { key, side: None });
            out.push(v);
        }
    }
    out
}

/// The environment parameters `rho`, `g`, `p_atm` (without `p_atm` when `with_p_atm` is false).
pub fn environment_parameters(p: &Params, with_p_atm: bool) -> Vec<Var> {
    KEYS.iter()
        .filter(|k| k.section == Section::Environment)
        .filter(|k| with_p_atm || k.id != Key::PAtm)
        .filter_map(|k| table_parameter(k, "", p, None))
        .collect()
}

/// The outputs of one actuator with `prefix`.
pub fn actuator_outputs(prefix: &str) -> Vec<Var> {
    vec![
        Var::output(
            format!("{prefix}water_volume"),
            Some("m3"),
            "Water volume in the tank Vw",
        )
        .display("ml")
        .bounds(Some(0.0), None),
        Var::output(
            format!("{prefix}fill_fraction"),
            None,
            "Fill fraction Vw/Vt",
        )
        .bounds(Some(0.0), Some(1.0)),
        Var::output(
            format!("{prefix}flow_rate"),
            Some("m3/s"),
            "Net water flow into the tank dVw/dt",
        )
        .display("ml/s"),
        Var::output(
            format!("{prefix}tank_pressure"),
            Some("Pa"),
            "Captive-air pressure Pg (absolute)",
        )
        .display("bar")
        .bounds(Some(0.0), None),
        Var::output(format!("{prefix}current"), Some("A"), "Motor current i"),
        Var::output(
            format!("{prefix}pump_speed"),
            Some("rad/s"),
            "Pump shaft speed omega (>= 0)",
        )
        .bounds(Some(0.0), None),
        Var::output(
            format!("{prefix}buoyancy_change"),
            Some("N"),
            "Buoyancy change -rho g (Vw - Vw0), positive up",
        ),
        Var::output(
            format!("{prefix}water_mass"),
            Some("kg"),
            "Water mass rho Vw",
        )
        .bounds(Some(0.0), None),
        Var::output(format!("{prefix}power"), Some("W"), "Electrical power E i"),
        Var::output(
            format!("{prefix}energy"),
            Some("J"),
            "Electrical energy drawn, integral of E i",
        ),
        Var::bool_output(
            format!("{prefix}stalled"),
            "The pump is stalled (held while powered, or below 1 % of its no-load speed after having run)",
        ),
    ]
}

/// A hash of the table, as an FMI GUID `{xxxxxxxx-xxxx-xxxx-xxxx-xxxxxxxxxxxx}`: it changes
/// whenever the interface does.
pub fn guid(model: &str, vars: &[Var]) -> String {
    let mut text = String::from(model);
    for v in vars {
        text.push_str(&format!(
            "|{}:{:?}:{}:{:?}:{:?}",
            v.name,
            v.ty,
            v.causality.name(),
            v.unit,
            v.start.map(f64::to_bits)
        ));
    }
    // Two FNV-1a 64-bit hashes with different offsets: 128 bits.
    let fnv = |seed: u64| {
        let mut h = fnv::FnvHasher::with_key(seed);
        h.write(text.as_bytes());
        h.finish()
    };
    let (a, b) = (fnv(0xcbf2_9ce4_8422_2325), fnv(0x8422_2325_cbf2_9ce4));
    format!(
        "{{{:08x}-{:04x}-{:04x}-{:04x}-{:012x}}}",
        a >> 32,
        (a >> 16) & 0xffff,
        a & 0xffff,
        b >> 48,
        b & 0xffff_ffff_ffff
    )
}
