//! # vbs-telemetry
//!
//! The MCAP log of docs/interfaces.md §7 in one place: topic names, the JSON schemas and message
//! types, a [`LogWriter`] and a reader ([`read_log`]). The bridge's recordings, `vbs simulate
//! --out run.mcap` and the fit all go through it, so a simulated run and a pool run are read
//! by the same tools. No physics here.
//!
//! Schema encoding `jsonschema`, message encoding `json`; `log_time` is the host's receive (or
//! send) time in ns since the Unix epoch; `publish_time` the vehicle's `time_boot_ms` in ns
//! where the message has it. Raw MAVLink frames go to `/mavlink/raw` (received) and
//! `/mavlink/raw_tx` (sent), schema id 0, message encoding `mavlink`.
//!
//! The reader takes logs from any MCAP writer, chunks uncompressed, zstd or lz4; it tells a
//! file cut short (fitted on what it holds) from a damaged one (an error naming the chunk):
//! see [`read_log`]. The writer writes uncompressed chunks unless asked otherwise
//! ([`Compression`]).
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod output_map;
mod reader;
mod topics;
mod writer;

pub use reader::{Log, ReadError, Record, read_log};
pub use topics::{Actuators, Attitude, Command, Depth, Event, Level, Pump, RAW_RX, RAW_TX, Topic};
pub use writer::{Compression, FileMetadata, LogWriter, WriteError};

/// Metadata key (of the `vbs` record): the parameter set as used, as a parameter file (TOML).
pub const META_PARAMS_TOML: &str = "params_toml";
/// Metadata key: the scenario as run, as a scenario file (TOML), for a simulated log.
pub const META_SCENARIO_TOML: &str = "scenario_toml";
/// Metadata key: the run's initial state, [`InitialState`] as JSON.
pub const META_INITIAL_STATE: &str = "initial_state";

/// How a logged run started (known for a simulated one; a recorder cannot know a vehicle's
/// fills).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct InitialState {
    /// Depth of the CB [m].
    pub depth_m: f64,
    /// Pitch [rad].
    pub pitch_rad: f64,
    /// Fore tank fill fraction [1].
    pub fill_fore: f64,
    /// Aft tank fill fraction [1].
    pub fill_aft: f64,
    /// At rest floating at the surface (the floating equilibrium of those fills).
    pub floating: bool,
}

impl InitialState {
    /// As the metadata value.
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).unwrap_or_default()
    }

    /// From the metadata value.
    pub fn from_json(text: &str) -> Option<Self> {
        serde_json::from_str(text).ok()
    }
}

/// A vehicle time (`time_boot_ms`, `time_usec`) that goes back by more than this [s] is a
/// reboot of the vehicle: the recorder starts a new segment of its log there (an event, and
/// publish times continued from the segment before), and the fit splits a log there.
pub const REBOOT_BACK_S: f64 = 1.0;

/// The name of the file metadata record.
pub const METADATA_NAME: &str = "vbs";
