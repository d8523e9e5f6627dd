//! # vbs-bridge
//!
//! The serial MAVLink link to the pool prototype, recorded to the MCAP log of
//! docs/interfaces.md §7, and the virtual prototype behind a pseudo-terminal (§5.2).
//!
//! - [`cli`]: the command line's clap types (the binary parses them; `cargo xtask man`).
//! - [`frame`]: finding MAVLink 1/2 frames in a byte stream (resync on garbage, CRC errors
//!   counted, every byte kept), encoding outgoing frames.
//! - [`signing`]: MAVLink 2 signing keys, signing and verification.
//! - [`ardupilot`]: ArduPilot's servo functions (which DO_SET_SERVO may drive, their names).
//! - [`background`]: a file written by a thread of its own (the log, so a slow disk does not
//!   stop the recorder's loop).
//! - [`decode`]: messages → telemetry topics; the output map's physical meaning.
//! - [`params_text`]: the parameter set as used (the file and its `--set`s), as TOML for the
//!   log's metadata.
//! - [`plan`]: timed command plans and their execution (resend until acked).
//! - [`record`]: the recorder's core (no I/O) and the session loop over any `Read + Write`
//!   link, with reopening; what drives the vehicle meanwhile: a plan, or the depth and pitch
//!   hold's controller (`vbs-bridge hold`).
//! - [`port`]: serial ports and pseudo-terminal pairs.
//! - [`sim_vehicle`]: the virtual prototype on the model's `Stepper`.
//! - [`sitl`]: the model as ArduPilot SITL's physics (its JSON interface), and the pump's
//!   current as a MAVLink component of the vehicle.
//!
//! No physics here beyond reading the model's state: the equations are `vbs-model`'s.
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod ardupilot;
pub mod background;
pub mod cli;
pub mod decode;
pub mod frame;
pub mod live;
pub mod params_text;
pub mod plan;
pub mod port;
pub mod record;
pub mod signing;
pub mod sim_vehicle;
pub mod sitl;

/// The version recorded in each log's metadata.
pub const VERSION: &str = concat!("vbs-bridge ", env!("CARGO_PKG_VERSION"));
