//! The parameter set as the recorder used it, as parameter-file TOML for the log's metadata:
//! the file's text as it is when nothing was changed on the command line, else its table
//! with every `--set` applied (the value replaced, its provenance "set on the command line").
//! Read back with `Params::parse`, it gives the set the recorder ran with.

use vbs_model::params::key_spec;

/// Why the text cannot be written (the file and the overrides were checked when the set was
/// loaded, so this is not expected).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("the parameters as used cannot be written: {0}")]
pub struct TextError(String);

/// The provenance an override gets.
pub const SET_ON_COMMAND_LINE: &str = "set on the command line";

/// `text` (a parameter file) with the overrides `sets` (`section.key=value`,
/// `vehicle.COMPONENT.FIELD=value`, `actuator.topology=name`) applied, in order.
pub fn as_used(text: &str, sets: &[String]) -> Result<String, TextError> {
    if sets.is_empty() {
        return Ok(text.to_string());
    }
    let bad = |m: String| TextError(m);
    let mut doc: toml::Table = text.parse().map_err(|e| bad(format!("{e}")))?;
    for set in sets {
        let (key, value) = set
            .split_once('=')
            .ok_or_else(|| bad(format!("{set}: not KEY=VALUE")))?;
        let (key, value) = (key.trim(), value.trim());
        let parts: Vec<&str> = key.split('.').collect();
        match parts.as_slice() {
            ["actuator", "topology"] => {
                let t = section(&mut doc, "actuator")?;
                t.insert("topology".into(), toml::Value::String(value.into()));
            }
            ["vehicle", name, field] => {
                let v: f64 = value
                    .parse()
                    .map_err(|_| bad(format!("{set}: not a number")))?;
                let list = section(&mut doc, "vehicle")?
                    .get_mut("component")
                    .and_then(toml::Value::as_array_mut)
                    .ok_or_else(|| bad(format!("{set}: the file has no [vehicle] components")))?;
                let c = list
                    .iter_mut()
                    .filter_map(toml::Value::as_table_mut)
                    .find(|c| c.get("name").and_then(toml::Value::as_str) == Some(name))
                    .ok_or_else(|| bad(format!("{set}: no component {name}")))?;
                c.insert((*field).into(), toml::Value::Float(v));
            }
            [sec, k] => {
                let v: f64 = value
                    .parse()
                    .map_err(|_| bad(format!("{set}: not a number")))?;
                let unit = key_spec(key).map_or("", |s| s.unit);
                let t = section(&mut doc, sec)?;
                let entry = match t.get(*k).and_then(toml::Value::as_array) {
                    Some(a) if a.len() >= 2 => {
                        let mut a = a.clone();
                        a[0] = toml::Value::Float(v);
                        if a.len() >= 3 {
                            a[2] = toml::Value::String(SET_ON_COMMAND_LINE.into());
                        } else {
                            a.push(toml::Value::String(SET_ON_COMMAND_LINE.into()));
                        }
                        a
                    }
                    _ => vec![
                        toml::Value::Float(v),
                        toml::Value::String(unit.into()),
                        toml::Value::String(SET_ON_COMMAND_LINE.into()),
                    ],
                };
                t.insert((*k).into(), toml::Value::Array(entry));
            }
            _ => {
                return Err(bad(format!(
                    "{set}: not section.key or vehicle.COMPONENT.FIELD"
                )));
            }
        }
    }
    toml::to_string(&doc).map_err(|e| bad(e.to_string()))
}

fn section<'a>(doc: &'a mut toml::Table, name: &str) -> Result<&'a mut toml::Table, TextError> {
    doc.entry(name.to_string())
        .or_insert_with(|| toml::Value::Table(toml::Table::new()))
        .as_table_mut()
        .ok_or_else(|| TextError(format!("[{name}] is not a table")))
}

#[cfg(test)]
mod tests {
    use super::*;
    use vbs_model::params::{DEMO_PLATFORM_TOML, Params};

    #[test]
    fn the_text_read_back_is_the_set_the_recorder_ran_with() {
        let sets: Vec<String> = include_str!("../../data/virtual_pool_vehicle.sets")
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty() && !l.starts_with('#'))
            .map(String::from)
            .chain(["actuator.supply_voltage=12.6".to_string()])
            .collect();
        let want = Params::parse_with_overrides(DEMO_PLATFORM_TOML, "demo", &sets).unwrap();
        let text = as_used(DEMO_PLATFORM_TOML, &sets).unwrap();
        let got = Params::parse(&text, "metadata").unwrap();
        for key in want.keys() {
            assert_eq!(got.get(&key).unwrap(), want.get(&key).unwrap(), "{key}");
        }
        assert_eq!(got.actuator.topology, want.actuator.topology);
        assert!(text.contains(SET_ON_COMMAND_LINE));
        // Nothing set: the file's text itself, comments and all.
        assert_eq!(
            as_used(DEMO_PLATFORM_TOML, &[]).unwrap(),
            DEMO_PLATFORM_TOML
        );
        let t = as_used(
            DEMO_PLATFORM_TOML,
            &["actuator.topology=pump_per_tank".into()],
        )
        .unwrap();
        assert_eq!(
            Params::parse(&t, "m").unwrap().actuator.topology.name(),
            "pump_per_tank"
        );
    }
}
