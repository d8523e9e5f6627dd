//! The virtual prototype: the model of a parameter set (a [`vbs_model::maneuver::Stepper`])
//! behind a MAVLink link, as the pool prototype's ArduSub would be. It sends HEARTBEAT (1 Hz),
//! ATTITUDE (20 Hz), SCALED_PRESSURE2 (10 Hz), BATTERY_STATUS id 1 (10 Hz) and
//! SERVO_OUTPUT_RAW (5 Hz, and at once whenever the outputs change, so that a log holds each
//! input change at its vehicle time) with seeded sensor noise, obeys COMMAND_LONG
//! DO_SET_SERVO with a COMMAND_ACK, and stops the pump and closes the vents when the GCS heartbeat has been
//! missing for 3 s (the GCS failsafe), until heartbeats return.
//!
//! [`VirtualVehicle`] does no I/O and keeps vehicle time (seconds since boot) given by its
//! caller; [`run`] drives it in real time, or `speed` times faster, over a port. Every clock
//! (time_boot_ms, the rates, the failsafe timeout) is vehicle time. The physics is the
//! model's: this module maps servo pulse widths to the model's inputs (through
//! [`crate::decode::LinkModel`]) and the model's state to sensor readings.

use crate::decode::{LinkModel, PUMP_BATTERY_ID, PUMP_CURRENT_AFT_NAME, PUMP_CURRENT_FORE_NAME};
use crate::frame::{Encoder, FrameParser, Item};
use crate::signing::{Check, Signer, SigningKey};
use mavlink::dialects::ardupilotmega::{
    ATTITUDE_DATA, BATTERY_STATUS_DATA, COMMAND_ACK_DATA, COMMAND_LONG_DATA, HEARTBEAT_DATA,
    MavAutopilot, MavBatteryFunction, MavBatteryType, MavCmd, MavMessage, MavModeFlag, MavResult,
    MavSeverity, MavState, MavType, NAMED_VALUE_FLOAT_DATA, SCALED_PRESSURE2_DATA,
    SERVO_OUTPUT_RAW_DATA, STATUSTEXT_DATA,
};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use std::io::{ErrorKind, Read, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use vbs_model::maneuver::{Inputs, Q, Start, Stepper, THETA, Vehicle, Z};
use vbs_model::ode::Options;
use vbs_model::params::{Params, Topology};
use vbs_telemetry::output_map::PWM_MIN;

/// The vehicle's system id.
pub const SYSTEM_ID: u8 = 1;
/// The vehicle's component id (MAV_COMP_ID_AUTOPILOT1).
pub const COMPONENT_ID: u8 = 1;
/// ArduSub's MANUAL mode number.
pub const MODE_MANUAL: u32 = 19;
/// GCS failsafe timeout [s of vehicle time].
pub const FAILSAFE_TIMEOUT_S: f64 = 3.0;
/// Pulse widths the vehicle accepts in DO_SET_SERVO [µs].
pub const ACCEPTED_PWM_US: (f32, f32) = (800.0, 2200.0);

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

/// Telemetry streams and their periods [s of vehicle time].
pub const STREAMS: [(Stream, f64); 5] = [
    (Stream::Heartbeat, 1.0),
    (Stream::Attitude, 0.05),
    (Stream::Pressure, 0.1),
    (Stream::Battery, 0.1),
    (Stream::Servo, 0.2),
];

/// A telemetry stream.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stream {
    /// HEARTBEAT.
    Heartbeat,
    /// ATTITUDE.
    Attitude,
    /// SCALED_PRESSURE2.
    Pressure,
    /// BATTERY_STATUS (and the per-pump NAMED_VALUE_FLOATs with a pump per tank).
    Battery,
    /// SERVO_OUTPUT_RAW.
    Servo,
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
    /// Signing key: sign telemetry, obey only signed and verified frames.
    pub signing: Option<SigningKey>,
    /// GCS failsafe timeout [s of vehicle time].
    pub failsafe_timeout_s: f64,
}

impl SimConfig {
    /// The defaults for `params`: 1 m deep, neutral fills, seed 0, the default noise (the
    /// command's default is a floating start: `floating`, fills from the params).
    pub fn new(params: Params) -> Self {
        Self {
            params,
            seed: 0,
            noise: Noise::scaled(1.0),
            initial_depth: 1.0,
            floating: false,
            initial_fill: InitialFill::Neutral,
            signing: None,
            failsafe_timeout_s: FAILSAFE_TIMEOUT_S,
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
}

/// The virtual vehicle's core.
pub struct VirtualVehicle {
    stepper: Stepper,
    model: LinkModel,
    noise: Noise,
    pwm: [u16; 17],
    encoder: Encoder,
    verifier: Option<Signer>,
    parser: FrameParser,
    rng: ChaCha8Rng,
    next: [f64; 5],
    t: f64,
    last_gcs_s: Option<f64>,
    failsafe: bool,
    failsafe_timeout_s: f64,
    out: Vec<u8>,
    /// Counters.
    pub stats: SimStats,
}

impl VirtualVehicle {
    /// Boot at vehicle time 0, at rest at the initial depth and fills, at the static pitch,
    /// every output at 1100 µs (pump off, selector aft, vents closed).
    pub fn new(cfg: &SimConfig) -> Result<Self, SimVehicleError> {
        let vehicle = Vehicle::from_params(&cfg.params)
            .map_err(|e| SimVehicleError::Vehicle(e.to_string()))?;
        let fill = match cfg.initial_fill {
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
            InitialFill::FromParams => [cfg.params.actuator.initial_fill; 2],
            InitialFill::Both(h) => [h, h],
            InitialFill::Each(f, a) => [f, a],
        };
        let start = if cfg.floating {
            vehicle
                .floating_start(fill)
                .map_err(|error| SimVehicleError::NoFloat {
                    fore: fill[0],
                    aft: fill[1],
                    error,
                })?
        } else {
            Start {
                depth: cfg.initial_depth,
                pitch: None,
                fill,
            }
        };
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
        // Streams staggered as an autopilot's scheduler would, but BATTERY_STATUS right after
        // SCALED_PRESSURE2 of the same instant: it has no timestamp, and a reader places it at
        // the time of the stamped message it follows (to the millisecond, which a pump's start
        // transient needs).
        let offsets = [0.0, 0.0, 0.02, 0.02, 0.03];
        let mut v = Self {
            stepper,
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
            next: offsets,
            t: 0.0,
            last_gcs_s: None,
            failsafe: false,
            failsafe_timeout_s: cfg.failsafe_timeout_s,
            out: Vec::new(),
            stats: SimStats::default(),
        };
        v.text(
            MavSeverity::MAV_SEVERITY_INFO,
            "VBS virtual prototype booted",
        );
        Ok(v)
    }

    /// Vehicle time of the next telemetry message [s].
    pub fn next_due(&self) -> f64 {
        self.next.iter().copied().fold(f64::INFINITY, f64::min)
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

    fn text(&mut self, severity: MavSeverity, text: &str) {
        self.send(&MavMessage::STATUSTEXT(STATUSTEXT_DATA {
            severity,
            text: text.into(),
            ..STATUSTEXT_DATA::default()
        }));
    }

    fn gauss(&mut self, sigma: f64) -> f64 {
        if sigma == 0.0 {
            return 0.0;
        }
        let z: f64 = StandardNormal.sample(&mut self.rng);
        sigma * z
    }

    fn cover(&mut self, t: f64) -> Result<(), SimVehicleError> {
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
            let (k, due) =
                self.next
                    .iter()
                    .copied()
                    .enumerate()
                    .fold(
                        (0, f64::INFINITY),
                        |a, (k, d)| if d < a.1 { (k, d) } else { a },
                    );
            if fs <= due && fs <= t {
                self.trigger_failsafe(fs)?;
                continue;
            }
            if due > t {
                break;
            }
            self.emit(STREAMS[k].0, due)?;
            self.next[k] = due + STREAMS[k].1;
        }
        self.t = self.t.max(t);
        Ok(())
    }

    /// Skip telemetry due more than `max_lag` before `t` (the host stalled: better a gap than
    /// a burst).
    pub fn skip_lagging(&mut self, t: f64, max_lag: f64) {
        for n in &mut self.next {
            if t - *n > max_lag {
                *n = t;
            }
        }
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
        self.stepper.set_inputs(t, inputs);
        Ok(())
    }

    fn emit(&mut self, s: Stream, t: f64) -> Result<(), SimVehicleError> {
        self.cover(t)?;
        let ms = (t * 1000.0).round() as u32;
        match s {
            Stream::Heartbeat => {
                let msg = MavMessage::HEARTBEAT(HEARTBEAT_DATA {
                    custom_mode: MODE_MANUAL,
                    mavtype: MavType::MAV_TYPE_SUBMARINE,
                    autopilot: MavAutopilot::MAV_AUTOPILOT_ARDUPILOTMEGA,
                    base_mode: MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED,
                    system_status: if self.failsafe {
                        MavState::MAV_STATE_CRITICAL
                    } else {
                        MavState::MAV_STATE_ACTIVE
                    },
                    mavlink_version: 3,
                });
                self.send(&msg);
            }
            Stream::Attitude => {
                let y = self.stepper.state_at(t);
                let (na, nr) = (self.noise.angle_rad, self.noise.rate_rad_s);
                let msg = MavMessage::ATTITUDE(ATTITUDE_DATA {
                    time_boot_ms: ms,
                    roll: self.gauss(na) as f32,
                    pitch: (y[THETA] + self.gauss(na)) as f32,
                    yaw: self.gauss(na) as f32,
                    rollspeed: self.gauss(nr) as f32,
                    pitchspeed: (y[Q] + self.gauss(nr)) as f32,
                    yawspeed: self.gauss(nr) as f32,
                });
                self.send(&msg);
            }
            Stream::Pressure => {
                let y = self.stepper.state_at(t);
                let p = self.stepper.system.act.ambient_pressure(y[Z]);
                let p = p + self.gauss(self.noise.pressure_pa);
                let msg = MavMessage::SCALED_PRESSURE2(SCALED_PRESSURE2_DATA {
                    time_boot_ms: ms,
                    press_abs: (p / 100.0) as f32,
                    press_diff: 0.0,
                    temperature: 1500,
                    temperature_press_diff: 0,
                });
                self.send(&msg);
            }
            Stream::Battery => {
                let o = self.stepper.outputs_at(t);
                let total = o.current[0] + o.current[1] + self.gauss(self.noise.current_a);
                let mut voltages = [u16::MAX; 10];
                voltages[0] = (self.model.supply_v * 1000.0).round().clamp(0.0, 65534.0) as u16;
                let msg = MavMessage::BATTERY_STATUS(BATTERY_STATUS_DATA {
                    id: PUMP_BATTERY_ID,
                    // In cA; −1 would mean "not measured": −0.01 A is sent as 0.
                    current_battery: match (total * 100.0).round().clamp(-32768.0, 32767.0) as i16 {
                        -1 => 0,
                        c => c,
                    },
                    voltages,
                    current_consumed: -1,
                    energy_consumed: (o.energy / 100.0).round() as i32,
                    temperature: i16::MAX,
                    battery_function: MavBatteryFunction::MAV_BATTERY_FUNCTION_PROPULSION,
                    mavtype: MavBatteryType::MAV_BATTERY_TYPE_LIPO,
                    battery_remaining: -1,
                    ..BATTERY_STATUS_DATA::default()
                });
                self.send(&msg);
                if self.model.topology == Topology::PumpPerTank {
                    for (name, i) in [
                        (PUMP_CURRENT_FORE_NAME, o.current[0]),
                        (PUMP_CURRENT_AFT_NAME, o.current[1]),
                    ] {
                        let value = (i + self.gauss(self.noise.current_a)) as f32;
                        self.send(&MavMessage::NAMED_VALUE_FLOAT(NAMED_VALUE_FLOAT_DATA {
                            time_boot_ms: ms,
                            value,
                            name: name.into(),
                        }));
                    }
                }
            }
            Stream::Servo => {
                let p = &self.pwm;
                let msg = MavMessage::SERVO_OUTPUT_RAW(SERVO_OUTPUT_RAW_DATA {
                    time_usec: (t * 1e6).round() as u64 as u32,
                    port: 0,
                    servo1_raw: p[1],
                    servo2_raw: p[2],
                    servo3_raw: p[3],
                    servo4_raw: p[4],
                    servo5_raw: p[5],
                    servo6_raw: p[6],
                    servo7_raw: p[7],
                    servo8_raw: p[8],
                    servo9_raw: p[9],
                    servo10_raw: p[10],
                    servo11_raw: p[11],
                    servo12_raw: p[12],
                    servo13_raw: p[13],
                    servo14_raw: p[14],
                    servo15_raw: p[15],
                    servo16_raw: p[16],
                });
                self.send(&msg);
            }
        }
        Ok(())
    }

    /// Bytes received at vehicle time `t` (telemetry up to `t` is sent first). A GCS
    /// heartbeat among them counts before time advances to `t`: bytes that waited in the
    /// port while this process was held up (a loaded host) arrived by `t`, and the failsafe
    /// must not trip on a heartbeat that was there in time.
    pub fn receive(&mut self, t: f64, bytes: &[u8]) -> Result<(), SimVehicleError> {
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
                MavMessage::COMMAND_LONG(c)
                    if c.target_system == 0 || c.target_system == SYSTEM_ID =>
                {
                    self.command(t, &c, sys, comp)?;
                }
                _ => {}
            }
        }
        Ok(())
    }

    fn command(
        &mut self,
        t: f64,
        c: &COMMAND_LONG_DATA,
        sys: u8,
        comp: u8,
    ) -> Result<(), SimVehicleError> {
        let servo = c.param1;
        let pwm = c.param2;
        let (result, param2) = if c.command != MavCmd::MAV_CMD_DO_SET_SERVO {
            (MavResult::MAV_RESULT_UNSUPPORTED, 0)
        } else if !(servo.is_finite()
            && servo.fract() == 0.0
            && (1.0..=16.0).contains(&servo)
            && pwm.is_finite()
            && (ACCEPTED_PWM_US.0..=ACCEPTED_PWM_US.1).contains(&pwm))
        {
            (MavResult::MAV_RESULT_DENIED, 0)
        } else if self.failsafe {
            (MavResult::MAV_RESULT_TEMPORARILY_REJECTED, servo as i32)
        } else {
            self.pwm[servo as usize] = pwm.round() as u16;
            self.apply(t)?;
            // Report the outputs at the instant they changed, besides the 5 Hz stream: the
            // log then carries each input change at its exact vehicle time.
            self.emit(Stream::Servo, t)?;
            (MavResult::MAV_RESULT_ACCEPTED, servo as i32)
        };
        if result == MavResult::MAV_RESULT_ACCEPTED {
            self.stats.accepted += 1;
        } else {
            self.stats.refused += 1;
        }
        self.send(&MavMessage::COMMAND_ACK(COMMAND_ACK_DATA {
            command: c.command,
            result,
            progress: 0,
            result_param2: param2,
            target_system: sys,
            target_component: comp,
        }));
        Ok(())
    }
}

/// Drive `v` in real time (× `speed`) over `port` until `stop` is set; `reopen` gives a new
/// port when the old one fails (None: stop).
pub fn run<P: Read + Write>(
    v: &mut VirtualVehicle,
    mut port: P,
    speed: f64,
    stop: &AtomicBool,
    mut set_timeout: impl FnMut(&mut P, std::time::Duration),
    mut on_full: impl FnMut(&mut P),
    mut reopen: impl FnMut() -> Option<P>,
) -> Result<(), SimVehicleError> {
    let start = std::time::Instant::now();
    let mut buf = vec![0u8; 4096];
    let vt = |s: &std::time::Instant| s.elapsed().as_secs_f64() * speed;
    while !stop.load(Ordering::Relaxed) {
        let t = vt(&start);
        v.skip_lagging(t, 1.0);
        v.advance(t)?;
        let out = v.take_output();
        let mut failed = false;
        if !out.is_empty() {
            match port.write_all(&out) {
                Ok(()) => {}
                Err(e) if matches!(e.kind(), ErrorKind::TimedOut | ErrorKind::WouldBlock) => {
                    // Nobody reads: drop what waits in the pty so a later reader gets fresh data.
                    on_full(&mut port);
                }
                Err(_) => failed = true,
            }
        }
        let wait = ((v.next_due() - vt(&start)) / speed).clamp(0.001, 0.02);
        set_timeout(&mut port, std::time::Duration::from_secs_f64(wait));
        match port.read(&mut buf) {
            Ok(0) => failed = true,
            Ok(n) => {
                let t = vt(&start);
                v.receive(t, &buf[..n])?;
            }
            Err(e)
                if matches!(
                    e.kind(),
                    ErrorKind::TimedOut | ErrorKind::WouldBlock | ErrorKind::Interrupted
                ) => {}
            Err(_) => failed = true,
        }
        if failed {
            loop {
                if stop.load(Ordering::Relaxed) {
                    return Ok(());
                }
                std::thread::sleep(std::time::Duration::from_millis(200));
                v.advance(vt(&start))?;
                v.take_output();
                if let Some(p) = reopen() {
                    port = p;
                    break;
                }
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::frame::Encoder;
    use crate::record::{GCS_COMPONENT_ID, GCS_SYSTEM_ID};

    fn decode_all(bytes: &[u8]) -> Vec<MavMessage> {
        let mut p = FrameParser::new();
        let mut v = Vec::new();
        p.push(bytes, |it| {
            if let Item::Frame(f) = it {
                v.push(f.decode().unwrap());
            }
        });
        v
    }

    fn gcs_hb() -> MavMessage {
        MavMessage::HEARTBEAT(HEARTBEAT_DATA {
            mavtype: MavType::MAV_TYPE_GCS,
            ..HEARTBEAT_DATA::default()
        })
    }

    fn set_servo(servo: f32, pwm: f32) -> MavMessage {
        MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
            command: MavCmd::MAV_CMD_DO_SET_SERVO,
            param1: servo,
            param2: pwm,
            target_system: 1,
            target_component: 1,
            ..COMMAND_LONG_DATA::default()
        })
    }

    #[test]
    fn telemetry_rates_and_a_neutral_start_at_rest() {
        let cfg = SimConfig::new(Params::demo_platform().unwrap());
        let mut v = VirtualVehicle::new(&cfg).unwrap();
        v.advance(10.0 - 1e-9).unwrap();
        let msgs = decode_all(&v.take_output());
        let count = |f: fn(&MavMessage) -> bool| msgs.iter().filter(|m| f(m)).count();
        assert_eq!(count(|m| matches!(m, MavMessage::ATTITUDE(_))), 200);
        assert_eq!(count(|m| matches!(m, MavMessage::SCALED_PRESSURE2(_))), 100);
        assert_eq!(count(|m| matches!(m, MavMessage::BATTERY_STATUS(_))), 100);
        assert_eq!(count(|m| matches!(m, MavMessage::SERVO_OUTPUT_RAW(_))), 50);
        assert_eq!(count(|m| matches!(m, MavMessage::HEARTBEAT(_))), 10);
        // Neutral and at rest: after 10 s the depth has hardly changed.
        let y = v.state();
        assert!((y[Z] - 1.0).abs() < 1e-3, "depth {}", y[Z]);
        // The pressure reads p_atm + rho g Z (within the noise).
        let p: Vec<f64> = msgs
            .iter()
            .filter_map(|m| match m {
                MavMessage::SCALED_PRESSURE2(p) => Some(f64::from(p.press_abs) * 100.0),
                _ => None,
            })
            .collect();
        let mean = p.iter().sum::<f64>() / p.len() as f64;
        assert!((mean - (101325.0 + 9810.0)).abs() < 10.0, "{mean}");
    }

    #[test]
    fn obeys_set_servo_with_acks_and_the_failsafe_stops_the_pump() {
        let cfg = SimConfig::new(Params::demo_platform().unwrap());
        let mut v = VirtualVehicle::new(&cfg).unwrap();
        let mut gcs = Encoder::new(GCS_SYSTEM_ID, GCS_COMPONENT_ID, None);
        v.receive(0.5, &gcs.encode(&gcs_hb())).unwrap();
        v.receive(0.6, &gcs.encode(&set_servo(10.0, 1900.0)))
            .unwrap();
        v.receive(0.7, &gcs.encode(&set_servo(9.0, 1900.0)))
            .unwrap();
        v.receive(0.8, &gcs.encode(&set_servo(3.0, 5000.0)))
            .unwrap();
        let msgs = decode_all(&v.take_output());
        let acks: Vec<_> = msgs
            .iter()
            .filter_map(|m| match m {
                MavMessage::COMMAND_ACK(a) => Some((a.result, a.result_param2)),
                _ => None,
            })
            .collect();
        assert_eq!(
            acks,
            vec![
                (MavResult::MAV_RESULT_ACCEPTED, 10),
                (MavResult::MAV_RESULT_ACCEPTED, 9),
                (MavResult::MAV_RESULT_DENIED, 0)
            ]
        );
        assert_eq!((v.servo(9), v.servo(10)), (1900, 1900));
        // Pumping into the fore tank: the current flows and the fore tank fills.
        v.advance(2.0).unwrap();
        let fill0 = v.stepper.outputs_at(2.0).fill[0];
        v.advance(3.4).unwrap();
        let o = v.stepper.outputs_at(3.4);
        assert!(o.current[0] > 0.1, "{:?}", o.current);
        assert!(o.fill[0] > fill0);
        assert!(!v.in_failsafe());
        // No heartbeat since 0.5 s: the failsafe at 3.5 s.
        v.advance(3.6).unwrap();
        assert!(v.in_failsafe());
        assert_eq!(v.servo(9), 1100);
        assert_eq!(v.servo(10), 1900, "the selector stays");
        let msgs = decode_all(&v.take_output());
        assert!(msgs.iter().any(|m| matches!(m, MavMessage::STATUSTEXT(t) if t.severity == MavSeverity::MAV_SEVERITY_CRITICAL)));
        v.receive(3.7, &gcs.encode(&set_servo(9.0, 1900.0)))
            .unwrap();
        assert_eq!(v.servo(9), 1100, "refused in failsafe");
        v.receive(4.0, &gcs.encode(&gcs_hb())).unwrap();
        assert!(!v.in_failsafe());
        v.receive(4.1, &gcs.encode(&set_servo(9.0, 1500.0)))
            .unwrap();
        assert_eq!(v.servo(9), 1500);
        assert_eq!(v.stats.failsafes, 1);
    }

    #[test]
    fn a_heartbeat_that_waited_in_the_port_while_the_vehicle_was_held_up_keeps_the_failsafe_off() {
        let cfg = SimConfig::new(Params::demo_platform().unwrap());
        let mut v = VirtualVehicle::new(&cfg).unwrap();
        let mut gcs = Encoder::new(GCS_SYSTEM_ID, GCS_COMPONENT_ID, None);
        v.receive(0.5, &gcs.encode(&gcs_hb())).unwrap();
        // The process was held up 4.5 s (vehicle time); a heartbeat waited for it.
        v.receive(5.0, &gcs.encode(&gcs_hb())).unwrap();
        assert!(!v.in_failsafe());
        assert_eq!(v.stats.failsafes, 0);
        // Without one, the failsafe trips 3 s after the last.
        v.receive(8.5, &gcs.encode(&set_servo(9.0, 1500.0)))
            .unwrap();
        assert!(v.in_failsafe());
        assert_eq!(v.stats.failsafes, 1);
    }

    #[test]
    fn with_a_key_unsigned_commands_are_ignored() {
        let key = SigningKey::from_text("pool").unwrap();
        let mut cfg = SimConfig::new(Params::demo_platform().unwrap());
        cfg.signing = Some(key.clone());
        let mut v = VirtualVehicle::new(&cfg).unwrap();
        let mut plain = Encoder::new(GCS_SYSTEM_ID, GCS_COMPONENT_ID, None);
        let mut signed = Encoder::new(GCS_SYSTEM_ID, GCS_COMPONENT_ID, Some(Signer::new(&key)));
        v.receive(0.1, &plain.encode(&set_servo(9.0, 1900.0)))
            .unwrap();
        assert_eq!(v.servo(9), 1100);
        assert_eq!(v.stats.ignored_unsigned, 1);
        v.receive(0.2, &signed.encode(&set_servo(9.0, 1900.0)))
            .unwrap();
        assert_eq!(v.servo(9), 1900);
        let out = v.take_output();
        let mut p = FrameParser::new();
        let mut all_signed = true;
        p.push(&out, |it| {
            if let Item::Frame(f) = it {
                all_signed &= f.signed;
            }
        });
        assert!(all_signed, "telemetry is signed");
    }

    #[test]
    fn seeded_noise_is_reproducible() {
        let cfg = SimConfig::new(Params::demo_platform().unwrap());
        let run = || {
            let mut v = VirtualVehicle::new(&cfg).unwrap();
            v.advance(2.0).unwrap();
            v.take_output()
        };
        assert_eq!(run(), run());
        let mut other = cfg.clone();
        other.seed = 7;
        let mut v = VirtualVehicle::new(&other).unwrap();
        v.advance(2.0).unwrap();
        assert_ne!(v.take_output(), run());
    }

    fn pressures(msgs: &[MavMessage]) -> Vec<f64> {
        msgs.iter()
            .filter_map(|m| match m {
                MavMessage::SCALED_PRESSURE2(p) => Some(f64::from(p.press_abs) * 100.0),
                _ => None,
            })
            .collect()
    }

    #[test]
    fn a_floating_start_rests_at_the_model_s_floating_equilibrium_and_reads_its_depth() {
        let params = Params::demo_platform().unwrap();
        let mut cfg = SimConfig::new(params.clone());
        cfg.floating = true;
        cfg.initial_fill = InitialFill::FromParams;
        let mut v = VirtualVehicle::new(&cfg).unwrap();
        // The model's own floating equilibrium at the params' fills (0.4 both).
        let want = Vehicle::from_params(&params)
            .unwrap()
            .floating_start([params.actuator.initial_fill; 2])
            .unwrap();
        let y0 = v.state();
        assert_eq!((y0[Z], y0[THETA]), (want.depth, want.pitch.unwrap()));
        assert!(want.depth > 0.0 && want.depth < 0.1, "{want:?}");
        v.advance(10.0).unwrap();
        let y = v.state();
        assert!((y[Z] - want.depth).abs() < 1e-4, "drifted to {}", y[Z]);
        assert!((y[THETA] - y0[THETA]).abs() < 1e-4, "pitch {}", y[THETA]);
        // press_abs = p_atm + rho g Z (noise sigma 20 Pa over ~100 samples: 2 Pa).
        let p = pressures(&decode_all(&v.take_output()));
        let mean = p.iter().sum::<f64>() / p.len() as f64;
        let expect =
            params.environment.p_atm + params.environment.rho * params.environment.g * want.depth;
        assert!((mean - expect).abs() < 10.0, "{mean} vs {expect}");
    }

    #[test]
    fn the_depth_sensor_above_the_surface_reads_the_atmosphere() {
        let params = Params::demo_platform().unwrap();
        let mut cfg = SimConfig::new(params.clone());
        cfg.noise = Noise::scaled(0.0);
        cfg.initial_depth = -0.5; // the CB half a metre above the water, falling
        let mut v = VirtualVehicle::new(&cfg).unwrap();
        v.advance(0.1).unwrap();
        assert!(v.state()[Z] < -0.4);
        let p = pressures(&decode_all(&v.take_output()));
        assert!(!p.is_empty());
        for x in p {
            // f32 hPa: 101325 Pa to 1e-2 Pa.
            assert!((x - params.environment.p_atm).abs() < 0.01, "{x}");
        }
    }

    #[test]
    fn heavy_at_the_fills_there_is_no_floating_start_and_the_error_names_w_minus_b() {
        let mut cfg = SimConfig::new(Params::demo_platform().unwrap());
        cfg.floating = true;
        cfg.initial_fill = InitialFill::Both(0.9);
        let e = VirtualVehicle::new(&cfg).err().unwrap().to_string();
        assert!(
            e.contains("--initial-depth float at fills 0.9000 fore, 0.9000 aft"),
            "{e}"
        );
        assert!(e.contains("W - B = 0.4675"), "{e}");
        assert!(e.contains("allowed: fills at which it is light"), "{e}");
    }

    #[test]
    fn initial_fill_forms() {
        assert_eq!(InitialFill::parse("neutral"), Ok(InitialFill::Neutral));
        assert_eq!(InitialFill::parse("0.5"), Ok(InitialFill::Both(0.5)));
        assert_eq!(
            InitialFill::parse("0.4,0.6"),
            Ok(InitialFill::Each(0.4, 0.6))
        );
        assert!(
            InitialFill::parse("1.5")
                .unwrap_err()
                .contains("outside 0-1")
        );
        assert!(InitialFill::parse("x").unwrap_err().contains("allowed"));
    }
}
