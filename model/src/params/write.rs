//! A parameter set written back as a parameter file: every key of the schema with its value as
//! used (the file's, and those `--set` changed), its unit, provenance, allowed range and what
//! it is; the components and the scenario tables. Reading the text back gives the same set,
//! bit for bit — for a log that must say exactly which vehicle it was made with (a simulated
//! log's metadata), and for the template a designer edits for a new vehicle (`vbs params
//! --toml`).
//!
//! Everything said about a key comes from the schema ([`KEYS`], [`FIELDS`]); a key the set does
//! not give (an optional one, or a hull where there is none) is written commented out, with
//! what stands in for it.

use super::access::DEFAULT_SAFETY_FACTOR;
use super::components::Component;
use super::scenarios::SCENARIO_KEYS;
use super::schema::{FIELDS, KEYS, Key, KeySpec, ParamKey, Section, VEHICLE};
use super::set::{Params, Topology};
use std::fmt::Write as _;
use toml::{Table, Value};

/// What every written file says first, after the line naming the set.
const PREAMBLE: &str = "\
Load it with `--params FILE` (docs/interfaces.md §2); edit it for a new vehicle. Every value \
is [value, \"unit\", \"provenance\"]: the unit exactly as written here (there is no \
conversion), the provenance where the value comes from (thesis, datasheet or assumed, and \
why). Above each key: what it is, its unit, the values allowed and whether it must be given; a \
key this set does not give is commented out, with what stands in for it.";

/// The longest line a comment is wrapped to.
const WIDTH: usize = 100;

impl Params {
    /// The set as a parameter file, annotated from the schema, read back by [`Params::parse`]
    /// to the same set (every value the same bits, the same provenance, components and
    /// scenarios).
    pub fn to_toml(&self) -> String {
        let mut doc = Doc::default();
        doc.comment(&format!(
            "VBS parameter file: {}, as used.",
            one_line(&self.source)
        ));
        doc.comment(PREAMBLE);
        for section in Section::ALL {
            self.write_section(&mut doc, section);
        }
        self.write_components(&mut doc);
        self.write_scenarios(&mut doc);
        doc.0
    }

    fn write_section(&self, doc: &mut Doc, section: Section) {
        let present = section != Section::Hull || self.hull.is_some();
        doc.blank();
        doc.comment(about_section(section, present));
        let header = format!("[{}]", section.name());
        doc.line_or_commented(present, &header);
        let specs: Vec<&KeySpec> = KEYS.iter().filter(|k| k.section == section).collect();
        for spec in specs {
            doc.comment(&about_key(spec));
            let (given, value) = if !present {
                (false, placeholder(spec.unit))
            } else if spec.id == Key::Topology {
                // A plain string: the file has no room for its provenance but a comment.
                let mut v = string(self.actuator.topology.name());
                if let Some(p) = self.provenance.get(&spec.full_key()) {
                    v = format!("{v}  # {}", one_line(p));
                }
                (true, v)
            } else {
                match spec.get(self) {
                    Some(v) => (true, self.entry(spec, v)),
                    None => (false, self.stand_in(spec)),
                }
            };
            // `key = value`, unaligned: what a reader greps for.
            doc.line_or_commented(given, &format!("{} = {value}", spec.key));
        }
    }

    /// `[value, "unit", "provenance"]` of a key the set gives.
    fn entry(&self, spec: &KeySpec, v: f64) -> String {
        let provenance = self
            .provenance
            .get(&spec.full_key())
            .map(String::as_str)
            .unwrap_or_default();
        format!(
            "[{}, {}, {}]",
            float(v),
            string(spec.unit),
            string(provenance)
        )
    }

    /// The entry, commented out, of an optional key the set does not give: the value in force
    /// in its place where there is one, else a placeholder.
    fn stand_in(&self, spec: &KeySpec) -> String {
        let derived = match spec.id {
            Key::Precharge => self.precharge().is_finite().then(|| {
                (
                    self.precharge(),
                    "derived: eq. 3, safety_factor × (p_atm + rho g depth_limit)",
                )
            }),
            Key::SupplyVoltage => Some((self.supply_voltage(), "the nominal voltage")),
            Key::SafetyFactor => Some((DEFAULT_SAFETY_FACTOR, "the analyses' default")),
            _ => None,
        };
        match derived {
            Some((v, why)) => format!("[{}, {}, {}]", float(v), string(spec.unit), string(why)),
            None => placeholder(spec.unit),
        }
    }

    fn write_components(&self, doc: &mut Doc) {
        doc.blank();
        let mut about = format!(
            "[[{VEHICLE}.component]]: the vehicle's point masses and buoyancies (thesis Table 3), \
             one table each, two of them the tanks. Keys: name (unique, without '.' or '='); "
        );
        for f in &FIELDS {
            let _ = write!(
                about,
                "{} [{}]: {}, allowed {}; ",
                f.name,
                f.unit,
                f.description,
                f.rule.describe()
            );
        }
        about.push_str(
            "tank (optional): \"fore\" or \"aft\", the tank this component is (its water sits at \
             its position); provenance: one string for the four numbers, or a table of strings \
             by field. A `--set` names a field as vehicle.NAME.FIELD.",
        );
        if self.components.is_empty() {
            about.push_str(" This set has none (an actuator-only file).");
        }
        doc.comment(&about);
        for c in &self.components {
            doc.line(&format!("[[{VEHICLE}.component]]"));
            doc.line(&format!("name = {}", string(&c.name)));
            for f in &FIELDS {
                doc.line(&format!("{} = {}", f.name, float(f.get(c))));
            }
            if let Some(tank) = c.tank {
                doc.line(&format!("tank = {}", string(tank.name())));
            }
            if let Some(p) = self.component_provenance(c) {
                doc.line(&format!("provenance = {p}"));
            }
        }
    }

    /// A component's provenance: one string where its four fields agree (as the files write
    /// it), else a table by field; None where the file gave none.
    fn component_provenance(&self, c: &Component) -> Option<String> {
        let given: Vec<(&str, &String)> = FIELDS
            .iter()
            .filter_map(|f| {
                let key = ParamKey::Component {
                    name: c.name.clone(),
                    field: f.id,
                };
                self.provenance.get(&key.to_string()).map(|p| (f.name, p))
            })
            .collect();
        let first = given.first()?.1;
        if given.len() == FIELDS.len() && given.iter().all(|(_, p)| *p == first) {
            return Some(string(first));
        }
        let by_field: Vec<String> = given
            .iter()
            .map(|(f, p)| format!("{f} = {}", string(p)))
            .collect();
        Some(format!("{{ {} }}", by_field.join(", ")))
    }

    fn write_scenarios(&self, doc: &mut Doc) {
        doc.blank();
        let mut about = String::from(
            "[scenario.NAME]: the runs `vbs simulate --scenario NAME` knows (docs/interfaces.md \
             §3.3): initial_depth [m] or \"float\"; duration [s]; initial_pitch [rad]; \
             initial_fill = { fore, aft } or \"neutral\"; fore and aft = { voltage [V], \
             vent_ratio [1], cut_at_stall }; for the shared pump, pump = { voltage [V], tank }; \
             and [[scenario.NAME.step]] tables: t_s [s] and the inputs that change then.",
        );
        if self.scenarios.is_empty() {
            about.push_str(" This set has none.");
        }
        doc.comment(&about);
        for (name, table) in &self.scenarios {
            let path = format!("scenario.{}", key(name));
            doc.line(&format!("[{path}]"));
            // The top-level keys in the order the scenarios are described, then any other.
            let mut keys: Vec<&String> = table.keys().collect();
            keys.sort_by_key(|k| SCENARIO_KEYS.iter().position(|s| s == k));
            let mut tables_after = Vec::new();
            for k in keys {
                match &table[k.as_str()] {
                    Value::Array(items)
                        if !items.is_empty() && items.iter().all(Value::is_table) =>
                    {
                        tables_after.push((k, items));
                    }
                    v => doc.line(&format!("{} = {}", key(k), inline(v))),
                }
            }
            for (k, items) in tables_after {
                for item in items.iter().filter_map(Value::as_table) {
                    doc.line(&format!("[[{path}.{}]]", key(k)));
                    for (ik, iv) in item {
                        doc.line(&format!("{} = {}", key(ik), inline(iv)));
                    }
                }
            }
        }
    }
}

/// What a section is, and, for a hull the set does not have, that it is commented out.
fn about_section(section: Section, present: bool) -> &'static str {
    match (section, present) {
        (Section::Environment, _) => "[environment]: water and air.",
        (Section::Actuator, _) => {
            "[actuator]: one tank with its motor, pump and vent, the same fore and aft."
        }
        (Section::Hull, true) => {
            "[hull]: the hull, a prolate ellipsoid for added mass and drag (the vehicle's \
             simulations need it, the analyses do not)."
        }
        (Section::Hull, false) => {
            "[hull]: the hull, a prolate ellipsoid for added mass and drag. This set has none (an \
             actuator-only file: the analyses only); a vehicle needs one, with every key below."
        }
    }
}

/// A key's comment: what it is, its unit, the values allowed, and whether it must be given.
fn about_key(spec: &KeySpec) -> String {
    if spec.id == Key::Topology {
        let names: Vec<String> = Topology::ALL.iter().map(|t| string(t.name())).collect();
        return format!(
            "topology: how the pump(s) feed the tanks, {} (one motor and pump per tank, or one pump \
             whose flow a selector valve directs to either tank); optional: absent, {}.",
            names.join(" or "),
            Topology::default().name()
        );
    }
    let need = match (spec.required, spec.id) {
        (true, _) => "required",
        (false, Key::Precharge) => {
            "optional where safety_factor and depth_limit are given (eq. 3 then derives it)"
        }
        (false, Key::SafetyFactor) => {
            "optional: with depth_limit it gives the precharge by eq. 3 where none is given; \
             absent, the analyses take 1.1"
        }
        (false, Key::DepthLimit) => {
            "optional: with safety_factor it gives the precharge by eq. 3 where none is given"
        }
        (false, Key::SupplyVoltage) => "optional: absent, the nominal voltage",
        (false, _) => "optional",
    };
    format!(
        "{}: {} [{}]; allowed: {}; {need}.",
        spec.key,
        spec.description,
        spec.unit,
        spec.rule.describe()
    )
}

/// The entry of a key with no value to give, for the designer to fill in.
fn placeholder(unit: &str) -> String {
    format!("[VALUE, {}, \"PROVENANCE\"]", string(unit))
}

/// A number as TOML, the shortest text that reads back to the same bits (`7e-8`, `0.4`,
/// `101325.0`; Rust's `{:?}`, whose exponent form TOML reads as well).
fn float(x: f64) -> String {
    if x.is_nan() {
        "nan".into()
    } else if x.is_infinite() {
        if x > 0.0 { "inf" } else { "-inf" }.into()
    } else {
        format!("{x:?}")
    }
}

/// A TOML string, quoted and escaped.
fn string(s: &str) -> String {
    Value::String(s.to_string()).to_string()
}

/// A key: bare where TOML allows it, else quoted.
fn key(k: &str) -> String {
    let bare = !k.is_empty()
        && k.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    if bare { k.to_string() } else { string(k) }
}

/// A value on one line: tables inline, numbers as [`float`].
fn inline(v: &Value) -> String {
    match v {
        Value::Float(x) => float(*x),
        Value::String(s) => string(s),
        Value::Array(items) => {
            let items: Vec<String> = items.iter().map(inline).collect();
            format!("[{}]", items.join(", "))
        }
        Value::Table(t) => inline_table(t),
        other => other.to_string(),
    }
}

fn inline_table(t: &Table) -> String {
    if t.is_empty() {
        return "{}".into();
    }
    let entries: Vec<String> = t
        .iter()
        .map(|(k, v)| format!("{} = {}", key(k), inline(v)))
        .collect();
    format!("{{ {} }}", entries.join(", "))
}

/// A text on one line (a source name in a comment).
fn one_line(s: &str) -> String {
    s.replace(['\n', '\r'], " ")
}

/// The text being written, line by line.
#[derive(Default)]
struct Doc(String);

impl Doc {
    fn line(&mut self, s: &str) {
        self.0.push_str(s);
        self.0.push('\n');
    }

    /// A line, or the same commented out.
    fn line_or_commented(&mut self, given: bool, s: &str) {
        if given {
            self.line(s);
        } else {
            self.line(&format!("# {s}"));
        }
    }

    fn blank(&mut self) {
        self.0.push('\n');
    }

    /// A comment, wrapped to [`WIDTH`] columns.
    fn comment(&mut self, text: &str) {
        let mut line = String::from("#");
        for word in text.split_whitespace() {
            if line.len() > 1 && line.len() + 1 + word.len() > WIDTH {
                self.line(&line);
                line = String::from("#");
            }
            line.push(' ');
            line.push_str(word);
        }
        self.line(&line);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sets the tests write: both shipped files, and each with `--set`s changing a table
    /// key, a component field (its provenance then by field) and the topology.
    fn sets() -> Vec<Params> {
        let mut out = Vec::new();
        for p in [
            Params::notional().unwrap(),
            Params::demo_platform().unwrap(),
        ] {
            let mut q = p.clone();
            for o in [
                "actuator.nozzle_efficiency=0.1234567890123",
                "actuator.pump_displacement=7.000000000000001e-8",
                "actuator.topology=shared_pump",
            ] {
                q.apply_override(o).unwrap();
            }
            let c = q.components[2].name.clone();
            q.apply_override(&format!("vehicle.{c}.mass=0.0203"))
                .unwrap();
            out.extend([p, q]);
        }
        out
    }

    /// The same set, bit for bit: every value (each key's, each component's field), the
    /// provenance, the topology, the optional keys given or not, components and scenarios.
    fn assert_same(back: &Params, p: &Params) {
        assert_eq!(back.environment, p.environment);
        assert_eq!(back.actuator, p.actuator);
        assert_eq!(back.hull, p.hull);
        assert_eq!(back.components, p.components);
        assert_eq!(back.scenarios, p.scenarios);
        // The topology is a plain string, whose provenance the file keeps in a comment only.
        let mut provenance = p.provenance.clone();
        provenance.remove(&Key::Topology.full_key());
        assert_eq!(back.provenance, provenance);
        assert_eq!(back.param_keys(), p.param_keys());
        for key in p.param_keys() {
            assert_eq!(
                back.get(&key).unwrap().to_bits(),
                p.get(&key).unwrap().to_bits(),
                "{key}"
            );
        }
        for spec in &KEYS {
            assert_eq!(
                spec.get(back).map(f64::to_bits),
                spec.get(p).map(f64::to_bits),
                "{}",
                spec.full_key()
            );
        }
    }

    /// Load, write, load: the same set; and written again, the same text (but for the line
    /// naming the source).
    #[test]
    fn a_set_written_and_read_back_is_the_same_set() {
        for p in sets() {
            let text = p.to_toml();
            let back = Params::parse(&text, "written").unwrap_or_else(|e| panic!("{e}\n{text}"));
            assert_same(&back, &p);
            let again = back.to_toml();
            // (The topology's provenance is a comment, not read back.)
            let body = |t: &str| {
                t.lines()
                    .skip(1)
                    .map(|l| match l.split_once("  # ") {
                        Some((entry, _)) if l.starts_with("topology") => entry,
                        _ => l,
                    })
                    .collect::<Vec<_>>()
                    .join("\n")
            };
            assert_eq!(body(&again), body(&text));
        }
    }

    /// Every key of the schema is in the file with its unit, range and description above it,
    /// given or (where the set does not give it) commented out; the components' fields are
    /// described from the schema too.
    #[test]
    fn every_key_is_written_with_its_unit_range_and_description() {
        for p in sets() {
            let text = p.to_toml();
            let lines: Vec<&str> = text.lines().collect();
            for spec in &KEYS {
                let i = lines
                    .iter()
                    .position(|l| {
                        let l = l.trim_start_matches("# ");
                        l.starts_with(spec.key) && l[spec.key.len()..].trim_start().starts_with('=')
                    })
                    .unwrap_or_else(|| panic!("{} missing:\n{text}", spec.full_key()));
                // The comment above it, from its first line `# KEY: ...` (wrapped).
                let head = format!("# {}:", spec.key);
                let j = lines[..i]
                    .iter()
                    .rposition(|l| l.starts_with(&head))
                    .unwrap_or_else(|| panic!("no comment above {}", spec.key));
                let comment = lines[j..i].join(" ");
                let comment: String = comment
                    .split_whitespace()
                    .filter(|w| *w != "#")
                    .collect::<Vec<_>>()
                    .join(" ");
                if spec.id != Key::Topology {
                    for needle in [
                        spec.description.to_string(),
                        format!("[{}]", spec.unit),
                        format!("allowed: {}", spec.rule.describe()),
                    ] {
                        assert!(
                            comment.contains(&needle),
                            "{}: {needle:?} in {comment:?}",
                            spec.key
                        );
                    }
                    let given = spec.get(&p).is_some()
                        && (spec.section != Section::Hull || p.hull.is_some());
                    assert_eq!(!lines[i].starts_with('#'), given, "{}", lines[i]);
                } else {
                    assert!(
                        comment.contains("\"pump_per_tank\" or \"shared_pump\""),
                        "{comment}"
                    );
                }
            }
            let flat: String = text
                .split_whitespace()
                .filter(|w| *w != "#")
                .collect::<Vec<_>>()
                .join(" ");
            for f in &FIELDS {
                let needle = format!(
                    "{} [{}]: {}, allowed {}",
                    f.name,
                    f.unit,
                    f.description,
                    f.rule.describe()
                );
                assert!(flat.contains(&needle), "{needle}");
            }
            for name in p.scenarios.keys() {
                assert!(text.contains(&format!("[scenario.{name}]")), "{name}");
            }
        }
    }

    /// A key the set does not give stays not given: the notional vehicle's precharge (derived
    /// by eq. 3) is written commented out with the derived value, and read back it is still
    /// derived, not fixed.
    #[test]
    fn a_derived_precharge_is_shown_and_stays_derived() {
        let p = Params::notional().unwrap();
        assert!(p.actuator.precharge_given.is_none());
        let text = p.to_toml();
        let line = text
            .lines()
            .find(|l| l.starts_with("# precharge "))
            .unwrap();
        assert!(line.contains(&float(p.precharge())), "{line}");
        assert!(line.contains("derived: eq. 3"), "{line}");
        let back = Params::parse(&text, "written").unwrap();
        assert!(back.actuator.precharge_given.is_none());
        assert_eq!(back.precharge().to_bits(), p.precharge().to_bits());
        // The demo platform gives it, and no safety factor or depth limit: those are the
        // commented ones there.
        let text = Params::demo_platform().unwrap().to_toml();
        assert!(text.lines().any(|l| l.starts_with("precharge ")), "{text}");
        assert!(
            text.lines().any(|l| l.starts_with("# depth_limit ")),
            "{text}"
        );
    }

    /// A set without a hull or components (an actuator-only file) is written with the hull
    /// commented out, placeholders for its keys, and reads back without one.
    #[test]
    fn an_actuator_only_set_is_written_with_its_hull_commented_out() {
        let text: String = crate::params::NOTIONAL_VEHICLE_TOML
            .split("\n[hull]")
            .next()
            .unwrap()
            .to_string();
        let p = Params::parse(&text, "actuator only").unwrap();
        assert!(p.hull.is_none() && p.components.is_empty());
        let written = p.to_toml();
        assert!(written.contains("# [hull]"), "{written}");
        assert!(
            written
                .lines()
                .any(|l| l.split_whitespace().collect::<Vec<_>>().join(" ")
                    == "# length = [VALUE, \"m\", \"PROVENANCE\"]"),
            "{written}"
        );
        let back = Params::parse(&written, "written").unwrap();
        assert_same(&back, &p);
    }

    /// Numbers are written as the shortest text that reads back to the same bits.
    #[test]
    fn numbers_are_written_shortest_and_exact() {
        for x in [
            7e-8,
            250e-6,
            0.1,
            101325.0,
            1e300,
            5e-324,
            -0.0,
            0.30000000000000004,
        ] {
            let s = float(x);
            let back: f64 = s.parse().unwrap();
            assert_eq!(back.to_bits(), x.to_bits(), "{s}");
            let t: Table = format!("x = {s}").parse().unwrap();
            assert_eq!(
                t["x"].as_float().map(f64::to_bits),
                Some(x.to_bits()),
                "{s}"
            );
        }
        assert_eq!(float(7e-8), "7e-8");
        assert_eq!(float(101325.0), "101325.0");
        assert_eq!(key("a b"), "\"a b\"");
        assert_eq!(key("pitch_depth"), "pitch_depth");
    }
}
