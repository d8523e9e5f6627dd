//! The recorder: bytes from the vehicle in, the MCAP log of docs/interfaces.md §7 and the frames to
//! send out. [`Recorder`] is the core and does no I/O of its own (time is given to it, bytes
//! are given to it, what it wants sent is taken from it), so it is tested over in-memory
//! streams; [`run_session`] drives it over any [`Connector`] of `Read + Write` links (a serial
//! port, a pty, an in-memory script), reopening a lost link with backoff.

mod clock;
mod core;
mod counters;
mod driver;
mod fresh;
mod health;
mod hold_adapter;
mod plan_adapter;
mod rates;
mod session;
mod setup;

pub use clock::{Reboot, TopicClocks, VehicleClock};
pub use core::Recorder;
pub use counters::{Counters, Counts, Status, Timing};
pub use driver::Driver;
pub use fresh::{Decision, Freshness};
pub use health::{HealthEvent, LinkHealth};
pub use hold_adapter::{HoldAdapter, HoldConfig, HoldOutcome, StopKind, WIND_DOWN_MAX_S};
pub use plan_adapter::{PlanAction, PlanAdapter, StartClock};
pub use rates::{Achieved, RateMeter};
pub use session::{Clock, Connector, HostClock, SessionOptions, run_session};
pub use setup::{Answer, DEFAULT_RATES, LinkSetup, PumpWatch, RateRequest, Telemetry};

use crate::decode::{LinkModel, PUMP_BATTERY_ID};
use crate::plan::{CommandFailure, Plan};
use crate::signing::SigningKey;
use serde::Serialize;
use vbs_telemetry::{Compression, Level, WriteError};

/// Our system id (a ground station's, as QGroundControl and MAVProxy use).
pub const GCS_SYSTEM_ID: u8 = 255;
/// Our component id (MAV_COMP_ID_MISSIONPLANNER).
pub const GCS_COMPONENT_ID: u8 = 190;

/// Why recording failed (the link's troubles are not failures: they are recorded).
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The log could not be written (disk full, file removed, …).
    #[error("{0}")]
    Log(#[from] WriteError),
    /// The hold's controller cannot be designed.
    #[error("the hold's controller: {0}")]
    Hold(String),
}

/// How the recorder behaves.
#[derive(Debug, Clone)]
pub struct RecorderConfig {
    /// The vehicle's output map and physical constants.
    pub model: LinkModel,
    /// The signing key, if any.
    pub signing: Option<SigningKey>,
    /// The command plan, if any.
    pub plan: Option<Plan>,
    /// The hold, if any (in place of a plan).
    pub hold: Option<HoldConfig>,
    /// GCS heartbeat interval [s] (1 Hz per docs/interfaces.md §6).
    pub heartbeat_interval_s: f64,
    /// Interval between flushes of the log to disk [s] (at most 1).
    pub flush_interval_s: f64,
    /// No frame for this long: the link is lost [s].
    pub link_timeout_s: f64,
    /// CRC-error and bad-signature counts go to `/vbs/event` at most this often [s].
    pub report_interval_s: f64,
    /// How many times faster than real time the vehicle's clock runs (1 for the pool
    /// prototype; a virtual prototype's `--speed`): the plan runs on the vehicle's clock.
    pub vehicle_speed: f64,
    /// Chunk compression of the log (none by default: a kill loses nothing that reached the
    /// disk).
    pub compression: Compression,
    /// The telemetry rates to ask for when the link comes up [Hz of vehicle time; 0: leave
    /// the vehicle's].
    pub rates: Vec<(Telemetry, f64)>,
    /// The BATTERY_STATUS id that carries the pump's current.
    pub pump_battery_id: u8,
    /// Hold the decoding of what arrives after each opening until a fresh heartbeat says
    /// whether it is a stale backlog (see [`Freshness`]); off here, on in `vbs-bridge record`
    /// (a stream of a peer that sends no heartbeat is then decoded a period and a half late).
    pub discard_backlog: bool,
}

impl RecorderConfig {
    /// The defaults for a link model: 1 Hz heartbeat, flush every 0.5 s, link lost after 3 s.
    pub fn new(model: LinkModel) -> Self {
        Self {
            model,
            signing: None,
            plan: None,
            hold: None,
            heartbeat_interval_s: 1.0,
            flush_interval_s: 0.5,
            link_timeout_s: 3.0,
            report_interval_s: 5.0,
            vehicle_speed: 1.0,
            compression: Compression::None,
            rates: DEFAULT_RATES.to_vec(),
            pump_battery_id: PUMP_BATTERY_ID,
            discard_backlog: false,
        }
    }
}

/// How a recording ended.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// The last status.
    pub status: Status,
    /// Plan commands that failed (never acked, refused, never sent), each described.
    pub failures: Vec<String>,
    /// The same, typed.
    pub failed: Vec<CommandFailure>,
    /// The rates asked for and what the vehicle answered.
    pub rates: Vec<RateRequest>,
    /// The rates achieved from a second after they were asked for to the end.
    pub achieved: Option<Achieved>,
    /// Frames recorded raw only, as a stale backlog.
    pub stale_frames: u64,
    /// Frames the vehicle sent that never arrived (gaps in its sequence numbers).
    pub frames_lost: u64,
    /// Reboots, and messages kept out of the decoded topics to keep each in time order.
    pub timing: Timing,
    /// The vehicle time the recording spans: from its first message to its last [s].
    pub vehicle_span_s: Option<(f64, f64)>,
    /// How the hold ended (`vbs-bridge hold`).
    pub hold: Option<HoldOutcome>,
}

#[derive(Serialize)]
struct EventMsg<'a> {
    level: Level,
    text: &'a str,
    #[serde(skip_serializing_if = "Option::is_none")]
    signed: Option<bool>,
}

#[derive(Serialize)]
struct CommandMsg<'a> {
    output: u32,
    pwm_us: f64,
    name: &'a str,
    acked: bool,
    #[serde(skip_serializing_if = "Option::is_none")]
    copy: Option<u32>,
    #[serde(skip_serializing_if = "Option::is_none")]
    signed: Option<bool>,
}
