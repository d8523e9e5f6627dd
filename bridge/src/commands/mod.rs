//! One module per command: each builds a validated configuration from its arguments before it
//! opens anything, then runs it. What they share: the outcome type (mapped to exit codes in
//! `main` only), the parameter set, the number checks, the signal flag.

pub mod completions;
pub mod hold;
pub mod record;
pub mod replay;
pub mod sim_vehicle;
pub mod sitl_physics;

use crate::cli::VehicleArgs;
use std::path::Path;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use vbs_bridge::signing::SigningKey;
use vbs_bridge::sim_vehicle::{InitialFill, Noise};
use vbs_model::params::{BuiltIn, Params};
use vbs_model::scenario::InitialDepth;

/// An outcome that is not success.
#[derive(Debug)]
pub enum Failure {
    /// Bad usage or input (exit 2): nothing was done.
    Usage(String),
    /// The work failed (exit 1).
    Work(String),
}

/// A bad usage or input.
pub fn usage(e: impl ToString) -> Failure {
    Failure::Usage(e.to_string())
}

/// A failure of the work.
pub fn work(e: impl ToString) -> Failure {
    Failure::Work(e.to_string())
}

/// The parameter set, its description for the log's metadata, and its text.
pub struct LoadedParams {
    /// The set, `--set`s applied, validated.
    pub params: Params,
    /// `SOURCE` or `SOURCE with --set K=V --set …`.
    pub described: String,
    /// The file's text (or the built-in set's).
    pub text: String,
}

/// The parameter set of `--params` (default: the built-in demo platform) and `--set`s.
pub fn load_params(path: Option<&Path>, sets: &[String]) -> Result<LoadedParams, Failure> {
    let (params, text) = Params::load(path, BuiltIn::DemoPlatform, sets, |p| {
        std::fs::read_to_string(p)
    })
    .map_err(usage)?;
    let described = if sets.is_empty() {
        params.source.clone()
    } else {
        format!("{} with --set {}", params.source, sets.join(" --set "))
    };
    Ok(LoadedParams {
        params,
        described,
        text,
    })
}

/// `ok` and finite, else "NAME V: out of range (allowed: …)".
pub fn check(name: &str, v: f64, allowed: &str, ok: bool) -> Result<(), Failure> {
    if v.is_finite() && ok {
        Ok(())
    } else {
        Err(usage(format!(
            "{name} {v}: out of range (allowed: {allowed})"
        )))
    }
}

/// A `--speed` factor: (0, 1000].
pub fn check_speed(speed: f64, allowed: &str) -> Result<(), Failure> {
    check("--speed", speed, allowed, speed > 0.0 && speed <= 1000.0)
}

/// The signing key of `--signing-key`, read.
pub fn signing_key(path: Option<&Path>) -> Result<Option<SigningKey>, Failure> {
    path.map(|p| SigningKey::from_file(p).map_err(usage))
        .transpose()
}

/// A flag raised by SIGINT, SIGTERM or SIGHUP.
pub fn stop_flag() -> Result<Arc<AtomicBool>, Failure> {
    let stop = Arc::new(AtomicBool::new(false));
    for sig in [
        signal_hook::consts::SIGINT,
        signal_hook::consts::SIGTERM,
        signal_hook::consts::SIGHUP,
    ] {
        signal_hook::flag::register(sig, Arc::clone(&stop))
            .map_err(|e| work(format!("cannot install the signal handler: {e}")))?;
    }
    Ok(stop)
}

/// The vehicle of the virtual prototype and of the SITL physics, checked: its parameters, its
/// start (floating, or at rest with its CB at a depth) and fills, its noise.
pub struct VehicleSetup {
    /// The parameter set.
    pub params: LoadedParams,
    /// Start floating at the surface.
    pub floating: bool,
    /// The CB's depth at the start, unless floating [m].
    pub initial_depth: f64,
    /// The fills at the start.
    pub initial_fill: InitialFill,
    /// Sensor noise.
    pub noise: Noise,
    /// Its seed.
    pub seed: u64,
    /// The pool's depth, where its floor is (`--pool-depth`; none: the params' floor or the
    /// virtual prototype's default) [m].
    pub pool_depth: Option<f64>,
}

impl VehicleSetup {
    /// Every vehicle option checked (`--noise`, `--initial-depth` by the rule of
    /// `vbs_model::scenario::check_initial_depth`, `--initial-fill`, the parameter set).
    pub fn from_args(a: &VehicleArgs) -> Result<Self, Failure> {
        check("--noise", a.noise, "a scale ≥ 0", a.noise >= 0.0)?;
        if let Some(d) = a.pool_depth {
            check("--pool-depth", d, "a depth of its floor in m, > 0", d > 0.0)?;
        }
        let depth: InitialDepth = a.initial_depth.parse().map_err(|_| {
            usage(format!(
                "--initial-depth {}: neither `float` nor a number (allowed: float, or the depth of the centre of buoyancy in m, from the vehicle's length above the water to 1000 m)",
                a.initial_depth
            ))
        })?;
        let floating = depth == InitialDepth::Float;
        let initial_fill = match &a.initial_fill {
            Some(s) => InitialFill::parse(s).map_err(usage)?,
            None if floating => InitialFill::FromParams,
            None => InitialFill::Neutral,
        };
        let params = load_params(a.params.as_deref(), &a.sets)?;
        let initial_depth = match depth {
            InitialDepth::Float => 0.0,
            InitialDepth::At(z) => {
                vbs_model::scenario::check_initial_depth(&params.params, z)
                    .map_err(|e| usage(format!("--initial-depth {e}")))?;
                z
            }
        };
        Ok(Self {
            params,
            floating,
            initial_depth,
            initial_fill,
            noise: Noise::scaled(a.noise),
            seed: a.seed,
            pool_depth: a.pool_depth,
        })
    }
}
