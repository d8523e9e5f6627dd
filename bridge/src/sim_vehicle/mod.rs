//! The virtual prototype: the model of a parameter set (a [`vbs_model::maneuver::Stepper`])
//! behind a MAVLink link, as the pool prototype's ArduSub would be. It sends HEARTBEAT (1 Hz),
//! ATTITUDE (20 Hz), SCALED_PRESSURE2 (10 Hz), BATTERY_STATUS id 1 (10 Hz) and
//! SERVO_OUTPUT_RAW (5 Hz, and at once whenever the outputs change, so that a log holds each
//! input change at its vehicle time) with seeded sensor noise, obeys COMMAND_LONG
//! DO_SET_SERVO with a COMMAND_ACK, and stops the pump and closes the vents when the GCS heartbeat has been
//! missing for 3 s (the GCS failsafe), until heartbeats return. It is a pool: its floor is the
//! model's (`--pool-depth`, docs/model.md §7.9), and it says by STATUSTEXT when the hull
//! touches down on it and when it lifts off.
//!
//! [`VirtualVehicle`] does no I/O and keeps vehicle time (seconds since boot) given by its
//! caller; [`run`] drives it in real time, or `speed` times faster, over a port. Every clock
//! (time_boot_ms, the rates, the failsafe timeout) is vehicle time. The physics is the
//! model's: this module maps servo pulse widths to the model's inputs (through
//! [`crate::decode::LinkModel`]) and the model's state to sensor readings.

mod commands;
mod config;
mod gcs;
pub mod params;
mod run;
pub mod streams;
mod telemetry;

pub use crate::ardupilot::{function_name, servo_free};
pub use config::{
    DEFAULT_POOL_DEPTH_M, FAILSAFE_TIMEOUT_S, InitialFill, Noise, SimConfig, SimStats,
    SimVehicleError,
};
pub use params::ParamTable;
pub use run::{PausingClock, run};
pub use streams::{Schedule, Stream};

use crate::decode::LinkModel;
use crate::frame::{Encoder, FrameParser, Item};
use crate::signing::{Check, Signer};
use mavlink::dialects::ardupilotmega::{MavMessage, MavSeverity, MavType, STATUSTEXT_DATA};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use vbs_model::events::EventKind;
use vbs_model::maneuver::{Inputs, Start, Stepper, Vehicle};
use vbs_model::ode::Options;
use vbs_model::params::{Key, ParamKey};
use vbs_telemetry::output_map::PWM_MIN;

/// The vehicle's system id.
pub const SYSTEM_ID: u8 = 1;
/// The vehicle's component id (MAV_COMP_ID_AUTOPILOT1).
pub const COMPONENT_ID: u8 = 1;
/// ArduSub's MANUAL mode number.
pub const MODE_MANUAL: u32 = 19;
/// What the vehicle writes at boot before its first frame (plain text, as ArduSub's).
pub const BOOT_BANNER: &str = "\r\n\r\nInit ArduSub V4.7.0-dev (vbs-bridge virtual prototype)\r\n\r\nFree RAM: 262144\r\nFW Ver: 4.7.0\r\nSerial 0: MAVLink 2\r\n";
/// The text a STATUSTEXT holds [bytes].
pub const TEXT_LEN: usize = 50;
/// Pulse widths the vehicle accepts in DO_SET_SERVO [µs].
pub const ACCEPTED_PWM_US: (f32, f32) = (800.0, 2200.0);

/// The virtual vehicle's core.
pub struct VirtualVehicle {
    stepper: Stepper,
    /// The leak [N/s] and the time of its next step [s].
    leak: (f64, f64),
    model: LinkModel,
    noise: Noise,
    pwm: [u16; 17],
    encoder: Encoder,
    verifier: Option<Signer>,
    parser: FrameParser,
    rng: ChaCha8Rng,
    schedule: Schedule,
    battery_turn: u8,
    params: ParamTable,
    text_id: u16,
    t: f64,
    last_gcs_s: Option<f64>,
    failsafe: bool,
    failsafe_timeout_s: f64,
    out: Vec<u8>,
    /// The model's events looked at for the floor so far (those up to the vehicle's time
    /// are final: nothing is applied before it).
    events_seen: usize,
    /// Whether the hull rests on the floor, as last announced.
    on_floor: bool,
    /// Counters.
    pub stats: SimStats,
}

/// The vehicle of `params` in a pool `pool_depth` deep (its floor, docs/model.md §7.9) and its
/// start: floating at the surface at the initial fills, or at rest with its CB at
/// `initial_depth`; refused (saying what is allowed) where the fills are out of range, it
/// cannot float, or the pool is shallower than the start. The virtual prototype's and the
/// SITL physics' (`vbs-bridge sitl-physics`) start alike.
pub fn start_in_pool(
    params: &vbs_model::params::Params,
    floating: bool,
    initial_depth: f64,
    initial_fill: InitialFill,
    pool_depth: f64,
) -> Result<(Vehicle, Start), SimVehicleError> {
    if !(pool_depth.is_finite() && pool_depth > 0.0) {
        return Err(SimVehicleError::Pool(format!(
            "--pool-depth {}: not a pool (allowed: a depth of its floor in m, > 0)",
            pool_depth
        )));
    }
    let mut in_pool = params.clone();
    in_pool.environment.floor_depth = Some(pool_depth);
    let vehicle =
        Vehicle::from_params(&in_pool).map_err(|e| SimVehicleError::Vehicle(e.to_string()))?;
    let fill = match initial_fill {
        InitialFill::Neutral => {
            let tanks = vehicle.act.tank_volume + vehicle.act_aft.tank_volume;
            let h = vehicle.body.neutral_water_volume() / tanks;
            if !(0.0..=1.0).contains(&h) {
                return Err(SimVehicleError::Fill(format!(
                    "--initial-fill neutral: the neutral fill is {h:.3}, outside 0-1: these parameters cannot be neutral with equal fills (give --initial-fill H or HF,HA)"
                )));
            }
            [h, h]
        }
        InitialFill::FromParams => [params.actuator.initial_fill; 2],
        InitialFill::Both(h) => [h, h],
        InitialFill::Each(f, a) => [f, a],
    };
    let start = if floating {
        vehicle
            .floating_start(fill)
            .map_err(|error| SimVehicleError::NoFloat {
                fore: fill[0],
                aft: fill[1],
                error,
            })?
    } else {
        Start {
            depth: initial_depth,
            pitch: None,
            fill,
        }
    };
    if let Some(clear) = vehicle.floor_clearance(&start)
        && clear < 0.0
    {
        let lowest = pool_depth - clear;
        return Err(SimVehicleError::Pool(format!(
            "--pool-depth {} m is shallower than the start: the hull's lowest corner is at {lowest:.3} m with its centre of buoyancy at {:.3} m (allowed: a pool deeper than {lowest:.3} m, or a start at most {:.3} m deep)",
            pool_depth,
            start.depth,
            start.depth + clear
        )));
    }
    Ok((vehicle, start))
}

impl VirtualVehicle {
    /// Boot at vehicle time 0, at rest at the initial depth and fills, at the static pitch,
    /// every output at 1100 µs (pump off, selector aft, vents closed).
    pub fn new(cfg: &SimConfig) -> Result<Self, SimVehicleError> {
        let (vehicle, start) = start_in_pool(
            &cfg.params,
            cfg.floating,
            cfg.initial_depth,
            cfg.initial_fill,
            cfg.pool_depth,
        )?;
        let mut params = cfg.params.clone();
        params.environment.floor_depth = Some(cfg.pool_depth);
        let stepper = Stepper::new(vehicle, start, Inputs::default(), Options::with_rtol(1e-8))
            .map_err(|e| SimVehicleError::Model {
                t: 0.0,
                message: e.to_string(),
            })?;
        let mut pwm = [0u16; 17];
        let model = LinkModel::from_params(&cfg.params, None);
        for (servo, _) in &model.map.outputs {
            if let Some(p) = pwm.get_mut(*servo as usize) {
                *p = PWM_MIN as u16;
            }
        }
        let mut v = Self {
            stepper,
            leak: (cfg.leak_n_per_s, config::LEAK_STEP_S),
            model,
            noise: cfg.noise,
            pwm,
            encoder: Encoder::new(
                SYSTEM_ID,
                COMPONENT_ID,
                cfg.signing.as_ref().map(Signer::new),
            ),
            verifier: cfg.signing.as_ref().map(Signer::new),
            parser: FrameParser::new(),
            rng: ChaCha8Rng::seed_from_u64(cfg.seed),
            schedule: Schedule::default(),
            // The first BATTERY_STATUS is the main battery's (id 0).
            battery_turn: 1,
            params: ParamTable::new(&params, &cfg.servo_functions, cfg.battery_capacity_mah),
            text_id: 0,
            t: 0.0,
            last_gcs_s: None,
            failsafe: false,
            failsafe_timeout_s: cfg.failsafe_timeout_s,
            out: Vec::new(),
            events_seen: 0,
            on_floor: false,
            stats: SimStats::default(),
        };
        v.on_floor = v.stepper.system.on_floor();
        for (name, value) in &cfg.ardupilot_params {
            let i = v.params.find(name).ok_or_else(|| {
                SimVehicleError::Param(format!(
                    "--param {name}: not a parameter of this vehicle (allowed: SERVO1..16_FUNCTION, BATT_MONITOR, BATT2_MONITOR, BATT_CAPACITY, BATT2_CAPACITY, ACT_SUPPLY_V, ACT_VENT_MAX; the model's others with --set)"
                ))
            })?;
            if let Some(why) = v.params.refusal(i, *value) {
                return Err(SimVehicleError::Param(format!(
                    "--param {name}={value}: {why}{}",
                    if v.params.params[i].writable() {
                        ""
                    } else {
                        " (give the model's parameters with --set)"
                    }
                )));
            }
            v.params.params[i].value = *value;
            if let params::Kind::Model { key, .. } = &v.params.params[i].kind {
                match key {
                    ParamKey::Table(Key::SupplyVoltage) => {
                        v.model.link.supply_v = f64::from(*value)
                    }
                    ParamKey::Table(Key::VentRatioMax) => {
                        v.model.link.vent_ratio_max = f64::from(*value)
                    }
                    _ => {}
                }
            }
        }
        // Plain text before the first frame, as ArduSub writes at boot (its SITL: 149 bytes).
        v.out.extend_from_slice(BOOT_BANNER.as_bytes());
        v.text(
            MavSeverity::MAV_SEVERITY_INFO,
            "VBS virtual prototype booted",
        );
        Ok(v)
    }

    /// Vehicle time of the next telemetry message [s].
    pub fn next_due(&self) -> f64 {
        self.schedule.next().map_or(f64::INFINITY, |(_, t)| t)
    }

    /// The telemetry schedule (ArduSub's default rates until a ground station asks).
    pub fn schedule(&self) -> &Schedule {
        &self.schedule
    }

    /// Vehicle time so far [s].
    pub fn time(&self) -> f64 {
        self.t
    }

    /// The tanks' fill fractions `[fore, aft]` now.
    pub fn fills(&self) -> [f64; 2] {
        self.stepper.outputs_at(self.t).fill
    }

    /// The failsafe is in force.
    pub fn in_failsafe(&self) -> bool {
        self.failsafe
    }

    /// The hull rests on the pool's floor (as announced, up to the vehicle's time).
    pub fn on_floor(&self) -> bool {
        self.on_floor
    }

    /// The depth of the pool's floor [m].
    pub fn pool_depth(&self) -> f64 {
        self.stepper
            .system
            .body
            .floor
            .map_or(f64::INFINITY, |f| f.depth)
    }

    /// Announce the model's floor events up to vehicle time `t` (each touchdown and lift-off,
    /// as a pool team's operator wants to know), in order: a STATUSTEXT at that time.
    fn announce_floor(&mut self, t: f64) {
        let depth = self.pool_depth();
        while let Some(e) = self.stepper.system.events.get(self.events_seen).copied() {
            if e.t > t {
                break;
            }
            self.events_seen += 1;
            if e.kind != EventKind::Floor {
                continue;
            }
            self.on_floor = !self.on_floor;
            if self.on_floor {
                self.stats.floor_contacts += 1;
                self.text(
                    MavSeverity::MAV_SEVERITY_INFO,
                    &format!("On the pool floor at {depth:.2} m"),
                );
            } else {
                self.text(MavSeverity::MAV_SEVERITY_INFO, "Off the pool floor");
            }
        }
    }

    /// The pulse width of servo `n` now [µs] (0: never set).
    pub fn servo(&self, n: usize) -> u16 {
        self.pwm.get(n).copied().unwrap_or(0)
    }

    /// The model's state `[X, Z, θ, …]` at the current time.
    pub fn state(&self) -> vbs_model::ode::Vector<{ vbs_model::maneuver::STATES }> {
        self.stepper.state_at(self.t)
    }

    /// The bytes to send, taken.
    pub fn take_output(&mut self) -> Vec<u8> {
        std::mem::take(&mut self.out)
    }

    fn send(&mut self, msg: &MavMessage) {
        self.encoder.encode_into(msg, &mut self.out);
        self.stats.sent += 1;
    }

    /// A STATUSTEXT; one longer than a message's 50 bytes goes in chunks of one `id`
    /// (MAVLink 2's `chunk_seq`), the last shorter than 50 (empty if need be) to end it.
    fn text(&mut self, severity: MavSeverity, text: &str) {
        let bytes = text.as_bytes();
        if bytes.len() <= TEXT_LEN {
            self.send(&MavMessage::STATUSTEXT(STATUSTEXT_DATA {
                severity,
                text: text.into(),
                ..STATUSTEXT_DATA::default()
            }));
            return;
        }
        self.text_id = self.text_id.wrapping_add(1).max(1);
        let mut chunks: Vec<&[u8]> = bytes.chunks(TEXT_LEN).collect();
        if bytes.len().is_multiple_of(TEXT_LEN) {
            chunks.push(&[]);
        }
        for (k, c) in chunks.into_iter().enumerate() {
            let mut t = [0u8; TEXT_LEN];
            t[..c.len()].copy_from_slice(c);
            self.send(&MavMessage::STATUSTEXT(STATUSTEXT_DATA {
                severity,
                text: t.into(),
                id: self.text_id,
                chunk_seq: k as u8,
            }));
        }
    }

    fn gauss(&mut self, sigma: f64) -> f64 {
        if sigma == 0.0 {
            return 0.0;
        }
        let z: f64 = StandardNormal.sample(&mut self.rng);
        sigma * z
    }

    fn cover(&mut self, t: f64) -> Result<(), SimVehicleError> {
        // The leak: the buoyancy lost so far, in steps.
        while self.leak.0 > 0.0 && self.leak.1 <= t {
            let (rate, at) = self.leak;
            let model = |e: vbs_model::sim::SimError| SimVehicleError::Model {
                t: at,
                message: e.to_string(),
            };
            self.stepper.cover(at).map_err(model)?;
            self.stepper
                .change_system(at, |v| v.body.external_buoyancy = -rate * at)
                .map_err(model)?;
            self.leak.1 += config::LEAK_STEP_S;
        }
        self.stepper
            .cover(t)
            .map(|_| ())
            .map_err(|e| SimVehicleError::Model {
                t,
                message: e.to_string(),
            })
    }

    /// Let vehicle time run to `t`: every telemetry message due is sent (sampled at its own
    /// time), the failsafe triggers at its time.
    pub fn advance(&mut self, t: f64) -> Result<(), SimVehicleError> {
        loop {
            let fs = match (self.failsafe, self.last_gcs_s) {
                (false, Some(last)) => last + self.failsafe_timeout_s,
                _ => f64::INFINITY,
            };
            let (stream, due) = self
                .schedule
                .next()
                .unwrap_or((Stream::Heartbeat, f64::INFINITY));
            if fs <= due && fs <= t {
                self.trigger_failsafe(fs)?;
                continue;
            }
            if due > t {
                break;
            }
            self.cover(due)?;
            self.announce_floor(due);
            self.emit(stream, due)?;
            self.schedule.sent(stream);
        }
        self.cover(t)?;
        self.announce_floor(t);
        self.t = self.t.max(t);
        Ok(())
    }

    /// Skip telemetry due more than `max_lag` before `t` (the host stalled: better a gap than
    /// a burst).
    pub fn skip_lagging(&mut self, t: f64, max_lag: f64) {
        self.schedule.skip_lagging(t, max_lag);
    }

    fn trigger_failsafe(&mut self, t: f64) -> Result<(), SimVehicleError> {
        self.failsafe = true;
        self.stats.failsafes += 1;
        for (servo, o) in self.model.map.outputs.clone() {
            use vbs_telemetry::output_map::Output as O;
            if matches!(
                o,
                O::Pump | O::PumpFore | O::PumpAft | O::VentFore | O::VentAft
            ) {
                self.pwm[servo as usize] = PWM_MIN as u16;
            }
        }
        self.apply(t)?;
        self.emit(Stream::Servo, t)?;
        self.text(
            MavSeverity::MAV_SEVERITY_CRITICAL,
            "Failsafe: GCS heartbeat lost, pump off, vents closed",
        );
        Ok(())
    }

    fn apply(&mut self, t: f64) -> Result<(), SimVehicleError> {
        let pwm = self.pwm;
        let f = self.model.fractions_of_pwm(|n| {
            pwm.get(n as usize)
                .filter(|&&p| p != 0)
                .map(|&p| f64::from(p))
        });
        let inputs = self.model.inputs(&f);
        self.cover(t)?;
        self.stepper
            .set_inputs(t, inputs)
            .map_err(|e| SimVehicleError::Model {
                t,
                message: e.to_string(),
            })
    }

    /// Bytes received at vehicle time `t` (telemetry up to `t` is sent first). A GCS
    /// heartbeat among them counts before time advances to `t`: bytes that waited in the
    /// port while this process was held up (a loaded host) arrived by `t`, and the failsafe
    /// must not trip on a heartbeat that was there in time. Nothing arrives before the
    /// vehicle time already simulated: a `t` behind it is taken as that time (a command
    /// applied earlier would rewind the model past telemetry already sent, whose samples and
    /// the command's echo would then tell two stories).
    pub fn receive(&mut self, t: f64, bytes: &[u8]) -> Result<(), SimVehicleError> {
        let t = t.max(self.t);
        let mut frames: Vec<(Vec<u8>, bool, u8, u8)> = Vec::new();
        self.parser.push(bytes, |it| {
            if let Item::Frame(f) = it {
                frames.push((f.bytes.to_vec(), f.signed, f.system_id, f.component_id));
            }
        });
        let mut msgs = Vec::with_capacity(frames.len());
        for (bytes, signed, sys, comp) in frames {
            if sys == SYSTEM_ID && comp == COMPONENT_ID {
                continue; // our own, echoed
            }
            if let Some(v) = &self.verifier
                && v.check(&bytes, signed) != Check::Verified
            {
                self.stats.ignored_unsigned += 1;
                continue;
            }
            if let Some(msg) = crate::frame::decode_frame(&bytes) {
                msgs.push((msg, sys, comp));
            }
        }
        let gcs_alive = msgs.iter().any(
            |(m, _, _)| matches!(m, MavMessage::HEARTBEAT(h) if h.mavtype == MavType::MAV_TYPE_GCS),
        );
        if gcs_alive && !self.failsafe && self.last_gcs_s.is_some() {
            self.last_gcs_s = Some(t);
        }
        self.advance(t)?;
        for (msg, sys, comp) in msgs {
            match msg {
                MavMessage::HEARTBEAT(h) if h.mavtype == MavType::MAV_TYPE_GCS => {
                    self.stats.gcs_heartbeats += 1;
                    self.last_gcs_s = Some(t);
                    if self.failsafe {
                        self.failsafe = false;
                        self.text(
                            MavSeverity::MAV_SEVERITY_INFO,
                            "GCS heartbeat regained: failsafe cleared",
                        );
                    }
                }
                MavMessage::COMMAND_LONG(c) if for_us(c.target_system) => {
                    self.command(t, &c, sys, comp)?;
                }
                MavMessage::PARAM_REQUEST_LIST(r) if for_us(r.target_system) => {
                    self.on_param_request_list();
                }
                MavMessage::PARAM_REQUEST_READ(r) if for_us(r.target_system) => {
                    self.on_param_request_read(&r);
                }
                MavMessage::PARAM_SET(r) if for_us(r.target_system) => self.on_param_set(t, &r)?,
                MavMessage::FILE_TRANSFER_PROTOCOL(f) if for_us(f.target_system) => {
                    self.on_ftp(&f, sys, comp);
                }
                #[allow(deprecated)]
                MavMessage::REQUEST_DATA_STREAM(r) if for_us(r.target_system) => {
                    self.schedule.request_data_stream(
                        t,
                        r.req_stream_id,
                        r.req_message_rate,
                        r.start_stop != 0,
                    );
                }
                _ => {}
            }
        }
        Ok(())
    }
}

/// A message for `target_system` is for this vehicle (0: for every system).
fn for_us(target_system: u8) -> bool {
    target_system == 0 || target_system == SYSTEM_ID
}

/// The parameters a ground station sees (see [`params`]).
impl VirtualVehicle {
    /// The parameter table.
    pub fn params(&self) -> &ParamTable {
        &self.params
    }
}

#[cfg(test)]
mod tests;
