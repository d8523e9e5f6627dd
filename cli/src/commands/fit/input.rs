//! What `vbs fit` reads before any work: the logs, the parameter set, how each run started,
//! the options — every value checked, each refusal naming it.

use crate::cli::FitArgs;
use crate::commands::load_params;
use crate::error::CliError;
use std::path::{Path, PathBuf};
use vbs_fit::{Channels, InitialFill, LogData, RunOptions, extract};
use vbs_model::params::{DEMO_PLATFORM_TOML, NOTIONAL_VEHICLE_TOML, Params};
use vbs_telemetry::{InitialState, Log};

/// A log read and made ready: its path, what the fit needs of it, how its run is fitted and
/// what its metadata said of how it was made.
pub(super) struct Loaded {
    pub path: PathBuf,
    pub data: LogData,
    pub options: RunOptions,
    pub from_log: Vec<&'static str>,
}

impl Loaded {
    /// The run's name in messages and provenance: the log's path as given.
    pub fn label(&self) -> String {
        self.path.display().to_string()
    }
}

/// Read a log (its bytes, then its records).
pub(super) fn read(path: &Path) -> Result<Log, CliError> {
    let bytes = std::fs::read(path)
        .map_err(|e| CliError::BadInput(format!("{}: cannot read it: {e}", path.display())))?;
    vbs_telemetry::read_log(&bytes).map_err(|e| {
        CliError::BadInput(format!("{}: not a readable MCAP log: {e}", path.display()))
    })
}

/// The parameter set: `--params` if given, else the set as used that the log's metadata
/// carries (`vbs simulate` and the recorder write it), else the set it names (a file that
/// exists here, or a built-in set), else the notional vehicle. The second: whether the log's
/// own set was used.
pub(super) fn params_for(
    args: &FitArgs,
    path: &Path,
    log: &Log,
) -> Result<(Params, bool), CliError> {
    if args.p.params.is_some() {
        return Ok((load_params(&args.p)?, false));
    }
    let meta = log.file_metadata().unwrap_or_default();
    let named = &meta.params;
    if let Some(text) = &meta.params_toml {
        let source = format!("the log's metadata (the set as used: {named})");
        let p = Params::parse_with_overrides(text, &source, &args.p.set).map_err(|e| {
            CliError::BadInput(format!(
                "{}: its metadata's parameter set is not valid ({e}); give --params",
                path.display()
            ))
        })?;
        return Ok((p, true));
    }
    // "data/x.toml with --set a=b": the file is the part before the overrides.
    let file = meta.params_source().to_string();
    if !file.is_empty() && Path::new(&file).is_file() {
        let text = std::fs::read_to_string(&file).map_err(|e| {
            CliError::BadInput(format!(
                "{file} (named by the log's metadata): cannot read it: {e}"
            ))
        })?;
        return Ok((
            Params::parse_with_overrides(&text, &file, &args.p.set)?,
            false,
        ));
    }
    let (text, source) = if named.contains("demo_platform") {
        (
            DEMO_PLATFORM_TOML,
            "built-in demo platform (data/demo_platform.toml), as the log names it",
        )
    } else {
        (
            NOTIONAL_VEHICLE_TOML,
            "built-in notional vehicle (data/notional_vehicle.toml)",
        )
    };
    Ok((
        Params::parse_with_overrides(text, source, &args.p.set)?,
        false,
    ))
}

/// How the log's metadata says the run started, if it does.
fn logged_initial_state(log: &Log) -> Option<InitialState> {
    log.file_metadata()?.initial_state
}

fn initial_fill(text: &str) -> Result<InitialFill, CliError> {
    let bad = |why: &str| {
        CliError::BadInput(format!(
            "--initial-fill {text}: {why} (allowed: params, neutral, a fill H in [0, 1) for both tanks, or HF,HA)"
        ))
    };
    match text {
        "params" => Ok(InitialFill::Params),
        "neutral" => Ok(InitialFill::Neutral),
        _ => {
            let v: Vec<f64> = text
                .split(',')
                .map(|x| x.trim().parse::<f64>())
                .collect::<Result<_, _>>()
                .map_err(|_| bad("not a number"))?;
            if v.iter().any(|h| !(0.0..1.0).contains(h)) {
                return Err(bad("a fill is outside [0, 1)"));
            }
            match v.as_slice() {
                [h] => Ok(InitialFill::Fixed([*h, *h])),
                [f, a] => Ok(InitialFill::Fixed([*f, *a])),
                _ => Err(bad("one or two fills")),
            }
        }
    }
}

fn sigma(name: &str, v: Option<f64>) -> Result<Option<f64>, CliError> {
    match v {
        Some(s) if !(s.is_finite() && s > 0.0) => Err(CliError::BadInput(format!(
            "--{name} {s}: a noise level must be a positive number"
        ))),
        other => Ok(other),
    }
}

/// The noise levels given on the command line.
pub(super) fn sigmas(args: &FitArgs) -> Result<Channels<Option<f64>>, CliError> {
    Ok(Channels::new(
        sigma("sigma-depth", args.sigma_depth)?,
        sigma("sigma-pitch", args.sigma_pitch)?,
        sigma("sigma-current", args.sigma_current)?,
    ))
}

/// The log `path` (already read: `log`) made ready for the fit with `params`: its data, its
/// run's options from the command line and its metadata (`params_from_log`: the set is the
/// log's own).
pub(super) fn load(
    args: &FitArgs,
    path: &Path,
    log: &Log,
    params: &Params,
    params_from_log: bool,
) -> Result<Loaded, CliError> {
    let logged = logged_initial_state(log);
    let explicit_fill = args.initial_fill.as_deref().map(initial_fill).transpose()?;
    let (fill, fill_from_log) = match (explicit_fill, logged) {
        (Some(f), _) => (f, false),
        (None, Some(s)) => (InitialFill::Fixed([s.fill_fore, s.fill_aft]), true),
        (None, None) => (InitialFill::Held, false),
    };
    let floating = match args.start.as_str() {
        "float" => Some(true),
        "rest" => Some(false),
        _ => logged.map(|s| s.floating),
    };
    let mut from_log: Vec<&'static str> = Vec::new();
    if params_from_log {
        from_log.push("params");
    }
    if fill_from_log {
        from_log.push("initial_fill");
    }
    if logged.is_some() && args.start == "auto" {
        from_log.push("start");
    }
    let data =
        extract(log, params).map_err(|e| CliError::BadInput(format!("{}: {e}", path.display())))?;
    let options = RunOptions {
        sigma: sigmas(args)?,
        start: None,
        initial_fill: fill,
        floating,
        // The fills are searched only where nothing said what they were.
        search_fills: explicit_fill.is_none() && !fill_from_log,
        fit_fills: None,
    };
    Ok(Loaded {
        path: path.to_path_buf(),
        data,
        options,
        from_log,
    })
}
