//! `vbs params`: the parameter set in use, every value with its unit and provenance; with
//! `--toml`, as a complete parameter file (the model's writer, annotated from the schema).

use crate::cli::ParamsArgs;
use crate::commands::load_params;
use crate::error::CliError;
use crate::out::outln;
use vbs_model::params::{COMPONENT_FIELDS, key_spec};

/// What is printed for a value whose file says nothing of where it comes from (a component
/// line without `provenance = "..."`; every `[value, unit, provenance]` entry has one).
const NO_PROVENANCE: &str = "(no provenance given in the file)";

/// Run it.
pub fn run(args: &ParamsArgs) -> Result<(), CliError> {
    let p = load_params(&args.p)?;
    if args.toml {
        // The writer ends every line, the last included.
        return crate::out::text(&p.to_toml());
    }
    let mut rows = Vec::new();
    for key in p.keys() {
        let value = p.get(&key)?;
        let unit = match key_spec(&key) {
            Some(spec) => spec.unit.to_string(),
            None => {
                let field = key.rsplit('.').next().unwrap_or("");
                COMPONENT_FIELDS
                    .iter()
                    .find(|(f, _)| *f == field)
                    .map(|(_, u)| u.to_string())
                    .unwrap_or_default()
            }
        };
        let provenance = if key == "actuator.precharge" && p.actuator.precharge_given.is_none() {
            "derived: eq. 3, safety_factor × (p_atm + rho g depth_limit)".to_string()
        } else {
            p.provenance
                .get(&key)
                .cloned()
                .unwrap_or_else(|| NO_PROVENANCE.to_string())
        };
        rows.push((key, value, unit, provenance));
    }
    if args.json {
        let map: serde_json::Map<String, serde_json::Value> = rows
            .into_iter()
            .map(|(k, v, u, pr)| (k, serde_json::json!([v, u, pr])))
            .collect();
        let text = serde_json::to_string_pretty(&map)
            .map_err(|e| CliError::Failed(format!("cannot encode: {e}")))?;
        outln!("{text}")?;
    } else {
        outln!("# {} (topology {})", p.source, p.actuator.topology.name())?;
        for (k, v, u, pr) in rows {
            outln!("{k} = {v} {u}    # {pr}")?;
        }
    }
    Ok(())
}
