//! MAVLink messages → the telemetry topics of docs/interfaces.md §7, and the servo outputs' physical
//! meaning (the output map and the params): one place, used by the recorder to decode what the
//! vehicle reports and by the virtual vehicle to apply what it is told.

use mavlink::dialects::ardupilotmega::{
    BATTERY_STATUS_DATA, MavCmd, MavMessage, MavResult, MavSeverity, MavState, MavType,
    SERVO_OUTPUT_RAW_DATA, STATUSTEXT_DATA,
};
use vbs_link::Link;
use vbs_model::params::{Params, Topology};
use vbs_telemetry::{Actuators, Attitude, Depth, Level, Pump};

/// Name of the NAMED_VALUE_FLOAT carrying the pump current [A] (ArduSub scripts may send it).
pub const PUMP_CURRENT_NAME: &str = "PUMP_I";
/// NAMED_VALUE_FLOAT of the fore pump's current with a pump per tank [A] (our extension).
pub const PUMP_CURRENT_FORE_NAME: &str = "PUMP_IF";
/// NAMED_VALUE_FLOAT of the aft pump's current with a pump per tank [A] (our extension).
pub const PUMP_CURRENT_AFT_NAME: &str = "PUMP_IA";
/// The BATTERY_STATUS id of the pump supply by default: ArduSub numbers its battery monitors
/// from 0 (`BATT_MONITOR` is id 0, the main battery), so the pump's own monitor,
/// `BATT2_MONITOR`, is id 1.
pub const PUMP_BATTERY_ID: u8 = 1;
/// What decoding needs to know about the vehicle: the link codec (which servo drives what
/// and what it means for the tanks, readable through `Deref`) and the depth sensor's
/// conversion.
#[derive(Debug, Clone, PartialEq)]
pub struct LinkModel {
    /// The servo outputs' codec.
    pub link: Link,
    /// Water density [kg/m³].
    pub rho: f64,
    /// Gravity [m/s²].
    pub g: f64,
    /// Pressure at the surface, for depth [Pa].
    pub p_surface_pa: f64,
}

impl std::ops::Deref for LinkModel {
    type Target = Link;
    fn deref(&self) -> &Link {
        &self.link
    }
}

impl LinkModel {
    /// From a parameter set: the default output map of its topology, its supply voltage, vent
    /// ratio and water; the surface pressure `p_surface` (default the params' `p_atm`).
    pub fn from_params(p: &Params, p_surface: Option<f64>) -> Self {
        Self {
            link: Link::from_params(p),
            rho: p.environment.rho,
            g: p.environment.g,
            p_surface_pa: p_surface.unwrap_or(p.environment.p_atm),
        }
    }

    /// Depth of an absolute pressure: `(p − p_surface)/(ρ g)`, the sensor conversion of
    /// the external depth sensor [m].
    pub fn depth_of(&self, pressure_pa: f64) -> f64 {
        (pressure_pa - self.p_surface_pa) / (self.rho * self.g)
    }

    /// What each tank sees for the servo pulse widths `pwm(servo)` (None: not reported,
    /// taken as 1100 µs: off, closed, aft): the physical fields and the raw fractions of
    /// `/vbs/actuators`.
    pub fn actuators(&self, pwm: impl Fn(u32) -> Option<f64>) -> Actuators {
        self.link
            .echo_of_fractions(&self.link.fractions_of_pwm(pwm))
    }
}

/// The pulse width of servo `n` (1–16) in a SERVO_OUTPUT_RAW (None: 0, not reported).
pub fn servo_raw(s: &SERVO_OUTPUT_RAW_DATA, n: u32) -> Option<f64> {
    let v = match n {
        1 => s.servo1_raw,
        2 => s.servo2_raw,
        3 => s.servo3_raw,
        4 => s.servo4_raw,
        5 => s.servo5_raw,
        6 => s.servo6_raw,
        7 => s.servo7_raw,
        8 => s.servo8_raw,
        9 => s.servo9_raw,
        10 => s.servo10_raw,
        11 => s.servo11_raw,
        12 => s.servo12_raw,
        13 => s.servo13_raw,
        14 => s.servo14_raw,
        15 => s.servo15_raw,
        16 => s.servo16_raw,
        _ => 0,
    };
    (v != 0).then_some(f64::from(v))
}

/// Puts STATUSTEXTs sent in chunks (MAVLink 2: one `id`, `chunk_seq` 0, 1, …, the last one
/// shorter than 50 bytes) back together; a text of one message (`id` 0) passes at once.
#[derive(Debug, Clone, Default)]
pub struct TextAssembler {
    open: Option<(u16, MavSeverity, Vec<u8>)>,
}

impl TextAssembler {
    /// The text of a STATUSTEXT, once whole (None while more chunks are to come). A chunk of
    /// another id ends the text before it, as it stands.
    pub fn push(&mut self, t: &STATUSTEXT_DATA) -> Vec<(MavSeverity, String)> {
        let raw: &[u8] = t.text.as_ref();
        let end = raw.iter().position(|&b| b == 0).unwrap_or(raw.len());
        let chunk = &raw[..end];
        let text = |b: &[u8]| String::from_utf8_lossy(b).into_owned();
        let mut out = Vec::new();
        if let Some((id, sev, buf)) = self.open.take() {
            if id == t.id && t.id != 0 {
                let mut buf = buf;
                buf.extend_from_slice(chunk);
                if end < raw.len() {
                    out.push((sev, text(&buf)));
                } else {
                    self.open = Some((id, sev, buf));
                }
                return out;
            }
            out.push((sev, text(&buf)));
        }
        if t.id == 0 || end < raw.len() {
            out.push((t.severity, text(chunk)));
        } else {
            self.open = Some((t.id, t.severity, chunk.to_vec()));
        }
        out
    }
}

/// A decoded message, ready for its topic (the recorder adds `signed` and the times).
#[derive(Debug, Clone, PartialEq)]
pub enum Decoded {
    /// `/vbs/depth`, with the vehicle time [ms].
    Depth(Depth),
    /// `/vbs/attitude`.
    Attitude(Attitude),
    /// `/vbs/pump`; the vehicle time [ms] where the message had one.
    Pump(Pump, Option<u64>),
    /// `/vbs/actuators`, with the vehicle time [µs].
    Actuators(Actuators, u64),
    /// A BATTERY_STATUS that is not the pump's (its id), or the pump's without a current.
    Battery(u8),
    /// A STATUSTEXT, whole: a `/vbs/event` from the vehicle (the text without the
    /// `vehicle: ` the event gets).
    Text(Level, String),
    /// A COMMAND_ACK.
    CommandAck {
        /// The command answered.
        command: MavCmd,
        /// The result.
        result: MavResult,
        /// `result_param2` (the virtual vehicle puts the servo number there).
        result_param2: i32,
    },
    /// A PARAM_VALUE.
    ParamValue {
        /// The parameter's name.
        name: String,
        /// Its value.
        value: f32,
    },
    /// A MESSAGE_INTERVAL: the interval [µs] at which the vehicle sends message `id` (−1:
    /// not at all, 0: not available).
    MessageInterval {
        /// The message id.
        id: u32,
        /// The interval [µs].
        interval_us: i32,
    },
    /// A HEARTBEAT.
    Heartbeat {
        /// The sender's type.
        mavtype: MavType,
        /// Its state.
        state: MavState,
    },
    /// Nothing for the topics (still recorded raw).
    Nothing,
}

/// Decodes messages with the link model, keeping what later messages need (the last pump
/// supply voltage, the per-pump currents, STATUSTEXT chunks).
#[derive(Debug, Clone)]
pub struct Decoder {
    /// The link model.
    pub model: LinkModel,
    /// The BATTERY_STATUS id of the pump's supply.
    pub pump_battery_id: u8,
    supply_v: Option<f64>,
    current_fore: Option<f64>,
    current_aft: Option<f64>,
    texts: TextAssembler,
}

impl Decoder {
    /// A decoder for `model`, the pump's current in BATTERY_STATUS [`PUMP_BATTERY_ID`].
    pub fn new(model: LinkModel) -> Self {
        Self {
            model,
            pump_battery_id: PUMP_BATTERY_ID,
            supply_v: None,
            current_fore: None,
            current_aft: None,
            texts: TextAssembler::default(),
        }
    }

    /// Decode one message.
    pub fn decode(&mut self, msg: &MavMessage) -> Decoded {
        if let Some(d) = reply(msg) {
            return d;
        }
        match msg {
            MavMessage::SCALED_PRESSURE2(p) => {
                let pressure_pa = f64::from(p.press_abs) * 100.0;
                Decoded::Depth(Depth {
                    time_boot_ms: u64::from(p.time_boot_ms),
                    pressure_pa,
                    depth_m: self.model.depth_of(pressure_pa),
                    signed: None,
                })
            }
            MavMessage::ATTITUDE(a) => Decoded::Attitude(Attitude {
                time_boot_ms: u64::from(a.time_boot_ms),
                roll_rad: f64::from(a.roll),
                pitch_rad: f64::from(a.pitch),
                yaw_rad: f64::from(a.yaw),
                pitch_rate_rad_s: f64::from(a.pitchspeed),
                signed: None,
            }),
            MavMessage::BATTERY_STATUS(b) if b.id == self.pump_battery_id => self.battery(b),
            MavMessage::BATTERY_STATUS(b) => Decoded::Battery(b.id),
            MavMessage::NAMED_VALUE_FLOAT(n) => {
                let name = n.name.to_str().unwrap_or("").trim_end_matches('\0');
                let v = f64::from(n.value);
                if !v.is_finite() {
                    return Decoded::Nothing;
                }
                match name {
                    PUMP_CURRENT_NAME => {
                        Decoded::Pump(self.pump(v), Some(u64::from(n.time_boot_ms)))
                    }
                    PUMP_CURRENT_FORE_NAME => {
                        self.current_fore = Some(v);
                        Decoded::Nothing
                    }
                    PUMP_CURRENT_AFT_NAME => {
                        self.current_aft = Some(v);
                        Decoded::Nothing
                    }
                    _ => Decoded::Nothing,
                }
            }
            MavMessage::SERVO_OUTPUT_RAW(s) if s.port == 0 => Decoded::Actuators(
                self.model.actuators(|n| servo_raw(s, n)),
                u64::from(s.time_usec),
            ),
            MavMessage::STATUSTEXT(t) => {
                // A chunk of a longer text waits for the rest; a whole one (or one that ended
                // an unfinished text) is told. Of two told at once, the last is kept.
                match self.texts.push(t).pop() {
                    Some((severity, text)) => Decoded::Text(level_of(severity), text),
                    None => Decoded::Nothing,
                }
            }
            MavMessage::HEARTBEAT(h) => Decoded::Heartbeat {
                mavtype: h.mavtype,
                state: h.system_status,
            },
            _ => Decoded::Nothing,
        }
    }

    fn pump(&self, current_a: f64) -> Pump {
        let per_tank = self.model.topology == Topology::PumpPerTank;
        Pump {
            current_a,
            voltage_v: self.supply_v.unwrap_or(self.model.supply_v),
            current_fore_a: if per_tank { self.current_fore } else { None },
            current_aft_a: if per_tank { self.current_aft } else { None },
            signed: None,
        }
    }

    fn battery(&mut self, b: &BATTERY_STATUS_DATA) -> Decoded {
        if b.voltages[0] != u16::MAX {
            self.supply_v = Some(f64::from(b.voltages[0]) / 1000.0);
        }
        if b.current_battery == -1 {
            // −1: the current is not measured (other negative values: current flowing back,
            // as a motor stopped under load drives it).
            return Decoded::Battery(b.id);
        }
        Decoded::Pump(self.pump(f64::from(b.current_battery) / 100.0), None)
    }
}

/// An answer to something asked (COMMAND_ACK, PARAM_VALUE, MESSAGE_INTERVAL): decoded
/// without any state.
pub fn reply(msg: &MavMessage) -> Option<Decoded> {
    Some(match msg {
        MavMessage::COMMAND_ACK(a) => Decoded::CommandAck {
            command: a.command,
            result: a.result,
            result_param2: a.result_param2,
        },
        MavMessage::PARAM_VALUE(p) => Decoded::ParamValue {
            name: param_name(p.param_id.as_ref()),
            value: p.param_value,
        },
        MavMessage::MESSAGE_INTERVAL(m) => Decoded::MessageInterval {
            id: u32::from(m.message_id),
            interval_us: m.interval_us,
        },
        _ => return None,
    })
}

/// The text of a NUL-padded MAVLink string (a PARAM_* `param_id`, a STATUSTEXT's text).
pub fn param_name(id: &[u8]) -> String {
    let end = id.iter().position(|&b| b == 0).unwrap_or(id.len());
    String::from_utf8_lossy(&id[..end]).into_owned()
}

/// The event level of a STATUSTEXT severity.
pub fn level_of(severity: MavSeverity) -> Level {
    match severity {
        MavSeverity::MAV_SEVERITY_EMERGENCY
        | MavSeverity::MAV_SEVERITY_ALERT
        | MavSeverity::MAV_SEVERITY_CRITICAL
        | MavSeverity::MAV_SEVERITY_ERROR => Level::Error,
        MavSeverity::MAV_SEVERITY_WARNING => Level::Warning,
        _ => Level::Info,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mavlink::dialects::ardupilotmega::{ATTITUDE_DATA, SCALED_PRESSURE2_DATA};

    fn model() -> LinkModel {
        LinkModel::from_params(&Params::demo_platform().unwrap(), None)
    }

    #[test]
    fn shared_pump_voltage_goes_to_the_selected_tank() {
        let m = model();
        let pwm = |fore: bool| {
            move |n: u32| match n {
                9 => Some(1500.0),
                10 => Some(if fore { 1900.0 } else { 1100.0 }),
                11 => Some(1900.0),
                12 => None,
                _ => None,
            }
        };
        let a = m.actuators(pwm(true));
        assert!((a.voltage_fore_v - 0.5 * m.supply_v).abs() < 1e-12);
        assert_eq!(a.voltage_aft_v, 0.0);
        assert_eq!(a.selector, Some(1.0));
        assert_eq!(a.pump_throttle, Some(0.5));
        assert!((a.vent_ratio_fore - m.vent_ratio_max).abs() < 1e-18);
        assert_eq!(a.vent_ratio_aft, 0.0);
        assert!(a.pump_fore.is_none());
        let b = m.actuators(pwm(false));
        assert_eq!(b.voltage_fore_v, 0.0);
        assert!((b.voltage_aft_v - 0.5 * m.supply_v).abs() < 1e-12);
        assert_eq!(b.selector, Some(0.0));
    }

    #[test]
    fn pressure_attitude_battery_and_named_values() {
        let mut d = Decoder::new(model());
        let p = d.decode(&MavMessage::SCALED_PRESSURE2(SCALED_PRESSURE2_DATA {
            time_boot_ms: 1234,
            press_abs: ((101325.0 + 1000.0 * 9.81 * 2.0) / 100.0) as f32,
            ..SCALED_PRESSURE2_DATA::default()
        }));
        let Decoded::Depth(p) = p else {
            panic!("{p:?}")
        };
        assert_eq!(p.time_boot_ms, 1234);
        assert!((p.depth_m - 2.0).abs() < 1e-3, "{}", p.depth_m);
        let a = d.decode(&MavMessage::ATTITUDE(ATTITUDE_DATA {
            time_boot_ms: 5,
            pitch: -0.25,
            pitchspeed: 0.5,
            ..ATTITUDE_DATA::default()
        }));
        assert!(matches!(
            a,
            Decoded::Attitude(Attitude {
                pitch_rad: -0.25,
                pitch_rate_rad_s: 0.5,
                ..
            })
        ));
        let mut v = [u16::MAX; 10];
        v[0] = 12_300;
        let b = d.decode(&MavMessage::BATTERY_STATUS(BATTERY_STATUS_DATA {
            id: 1,
            current_battery: 150,
            voltages: v,
            ..BATTERY_STATUS_DATA::default()
        }));
        let Decoded::Pump(b, None) = b else {
            panic!("{b:?}")
        };
        assert_eq!((b.current_a, b.voltage_v), (1.5, 12.3));
        let other = d.decode(&MavMessage::BATTERY_STATUS(BATTERY_STATUS_DATA {
            id: 0,
            ..BATTERY_STATUS_DATA::default()
        }));
        assert_eq!(
            other,
            Decoded::Battery(0),
            "only battery id 1 is the pump supply"
        );
        let n = d.decode(&MavMessage::NAMED_VALUE_FLOAT(
            mavlink::dialects::ardupilotmega::NAMED_VALUE_FLOAT_DATA {
                time_boot_ms: 9,
                value: 0.75,
                name: "PUMP_I".into(),
            },
        ));
        let Decoded::Pump(n, Some(9)) = n else {
            panic!("{n:?}")
        };
        assert_eq!((n.current_a, n.voltage_v), (0.75, 12.3));
    }
}
