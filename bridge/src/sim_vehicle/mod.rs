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

mod config;
mod run;

pub use config::{FAILSAFE_TIMEOUT_S, InitialFill, Noise, SimConfig, SimStats, SimVehicleError};
pub use run::run;

use crate::decode::{LinkModel, PUMP_BATTERY_ID, PUMP_CURRENT_AFT_NAME, PUMP_CURRENT_FORE_NAME};
use crate::frame::{Encoder, FrameParser, Item};
use crate::signing::{Check, Signer};
use mavlink::dialects::ardupilotmega::{
    ATTITUDE_DATA, BATTERY_STATUS_DATA, COMMAND_ACK_DATA, COMMAND_LONG_DATA, HEARTBEAT_DATA,
    MavAutopilot, MavBatteryFunction, MavBatteryType, MavCmd, MavMessage, MavModeFlag, MavResult,
    MavSeverity, MavState, MavType, NAMED_VALUE_FLOAT_DATA, SCALED_PRESSURE2_DATA,
    SERVO_OUTPUT_RAW_DATA, STATUSTEXT_DATA,
};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use vbs_model::maneuver::{Inputs, Q, Start, Stepper, THETA, Vehicle, Z};
use vbs_model::ode::Options;
use vbs_model::params::Topology;
use vbs_telemetry::output_map::PWM_MIN;

/// The vehicle's system id.
pub const SYSTEM_ID: u8 = 1;
/// The vehicle's component id (MAV_COMP_ID_AUTOPILOT1).
pub const COMPONENT_ID: u8 = 1;
/// ArduSub's MANUAL mode number.
pub const MODE_MANUAL: u32 = 19;
/// Pulse widths the vehicle accepts in DO_SET_SERVO [µs].
pub const ACCEPTED_PWM_US: (f32, f32) = (800.0, 2200.0);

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

#[cfg(test)]
mod tests;
