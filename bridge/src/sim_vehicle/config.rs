//! What the virtual vehicle is: its parameters, start, noise and signing; its errors and
//! counters.

use crate::signing::SigningKey;
use vbs_model::params::Params;

/// GCS failsafe timeout [s of vehicle time].
pub const FAILSAFE_TIMEOUT_S: f64 = 3.0;

/// The pool's depth where the parameters give no floor [m]: the thesis' pool, 11 ft deep
/// (thesis §8; the demo platform's `environment.floor_depth`).
pub const DEFAULT_POOL_DEPTH_M: f64 = 3.35;

/// Sensor noise (standard deviations), at `--noise 1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Noise {
    /// External pressure sensor [Pa] (a Bar30-class sensor: 0.2 mbar, 2 mm of water).
    pub pressure_pa: f64,
    /// Roll, pitch, yaw [rad] (0.1°).
    pub angle_rad: f64,
    /// Angular rates [rad/s].
    pub rate_rad_s: f64,
    /// Pump current [A].
    pub current_a: f64,
}

impl Noise {
    /// The default noise scaled by `k` (0: none).
    pub fn scaled(k: f64) -> Self {
        Self {
            pressure_pa: 20.0 * k,
            angle_rad: 0.1f64.to_radians() * k,
            rate_rad_s: 0.005 * k,
            current_a: 0.01 * k,
        }
    }
}

/// The initial fills.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InitialFill {
    /// Equal fills at which the vehicle is neutral (W = B).
    Neutral,
    /// Both tanks at the parameters' `actuator.initial_fill`.
    FromParams,
    /// Both tanks at this fill.
    Both(f64),
    /// Fore and aft fills.
    Each(f64, f64),
}

impl InitialFill {
    /// Parse `neutral`, `H` or `HF,HA` (fills in [0, 1]).
    pub fn parse(s: &str) -> Result<Self, String> {
        let bad = |why: &str| {
            format!("--initial-fill {s}: {why} (allowed: neutral, a fill H in 0-1, or HF,HA)")
        };
        let fill = |x: &str| -> Result<f64, String> {
            let v: f64 = x.trim().parse().map_err(|_| bad("not a number"))?;
            if (0.0..=1.0).contains(&v) {
                Ok(v)
            } else {
                Err(bad("a fill outside 0-1"))
            }
        };
        if s.trim() == "neutral" {
            return Ok(Self::Neutral);
        }
        match s.split_once(',') {
            Some((a, b)) => Ok(Self::Each(fill(a)?, fill(b)?)),
            None => Ok(Self::Both(fill(s)?)),
        }
    }
}

/// What the virtual vehicle is.
#[derive(Debug, Clone)]
pub struct SimConfig {
    /// Its parameters.
    pub params: Params,
    /// Noise seed.
    pub seed: u64,
    /// Noise.
    pub noise: Noise,
    /// Initial depth of the CB [m] (unless `floating`).
    pub initial_depth: f64,
    /// Start at rest floating at the surface (the floating equilibrium of the initial fills):
    /// overrides `initial_depth`, as a pool session starts.
    pub floating: bool,
    /// Initial fills.
    pub initial_fill: InitialFill,
    /// The pool's depth, where its floor is [m] (`--pool-depth`): the model's
    /// `environment.floor_depth` for this run (docs/model.md §7.9).
    pub pool_depth: f64,
    /// Signing key: sign telemetry, obey only signed and verified frames.
    pub signing: Option<SigningKey>,
    /// GCS failsafe timeout [s of vehicle time].
    pub failsafe_timeout_s: f64,
    /// ArduSub's `SERVOn_FUNCTION` of each output (servo, function).
    pub servo_functions: Vec<(u32, u16)>,
    /// The battery's capacity [mAh] (0: unknown), full at boot.
    pub battery_capacity_mah: f32,
    /// ArduSub parameters set at boot (`--param NAME=VALUE`), after the above.
    pub ardupilot_params: Vec<(String, f32)>,
    /// A slow loss of buoyancy (`--leak`, to test the live model's divergence warning): the
    /// vehicle grows heavier by this much each second of vehicle time, applied as an external
    /// force (docs/model.md §7.8) in steps of [`LEAK_STEP_S`] [N/s; 0: none].
    pub leak_n_per_s: f64,
}

/// The step of the leak's force [s of vehicle time].
pub const LEAK_STEP_S: f64 = 0.1;

impl SimConfig {
    /// The defaults for `params`: 1 m deep, neutral fills, seed 0, the default noise, the
    /// pool as deep as the params' floor or else [`DEFAULT_POOL_DEPTH_M`] (the command's
    /// default is a floating start: `floating`, fills from the params).
    pub fn new(params: Params) -> Self {
        let pool_depth = params
            .environment
            .floor_depth
            .unwrap_or(DEFAULT_POOL_DEPTH_M);
        Self {
            pool_depth,
            params,
            seed: 0,
            noise: Noise::scaled(1.0),
            initial_depth: 1.0,
            floating: false,
            initial_fill: InitialFill::Neutral,
            signing: None,
            leak_n_per_s: 0.0,
            failsafe_timeout_s: FAILSAFE_TIMEOUT_S,
            servo_functions: super::params::SERVO_FUNCTIONS.to_vec(),
            battery_capacity_mah: super::params::BATTERY_CAPACITY_MAH,
            ardupilot_params: Vec::new(),
        }
    }
}

/// Why the virtual vehicle stops.
#[derive(Debug, thiserror::Error)]
pub enum SimVehicleError {
    /// The parameter set does not make a vehicle.
    #[error("the parameters do not make a vehicle: {0}")]
    Vehicle(String),
    /// An initial fill out of range.
    #[error("{0}")]
    Fill(String),
    /// A floating start asked for where the vehicle does not float.
    #[error(
        "--initial-depth float at fills {fore:.4} fore, {aft:.4} aft: {error} (allowed: fills at which it is light, e.g. --initial-fill 0.4, or a depth, --initial-depth 1.0)"
    )]
    NoFloat {
        /// Fore fill.
        fore: f64,
        /// Aft fill.
        aft: f64,
        /// The model's reason (it names W − B).
        error: vbs_model::vehicle::FloatError,
    },
    /// The model failed.
    #[error("the model failed at t = {t:.3} s: {message}")]
    Model {
        /// Vehicle time.
        t: f64,
        /// The model's error.
        message: String,
    },
    /// The port failed.
    #[error("{0}")]
    Port(String),
    /// A parameter set at boot is not one, or not settable, or out of range.
    #[error("{0}")]
    Param(String),
    /// The pool is not one the vehicle can start in.
    #[error("{0}")]
    Pool(String),
}

/// Counters of the virtual vehicle.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct SimStats {
    /// Frames sent.
    pub sent: u64,
    /// DO_SET_SERVO commands accepted.
    pub accepted: u64,
    /// Commands refused (bad servo or pulse width, failsafe, unsupported).
    pub refused: u64,
    /// Frames ignored for want of a good signature.
    pub ignored_unsigned: u64,
    /// GCS heartbeats received.
    pub gcs_heartbeats: u64,
    /// Times the failsafe triggered.
    pub failsafes: u64,
    /// PARAM_SETs that changed a parameter.
    pub params_set: u64,
    /// PARAM_SETs refused (a read-only parameter, a value out of range).
    pub params_refused: u64,
    /// MAVFTP requests answered with a NAK.
    pub ftp_naks: u64,
    /// Times the hull touched down on the pool's floor.
    pub floor_contacts: u64,
}
