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

mod metadata;
pub mod output_map;
mod reader;
mod topics;
mod writer;

pub use metadata::{FileMetadata, InitialState};
pub use reader::{Log, ReadError, Record, read_log};
pub use topics::{
    Actuators, Attitude, Command, Control, Depth, Event, Level, ModelAttitude, ModelDepth,
    ModelPump, Pump, RAW_RX, RAW_TX, Residual, Sent, Setpoint, Signal, Topic,
};
pub use writer::{Compression, Extra, LogWriter, Tap, WriteError};

/// A vehicle time (`time_boot_ms`, `time_usec`) that goes back by more than this [s] is a
/// reboot of the vehicle: the recorder starts a new segment of its log there (an event, and
/// publish times continued from the segment before), and the fit splits a log there.
pub const REBOOT_BACK_S: f64 = 1.0;

/// The name of the file metadata record.
pub const METADATA_NAME: &str = "vbs";
