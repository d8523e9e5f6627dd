//! The vehicle's components (`[[vehicle.component]]`): point masses and buoyancies, two of
//! which are the tanks.

use super::entry::{as_number, describe_toml_type};
use super::error::ParamError;
use super::rule::Violation;
use super::schema::{FIELDS, Field, ParamKey, VEHICLE};
use crate::words::{Reader, Words};
use std::collections::{BTreeMap, BTreeSet};
use std::fmt;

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

impl Words for Tank {
    fn put(&self, out: &mut Vec<f64>) {
        (*self == Tank::Aft).put(out);
    }
    fn take(r: &mut Reader<'_>) -> Option<Self> {
        Some(if r.bool()? { Tank::Aft } else { Tank::Fore })
    }
}

/// The fields' names, `mass, buoyancy, x, z`.
fn field_names() -> String {
    FIELDS.iter().map(|f| f.name).collect::<Vec<_>>().join(", ")
}

/// What a component line holds, `{ name, mass, buoyancy, x, z, tank, provenance }`.
fn line_form() -> String {
    format!("{{ name, {}, tank, provenance }}", field_names())
}

/// The key of field `field` of component `name`, as text.
fn field_key(name: &str, field: Field) -> String {
    ParamKey::Component {
        name: name.to_string(),
        field,
    }
    .to_string()
}

/// The components of `[vehicle]`, and the provenance of each component's fields by full key
/// (`vehicle.NAME.FIELD`), from the line's optional `provenance = "..."` (it applies to the
/// line's four numbers; a line without one leaves them without provenance).
pub(super) fn parse_vehicle(
    content: &toml::Value,
) -> Result<(Vec<Component>, BTreeMap<String, String>), ParamError> {
    let toml::Value::Table(table) = content else {
        return Err(ParamError::Form {
            key: VEHICLE.to_string(),
            message: "must be a table".to_string(),
        });
    };
    let mut out = Vec::new();
    let mut provenance = BTreeMap::new();
    for (key, value) in table {
        if key != "component" {
            return Err(ParamError::UnknownKey {
                key: format!("{VEHICLE}.{key}"),
                allowed: "component".to_string(),
            });
        }
        let toml::Value::Array(items) = value else {
            return Err(ParamError::Form {
                key: format!("{VEHICLE}.component"),
                message: format!("must be an array of tables {}", line_form()),
            });
        };
        for (i, item) in items.iter().enumerate() {
            let (c, p) = parse_component(i, item)?;
            for (field, text) in p {
                provenance.insert(field_key(&c.name, field), text);
            }
            out.push(c);
        }
    }
    Ok((out, provenance))
}

/// Provenance by field.
type FieldProvenance = Vec<(Field, String)>;

/// A line's `provenance`: one string for its four numbers, or a table giving it per field
/// (`{ mass = "...", x = "..." }`, as a set written back after `--set` changed one of them).
fn line_provenance(key: &str, v: &toml::Value) -> Result<FieldProvenance, ParamError> {
    let bad = |v: &toml::Value| ParamError::Form {
        key: key.to_string(),
        message: format!(
            "must be a string saying where the line's values come from (thesis, datasheet or assumed, and why), or a table of such strings by field ({}), found {}",
            field_names(),
            describe_toml_type(v)
        ),
    };
    match v {
        toml::Value::String(s) => Ok(Field::ALL.iter().map(|f| (*f, s.clone())).collect()),
        toml::Value::Table(t) => {
            let mut out = Vec::new();
            for (field, text) in t {
                let Some(f) = Field::parse(field) else {
                    return Err(ParamError::UnknownKey {
                        key: format!("{key}.{field}"),
                        allowed: field_names(),
                    });
                };
                match text {
                    toml::Value::String(s) => out.push((f, s.clone())),
                    other => return Err(bad(other)),
                }
            }
            Ok(out)
        }
        other => Err(bad(other)),
    }
}

fn parse_component(
    index: usize,
    item: &toml::Value,
) -> Result<(Component, FieldProvenance), ParamError> {
    let here = format!("{VEHICLE}.component[{index}]");
    let toml::Value::Table(t) = item else {
        return Err(ParamError::Form {
            key: here,
            message: format!("must be a table {}", line_form()),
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
    let mut numbers: BTreeMap<Field, f64> = BTreeMap::new();
    let mut tank = None;
    let mut provenance = Vec::new();
    for (k, v) in t {
        let key = format!("{VEHICLE}.{name}.{k}");
        match k.as_str() {
            "name" => {}
            "tank" => {
                tank = match v {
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
            "provenance" => {
                provenance = line_provenance(&key, v)?;
            }
            other => {
                let Some(field) = Field::parse(other) else {
                    let fields: Vec<String> = FIELDS
                        .iter()
                        .map(|f| format!("{} [{}]", f.name, f.unit))
                        .collect();
                    return Err(ParamError::UnknownKey {
                        key,
                        allowed: format!("name, {}, tank, provenance", fields.join(", ")),
                    });
                };
                let x = as_number(v).ok_or_else(|| ParamError::Form {
                    key: key.clone(),
                    message: format!("must be a number, found {}", describe_toml_type(v)),
                })?;
                numbers.insert(field, x);
            }
        }
    }
    // Every field must be there; a missing one is named in the table's order.
    let number = |field: Field| {
        numbers
            .get(&field)
            .copied()
            .ok_or_else(|| ParamError::Missing {
                key: field_key(&name, field),
                why: format!(
                    "every component needs {} [{}]",
                    field.name(),
                    field.spec().unit
                ),
            })
    };
    for f in Field::ALL {
        number(f)?;
    }
    let component = Component {
        mass: number(Field::Mass)?,
        buoyancy: number(Field::Buoyancy)?,
        x: number(Field::X)?,
        z: number(Field::Z)?,
        tank,
        name,
    };
    Ok((component, provenance))
}

pub(super) fn validate_components(components: &[Component]) -> Result<(), ParamError> {
    if components.is_empty() {
        return Ok(());
    }
    let mut names = BTreeSet::new();
    for c in components {
        if !names.insert(c.name.as_str()) {
            return Err(ParamError::Form {
                key: format!("{VEHICLE}.{}", c.name),
                message: "component names must be unique".to_string(),
            });
        }
        for f in &FIELDS {
            let v = f.get(c);
            if let Err(Violation { why, allowed }) = f.rule.check(v) {
                return Err(ParamError::OutOfRange {
                    key: field_key(&c.name, f.id),
                    value: v,
                    unit: f.unit.to_string(),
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
                key: format!("{VEHICLE}.component"),
                message: format!("exactly one component must be tank = \"{t}\", found {n}"),
            });
        }
    }
    let mass: f64 = components.iter().map(|c| c.mass).sum();
    let buoyancy: f64 = components.iter().map(|c| c.buoyancy).sum();
    if mass <= 0.0 || buoyancy <= 0.0 {
        return Err(ParamError::Form {
            key: format!("{VEHICLE}.component"),
            message: format!(
                "the vehicle needs a positive total mass and buoyancy (found {mass} kg, {buoyancy} N)"
            ),
        });
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::fixtures::{edited, load};
    use super::super::*;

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
    fn component_fields_are_read_back_and_a_missing_one_is_named() {
        // data/notional_vehicle.toml: { name = "keel", mass = 0.01907, buoyancy = 0.0165,
        // x = 0.4549, z = 0.040 }.
        let p = load(NOTIONAL_VEHICLE_TOML).unwrap();
        let keel = p.components.iter().find(|c| c.name == "keel").unwrap();
        assert_eq!(
            (keel.mass, keel.buoyancy, keel.x, keel.z, keel.tank),
            (0.01907, 0.0165, 0.4549, 0.040, None)
        );
        assert_eq!(p.tank_component(Tank::Aft).unwrap().name, "tank_aft");
        let e = load(&edited("x = 0.4549, z = 0.040", "x = 0.4549")).unwrap_err();
        assert!(
            matches!(&e, ParamError::Missing { key, .. } if key == "vehicle.keel.z"),
            "{e}"
        );
        assert!(e.to_string().contains("every component needs z [m]"), "{e}");
    }
    #[test]
    fn every_component_line_of_the_shipped_files_has_its_provenance() {
        // Both shipped files give `provenance = "..."` on every component line; it is each of
        // the line's four values' provenance, and says where they come from as the other
        // values do (thesis, datasheet or assumed).
        for p in [
            Params::notional().unwrap(),
            Params::demo_platform().unwrap(),
        ] {
            assert!(!p.components.is_empty(), "{}", p.source);
            for c in &p.components {
                for (field, _) in COMPONENT_FIELDS {
                    let key = format!("vehicle.{}.{field}", c.name);
                    let prov = p.provenance.get(&key).map(String::as_str).unwrap_or("");
                    assert!(
                        ["thesis", "datasheet", "assumed"]
                            .iter()
                            .any(|w| prov.starts_with(w)),
                        "{}: {key} has provenance {prov:?}",
                        p.source
                    );
                }
            }
        }
        // The lost keel of the notional vehicle is said to be assumed, the tanks' masses
        // and buoyancies the thesis' (Table 3).
        let p = Params::notional().unwrap();
        assert!(p.provenance["vehicle.keel.mass"].starts_with("assumed"));
        assert!(p.provenance["vehicle.tank_fore.buoyancy"].contains("Table 3"));
    }

    #[test]
    fn a_component_provenance_is_optional_and_must_be_a_string() {
        // The keel's line with its provenance replaced by `with`.
        let keel = |with: &str| {
            let from = "provenance = \"assumed: Table 3's sixth point mass is lost;";
            let at = NOTIONAL_VEHICLE_TOML.find(from).unwrap();
            let end = at + NOTIONAL_VEHICLE_TOML[at..].find(" },").unwrap();
            format!(
                "{}{with}{}",
                &NOTIONAL_VEHICLE_TOML[..at],
                &NOTIONAL_VEHICLE_TOML[end..]
            )
        };
        // Without it the line loads, its values without provenance.
        let p = load(&keel("tank_free = 1").replace(", tank_free = 1", "")).unwrap();
        assert!(!p.provenance.contains_key("vehicle.keel.x"));
        assert!(p.provenance.contains_key("vehicle.electronics.x"));
        // A number where the text belongs is refused, naming the key.
        let e = load(&keel("provenance = 3")).unwrap_err();
        assert!(
            matches!(&e, ParamError::Form { key, .. } if key == "vehicle.keel.provenance"),
            "{e}"
        );
    }
}
