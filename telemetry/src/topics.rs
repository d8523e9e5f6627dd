//! Topics, their messages and JSON schemas (docs/interfaces.md §7.2). SI units; more fields than the
//! interface names are allowed and added where useful (`signed` with a signing key).

use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

/// Raw frames received, byte for byte.
pub const RAW_RX: &str = "/mavlink/raw";
/// Raw frames sent, byte for byte.
pub const RAW_TX: &str = "/mavlink/raw_tx";

/// The JSON topics.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Topic {
    /// `/vbs/depth`.
    Depth,
    /// `/vbs/attitude`.
    Attitude,
    /// `/vbs/pump`.
    Pump,
    /// `/vbs/actuators`.
    Actuators,
    /// `/vbs/command`.
    Command,
    /// `/vbs/event`.
    Event,
    /// `/vbs/model/depth`: the model's depth at each `/vbs/depth` sample (`vbs-bridge record
    /// --live --params`).
    ModelDepth,
    /// `/vbs/model/attitude`: the model's pitch at each `/vbs/attitude` sample.
    ModelAttitude,
    /// `/vbs/model/pump`: the model's pump current at each `/vbs/pump` sample.
    ModelPump,
    /// `/vbs/residual`: measured − predicted, per signal, with the noise level.
    Residual,
    /// `/vbs/setpoint`: what the hold holds (`vbs-bridge hold`), at each change and each
    /// second.
    Setpoint,
    /// `/vbs/control`: each control step of the hold: the errors, the controller's
    /// estimates, its command and the outputs sent, and why.
    Control,
}

impl Topic {
    /// Every JSON topic.
    pub const ALL: [Topic; 6] = [
        Topic::Depth,
        Topic::Attitude,
        Topic::Pump,
        Topic::Actuators,
        Topic::Command,
        Topic::Event,
    ];

    /// The model's topics, beside the vehicle's (written with `--live --params`).
    pub const MODEL: [Topic; 4] = [
        Topic::ModelDepth,
        Topic::ModelAttitude,
        Topic::ModelPump,
        Topic::Residual,
    ];

    /// The hold's topics (`vbs-bridge hold`).
    pub const HOLD: [Topic; 2] = [Topic::Setpoint, Topic::Control];

    /// Every topic a log may hold: the vehicle's ([`Topic::ALL`]), the model's and the
    /// hold's.
    pub const EVERY: [Topic; 12] = [
        Topic::Depth,
        Topic::Attitude,
        Topic::Pump,
        Topic::Actuators,
        Topic::Command,
        Topic::Event,
        Topic::ModelDepth,
        Topic::ModelAttitude,
        Topic::ModelPump,
        Topic::Residual,
        Topic::Setpoint,
        Topic::Control,
    ];

    /// The topic name.
    pub fn name(self) -> &'static str {
        match self {
            Topic::Depth => "/vbs/depth",
            Topic::Attitude => "/vbs/attitude",
            Topic::Pump => "/vbs/pump",
            Topic::Actuators => "/vbs/actuators",
            Topic::Command => "/vbs/command",
            Topic::Event => "/vbs/event",
            Topic::ModelDepth => "/vbs/model/depth",
            Topic::ModelAttitude => "/vbs/model/attitude",
            Topic::ModelPump => "/vbs/model/pump",
            Topic::Residual => "/vbs/residual",
            Topic::Setpoint => "/vbs/setpoint",
            Topic::Control => "/vbs/control",
        }
    }

    /// The topic of a name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::EVERY.into_iter().find(|t| t.name() == name)
    }

    /// The schema's name.
    pub fn schema_name(self) -> &'static str {
        match self {
            Topic::Depth => "vbs.Depth",
            Topic::Attitude => "vbs.Attitude",
            Topic::Pump => "vbs.Pump",
            Topic::Actuators => "vbs.Actuators",
            Topic::Command => "vbs.Command",
            Topic::Event => "vbs.Event",
            Topic::ModelDepth => "vbs.ModelDepth",
            Topic::ModelAttitude => "vbs.ModelAttitude",
            Topic::ModelPump => "vbs.ModelPump",
            Topic::Residual => "vbs.Residual",
            Topic::Setpoint => "vbs.Setpoint",
            Topic::Control => "vbs.Control",
        }
    }

    /// The fields every message of the topic has (docs/interfaces.md §7.2).
    pub fn required_fields(self) -> &'static [&'static str] {
        match self {
            Topic::Depth => &["time_boot_ms", "pressure_pa", "depth_m"],
            Topic::Attitude => &[
                "time_boot_ms",
                "roll_rad",
                "pitch_rad",
                "yaw_rad",
                "pitch_rate_rad_s",
            ],
            Topic::Pump => &["current_a", "voltage_v"],
            Topic::Actuators => &[
                "voltage_fore_v",
                "voltage_aft_v",
                "vent_ratio_fore",
                "vent_ratio_aft",
            ],
            Topic::Command => &["output", "pwm_us", "name", "acked"],
            Topic::Event => &["level", "text"],
            Topic::ModelDepth => &["time_boot_ms", "depth_m"],
            Topic::ModelAttitude => &["time_boot_ms", "pitch_rad", "pitch_rate_rad_s"],
            Topic::ModelPump => &["current_a"],
            Topic::Residual => &["signal", "residual", "sigma", "ratio"],
            Topic::Setpoint => &["t_s", "segment", "depth_m", "pitch_rad"],
            Topic::Control => &[
                "t_s",
                "mode",
                "depth_error_m",
                "pitch_error_rad",
                "why",
                "sent",
            ],
        }
    }

    /// The JSON schema (draft 2020-12) of the topic's messages.
    pub fn schema(self) -> Value {
        let number = |d: &str| json!({"type": "number", "description": d});
        let (title, props): (&str, Vec<(&str, Value)>) = match self {
            Topic::Depth => (
                "Depth from the external pressure sensor",
                vec![
                    (
                        "time_boot_ms",
                        json!({"type": "integer", "description": "vehicle time since boot [ms]"}),
                    ),
                    ("pressure_pa", number("absolute pressure [Pa]")),
                    ("depth_m", number("depth = (p - p_surface)/(rho g) [m]")),
                    (
                        "signed",
                        json!({"type": "boolean", "description": "frame signed and verified (with a signing key)"}),
                    ),
                ],
            ),
            Topic::Attitude => (
                "Attitude",
                vec![
                    (
                        "time_boot_ms",
                        json!({"type": "integer", "description": "vehicle time since boot [ms]"}),
                    ),
                    ("roll_rad", number("roll [rad]")),
                    ("pitch_rad", number("pitch, nose up > 0 [rad]")),
                    ("yaw_rad", number("yaw [rad]")),
                    ("pitch_rate_rad_s", number("pitch rate [rad/s]")),
                    ("signed", json!({"type": "boolean"})),
                ],
            ),
            Topic::Pump => (
                "The pump supply: total of all pump motors",
                vec![
                    ("current_a", number("pump motor current, total [A]")),
                    ("voltage_v", number("pump supply voltage [V]")),
                    (
                        "current_fore_a",
                        number("fore pump current, with a pump per tank [A]"),
                    ),
                    (
                        "current_aft_a",
                        number("aft pump current, with a pump per tank [A]"),
                    ),
                    ("signed", json!({"type": "boolean"})),
                ],
            ),
            Topic::Actuators => (
                "The physical inputs each tank's model sees, and the raw output fractions",
                vec![
                    (
                        "voltage_fore_v",
                        number("motor voltage on the fore tank's pump [V]"),
                    ),
                    (
                        "voltage_aft_v",
                        number("motor voltage on the aft tank's pump [V]"),
                    ),
                    ("vent_ratio_fore", number("fore vent area ratio Av/At [1]")),
                    ("vent_ratio_aft", number("aft vent area ratio Av/At [1]")),
                    ("pump_throttle", number("shared pump ESC throttle, 0-1")),
                    ("selector", number("tank selector, 1 = fore, 0 = aft")),
                    (
                        "pump_fore",
                        number("fore pump throttle, 0-1 (a pump per tank)"),
                    ),
                    (
                        "pump_aft",
                        number("aft pump throttle, 0-1 (a pump per tank)"),
                    ),
                    ("vent_fore", number("fore vent opening, 0-1")),
                    ("vent_aft", number("aft vent opening, 0-1")),
                    ("signed", json!({"type": "boolean"})),
                ],
            ),
            Topic::Command => (
                "An actuator command sent (acked false) or its acknowledgement (acked true)",
                vec![
                    (
                        "output",
                        json!({"type": "integer", "description": "servo output number"}),
                    ),
                    (
                        "pwm_us",
                        json!({"type": "number", "description": "pulse width [us]"}),
                    ),
                    (
                        "name",
                        json!({"type": "string", "description": "the plan's output name"}),
                    ),
                    ("acked", json!({"type": "boolean"})),
                ],
            ),
            Topic::Event => (
                "Something that happened",
                vec![
                    (
                        "level",
                        json!({"type": "string", "enum": ["info", "warning", "error"]}),
                    ),
                    ("text", json!({"type": "string"})),
                ],
            ),
            Topic::ModelDepth => (
                "The model's depth at a /vbs/depth sample (run on the echoed inputs)",
                vec![
                    (
                        "time_boot_ms",
                        json!({"type": "integer", "description": "the sample's vehicle time [ms]"}),
                    ),
                    ("depth_m", number("predicted depth of the CB [m]")),
                ],
            ),
            Topic::ModelAttitude => (
                "The model's pitch at an /vbs/attitude sample",
                vec![
                    (
                        "time_boot_ms",
                        json!({"type": "integer", "description": "the sample's vehicle time [ms]"}),
                    ),
                    ("pitch_rad", number("predicted pitch, nose up > 0 [rad]")),
                    ("pitch_rate_rad_s", number("predicted pitch rate [rad/s]")),
                ],
            ),
            Topic::ModelPump => (
                "The model's pump current at a /vbs/pump sample",
                vec![("current_a", number("predicted pump current, total [A]"))],
            ),
            Topic::Residual => (
                "Measured − predicted of one sample, with the noise level the fit uses",
                vec![
                    (
                        "signal",
                        json!({"type": "string", "enum": ["depth", "pitch", "current"]}),
                    ),
                    (
                        "residual",
                        number("measured − predicted [m, rad or A, by signal]"),
                    ),
                    (
                        "sigma",
                        number(
                            "the signal's noise level (second differences, as vbs fit) [m, rad or A]",
                        ),
                    ),
                    ("ratio", number("residual / sigma [1]")),
                    ("depth_m", number("the residual of a depth sample [m]")),
                    ("pitch_rad", number("the residual of a pitch sample [rad]")),
                    ("current_a", number("the residual of a current sample [A]")),
                ],
            ),
            Topic::Setpoint => (
                "The setpoint the hold holds, at each change and each second",
                vec![
                    (
                        "t_s",
                        number("time since the hold started (vehicle time) [s]"),
                    ),
                    (
                        "segment",
                        json!({"type": "integer", "description": "the setpoint's number, from 1"}),
                    ),
                    ("depth_m", number("depth of the CB to hold [m]")),
                    ("pitch_rad", number("pitch to hold, nose up > 0 [rad]")),
                    ("pitch_deg", number("the same [deg]")),
                ],
            ),
            Topic::Control => (
                "One control step of the hold: errors, estimates, command, outputs sent and why",
                Self::control_properties(number),
            ),
        };
        let properties: serde_json::Map<String, Value> =
            props.into_iter().map(|(k, v)| (k.to_string(), v)).collect();
        json!({
            "$schema": "https://json-schema.org/draft/2020-12/schema",
            "title": title,
            "type": "object",
            "properties": properties,
            "required": self.required_fields(),
        })
    }
}

impl Topic {
    fn control_properties(number: impl Fn(&str) -> Value) -> Vec<(&'static str, Value)> {
        vec![
            (
                "t_s",
                number("time since the hold started (vehicle time) [s]"),
            ),
            (
                "mode",
                json!({"type": "string", "enum": ["hold", "surfacing"], "description": "holding, or stopped and surfacing (pump off, vents open)"}),
            ),
            ("depth_m", number("the latest depth measured [m]")),
            ("pitch_rad", number("the latest pitch measured [rad]")),
            ("depth_error_m", number("measured − setpoint depth [m]")),
            ("pitch_error_rad", number("measured − setpoint pitch [rad]")),
            ("depth_est_m", number("the observer's depth [m]")),
            (
                "descent_rate_est_m_s",
                number("the observer's descent rate, down > 0 [m/s]"),
            ),
            (
                "buoyancy_est_n",
                number("the observer's unmodelled buoyancy, up > 0 [N]"),
            ),
            ("pitch_est_rad", number("the observer's pitch [rad]")),
            (
                "pitch_rate_est_rad_s",
                number("the observer's pitch rate [rad/s]"),
            ),
            (
                "moment_est_nm",
                number("the observer's unmodelled moment [N m]"),
            ),
            (
                "water_fore_m3",
                number("estimated water in the fore tank [m^3]"),
            ),
            (
                "water_aft_m3",
                number("estimated water in the aft tank [m^3]"),
            ),
            (
                "target_fore_m3",
                number("the fore tank's water target [m^3]"),
            ),
            ("target_aft_m3", number("the aft tank's water target [m^3]")),
            ("force_n", number("vertical force asked for, down > 0 [N]")),
            (
                "reference_depth_m",
                number("the depth reference (law vbs) [m]"),
            ),
            (
                "reference_speed_m_s",
                number("the depth reference's speed (law vbs) [m/s]"),
            ),
            (
                "reference_pitch_rad",
                number("the pitch reference (law vbs) [rad]"),
            ),
            (
                "why",
                json!({"type": "string", "enum": ["holding", "pumping", "venting", "pumping_and_venting", "switching", "at_fill_limit", "surfacing"], "description": "what the water servo did and why"}),
            ),
            (
                "voltage_fore_v",
                number("commanded motor voltage, fore tank's pump [V]"),
            ),
            (
                "voltage_aft_v",
                number("commanded motor voltage, aft tank's pump [V]"),
            ),
            ("vent_ratio_fore", number("commanded fore vent ratio [1]")),
            ("vent_ratio_aft", number("commanded aft vent ratio [1]")),
            (
                "selector",
                json!({"type": "string", "enum": ["fore", "aft"], "description": "the tank the shared pump feeds"}),
            ),
            (
                "sent",
                json!({"type": "array", "description": "the outputs commanded at this step (DO_SET_SERVO, each on /vbs/command), with the reason", "items": {"type": "object", "properties": {
                    "name": {"type": "string"},
                    "pwm_us": {"type": "number"},
                    "reason": {"type": "string", "enum": ["change", "stop", "surface"]}
                }}}),
            ),
        ]
    }
}

/// `/vbs/setpoint`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Setpoint {
    /// Time since the hold started (vehicle time) [s].
    pub t_s: f64,
    /// The setpoint's number, from 1.
    pub segment: u32,
    /// Depth [m].
    pub depth_m: f64,
    /// Pitch [rad].
    pub pitch_rad: f64,
    /// Pitch [deg].
    pub pitch_deg: f64,
}

/// An output commanded at a control step.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sent {
    /// The output's name (the map's).
    pub name: String,
    /// Pulse width [µs].
    pub pwm_us: f64,
    /// Why: `change` (the controller's command moved it), `stop` (a pump or vent back to
    /// off, sent at once), `surface` (the safe state: pump off, vents open).
    pub reason: String,
}

/// `/vbs/control`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Control {
    /// Time since the hold started (vehicle time) [s].
    pub t_s: f64,
    /// `hold` or `surfacing`.
    pub mode: String,
    /// The latest depth measured [m].
    pub depth_m: f64,
    /// The latest pitch measured [rad].
    pub pitch_rad: f64,
    /// Measured − setpoint depth [m].
    pub depth_error_m: f64,
    /// Measured − setpoint pitch [rad].
    pub pitch_error_rad: f64,
    /// The observer's depth [m].
    pub depth_est_m: f64,
    /// The observer's descent rate [m/s].
    pub descent_rate_est_m_s: f64,
    /// The observer's unmodelled buoyancy [N].
    pub buoyancy_est_n: f64,
    /// The observer's pitch [rad].
    pub pitch_est_rad: f64,
    /// The observer's pitch rate [rad/s].
    pub pitch_rate_est_rad_s: f64,
    /// The observer's unmodelled moment [N m].
    pub moment_est_nm: f64,
    /// Estimated water, fore [m³].
    pub water_fore_m3: f64,
    /// Estimated water, aft [m³].
    pub water_aft_m3: f64,
    /// Water target, fore [m³].
    pub target_fore_m3: f64,
    /// Water target, aft [m³].
    pub target_aft_m3: f64,
    /// Vertical force asked for [N].
    pub force_n: f64,
    /// Depth reference [m].
    pub reference_depth_m: f64,
    /// Its speed [m/s].
    pub reference_speed_m_s: f64,
    /// Pitch reference [rad].
    pub reference_pitch_rad: f64,
    /// What the water servo did.
    pub why: String,
    /// Commanded voltage, fore [V].
    pub voltage_fore_v: f64,
    /// Commanded voltage, aft [V].
    pub voltage_aft_v: f64,
    /// Commanded vent ratio, fore [1].
    pub vent_ratio_fore: f64,
    /// Commanded vent ratio, aft [1].
    pub vent_ratio_aft: f64,
    /// `fore` or `aft`.
    pub selector: String,
    /// The outputs commanded at this step.
    pub sent: Vec<Sent>,
}

/// `/vbs/model/depth`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ModelDepth {
    /// The sample's vehicle time [ms].
    pub time_boot_ms: u64,
    /// Predicted depth [m].
    pub depth_m: f64,
}

/// `/vbs/model/attitude`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ModelAttitude {
    /// The sample's vehicle time [ms].
    pub time_boot_ms: u64,
    /// Predicted pitch [rad].
    pub pitch_rad: f64,
    /// Predicted pitch rate [rad/s].
    pub pitch_rate_rad_s: f64,
}

/// `/vbs/model/pump`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ModelPump {
    /// Predicted pump current, total [A].
    pub current_a: f64,
}

/// A signal of the residuals.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Signal {
    /// Depth [m].
    Depth,
    /// Pitch [rad].
    Pitch,
    /// Pump current [A].
    Current,
}

impl Signal {
    /// All three, in the fit's order.
    pub const ALL: [Signal; 3] = [Signal::Depth, Signal::Pitch, Signal::Current];
    /// Its name.
    pub fn name(self) -> &'static str {
        match self {
            Signal::Depth => "depth",
            Signal::Pitch => "pitch",
            Signal::Current => "current",
        }
    }
    /// Its unit.
    pub fn unit(self) -> &'static str {
        match self {
            Signal::Depth => "m",
            Signal::Pitch => "rad",
            Signal::Current => "A",
        }
    }
}

/// `/vbs/residual`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Residual {
    /// Which signal.
    pub signal: Signal,
    /// Measured − predicted.
    pub residual: f64,
    /// The noise level.
    pub sigma: f64,
    /// `residual / sigma`.
    pub ratio: f64,
    /// The residual again under the signal's own field name, for a plot's path.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub depth_m: Option<f64>,
    /// See `depth_m`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pitch_rad: Option<f64>,
    /// See `depth_m`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub current_a: Option<f64>,
}

impl Residual {
    /// The residual `r` of `signal` with noise level `sigma`.
    pub fn new(signal: Signal, r: f64, sigma: f64) -> Self {
        Self {
            signal,
            residual: r,
            sigma,
            ratio: r / sigma,
            depth_m: (signal == Signal::Depth).then_some(r),
            pitch_rad: (signal == Signal::Pitch).then_some(r),
            current_a: (signal == Signal::Current).then_some(r),
        }
    }
}

/// `/vbs/depth`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Depth {
    /// Vehicle time since boot [ms].
    pub time_boot_ms: u64,
    /// Absolute pressure [Pa].
    pub pressure_pa: f64,
    /// Depth [m].
    pub depth_m: f64,
    /// Signed and verified (with a signing key).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub signed: Option<bool>,
}

/// `/vbs/attitude`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Attitude {
    /// Vehicle time since boot [ms].
    pub time_boot_ms: u64,
    /// Roll [rad].
    pub roll_rad: f64,
    /// Pitch, nose up > 0 [rad].
    pub pitch_rad: f64,
    /// Yaw [rad].
    pub yaw_rad: f64,
    /// Pitch rate [rad/s].
    pub pitch_rate_rad_s: f64,
    /// Signed and verified.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub signed: Option<bool>,
}

/// `/vbs/pump`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Pump {
    /// Total pump current [A].
    pub current_a: f64,
    /// Supply voltage [V].
    pub voltage_v: f64,
    /// Fore pump current, with a pump per tank [A].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub current_fore_a: Option<f64>,
    /// Aft pump current, with a pump per tank [A].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub current_aft_a: Option<f64>,
    /// Signed and verified.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub signed: Option<bool>,
}

/// `/vbs/actuators`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
pub struct Actuators {
    /// Voltage on the fore tank's pump [V].
    pub voltage_fore_v: f64,
    /// Voltage on the aft tank's pump [V].
    pub voltage_aft_v: f64,
    /// Fore vent area ratio [1].
    pub vent_ratio_fore: f64,
    /// Aft vent area ratio [1].
    pub vent_ratio_aft: f64,
    /// Shared pump throttle, 0–1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pump_throttle: Option<f64>,
    /// Selector, 1 fore, 0 aft.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub selector: Option<f64>,
    /// Fore pump throttle (pump per tank), 0–1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pump_fore: Option<f64>,
    /// Aft pump throttle (pump per tank), 0–1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pump_aft: Option<f64>,
    /// Fore vent opening, 0–1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vent_fore: Option<f64>,
    /// Aft vent opening, 0–1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vent_aft: Option<f64>,
    /// Signed and verified.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub signed: Option<bool>,
}

/// `/vbs/command`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Command {
    /// Servo output number.
    pub output: u32,
    /// Pulse width [µs].
    pub pwm_us: f64,
    /// The plan's output name.
    pub name: String,
    /// False for each copy sent, true for its ack.
    pub acked: bool,
}

/// The level of an event.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Level {
    /// Information.
    Info,
    /// A warning.
    Warning,
    /// An error.
    Error,
}

/// `/vbs/event`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Event {
    /// Level.
    pub level: Level,
    /// What happened.
    pub text: String,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schemas_list_the_interface_fields_and_messages_carry_them() {
        for t in Topic::EVERY {
            let s = t.schema();
            for f in t.required_fields() {
                assert!(s["properties"].get(*f).is_some(), "{} lacks {f}", t.name());
            }
            assert_eq!(Topic::from_name(t.name()), Some(t));
        }
        let d = serde_json::to_value(Depth {
            time_boot_ms: 5,
            pressure_pa: 1e5,
            depth_m: 0.2,
            signed: None,
        })
        .unwrap();
        for f in Topic::Depth.required_fields() {
            assert!(d.get(*f).is_some());
        }
        assert!(d.get("signed").is_none(), "absent without a signing key");
    }
}
