//! The recorder: bytes from the vehicle in, the MCAP log of docs/interfaces.md §7 and the frames to
//! send out. [`Recorder`] is the core and does no I/O of its own (time is given to it, bytes
//! are given to it, what it wants sent is taken from it), so it is tested over in-memory
//! streams; [`run_session`] drives it over any [`Connector`] of `Read + Write` links (a serial
//! port, a pty, an in-memory script), reopening a lost link with backoff.

use crate::decode::{Decoded, Decoder, LinkModel};
use crate::frame::{Encoder, Frame, FrameParser, Item, ParseStats};
use crate::plan::{Plan, PlanEvent, PlanRunner};
use crate::signing::{Check, Signer, SigningKey};
use mavlink::dialects::ardupilotmega::{
    COMMAND_LONG_DATA, HEARTBEAT_DATA, MavAutopilot, MavCmd, MavMessage, MavModeFlag, MavState,
    MavType,
};
use serde::Serialize;
use std::io::{ErrorKind, Read, Seek, Write};
use std::sync::atomic::{AtomicBool, Ordering};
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

/// Counts of decoded messages by kind (for rates).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Counts {
    /// ATTITUDE.
    pub attitude: u64,
    /// SCALED_PRESSURE2.
    pub pressure: u64,
    /// BATTERY_STATUS (pump supply) and PUMP_I.
    pub pump: u64,
    /// SERVO_OUTPUT_RAW.
    pub servo: u64,
    /// HEARTBEAT from the vehicle.
    pub heartbeat: u64,
    /// Every valid frame.
    pub frames: u64,
}

impl Counts {
    fn minus(&self, o: &Counts) -> Counts {
        Counts {
            attitude: self.attitude - o.attitude,
            pressure: self.pressure - o.pressure,
            pump: self.pump - o.pump,
            servo: self.servo - o.servo,
            heartbeat: self.heartbeat - o.heartbeat,
            frames: self.frames - o.frames,
        }
    }
}

/// What the status line shows.
#[derive(Debug, Clone, PartialEq)]
pub struct Status {
    /// Seconds since the start.
    pub elapsed_s: f64,
    /// Messages per second over the last interval, by kind.
    pub rates: [f64; 6],
    /// Totals.
    pub totals: Counts,
    /// Last depth [m].
    pub depth_m: Option<f64>,
    /// Last pitch [rad].
    pub pitch_rad: Option<f64>,
    /// Last pump current [A].
    pub current_a: Option<f64>,
    /// Parser counters (CRC errors, junk bytes, …).
    pub parse: ParseStats,
    /// Signed frames whose signature was bad.
    pub bad_signatures: u64,
    /// Frames verified with the key.
    pub verified: u64,
    /// The link is up (a frame within the link timeout).
    pub link_up: bool,
    /// The port is open.
    pub port_open: bool,
    /// Times the port was reopened.
    pub reopens: u64,
    /// Plan commands acked, failed, in all.
    pub commands: (usize, usize, usize),
}

impl Status {
    /// The one-line form of the status.
    pub fn line(&self) -> String {
        let opt =
            |v: Option<f64>, f: &dyn Fn(f64) -> String| v.map(f).unwrap_or_else(|| "-".into());
        let r = &self.rates;
        let mut s = format!(
            "{:7.1} s | {} | rx {:.0}/s (att {:.0} prs {:.0} bat {:.0} srv {:.0} hb {:.0}) | depth {} m pitch {}° I {} A | crc {} junk {} B",
            self.elapsed_s,
            if !self.port_open {
                "PORT LOST"
            } else if self.link_up {
                "link ok"
            } else {
                "NO LINK"
            },
            r[5],
            r[0],
            r[1],
            r[2],
            r[3],
            r[4],
            opt(self.depth_m, &|v| format!("{v:.3}")),
            opt(self.pitch_rad, &|v| format!("{:.1}", v.to_degrees())),
            opt(self.current_a, &|v| format!("{v:.2}")),
            self.parse.crc_errors,
            self.parse.junk_bytes,
        );
        if self.verified > 0 || self.bad_signatures > 0 {
            s += &format!(" | signed {} bad {}", self.verified, self.bad_signatures);
        }
        if self.reopens > 0 {
            s += &format!(" | reopened {}", self.reopens);
        }
        let (acked, failed, all) = self.commands;
        if all > 0 {
            s += &format!(" | cmds {acked}/{all} acked");
            if failed > 0 {
                s += &format!(" {failed} FAILED");
            }
        }
        s
    }
}

/// How a recording ended.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// The last status.
    pub status: Status,
    /// Plan commands that failed (never acked, refused, never sent), each described.
    pub failures: Vec<String>,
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
    plan: Option<PlanRunner>,
    epoch_ns: u64,
    outbox: Vec<Vec<u8>>,
    vehicle: Option<(u8, u8)>,
    first_frame_s: Option<f64>,
    last_rx_s: Option<f64>,
    link_up: bool,
    port_open: bool,
    reopens: u64,
    next_heartbeat_s: f64,
    last_flush_s: f64,
    last_report_s: f64,
    reported: (u64, u64),
    counts: Counts,
    status_counts: Counts,
    status_s: f64,
    last: (Option<f64>, Option<f64>, Option<f64>),
    bad_signatures: u64,
    verified: u64,
    undecodable: u64,
    error: Option<WriteError>,
    plan_events: Vec<PlanEvent>,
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
        let plan = cfg.plan.clone().map(PlanRunner::new);
        let mut r = Self {
            log,
            parser: FrameParser::new(),
            decoder: Decoder::new(cfg.model.clone()),
            encoder,
            verifier,
            plan,
            epoch_ns,
            outbox: Vec::new(),
            vehicle: None,
            first_frame_s: None,
            last_rx_s: None,
            link_up: false,
            port_open: true,
            reopens: 0,
            next_heartbeat_s: 0.0,
            last_flush_s: 0.0,
            last_report_s: 0.0,
            reported: (0, 0),
            counts: Counts::default(),
            status_counts: Counts::default(),
            status_s: 0.0,
            last: (None, None, None),
            bad_signatures: 0,
            verified: 0,
            undecodable: 0,
            error: None,
            plan_events: Vec::new(),
            cfg,
        };
        let text = format!(
            "recording started{}{}",
            if r.cfg.signing.is_some() {
                ", signing with the key given"
            } else {
                ""
            },
            r.cfg
                .plan
                .as_ref()
                .map(|p| format!(", plan of {} commands", p.commands.len()))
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
        self.run_plan_events(t);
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
        self.counts.frames += 1;
        if self.first_frame_s.is_none() {
            self.first_frame_s = Some(t);
            let text = format!(
                "first frame from the vehicle (system {}, MAVLink {})",
                f.system_id,
                if f.version == mavlink::MavlinkVersion::V2 {
                    2
                } else {
                    1
                }
            );
            self.event(t, Level::Info, &text, None);
        }
        if !self.link_up {
            if let Some(last) = self.last_rx_s {
                let text = format!("link regained after {:.1} s without frames", t - last);
                self.event(t, Level::Info, &text, None);
            }
            self.link_up = true;
        }
        self.last_rx_s = Some(t);
        let signed = match &self.verifier {
            None => None,
            Some(v) => match v.check(f.bytes, f.signed) {
                Check::Verified => {
                    self.verified += 1;
                    Some(true)
                }
                Check::Unsigned => Some(false),
                Check::Bad => {
                    self.bad_signatures += 1;
                    Some(false)
                }
            },
        };
        let msg = match f.decode() {
            Ok(m) => m,
            Err(_) => {
                self.undecodable += 1;
                return;
            }
        };
        match self.decoder.decode(&msg) {
            Decoded::Depth(mut d) => {
                d.signed = signed;
                self.counts.pressure += 1;
                self.last.0 = Some(d.depth_m);
                let r = self
                    .log
                    .write(Topic::Depth, lt, d.time_boot_ms * 1_000_000, &d);
                self.keep(r);
            }
            Decoded::Attitude(mut a) => {
                a.signed = signed;
                self.counts.attitude += 1;
                self.last.1 = Some(a.pitch_rad);
                let r = self
                    .log
                    .write(Topic::Attitude, lt, a.time_boot_ms * 1_000_000, &a);
                self.keep(r);
            }
            Decoded::Pump(mut p, ms) => {
                p.signed = signed;
                self.counts.pump += 1;
                self.last.2 = Some(p.current_a);
                let pt = ms.map(|ms| ms * 1_000_000).unwrap_or(lt);
                let r = self.log.write(Topic::Pump, lt, pt, &p);
                self.keep(r);
            }
            Decoded::Actuators(mut a, us) => {
                a.signed = signed;
                self.counts.servo += 1;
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
                if let Some(p) = self.plan.as_mut()
                    && let Some(ev) = p.on_ack(result as u32, result_param2)
                {
                    self.ack_event(t, &ev, signed);
                }
            }
            Decoded::Heartbeat { mavtype, state } => {
                if mavtype != MavType::MAV_TYPE_GCS {
                    self.counts.heartbeat += 1;
                    if self.vehicle != Some((f.system_id, f.component_id)) {
                        self.vehicle = Some((f.system_id, f.component_id));
                        let text = format!(
                            "vehicle: system {} component {}, {:?}, {:?}",
                            f.system_id, f.component_id, mavtype, state
                        );
                        self.event(t, Level::Info, &text, signed);
                    }
                }
            }
            Decoded::Nothing => {}
        }
    }

    fn ack_event(&mut self, t: f64, ev: &PlanEvent, signed: Option<bool>) {
        let Some(plan) = self.plan.as_ref() else {
            return;
        };
        match *ev {
            PlanEvent::Acked { index } => {
                let c = plan.plan.commands[index].clone();
                let lt = self.ns(t);
                let r = self.log.write(
                    Topic::Command,
                    lt,
                    lt,
                    &CommandMsg {
                        output: c.servo,
                        pwm_us: c.pwm_us,
                        name: &c.name,
                        acked: true,
                        copy: None,
                        signed,
                    },
                );
                self.keep(r);
            }
            PlanEvent::Refused { index, result } => {
                let c = &plan.plan.commands[index];
                let text = format!(
                    "command {} ({} = servo {} at {} us) refused by the vehicle: MAV_RESULT {result}",
                    index + 1,
                    c.name,
                    c.servo,
                    c.pwm_us
                );
                self.event(t, Level::Warning, &text, signed);
            }
            _ => {}
        }
    }

    /// The host time [s] at which the next plan command is due, if one is to come (the
    /// session loop wakes up for it rather than sleep past it).
    pub fn next_plan_s(&self) -> Option<f64> {
        let (t0, plan) = (self.first_frame_s?, self.plan.as_ref()?);
        plan.next_due().map(|t| t0 + t / self.cfg.vehicle_speed)
    }

    fn run_plan_events(&mut self, t: f64) {
        let (Some(t0), Some(plan)) = (self.first_frame_s, self.plan.as_mut()) else {
            return;
        };
        let mut events = std::mem::take(&mut self.plan_events);
        plan.poll((t - t0) * self.cfg.vehicle_speed, &mut events);
        for ev in events.drain(..) {
            self.plan_event(t, &ev);
        }
        self.plan_events = events;
    }

    fn plan_event(&mut self, t: f64, ev: &PlanEvent) {
        let Some(plan) = self.plan.as_ref() else {
            return;
        };
        match *ev {
            PlanEvent::Send { index, copy } => {
                let c = plan.plan.commands[index].clone();
                let (sys, comp) = self.vehicle.unwrap_or((1, 1));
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
                let lt = self.ns(t);
                let r = self.log.write(
                    Topic::Command,
                    lt,
                    lt,
                    &CommandMsg {
                        output: c.servo,
                        pwm_us: c.pwm_us,
                        name: &c.name,
                        acked: false,
                        copy: Some(copy),
                        signed: None,
                    },
                );
                self.keep(r);
            }
            PlanEvent::GaveUp { index } => {
                let c = &plan.plan.commands[index];
                let text = format!(
                    "command {} ({} = servo {} at {} us, t_s = {}) never acked",
                    index + 1,
                    c.name,
                    c.servo,
                    c.pwm_us,
                    c.t_s
                );
                self.event(t, Level::Warning, &text, None);
            }
            PlanEvent::Acked { .. } | PlanEvent::Refused { .. } => self.ack_event(t, ev, None),
        }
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
        self.run_plan_events(t);
        if self.link_up
            && let Some(last) = self.last_rx_s
            && t - last > self.cfg.link_timeout_s
        {
            self.link_up = false;
            let text = format!(
                "link lost: no frame from the vehicle for {:.1} s",
                self.cfg.link_timeout_s
            );
            self.event(t, Level::Warning, &text, None);
        }
        if t - self.last_report_s >= self.cfg.report_interval_s {
            self.report(t, false);
        }
        if t - self.last_flush_s >= self.cfg.flush_interval_s {
            self.flush(t)?;
        }
        self.check()
    }

    fn report(&mut self, t: f64, always: bool) {
        self.last_report_s = t;
        let s = self.parser.stats;
        let (crc0, bad0) = self.reported;
        if s.crc_errors > crc0 || always && s.crc_errors > 0 {
            let text = format!(
                "{} CRC errors since the last report ({} in all; {} bytes not in any valid frame in all)",
                s.crc_errors - crc0,
                s.crc_errors,
                s.junk_bytes
            );
            self.event(t, Level::Warning, &text, None);
        }
        if self.bad_signatures > bad0 || always && self.bad_signatures > 0 {
            let text = format!(
                "{} frames with a bad signature since the last report ({} in all)",
                self.bad_signatures - bad0,
                self.bad_signatures
            );
            self.event(t, Level::Warning, &text, None);
        }
        self.reported = (s.crc_errors, self.bad_signatures);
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
    /// [`Recorder::sent`] is called for it).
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
        self.port_open = false;
        self.outbox.clear();
        let text = format!("port lost: {reason}; reopening with backoff");
        self.event(t, Level::Warning, &text, None);
    }

    /// The port is open again at `t` after `attempts` attempts.
    pub fn port_reopened(&mut self, t: f64, lost_at: f64, attempts: u32) {
        self.port_open = true;
        self.reopens += 1;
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
        self.plan.as_ref().is_none_or(PlanRunner::done)
    }

    /// The status now, with rates since the previous call.
    pub fn status(&mut self, t: f64) -> Status {
        let dt = (t - self.status_s).max(1e-9);
        let d = self.counts.minus(&self.status_counts);
        self.status_counts = self.counts;
        self.status_s = t;
        let rate = |n: u64| n as f64 / dt;
        let commands = self.plan.as_ref().map_or((0, 0, 0), |p| {
            let acked = p
                .states
                .iter()
                .filter(|s| matches!(s, crate::plan::CommandState::Acked { .. }))
                .count();
            (acked, p.failures().len(), p.states.len())
        });
        Status {
            elapsed_s: t,
            rates: [
                rate(d.attitude),
                rate(d.pressure),
                rate(d.pump),
                rate(d.servo),
                rate(d.heartbeat),
                rate(d.frames),
            ],
            totals: self.counts,
            depth_m: self.last.0,
            pitch_rad: self.last.1,
            current_a: self.last.2,
            parse: self.parser.stats,
            bad_signatures: self.bad_signatures,
            verified: self.verified,
            link_up: self.link_up,
            port_open: self.port_open,
            reopens: self.reopens,
            commands,
        }
    }

    /// End the recording at `t`: the plan's open commands fail, a summary event, the file's
    /// summary and footer. Gives the writer back.
    pub fn finish(mut self, t: f64) -> Result<(W, Summary), RecordError> {
        let mut parser = std::mem::take(&mut self.parser);
        parser.finish(|item| self.on_item(t, item));
        self.parser = parser;
        let mut failures = Vec::new();
        if let Some(p) = self.plan.as_mut() {
            let events = p.finish();
            for ev in &events {
                self.plan_event(t, ev);
            }
            if let Some(p) = self.plan.as_ref() {
                failures = p.failures();
            }
            for f in failures.clone() {
                if f.contains("never sent") {
                    self.event(t, Level::Warning, &f, None);
                }
            }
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
            self.undecodable,
            self.bad_signatures,
            self.reopens,
            failures.len()
        );
        self.event(t, Level::Info, &text, None);
        self.check()?;
        let status = self.status(t);
        let w = self.log.finish()?;
        Ok((w, Summary { status, failures }))
    }
}

/// A source of time: seconds since the start, monotonic.
pub trait Clock {
    /// Seconds since the start.
    fn now(&mut self) -> f64;
    /// Wait `s` seconds.
    fn sleep(&mut self, s: f64);
}

/// The host's monotonic clock.
#[derive(Debug, Clone, Copy)]
pub struct HostClock(std::time::Instant);

impl HostClock {
    /// A clock starting now.
    pub fn start() -> Self {
        Self(std::time::Instant::now())
    }
}

impl Clock for HostClock {
    fn now(&mut self) -> f64 {
        self.0.elapsed().as_secs_f64()
    }
    fn sleep(&mut self, s: f64) {
        if s > 0.0 {
            std::thread::sleep(std::time::Duration::from_secs_f64(s));
        }
    }
}

/// Opens the link (again).
pub trait Connector {
    /// The link.
    type Link: Read + Write;
    /// Open it; the error's text says why not.
    fn open(&mut self) -> Result<Self::Link, String>;
}

/// How [`run_session`] runs.
#[derive(Debug, Clone)]
pub struct SessionOptions {
    /// Stop after this many seconds.
    pub duration_s: Option<f64>,
    /// Status every this many seconds.
    pub status_interval_s: f64,
    /// After a read of fewer than `coalesce_below` bytes, wait this long before reading again
    /// (the bytes wait in the kernel's buffer: fewer wake-ups) [s].
    pub coalesce_s: f64,
    /// See `coalesce_s`.
    pub coalesce_below: usize,
    /// First wait before reopening a lost port [s]; doubled each attempt up to `backoff_max_s`.
    pub backoff_s: f64,
    /// Longest wait between reopen attempts [s].
    pub backoff_max_s: f64,
}

impl Default for SessionOptions {
    fn default() -> Self {
        Self {
            duration_s: None,
            status_interval_s: 1.0,
            coalesce_s: 0.01,
            coalesce_below: 512,
            backoff_s: 0.1,
            backoff_max_s: 2.0,
        }
    }
}

/// Record over `link` (already open) until `stop` is set or the duration is over, reopening
/// the link through `connector` whenever it is lost. `on_status` is called every status
/// interval. The recorder is left to be finished by the caller.
pub fn run_session<W: Write + Seek, C: Connector, K: Clock>(
    rec: &mut Recorder<W>,
    connector: &mut C,
    link: C::Link,
    clock: &mut K,
    opts: &SessionOptions,
    stop: &AtomicBool,
    mut on_status: impl FnMut(&Status),
) -> Result<(), RecordError> {
    let mut link = Some(link);
    let mut buf = vec![0u8; 16 * 1024];
    let mut next_status = opts.status_interval_s;
    let mut lost: Option<(f64, u32, f64)> = None; // (when, attempts, next try)
    let mut backoff = opts.backoff_s;
    loop {
        let t = clock.now();
        if stop.load(Ordering::Relaxed) || opts.duration_s.is_some_and(|d| t >= d) {
            return Ok(());
        }
        if t >= next_status {
            next_status = t + opts.status_interval_s;
            let s = rec.status(t);
            on_status(&s);
        }
        match link.as_mut() {
            Some(l) => {
                let mut gone: Option<String> = None;
                match l.read(&mut buf) {
                    Ok(0) => gone = Some("end of file (the other end closed)".into()),
                    Ok(n) => {
                        let t = clock.now();
                        rec.receive(t, &buf[..n])?;
                        if n < opts.coalesce_below && opts.coalesce_s > 0.0 {
                            // Not past the next plan command: it goes out on time.
                            let until_plan =
                                rec.next_plan_s().map_or(f64::INFINITY, |d| d - clock.now());
                            let pause = opts.coalesce_s.min(until_plan);
                            if pause > 0.0 {
                                clock.sleep(pause);
                            }
                        }
                    }
                    Err(e)
                        if matches!(
                            e.kind(),
                            ErrorKind::TimedOut | ErrorKind::WouldBlock | ErrorKind::Interrupted
                        ) => {}
                    Err(e) => gone = Some(e.to_string()),
                }
                let t = clock.now();
                rec.poll(t)?;
                if gone.is_none()
                    && let Err(e) = rec.transmit(t, l)
                    && !matches!(e.kind(), ErrorKind::TimedOut | ErrorKind::WouldBlock)
                {
                    gone = Some(format!("writing: {e}"));
                }
                if let Some(reason) = gone {
                    link = None;
                    rec.port_lost(t, &reason);
                    backoff = opts.backoff_s;
                    lost = Some((t, 0, t + backoff));
                }
            }
            None => {
                rec.discard_outgoing();
                rec.poll(t)?;
                rec.discard_outgoing();
                let Some((when, attempts, next_try)) = lost else {
                    return Ok(());
                };
                if t >= next_try {
                    match connector.open() {
                        Ok(l) => {
                            let t = clock.now();
                            rec.port_reopened(t, when, attempts + 1);
                            link = Some(l);
                            lost = None;
                        }
                        Err(_) => {
                            backoff = (backoff * 2.0).min(opts.backoff_max_s);
                            lost = Some((when, attempts + 1, t + backoff));
                        }
                    }
                } else {
                    clock.sleep((next_try - t).min(0.05));
                }
            }
        }
    }
}
