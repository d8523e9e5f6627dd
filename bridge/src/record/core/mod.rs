//! The recorder's core: bytes in, log records and frames to send out (no I/O of its own).

mod intake;
mod replies;

use super::clock::{Reboot, TopicClocks, VehicleClock, ns};
use super::counters::{Counters, Status, Timing};
use super::driver::Driver;
use super::fresh::{Decision, Freshness, Intake};
use super::health::{HealthEvent, LinkHealth};
use super::hold_adapter::HoldAdapter;
use super::plan_adapter::{PlanAction, PlanAdapter};
use super::rates::RateMeter;
use super::setup::{LinkSetup, PumpWatch, Telemetry};
use super::{
    CommandMsg, EventMsg, GCS_COMPONENT_ID, GCS_SYSTEM_ID, RecordError, RecorderConfig, Summary,
};
use crate::decode::{Decoded, Decoder};
use crate::frame::{Encoder, Frame, FrameParser, Item};
use crate::plan::PlannedCommand;
use crate::signing::{Check, Signer};
use mavlink::dialects::ardupilotmega::{
    COMMAND_LONG_DATA, HEARTBEAT_DATA, MavAutopilot, MavCmd, MavMessage, MavModeFlag, MavState,
    MavType,
};
use std::io::{Seek, Write};
use vbs_telemetry::{FileMetadata, Level, LogWriter, Topic, WriteError};

/// The recorder's core.
pub struct Recorder<W: Write + Seek> {
    log: LogWriter<W>,
    cfg: RecorderConfig,
    parser: FrameParser,
    decoder: Decoder,
    encoder: Encoder,
    verifier: Option<Signer>,
    driver: Option<Driver>,
    health: LinkHealth,
    counters: Counters,
    intake: Intake,
    setup: LinkSetup,
    watch: PumpWatch,
    meter: RateMeter,
    clock: VehicleClock,
    topics: TopicClocks,
    timing: Timing,
    epoch_ns: u64,
    outbox: Vec<Vec<u8>>,
    next_heartbeat_s: f64,
    last_flush_s: f64,
    error: Option<WriteError>,
    notices: Vec<String>,
}

impl<W: Write + Seek> Recorder<W> {
    /// Start a recording on `w`; `epoch_ns` is the host time [ns since the Unix epoch] of
    /// recorder time 0 (every later time given is seconds since then), when the port was
    /// opened.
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
        let driver = match (&cfg.plan, &cfg.hold) {
            (_, Some(h)) => Some(Driver::Hold(Box::new(
                HoldAdapter::new(
                    h.clone(),
                    cfg.model.link.clone(),
                    cfg.vehicle_speed,
                    cfg.link_timeout_s,
                )
                .map_err(|e| RecordError::Hold(e.to_string()))?,
            ))),
            (Some(p), None) => Some(Driver::Plan(PlanAdapter::new(p.clone(), cfg.vehicle_speed))),
            (None, None) => None,
        };
        let mut decoder = Decoder::new(cfg.model.clone());
        decoder.pump_battery_id = cfg.pump_battery_id;
        // Every output of the map and every servo the plan names: their function on the
        // vehicle is read before the plan.
        let mut outputs: Vec<(u32, String)> = cfg
            .model
            .outputs()
            .map(|(n, o)| (n, o.name().to_string()))
            .collect();
        if let Some(p) = &cfg.plan {
            for c in &p.commands {
                if !outputs.iter().any(|(n, _)| *n == c.servo) {
                    outputs.push((c.servo, c.name.clone()));
                }
            }
        }
        outputs.sort_by_key(|(n, _)| *n);
        let mut r = Self {
            log,
            parser: FrameParser::new(),
            decoder,
            encoder,
            verifier,
            driver,
            health: LinkHealth::new(cfg.link_timeout_s),
            counters: Counters::default(),
            intake: Intake::new(
                Self::freshness(&cfg, 0.0),
                VehicleClock::new(cfg.vehicle_speed),
            ),
            setup: LinkSetup::new(&cfg.rates, &outputs),
            watch: PumpWatch::new(cfg.pump_battery_id),
            meter: RateMeter::default(),
            clock: VehicleClock::new(cfg.vehicle_speed),
            topics: TopicClocks::default(),
            timing: Timing::default(),
            epoch_ns,
            outbox: Vec::new(),
            next_heartbeat_s: 0.0,
            last_flush_s: 0.0,
            error: None,
            notices: Vec::new(),
            cfg,
        };
        let text = format!(
            "recording started{}{}",
            if r.cfg.signing.is_some() {
                ", signing with the key given"
            } else {
                ""
            },
            match (&r.driver, &r.cfg.hold) {
                (Some(Driver::Plan(p)), _) => format!(", plan of {} commands", p.len()),
                (Some(Driver::Hold(_)), Some(h)) => format!(
                    ", hold of {} setpoints over {} s (controller {}, {} Hz, floor limit {} m)",
                    h.plan.setpoints.len(),
                    h.plan.duration,
                    h.design.law.name(),
                    1.0 / h.design.period_s,
                    h.max_depth_m
                ),
                _ => String::new(),
            }
        );
        r.event(0.0, Level::Info, &text, None);
        r.check()?;
        Ok(r)
    }

    fn freshness(cfg: &RecorderConfig, t: f64) -> Freshness {
        if cfg.discard_backlog {
            Freshness::opened(t, 1.0 / cfg.vehicle_speed)
        } else {
            Freshness::live()
        }
    }

    fn ns(&self, t: f64) -> u64 {
        self.epoch_ns + (t.max(0.0) * 1e9) as u64
    }

    /// The publish time of what happens at host time `t`: the vehicle's clock then (0 before
    /// anything timestamped came from it).
    fn vehicle_ns(&self, t: f64) -> u64 {
        self.clock.at(t).map_or(0, ns)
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
        let pt = self.topics.host(Topic::Event, self.vehicle_ns(t));
        let r = self.log.write(
            Topic::Event,
            lt,
            pt,
            &EventMsg {
                level,
                text,
                signed,
            },
        );
        self.keep(r);
        match level {
            Level::Warning => self.notices.push(format!("warning: {text}")),
            Level::Error => self.notices.push(format!("error: {text}")),
            _ => {}
        }
    }

    /// Show every JSON message written to the log from now on to `tap` (`--live`: the live
    /// server's feed and the model beside the vehicle; see [`vbs_telemetry::Tap`]).
    pub fn set_tap(&mut self, tap: Box<dyn vbs_telemetry::Tap>) {
        self.log.set_tap(tap);
    }

    /// The warnings and errors recorded since the last call (for stderr).
    pub fn take_notices(&mut self) -> Vec<String> {
        std::mem::take(&mut self.notices)
    }

    /// Bytes received at `t`.
    pub fn receive(&mut self, t: f64, bytes: &[u8]) -> Result<(), RecordError> {
        let mut parser = std::mem::take(&mut self.parser);
        parser.push(bytes, |item| self.on_item(t, item));
        self.parser = parser;
        self.run_plan(t);
        self.check()
    }

    fn ours(f: &Frame<'_>) -> bool {
        f.system_id == GCS_SYSTEM_ID && f.component_id == GCS_COMPONENT_ID
    }

    fn process(&mut self, t: f64, item: Item<'_>) {
        let lt = self.ns(t);
        match item {
            Item::Junk(j) => {
                let r = self.log.write_raw(true, lt, j);
                self.keep(r);
            }
            Item::Frame(f) => {
                let r = self.log.write_raw(true, lt, f.bytes);
                self.keep(r);
                self.on_frame(t, lt, &f, false);
            }
        }
    }

    fn on_frame(&mut self, t: f64, lt: u64, f: &Frame<'_>, handled: bool) {
        if Self::ours(f) {
            return; // our own frames echoed back
        }
        self.counters.counts.frames += 1;
        self.counters
            .sequence((f.system_id, f.component_id), f.sequence);
        self.setup.offer((f.system_id, f.component_id));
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
        let msg = f.decode();
        if let Some(raw) = msg.as_ref().ok().and_then(|m| stamp_ns(&self.clock, m)) {
            let (v, reboot) = self.clock.observe(t, raw, true);
            if let Some(r) = reboot {
                self.rebooted(t, r);
            }
            self.watch.start(v as f64 * 1e-9);
        }
        let mut changes = Vec::new();
        self.health.on_frame(t, f, &mut changes);
        for c in &changes {
            if matches!(c, HealthEvent::FirstFrame(_))
                && let Some(d) = self.driver.as_mut()
            {
                d.start(t);
            }
            self.event(t, c.level(), c.text(), None);
        }
        let msg = match msg {
            Ok(m) => m,
            Err(_) => {
                self.counters.undecodable += 1;
                return;
            }
        };
        let decoded = self.decoder.decode(&msg);
        if let Some(d) = self.driver.as_mut() {
            d.observe(t, &decoded);
        }
        if let Some(v) = self.clock.at(t) {
            let pump = matches!(decoded, Decoded::Pump(..));
            match Telemetry::of_id(f.message_id) {
                Some(m) => self.meter.on_message(v, m, pump),
                // PUMP_I: the pump's current, on no stream the recorder asks for.
                None if pump => self.meter.on_pump(v),
                None => {}
            }
        }
        match decoded {
            Decoded::Depth(mut d) => {
                let pt = self.clock.continued(d.time_boot_ms * 1_000_000);
                if self.in_order(Topic::Depth, pt) {
                    d.signed = signed;
                    self.counters.counts.pressure += 1;
                    self.counters.last.0 = Some(d.depth_m);
                    let r = self.log.write(Topic::Depth, lt, pt, &d);
                    self.keep(r);
                }
            }
            Decoded::Attitude(mut a) => {
                let pt = self.clock.continued(a.time_boot_ms * 1_000_000);
                if self.in_order(Topic::Attitude, pt) {
                    a.signed = signed;
                    self.counters.counts.attitude += 1;
                    self.counters.last.1 = Some(a.pitch_rad);
                    let r = self.log.write(Topic::Attitude, lt, pt, &a);
                    self.keep(r);
                }
            }
            Decoded::Pump(mut p, ms) => {
                // BATTERY_STATUS has no time: it is placed at the latest vehicle time received
                // before it, as the fit places it; before any, nothing says when it was sent.
                let pt = match ms {
                    Some(ms) => Some(self.clock.continued(ms * 1_000_000)),
                    None => self.clock.untimed(t),
                };
                let Some(pt) = pt else {
                    self.timing.untimed += 1;
                    return;
                };
                if self.in_order(Topic::Pump, pt) {
                    p.signed = signed;
                    self.counters.counts.pump += 1;
                    self.counters.last.2 = Some(p.current_a);
                    self.watch.pump();
                    let r = self.log.write(Topic::Pump, lt, pt, &p);
                    self.keep(r);
                }
            }
            Decoded::Actuators(mut a, us) => {
                let pt = self.clock.continued(self.clock.unwrap_usec(us));
                if self.in_order(Topic::Actuators, pt) {
                    a.signed = signed;
                    self.counters.counts.servo += 1;
                    let r = self.log.write(Topic::Actuators, lt, pt, &a);
                    self.keep(r);
                }
            }
            Decoded::Battery(id) => self.watch.battery(id),
            Decoded::Text(level, text) => {
                self.event(t, level, &format!("vehicle: {text}"), signed);
                let mut actions = Vec::new();
                if let Some(d) = self.driver.as_mut() {
                    d.on_text(t, &text, &mut actions);
                }
                self.act(t, actions, signed);
                self.setup.on_text(t, &text);
            }
            Decoded::CommandAck {
                command: MavCmd::MAV_CMD_DO_SET_SERVO,
                result,
                result_param2,
            } => {
                if signed == Some(false) {
                    let text = "a COMMAND_ACK without a good signature was ignored";
                    self.event(t, Level::Warning, text, signed);
                    return;
                }
                if let Some(d) = self.driver.as_mut() {
                    let mut actions = Vec::new();
                    // Its reason, if the vehicle gives one, comes right after.
                    d.on_ack(t, result as u32, result_param2, &mut actions);
                    self.act(t, actions, signed);
                }
            }
            d @ (Decoded::CommandAck { .. }
            | Decoded::ParamValue { .. }
            | Decoded::MessageInterval { .. }) => {
                if !handled && signed != Some(false) {
                    self.reply(t, d);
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

    /// Whether a vehicle message of log-clock time `pt` is in order on `topic` (at or after the
    /// topic's last); one that is not (a stale or reordered copy) is counted and stays in the
    /// raw records only.
    fn in_order(&mut self, topic: Topic, pt: u64) -> bool {
        let ok = self.topics.vehicle(topic, pt).is_some();
        if !ok {
            self.timing.out_of_order += 1;
        }
        ok
    }

    /// The vehicle rebooted (its time went back): an event, and the log's clock runs on.
    fn rebooted(&mut self, t: f64, r: Reboot) {
        self.timing.reboots += 1;
        let text = format!(
            "vehicle rebooted: its time went back from {:.3} s to {:.3} s; segment {} of the log starts here, its publish times continued from the segment before (shifted by {:.3} s)",
            r.from_s,
            r.to_s,
            r.segment,
            r.offset_ns as f64 * 1e-9
        );
        self.event(t, Level::Warning, &text, None);
    }

    /// Carry out the plan's actions at `t` (`signed`: of the frame that caused them).
    fn act(&mut self, t: f64, actions: Vec<PlanAction>, signed: Option<bool>) {
        for a in actions {
            match a {
                PlanAction::Send { command, copy } => self.send_command(t, &command, copy),
                PlanAction::Acked { command } => {
                    self.log_command(t, &command, true, None, signed);
                }
                PlanAction::Failed(text) => self.event(t, Level::Warning, &text, signed),
                PlanAction::Note(level, text) => self.event(t, level, &text, None),
                PlanAction::Record {
                    topic,
                    vehicle_s,
                    json,
                } => {
                    let lt = self.ns(t);
                    let pt = self.topics.host(topic, ns(vehicle_s));
                    let r = self.log.write(topic, lt, pt, &json);
                    self.keep(r);
                }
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
        let pt = self.topics.host(Topic::Command, self.vehicle_ns(t));
        let r = self.log.write(
            Topic::Command,
            lt,
            pt,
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
        self.driver.as_ref()?.next_due_s(&self.clock)
    }

    fn run_plan(&mut self, t: f64) {
        let Some(driver) = self.driver.as_mut() else {
            return;
        };
        let mut actions = Vec::new();
        driver.poll(t, &self.clock, &mut actions);
        self.act(t, actions, None);
    }

    /// Let time pass to `t`: heartbeats, the link's setup and plan commands are queued, the
    /// link watched, counts reported, the log flushed when due.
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
        if let Some(d) = self.intake.fresh.poll(t) {
            self.decide(t, d);
        }
        let mut out = Vec::new();
        self.setup.poll(t, &mut out);
        self.setup_actions(t, out);
        if let Some(v) = self.clock.at(t) {
            if self.setup.rates_done() {
                self.meter.settled(v);
            }
            if let Some(a) = self.meter.window_over(v) {
                self.rates_event(t, &a);
            }
            if let Some(text) = self.watch.poll(v) {
                self.event(t, Level::Warning, &text, None);
            }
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
        if !self.intake.fresh.is_live() {
            // Nothing came to tell a backlog from the current: it is let through.
            self.decide(t, Decision::Release);
        }
        self.health.port_lost();
        self.outbox.clear();
        let text = format!("port lost: {reason}; reopening with backoff");
        self.event(t, Level::Warning, &text, None);
    }

    /// The port is open again at `t` after `attempts` attempts (what arrived in the gap is
    /// current enough: it is decoded as it comes).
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

    /// Whether the recording ends at `t`: when `asked` (Some: by a signal if true, else its
    /// duration is over) and its driver may end (a hold stops first: the safe state, answered),
    /// or when the driver ended it (a hold stopped for safety).
    pub fn should_end(&mut self, t: f64, asked: Option<bool>) -> bool {
        let Some(d) = self.driver.as_mut() else {
            return asked.is_some();
        };
        match asked {
            Some(signal) => {
                let mut actions = Vec::new();
                let end = d.wind_down(t, signal, &self.clock, &mut actions);
                self.act(t, actions, None);
                end
            }
            None => d.ended(t),
        }
    }

    /// The plan is carried out completely (or there is none).
    pub fn plan_done(&self) -> bool {
        self.driver.as_ref().is_none_or(Driver::done)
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
            commands: self.driver.as_ref().map_or((0, 0, 0), Driver::counts),
            notices: self.take_notices(),
        }
    }

    /// End the recording at `t`: what is held is let through, the plan's open commands fail,
    /// a summary event, the file's summary and footer. Gives the writer back.
    pub fn finish(mut self, t: f64) -> Result<(W, Summary), RecordError> {
        let mut parser = std::mem::take(&mut self.parser);
        parser.finish(|item| self.on_item(t, item));
        self.parser = parser;
        if !self.intake.fresh.is_live() {
            self.decide(t, Decision::Release);
        }
        let mut failed = Vec::new();
        if let Some(p) = self.driver.as_mut() {
            let mut actions = Vec::new();
            p.finish(&mut actions);
            failed = p.failed();
            // In the log; on stderr the program's last line lists them.
            let told = self.notices.len();
            self.act(t, actions, None);
            self.notices.truncate(told);
        }
        self.report(t, true);
        let s = self.parser.stats;
        let vehicle_span_s = self.span();
        let text = format!(
            "recording ended after {:.1} s of host time{}: {} frames ({} MAVLink 1), {} CRC errors, {} bytes not in any valid frame, {} undecodable, {} bad signatures, {} port reopens, {} stale frames discarded, {} frames lost (sequence gaps), {} vehicle reboots, {} messages out of order and {} before the vehicle's first time (recorded raw only), {} plan commands failed",
            t,
            vehicle_span_s
                .map(|(a, b)| format!(" ({:.1} s of vehicle time, {a:.1}-{b:.1} s)", b - a))
                .unwrap_or_default(),
            s.frames,
            s.frames_v1,
            s.crc_errors,
            s.junk_bytes,
            self.counters.undecodable,
            self.counters.bad_signatures,
            self.health.reopens,
            self.intake.stale_frames,
            self.counters.lost,
            self.timing.reboots,
            self.timing.out_of_order,
            self.timing.untimed,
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
                rates: self.setup.rates.clone(),
                achieved: self.meter.total(),
                stale_frames: self.intake.stale_frames,
                frames_lost: self.counters.lost,
                timing: self.timing,
                vehicle_span_s,
                hold: self.driver.as_ref().and_then(Driver::hold_outcome),
            },
        ))
    }

    fn span(&self) -> Option<(f64, f64)> {
        self.clock.span()
    }
}

/// The vehicle time a message carries, since the vehicle's boot [ns] (None: it has none);
/// SERVO_OUTPUT_RAW's 32-bit `time_usec` unwrapped on `clock`.
fn stamp_ns(clock: &VehicleClock, msg: &MavMessage) -> Option<u64> {
    let ms = |ms: u32| u64::from(ms) * 1_000_000;
    match msg {
        MavMessage::ATTITUDE(a) => Some(ms(a.time_boot_ms)),
        MavMessage::SCALED_PRESSURE2(p) => Some(ms(p.time_boot_ms)),
        MavMessage::NAMED_VALUE_FLOAT(n) => Some(ms(n.time_boot_ms)),
        MavMessage::SERVO_OUTPUT_RAW(s) => Some(clock.unwrap_usec(u64::from(s.time_usec))),
        _ => None,
    }
}
