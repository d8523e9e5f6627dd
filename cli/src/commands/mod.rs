//! One module per command.

pub mod analyze;
pub mod figures;
pub mod fit;
pub mod params;
pub mod simulate;
pub mod sweep;

use crate::cli::ParamsSel;
use crate::error::CliError;
use crate::out::outln;
use vbs_model::params::{BuiltIn, Params};

/// The parameter set a command runs on: the file given (or the built-in notional vehicle),
/// with the `--set` overrides applied, validated.
pub fn load_params(sel: &ParamsSel) -> Result<Params, CliError> {
    let (params, _) = Params::load(
        sel.params.as_deref(),
        BuiltIn::NotionalVehicle,
        &sel.set,
        |p| std::fs::read_to_string(p),
    )?;
    Ok(params)
}

/// Print a result: pretty JSON with `--json`, else one `name = value` line per field.
pub fn print_result<T: serde::Serialize>(value: &T, json: bool) -> Result<(), CliError> {
    let v = serde_json::to_value(value)
        .map_err(|e| CliError::Failed(format!("cannot encode the result: {e}")))?;
    if json {
        let text = serde_json::to_string_pretty(&v)
            .map_err(|e| CliError::Failed(format!("cannot encode the result: {e}")))?;
        outln!("{text}")?;
    } else if let serde_json::Value::Object(map) = v {
        for (k, v) in map {
            match v {
                serde_json::Value::Object(_) | serde_json::Value::Array(_) => {}
                other => outln!("{k} = {other}")?,
            }
        }
    }
    Ok(())
}

/// `--plot PATH` could not be drawn: a bad name is the user's (exit 2), the rest the work's.
pub fn plot_error(path: &std::path::Path, e: vbs_figures::plot::PlotError) -> CliError {
    use vbs_figures::plot::PlotError;
    match e {
        PlotError::Extension { .. } | PlotError::Io { .. } => {
            CliError::BadInput(format!("--plot {}: {e}", path.display()))
        }
        other => CliError::Failed(format!("--plot {}: {other}", path.display())),
    }
}
