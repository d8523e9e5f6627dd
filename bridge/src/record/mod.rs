//! The recorder: bytes from the vehicle in, the MCAP log of INTERFACES.md §4 and the frames to
//! send out. [`Recorder`] is the core and does no I/O of its own (time is given to it, bytes
//! are given to it, what it wants sent is taken from it), so it is tested over in-memory
//! streams; [`run_session`] drives it over any [`Connector`] of `Read + Write` links (a serial
//! port, a pty, an in-memory script), reopening a lost link with backoff.

mod counters;
mod health;
mod plan_adapter;
mod session;

pub use counters::{Counters, Counts, Status};
pub use health::{HealthEvent, LinkHealth};
pub use plan_adapter::{PlanAction, PlanAdapter};
pub use session::{Clock, Connector, HostClock, SessionOptions, run_session};

use crate::decode::{Decoded, Decoder, LinkModel};
use crate::frame::{Encoder, Frame, FrameParser, Item};
use crate::plan::{CommandFailure, Plan, PlannedCommand};
use crate::signing::{Check, Signer, SigningKey};
use mavlink::dialects::ardupilotmega::{
    COMMAND_LONG_DATA, HEARTBEAT_DATA, MavAutopilot, MavCmd, MavMessage, MavModeFlag, MavState,
    MavType,
};
use serde::Serialize;
use std::io::{Seek, Write};
use vbs_telemetry::{Compression, FileMetadata, Level, LogWriter, Topic, WriteError};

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
    /// GCS heartbeat interval [s] (1 Hz per INTERFACES.md §3).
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
}

impl RecorderConfig {
    /// The defaults for a link model: 1 Hz heartbeat, flush every 0.5 s, link lost after 3 s.
    pub fn new(model: LinkModel) -> Self {
        Self {
            model,
            signing: None,
            plan: None,
            heartbeat_interval_s: 1.0,
            flush_interval_s: 0.5,
            link_timeout_s: 3.0,
            report_interval_s: 5.0,
            vehicle_speed: 1.0,
            compression: Compression::None,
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

/// The recorder's core.
pub struct Recorder<W: Write + Seek> {
    log: LogWriter<W>,
    cfg: RecorderConfig,
    parser: FrameParser,
    decoder: Decoder,
    encoder: Encoder,
    verifier: Option<Signer>,
    plan: Option<PlanAdapter>,
    health: LinkHealth,
    counters: Counters,
    epoch_ns: u64,
    outbox: Vec<Vec<u8>>,
    next_heartbeat_s: f64,
    last_flush_s: f64,
    error: Option<WriteError>,
    actions: Vec<PlanAction>,
}

impl<W: Write + Seek> Recorder<W> {
    /// Start a recording on `w`; `epoch_ns` is the host time [ns since the Unix epoch] of
    /// recorder time 0 (every later time given is seconds since then).
    pub fn new(
        w: W,
        meta: &FileMetadata,
        cfg: RecorderConfig,
        epoch_ns: u64,
    ) -> Result<Self, RecordError> {
        let log = LogWriter::with_compression(w, meta, cfg.compression)?;
        let encoder = Encoder::new(
            GCS_SYSTEM_ID,
            GCS_COMPONENT_ID,
            cfg.signing.as_ref().map(Signer::new),
        );
        let verifier = cfg.signing.as_ref().map(Signer::new);
        let plan = cfg
            .plan
            .clone()
            .map(|p| PlanAdapter::new(p, cfg.vehicle_speed));
        let mut r = Self {
            log,
            parser: FrameParser::new(),
            decoder: Decoder::new(cfg.model.clone()),
            encoder,
            verifier,
            plan,
            health: LinkHealth::new(cfg.link_timeout_s),
            counters: Counters::default(),
            epoch_ns,
            outbox: Vec::new(),
            next_heartbeat_s: 0.0,
            last_flush_s: 0.0,
            error: None,
            actions: Vec::new(),
            cfg,
        };
        let text = format!(
            "recording started{}{}",
            if r.cfg.signing.is_some() {
                ", signing with the key given"
            } else {
                ""
            },
            r.plan
                .as_ref()
                .map(|p| format!(", plan of {} commands", p.len()))
                .unwrap_or_default()
        );
        r.event(0.0, Level::Info, &text, None);
        r.check()?;
        Ok(r)
    }

    fn ns(&self, t: f64) -> u64 {
        self.epoch_ns + (t.max(0.0) * 1e9) as u64
    }

    fn keep<T>(&mut self, r: Result<T, WriteError>) {
        if let Err(e) = r
            && self.error.is_none()
        {
            self.error = Some(e);
        }
    }

    fn check(&mut self) -> Result<(), RecordError> {
        match self.error.take() {
            Some(e) => Err(e.into()),
            None => Ok(()),
        }
    }

    fn event(&mut self, t: f64, level: Level, text: &str, signed: Option<bool>) {
        let lt = self.ns(t);
        let r = self.log.write(
            Topic::Event,
            lt,
            lt,
            &EventMsg {
                level,
                text,
                signed,
            },
        );
        self.keep(r);
    }

    /// Bytes received at `t`.
    pub fn receive(&mut self, t: f64, bytes: &[u8]) -> Result<(), RecordError> {
        let mut parser = std::mem::take(&mut self.parser);
        parser.push(bytes, |item| self.on_item(t, item));
        self.parser = parser;
        self.run_plan(t);
        self.check()
    }

    fn on_item(&mut self, t: f64, item: Item<'_>) {
        let lt = self.ns(t);
        match item {
            Item::Junk(j) => {
                let r = self.log.write_raw(true, lt, j);
                self.keep(r);
            }
            Item::Frame(f) => {
                let r = self.log.write_raw(true, lt, f.bytes);
                self.keep(r);
                self.on_frame(t, lt, &f);
            }
        }
    }

    fn on_frame(&mut self, t: f64, lt: u64, f: &Frame<'_>) {
        if f.system_id == GCS_SYSTEM_ID && f.component_id == GCS_COMPONENT_ID {
            return; // our own frames echoed back
        }
        self.counters.counts.frames += 1;
        let mut changes = Vec::new();
        self.health.on_frame(t, f, &mut changes);
        for c in &changes {
            if matches!(c, HealthEvent::FirstFrame(_))
                && let Some(p) = self.plan.as_mut()
            {
                p.start(t);
            }
            self.event(t, c.level(), c.text(), None);
        }
        let signed = match &self.verifier {
            None => None,
            Some(v) => match v.check(f.bytes, f.signed) {
                Check::Verified => {
                    self.counters.verified += 1;
                    Some(true)
                }
                Check::Unsigned => Some(false),
                Check::Bad => {
                    self.counters.bad_signatures += 1;
                    Some(false)
                }
            },
        };
        let msg = match f.decode() {
            Ok(m) => m,
            Err(_) => {
                self.counters.undecodable += 1;
                return;
            }
        };
        match self.decoder.decode(&msg) {
            Decoded::Depth(mut d) => {
                d.signed = signed;
                self.counters.counts.pressure += 1;
                self.counters.last.0 = Some(d.depth_m);
                let r = self
                    .log
                    .write(Topic::Depth, lt, d.time_boot_ms * 1_000_000, &d);
                self.keep(r);
            }
            Decoded::Attitude(mut a) => {
                a.signed = signed;
                self.counters.counts.attitude += 1;
                self.counters.last.1 = Some(a.pitch_rad);
                let r = self
                    .log
                    .write(Topic::Attitude, lt, a.time_boot_ms * 1_000_000, &a);
                self.keep(r);
            }
            Decoded::Pump(mut p, ms) => {
                p.signed = signed;
                self.counters.counts.pump += 1;
                self.counters.last.2 = Some(p.current_a);
                let pt = ms.map(|ms| ms * 1_000_000).unwrap_or(lt);
                let r = self.log.write(Topic::Pump, lt, pt, &p);
                self.keep(r);
            }
            Decoded::Actuators(mut a, us) => {
                a.signed = signed;
                self.counters.counts.servo += 1;
                let r = self.log.write(Topic::Actuators, lt, us * 1000, &a);
                self.keep(r);
            }
            Decoded::Text(level, text) => self.event(t, level, &text, signed),
            Decoded::ServoAck {
                result,
                result_param2,
            } => {
                if signed == Some(false) {
                    let text = "a COMMAND_ACK without a good signature was ignored";
                    self.event(t, Level::Warning, text, signed);
                    return;
                }
                if let Some(p) = self.plan.as_mut() {
                    let mut actions = std::mem::take(&mut self.actions);
                    p.on_ack(result as u32, result_param2, None, &mut actions);
                    self.act(t, &mut actions, signed);
                    self.actions = actions;
                }
            }
            Decoded::Heartbeat { mavtype, state } => {
                if mavtype != MavType::MAV_TYPE_GCS {
                    self.counters.counts.heartbeat += 1;
                    let id = (f.system_id, f.component_id);
                    if let Some(text) = self.health.on_heartbeat(id, || {
                        format!(
                            "vehicle: system {} component {}, {:?}, {:?}",
                            id.0, id.1, mavtype, state
                        )
                    }) {
                        self.event(t, Level::Info, &text, signed);
                    }
                }
            }
            Decoded::Nothing => {}
        }
    }

    /// Carry out the plan's actions at `t` (`signed`: of the frame that caused them).
    fn act(&mut self, t: f64, actions: &mut Vec<PlanAction>, signed: Option<bool>) {
        for a in actions.drain(..) {
            match a {
                PlanAction::Send { command, copy } => self.send_command(t, &command, copy),
                PlanAction::Acked { command } => {
                    self.log_command(t, &command, true, None, signed);
                }
                PlanAction::Failed(text) => self.event(t, Level::Warning, &text, signed),
            }
        }
    }

    fn log_command(
        &mut self,
        t: f64,
        c: &PlannedCommand,
        acked: bool,
        copy: Option<u32>,
        signed: Option<bool>,
    ) {
        let lt = self.ns(t);
        let r = self.log.write(
            Topic::Command,
            lt,
            lt,
            &CommandMsg {
                output: c.servo,
                pwm_us: c.pwm_us,
                name: &c.name,
                acked,
                copy,
                signed,
            },
        );
        self.keep(r);
    }

    fn send_command(&mut self, t: f64, c: &PlannedCommand, copy: u32) {
        let (sys, comp) = self.health.vehicle.unwrap_or((1, 1));
        let msg = MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
            command: MavCmd::MAV_CMD_DO_SET_SERVO,
            param1: c.servo as f32,
            param2: c.pwm_us as f32,
            target_system: sys,
            target_component: comp,
            confirmation: copy.min(255) as u8,
            ..COMMAND_LONG_DATA::default()
        });
        let frame = self.encoder.encode(&msg);
        self.outbox.push(frame);
        self.log_command(t, c, false, Some(copy), None);
    }

    /// The host time [s] at which the next plan command is due, if one is to come (the
    /// session loop wakes up for it rather than sleep past it).
    pub fn next_plan_s(&self) -> Option<f64> {
        self.plan.as_ref()?.next_due_s()
    }

    fn run_plan(&mut self, t: f64) {
        let Some(plan) = self.plan.as_mut() else {
            return;
        };
        let mut actions = std::mem::take(&mut self.actions);
        plan.poll(t, &mut actions);
        self.act(t, &mut actions, None);
        self.actions = actions;
    }

    /// Let time pass to `t`: heartbeats and plan commands are queued, the link watched, counts
    /// reported, the log flushed when due.
    pub fn poll(&mut self, t: f64) -> Result<(), RecordError> {
        if t >= self.next_heartbeat_s {
            self.next_heartbeat_s = t + self.cfg.heartbeat_interval_s;
            let hb = MavMessage::HEARTBEAT(HEARTBEAT_DATA {
                custom_mode: 0,
                mavtype: MavType::MAV_TYPE_GCS,
                autopilot: MavAutopilot::MAV_AUTOPILOT_INVALID,
                base_mode: MavModeFlag::empty(),
                system_status: MavState::MAV_STATE_ACTIVE,
                mavlink_version: 3,
            });
            let frame = self.encoder.encode(&hb);
            self.outbox.push(frame);
        }
        self.run_plan(t);
        if let Some(c) = self.health.poll(t) {
            self.event(t, c.level(), c.text(), None);
        }
        if self.counters.report_due(t, self.cfg.report_interval_s) {
            self.report(t, false);
        }
        if t - self.last_flush_s >= self.cfg.flush_interval_s {
            self.flush(t)?;
        }
        self.check()
    }

    fn report(&mut self, t: f64, always: bool) {
        let stats = self.parser.stats;
        for text in self.counters.report(t, &stats, always) {
            self.event(t, Level::Warning, &text, None);
        }
    }

    /// Write what is buffered to the file (junk held back, the open chunk).
    pub fn flush(&mut self, t: f64) -> Result<(), RecordError> {
        self.last_flush_s = t;
        let mut parser = std::mem::take(&mut self.parser);
        parser.flush_junk(|item| self.on_item(t, item));
        self.parser = parser;
        self.check()?;
        self.log.flush()?;
        Ok(())
    }

    /// The frames waiting to be sent (each is recorded on `/mavlink/raw_tx` when
    /// [`Recorder::transmit`] sends it).
    pub fn outgoing(&self) -> &[Vec<u8>] {
        &self.outbox
    }

    /// Send the waiting frames over `w`, recording each one sent at `t`. On a write error the
    /// frames not sent are dropped (the plan resends its commands) and the error returned.
    pub fn transmit(&mut self, t: f64, w: &mut impl Write) -> std::io::Result<()> {
        let frames = std::mem::take(&mut self.outbox);
        let lt = self.ns(t);
        for f in &frames {
            w.write_all(f)?;
            let r = self.log.write_raw(false, lt, f);
            self.keep(r);
        }
        w.flush()
    }

    /// Drop the frames waiting to be sent (the port is down).
    pub fn discard_outgoing(&mut self) {
        self.outbox.clear();
    }

    /// The port was lost at `t` (closed, unplugged, an I/O error): what the parser held is
    /// recorded, and an event says so.
    pub fn port_lost(&mut self, t: f64, reason: &str) {
        let mut parser = std::mem::take(&mut self.parser);
        parser.finish(|item| self.on_item(t, item));
        self.parser = parser;
        self.health.port_lost();
        self.outbox.clear();
        let text = format!("port lost: {reason}; reopening with backoff");
        self.event(t, Level::Warning, &text, None);
    }

    /// The port is open again at `t` after `attempts` attempts.
    pub fn port_reopened(&mut self, t: f64, lost_at: f64, attempts: u32) {
        self.health.port_reopened();
        self.next_heartbeat_s = t;
        let text = format!(
            "port reopened after a gap of {:.2} s ({attempts} attempts)",
            t - lost_at
        );
        self.event(t, Level::Info, &text, None);
    }

    /// Record an event of the caller's.
    pub fn note(&mut self, t: f64, level: Level, text: &str) -> Result<(), RecordError> {
        self.event(t, level, text, None);
        self.check()
    }

    /// The plan is carried out completely (or there is none).
    pub fn plan_done(&self) -> bool {
        self.plan.as_ref().is_none_or(PlanAdapter::done)
    }

    /// The status now, with rates since the previous call.
    pub fn status(&mut self, t: f64) -> Status {
        let rates = self.counters.rates(t);
        Status {
            elapsed_s: t,
            rates,
            totals: self.counters.counts,
            depth_m: self.counters.last.0,
            pitch_rad: self.counters.last.1,
            current_a: self.counters.last.2,
            parse: self.parser.stats,
            bad_signatures: self.counters.bad_signatures,
            verified: self.counters.verified,
            link_up: self.health.link_up,
            port_open: self.health.port_open,
            reopens: self.health.reopens,
            commands: self.plan.as_ref().map_or((0, 0, 0), PlanAdapter::counts),
        }
    }

    /// End the recording at `t`: the plan's open commands fail, a summary event, the file's
    /// summary and footer. Gives the writer back.
    pub fn finish(mut self, t: f64) -> Result<(W, Summary), RecordError> {
        let mut parser = std::mem::take(&mut self.parser);
        parser.finish(|item| self.on_item(t, item));
        self.parser = parser;
        let mut failed = Vec::new();
        if let Some(p) = self.plan.as_mut() {
            let mut actions = Vec::new();
            p.finish(&mut actions);
            failed = p.failed();
            self.act(t, &mut actions, None);
        }
        self.report(t, true);
        let s = self.parser.stats;
        let text = format!(
            "recording ended after {:.1} s: {} frames ({} MAVLink 1), {} CRC errors, {} bytes not in any valid frame, {} undecodable, {} bad signatures, {} port reopens, {} plan commands failed",
            t,
            s.frames,
            s.frames_v1,
            s.crc_errors,
            s.junk_bytes,
            self.counters.undecodable,
            self.counters.bad_signatures,
            self.health.reopens,
            failed.len()
        );
        self.event(t, Level::Info, &text, None);
        self.check()?;
        let status = self.status(t);
        let w = self.log.finish()?;
        let failures = failed.iter().map(ToString::to_string).collect();
        Ok((
            w,
            Summary {
                status,
                failures,
                failed,
            },
        ))
    }
}
