//! The `[scenario.NAME]` tables of a parameter file: kept as TOML, their top-level keys checked
//! here, the rest by the scenario reader (`crate::scenario`).

use super::error::ParamError;
use std::collections::BTreeMap;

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

pub(super) fn parse_scenarios(
    content: &toml::Value,
) -> Result<BTreeMap<String, toml::Table>, ParamError> {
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
    use super::super::fixtures::{edited, load, notional};
    use super::super::*;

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
}
