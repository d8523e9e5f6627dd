//! What the recorder asks of the vehicle when the link comes up, as a pool team with an
//! ArduSub vehicle needs it: the telemetry rates identification needs (ArduSub's defaults
//! are 2 Hz depth and servo outputs, 10 Hz attitude, 3 Hz battery), and which function each
//! output the plan drives has on the vehicle (ArduSub refuses DO_SET_SERVO on an output it
//! gives to a camera mount or lights).
//!
//! Rates: one message at a time, MAV_CMD_SET_MESSAGE_INTERVAL, sent again every 0.5 s until
//! its COMMAND_ACK, at most 5 times; accepted, the interval is read back with
//! MAV_CMD_REQUEST_MESSAGE of MESSAGE_INTERVAL (the vehicle answers MESSAGE_INTERVAL); refused or never
//! answered, the message's stream is asked for with REQUEST_DATA_STREAM instead (twice, it
//! has no answer). Outputs: PARAM_REQUEST_READ of `SERVOn_FUNCTION` for each, every 1 s until
//! answered, at most 3 times.
// REQUEST_DATA_STREAM and its streams are MAVLink's old way, deprecated: the fallback for a
// vehicle that does not take SET_MESSAGE_INTERVAL.
#![allow(deprecated)]

use crate::ardupilot::{function_name, servo_free};
use crate::plan::result_name;
use mavlink::dialects::ardupilotmega::{
    COMMAND_LONG_DATA, MavCmd, MavDataStream, MavMessage, MavResult, PARAM_REQUEST_READ_DATA,
    REQUEST_DATA_STREAM_DATA,
};
use vbs_telemetry::Level;

/// A telemetry message whose rate the recorder asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Telemetry {
    /// ATTITUDE: `/vbs/attitude`.
    Attitude,
    /// SCALED_PRESSURE2: `/vbs/depth`.
    ScaledPressure2,
    /// SERVO_OUTPUT_RAW: `/vbs/actuators`.
    ServoOutputRaw,
    /// BATTERY_STATUS: `/vbs/pump` (ArduSub sends its monitors in turn at this rate).
    BatteryStatus,
    /// SYS_STATUS.
    SysStatus,
}

impl Telemetry {
    /// All of them, in the order they are asked for.
    pub const ALL: [Telemetry; 5] = [
        Telemetry::Attitude,
        Telemetry::ScaledPressure2,
        Telemetry::ServoOutputRaw,
        Telemetry::BatteryStatus,
        Telemetry::SysStatus,
    ];

    /// The MAVLink message id.
    pub fn id(self) -> u32 {
        match self {
            Telemetry::Attitude => 30,
            Telemetry::ScaledPressure2 => 137,
            Telemetry::ServoOutputRaw => 36,
            Telemetry::BatteryStatus => 147,
            Telemetry::SysStatus => 1,
        }
    }

    /// The MAVLink name.
    pub fn name(self) -> &'static str {
        match self {
            Telemetry::Attitude => "ATTITUDE",
            Telemetry::ScaledPressure2 => "SCALED_PRESSURE2",
            Telemetry::ServoOutputRaw => "SERVO_OUTPUT_RAW",
            Telemetry::BatteryStatus => "BATTERY_STATUS",
            Telemetry::SysStatus => "SYS_STATUS",
        }
    }

    /// The ArduPilot stream it belongs to (for REQUEST_DATA_STREAM).
    pub fn stream(self) -> MavDataStream {
        match self {
            Telemetry::Attitude => MavDataStream::MAV_DATA_STREAM_EXTRA1,
            Telemetry::ScaledPressure2 => MavDataStream::MAV_DATA_STREAM_RAW_SENSORS,
            Telemetry::ServoOutputRaw => MavDataStream::MAV_DATA_STREAM_RC_CHANNELS,
            Telemetry::BatteryStatus => MavDataStream::MAV_DATA_STREAM_EXTRA3,
            Telemetry::SysStatus => MavDataStream::MAV_DATA_STREAM_EXTENDED_STATUS,
        }
    }

    /// Of a message id.
    pub fn of_id(id: u32) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.id() == id)
    }

    /// Of its MAVLink name, in any case.
    pub fn parse(name: &str) -> Option<Self> {
        Self::ALL
            .into_iter()
            .find(|m| m.name().eq_ignore_ascii_case(name.trim()))
    }
}

/// The rates asked for unless told otherwise [Hz of vehicle time]: what identification needs
/// (depth and current at least 10 Hz, attitude 20 Hz). BATTERY_STATUS at 20 Hz because
/// ArduSub sends its battery monitors in turn at that rate: with the main battery and the
/// pump's, each comes at 10 Hz.
pub const DEFAULT_RATES: [(Telemetry, f64); 5] = [
    (Telemetry::Attitude, 20.0),
    (Telemetry::ScaledPressure2, 10.0),
    (Telemetry::ServoOutputRaw, 10.0),
    (Telemetry::BatteryStatus, 20.0),
    (Telemetry::SysStatus, 2.0),
];

/// The MAVLink id of MESSAGE_INTERVAL (asked for with MAV_CMD_REQUEST_MESSAGE).
pub const MESSAGE_INTERVAL_ID: f32 = 244.0;
/// Copies of SET_MESSAGE_INTERVAL sent at most, 0.5 s apart.
pub const RATE_COPIES: u32 = 5;
/// Copies of REQUEST_DATA_STREAM sent.
pub const STREAM_COPIES: u32 = 2;
/// Copies of PARAM_REQUEST_READ sent at most, 1 s apart.
pub const READ_COPIES: u32 = 3;
/// Seconds of vehicle time after the link came up by which pump current must have arrived.
pub const PUMP_CURRENT_WITHIN_S: f64 = 5.0;
/// MAV_COMP_ID_AUTOPILOT1: the component requests go to once heard.
pub const AUTOPILOT_COMPONENT: u8 = 1;

/// How a rate was asked for, and what the vehicle said.
#[derive(Debug, Clone, PartialEq)]
pub enum Answer {
    /// Not yet answered.
    Waiting,
    /// SET_MESSAGE_INTERVAL accepted; the interval the vehicle then reported [µs].
    Accepted {
        /// MESSAGE_INTERVAL's `interval_us`, once it came.
        interval_us: Option<i32>,
    },
    /// SET_MESSAGE_INTERVAL refused (MAV_RESULT, and the vehicle's STATUSTEXT about it);
    /// REQUEST_DATA_STREAM sent instead.
    Refused {
        /// The MAV_RESULT value.
        result: u32,
        /// What the vehicle said just before.
        reason: Option<String>,
    },
    /// SET_MESSAGE_INTERVAL never answered; REQUEST_DATA_STREAM sent instead.
    NoAnswer,
}

/// One rate asked for.
#[derive(Debug, Clone, PartialEq)]
pub struct RateRequest {
    /// The message.
    pub msg: Telemetry,
    /// The rate [Hz of vehicle time].
    pub hz: f64,
    /// What became of it.
    pub answer: Answer,
    copies: u32,
    last_s: f64,
    stream_copies: u32,
}

impl RateRequest {
    fn done(&self) -> bool {
        match self.answer {
            Answer::Accepted { .. } => true,
            Answer::Waiting => false,
            _ => self.stream_copies >= STREAM_COPIES,
        }
    }

    /// How it was asked for, for the log and the summary.
    pub fn method(&self) -> &'static str {
        match self.answer {
            Answer::Waiting => "waiting",
            Answer::Accepted { .. } => "SET_MESSAGE_INTERVAL",
            _ => "REQUEST_DATA_STREAM",
        }
    }

    /// The vehicle's answer, in words.
    pub fn describe(&self) -> String {
        match &self.answer {
            Answer::Waiting => "not answered yet".into(),
            Answer::Accepted { interval_us: None } => "SET_MESSAGE_INTERVAL accepted".into(),
            Answer::Accepted {
                interval_us: Some(us),
            } => format!("SET_MESSAGE_INTERVAL accepted, the vehicle says every {us} us"),
            Answer::Refused { result, reason } => format!(
                "SET_MESSAGE_INTERVAL refused (MAV_RESULT {result}, {}){}, REQUEST_DATA_STREAM {:?} sent",
                result_name(*result),
                reason
                    .as_ref()
                    .map(|r| format!(": \"{r}\""))
                    .unwrap_or_default(),
                self.msg.stream()
            ),
            Answer::NoAnswer => format!(
                "SET_MESSAGE_INTERVAL never answered, REQUEST_DATA_STREAM {:?} sent",
                self.msg.stream()
            ),
        }
    }
}

/// A `SERVOn_FUNCTION` read.
#[derive(Debug, Clone, PartialEq)]
pub struct FunctionRead {
    /// The output.
    pub servo: u32,
    /// Its name in the output map or the plan.
    pub name: String,
    /// The value, once answered.
    pub function: Option<u16>,
    copies: u32,
    last_s: f64,
}

/// What the recorder must do for the link's setup.
#[derive(Debug, Clone, PartialEq)]
pub enum SetupAction {
    /// Send this message to the vehicle.
    Send(Box<MavMessage>),
    /// Record this event (a warning is also told on stderr).
    Event(Level, String),
}

/// The link's setup.
#[derive(Debug, Clone)]
pub struct LinkSetup {
    /// The rates asked for, in order.
    pub rates: Vec<RateRequest>,
    /// The outputs' functions read.
    pub functions: Vec<FunctionRead>,
    target: (u8, u8),
    started: bool,
    current: usize,
    rates_told: bool,
    /// A refusal without a reason yet: the rate's index and when [host s].
    awaiting: Option<(usize, f64)>,
}

impl LinkSetup {
    /// The setup for `rates` (a rate of 0 is not asked for) and the outputs `outputs`
    /// (servo, name).
    pub fn new(rates: &[(Telemetry, f64)], outputs: &[(u32, String)]) -> Self {
        Self {
            rates: rates
                .iter()
                .filter(|(_, hz)| *hz > 0.0)
                .map(|&(msg, hz)| RateRequest {
                    msg,
                    hz,
                    answer: Answer::Waiting,
                    copies: 0,
                    last_s: f64::NEG_INFINITY,
                    stream_copies: 0,
                })
                .collect(),
            functions: outputs
                .iter()
                .map(|(servo, name)| FunctionRead {
                    servo: *servo,
                    name: name.clone(),
                    function: None,
                    copies: 0,
                    last_s: f64::NEG_INFINITY,
                })
                .collect(),
            target: (1, 1),
            started: false,
            current: 0,
            rates_told: false,
            awaiting: None,
        }
    }

    /// The link is up at `t`: the vehicle is `target` (system, component).
    pub fn start(&mut self, target: (u8, u8)) {
        self.target = target;
        self.started = true;
    }

    /// A frame came from `id`: the first sender is taken for the vehicle, and the vehicle's
    /// autopilot (component 1 of that system) for it once it is heard, if the first was
    /// another of its components (a peripheral that spoke first: a SITL physics' pump
    /// component, a camera). Requests sent from then on go to it.
    pub fn offer(&mut self, id: (u8, u8)) {
        if !self.started {
            self.start(id);
        } else if self.target.1 != AUTOPILOT_COMPONENT
            && id.1 == AUTOPILOT_COMPONENT
            && id.0 == self.target.0
        {
            self.target = id;
        }
    }

    /// The vehicle the requests go to (system, component).
    pub fn target(&self) -> (u8, u8) {
        self.target
    }

    /// Started.
    pub fn started(&self) -> bool {
        self.started
    }

    /// Every rate is asked for and answered (or given up).
    pub fn rates_done(&self) -> bool {
        self.started && self.current >= self.rates.len()
    }

    fn command(&self, command: MavCmd, param1: f32, param2: f32, copy: u32) -> MavMessage {
        MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
            command,
            param1,
            param2,
            target_system: self.target.0,
            target_component: self.target.1,
            confirmation: copy.min(255) as u8,
            ..COMMAND_LONG_DATA::default()
        })
    }

    /// Time passes to `t` [host s]: what is due goes out.
    pub fn poll(&mut self, t: f64, out: &mut Vec<SetupAction>) {
        if !self.started {
            return;
        }
        for k in 0..self.functions.len() {
            let f = &self.functions[k];
            if f.function.is_none() && f.copies < READ_COPIES && t - f.last_s >= 1.0 - 1e-9 {
                let msg = MavMessage::PARAM_REQUEST_READ(PARAM_REQUEST_READ_DATA {
                    param_index: -1,
                    target_system: self.target.0,
                    target_component: self.target.1,
                    param_id: format!("SERVO{}_FUNCTION", f.servo).as_str().into(),
                });
                out.push(SetupAction::Send(Box::new(msg)));
                let f = &mut self.functions[k];
                f.copies += 1;
                f.last_s = t;
            } else if f.function.is_none() && f.copies == READ_COPIES && t - f.last_s >= 1.0 - 1e-9
            {
                let text = format!(
                    "SERVO{}_FUNCTION of output {} ({}) not answered after {READ_COPIES} requests: its function on the vehicle is not known",
                    f.servo, f.servo, f.name
                );
                out.push(SetupAction::Event(Level::Info, text));
                let f = &mut self.functions[k];
                f.copies += 1;
            }
        }
        while let Some(r) = self.rates.get(self.current) {
            if r.done() {
                self.current += 1;
                continue;
            }
            if t - r.last_s < 0.5 - 1e-9 {
                break;
            }
            let (msg, hz, copies) = (r.msg, r.hz, r.copies);
            match r.answer {
                Answer::Waiting if copies < RATE_COPIES => {
                    let m = self.command(
                        MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL,
                        msg.id() as f32,
                        (1e6 / hz).round() as f32,
                        copies,
                    );
                    out.push(SetupAction::Send(Box::new(m)));
                    let r = &mut self.rates[self.current];
                    r.copies += 1;
                    r.last_s = t;
                    break;
                }
                Answer::Waiting => {
                    // Never answered: its stream instead, at once.
                    self.rates[self.current].answer = Answer::NoAnswer;
                }
                _ => {
                    let m = MavMessage::REQUEST_DATA_STREAM(REQUEST_DATA_STREAM_DATA {
                        req_message_rate: hz.ceil().clamp(1.0, 65535.0) as u16,
                        target_system: self.target.0,
                        target_component: self.target.1,
                        req_stream_id: msg.stream(),
                        start_stop: 1,
                    });
                    out.push(SetupAction::Send(Box::new(m)));
                    let r = &mut self.rates[self.current];
                    r.stream_copies += 1;
                    r.last_s = t;
                    if !r.done() {
                        break;
                    }
                }
            }
        }
        if self.rates_done() && !self.rates_told && !self.rates.is_empty() {
            self.rates_told = true;
            let text = format!(
                "stream rates asked for: {}",
                self.rates
                    .iter()
                    .map(|r| format!("{} {} Hz ({})", r.msg.name(), r.hz, r.describe()))
                    .collect::<Vec<_>>()
                    .join("; ")
            );
            let level = if self
                .rates
                .iter()
                .all(|r| matches!(r.answer, Answer::Accepted { .. }))
            {
                Level::Info
            } else {
                Level::Warning
            };
            out.push(SetupAction::Event(level, text));
        }
    }

    /// A COMMAND_ACK of `command` with `result`; `reason` the vehicle's STATUSTEXT just
    /// before it. True when it was the setup's.
    pub fn on_ack(
        &mut self,
        t: f64,
        command: MavCmd,
        result: MavResult,
        reason: Option<String>,
        out: &mut Vec<SetupAction>,
    ) -> bool {
        match command {
            MavCmd::MAV_CMD_REQUEST_MESSAGE => true,
            MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL => {
                let Some(r) = self.rates.get_mut(self.current) else {
                    return true;
                };
                if r.answer != Answer::Waiting {
                    return true; // a late answer to a copy
                }
                if result == MavResult::MAV_RESULT_ACCEPTED {
                    r.answer = Answer::Accepted { interval_us: None };
                    let id = r.msg.id() as f32;
                    let m =
                        self.command(MavCmd::MAV_CMD_REQUEST_MESSAGE, MESSAGE_INTERVAL_ID, id, 0);
                    out.push(SetupAction::Send(Box::new(m)));
                } else {
                    if reason.is_none() {
                        // ArduPilot sends its text about it right after the ack.
                        self.awaiting = Some((self.current, t));
                    }
                    r.answer = Answer::Refused {
                        result: result as u32,
                        reason,
                    };
                    // Its stream at once.
                    r.last_s = f64::NEG_INFINITY;
                }
                self.poll(t, out);
                true
            }
            _ => false,
        }
    }

    /// The vehicle said `text` at `t`: the reason of the refusal just before, if one waits.
    pub fn on_text(&mut self, t: f64, text: &str) {
        if let Some((k, at)) = self.awaiting.take()
            && t - at <= 1.0
            && let Some(Answer::Refused { reason, .. }) =
                self.rates.get_mut(k).map(|r| &mut r.answer)
        {
            *reason = Some(text.to_string());
        }
    }

    /// A MESSAGE_INTERVAL: the vehicle's interval for message `id`.
    pub fn on_message_interval(&mut self, id: u32, interval_us: i32) {
        for r in &mut self.rates {
            if r.msg.id() == id
                && let Answer::Accepted { interval_us: i } = &mut r.answer
            {
                *i = Some(interval_us);
            }
        }
    }

    /// A PARAM_VALUE `name` = `value`: a warning naming the output and its function when it
    /// is one the setup asked for and the output is taken.
    pub fn on_param_value(&mut self, name: &str, value: f32, out: &mut Vec<SetupAction>) {
        for f in &mut self.functions {
            if f.function.is_some() || name != format!("SERVO{}_FUNCTION", f.servo) {
                continue;
            }
            let function = value.clamp(0.0, 65535.0) as u16;
            f.function = Some(function);
            let what = format!(
                "output {} ({}): SERVO{}_FUNCTION = {function} ({})",
                f.servo,
                f.name,
                f.servo,
                function_name(function)
            );
            let text = if function == 0 {
                (Level::Info, format!("{what}: free for DO_SET_SERVO"))
            } else if servo_free(function) {
                (
                    Level::Warning,
                    format!(
                        "{what}: DO_SET_SERVO is accepted on it, but its function drives it too; set SERVO{}_FUNCTION = 0 (data/ardusub_vbs.parm)",
                        f.servo
                    ),
                )
            } else {
                (
                    Level::Warning,
                    format!(
                        "{what}: taken by another function, ArduSub refuses DO_SET_SERVO on it (\"Channel {} is already in use\"); set SERVO{}_FUNCTION = 0 (data/ardusub_vbs.parm)",
                        f.servo, f.servo
                    ),
                )
            };
            out.push(SetupAction::Event(text.0, text.1));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sent(out: &[SetupAction]) -> Vec<MavMessage> {
        out.iter()
            .filter_map(|a| match a {
                SetupAction::Send(m) => Some((**m).clone()),
                _ => None,
            })
            .collect()
    }

    #[test]
    fn rates_one_at_a_time_read_back_when_accepted_by_stream_when_refused_or_unanswered() {
        let rates = [
            (Telemetry::Attitude, 20.0),
            (Telemetry::BatteryStatus, 20.0),
            (Telemetry::SysStatus, 0.0),
        ];
        let mut s = LinkSetup::new(&rates, &[]);
        assert_eq!(s.rates.len(), 2, "a rate of 0 is not asked for");
        let mut out = Vec::new();
        s.poll(0.0, &mut out);
        assert!(out.is_empty(), "nothing before the link is up");
        s.start((1, 1));
        s.poll(0.0, &mut out);
        let m = sent(&out);
        assert_eq!(m.len(), 1);
        let MavMessage::COMMAND_LONG(c) = &m[0] else {
            panic!("{m:?}")
        };
        assert_eq!(
            (c.command, c.param1, c.param2),
            (MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL, 30.0, 50_000.0)
        );
        out.clear();
        assert!(s.on_ack(
            0.1,
            MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL,
            MavResult::MAV_RESULT_ACCEPTED,
            None,
            &mut out
        ));
        let m = sent(&out);
        assert!(
            matches!(&m[0], MavMessage::COMMAND_LONG(c) if c.command == MavCmd::MAV_CMD_REQUEST_MESSAGE && c.param1 == 244.0 && c.param2 == 30.0)
        );
        assert!(
            matches!(&m[1], MavMessage::COMMAND_LONG(c) if c.command == MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL && c.param1 == 147.0),
            "the next one at once"
        );
        s.on_message_interval(30, 50_000);
        assert_eq!(
            s.rates[0].answer,
            Answer::Accepted {
                interval_us: Some(50_000)
            }
        );
        out.clear();
        s.on_ack(
            0.2,
            MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL,
            MavResult::MAV_RESULT_DENIED,
            Some("too fast".into()),
            &mut out,
        );
        let m = sent(&out);
        let MavMessage::REQUEST_DATA_STREAM(d) = &m[0] else {
            panic!("{m:?}")
        };
        assert_eq!(
            (d.req_stream_id, d.req_message_rate, d.start_stop),
            (MavDataStream::MAV_DATA_STREAM_EXTRA3, 20, 1)
        );
        out.clear();
        s.poll(0.7, &mut out);
        assert!(s.rates_done());
        let told: Vec<_> = out
            .iter()
            .filter_map(|a| match a {
                SetupAction::Event(l, t) => Some((*l, t.clone())),
                _ => None,
            })
            .collect();
        assert_eq!(told.len(), 1);
        assert_eq!(told[0].0, Level::Warning);
        assert!(
            told[0].1.contains(
                "ATTITUDE 20 Hz (SET_MESSAGE_INTERVAL accepted, the vehicle says every 50000 us)"
            ),
            "{}",
            told[0].1
        );
        assert!(told[0].1.contains("BATTERY_STATUS 20 Hz (SET_MESSAGE_INTERVAL refused (MAV_RESULT 2, DENIED): \"too fast\""), "{}", told[0].1);
        // Never answered: 5 copies 0.5 s apart, then the stream.
        let mut s = LinkSetup::new(&[(Telemetry::ScaledPressure2, 10.0)], &[]);
        s.start((1, 1));
        let mut out = Vec::new();
        let mut t = 0.0;
        while t < 5.0 {
            s.poll(t, &mut out);
            t += 0.01;
        }
        let m = sent(&out);
        assert_eq!(
            m.iter()
                .filter(|m| matches!(m, MavMessage::COMMAND_LONG(_)))
                .count(),
            5
        );
        assert_eq!(
            m.iter()
                .filter(|m| matches!(m, MavMessage::REQUEST_DATA_STREAM(_)))
                .count(),
            2
        );
        assert_eq!(s.rates[0].answer, Answer::NoAnswer);
    }

    #[test]
    fn an_output_taken_by_another_function_is_warned_about_by_name() {
        let outputs = [(9, "pump".to_string()), (10, "selector".to_string())];
        let mut s = LinkSetup::new(&[], &outputs);
        s.start((1, 1));
        let mut out = Vec::new();
        s.poll(0.0, &mut out);
        let names: Vec<String> = sent(&out)
            .iter()
            .filter_map(|m| match m {
                MavMessage::PARAM_REQUEST_READ(r) => {
                    Some(crate::decode::param_name(r.param_id.as_ref()))
                }
                _ => None,
            })
            .collect();
        assert_eq!(names, vec!["SERVO9_FUNCTION", "SERVO10_FUNCTION"]);
        out.clear();
        s.on_param_value("SERVO9_FUNCTION", 0.0, &mut out);
        s.on_param_value("SERVO10_FUNCTION", 7.0, &mut out);
        let SetupAction::Event(l, t) = &out[1] else {
            panic!()
        };
        assert_eq!(*l, Level::Warning);
        assert!(
            t.starts_with(
                "output 10 (selector): SERVO10_FUNCTION = 7 (MountTilt): taken by another function"
            ),
            "{t}"
        );
        // Answered: no more requests; unanswered ones go 3 times, then are told.
        out.clear();
        let mut s2 = LinkSetup::new(&[], &outputs[..1]);
        s2.start((1, 1));
        let mut t = 0.0;
        while t < 5.0 {
            s2.poll(t, &mut out);
            t += 0.1;
        }
        assert_eq!(sent(&out).len(), 3);
        assert!(
            out.iter()
                .any(|a| matches!(a, SetupAction::Event(_, t) if t.contains("not answered")))
        );
    }
    #[test]
    fn requests_go_to_the_autopilot_once_heard_even_if_another_component_spoke_first() {
        // A SITL physics' pump component (1/25) may be heard before the autopilot (1/1).
        let mut s = LinkSetup::new(&[(Telemetry::Attitude, 20.0)], &[]);
        s.offer((1, 25));
        assert!(s.started());
        assert_eq!(s.target(), (1, 25));
        s.offer((1, 1));
        assert_eq!(s.target(), (1, 1));
        // Once the autopilot is the target, nothing takes its place: neither another of its
        // components nor another system's autopilot.
        s.offer((1, 25));
        s.offer((2, 1));
        assert_eq!(s.target(), (1, 1));
        let mut out = Vec::new();
        s.poll(0.0, &mut out);
        let MavMessage::COMMAND_LONG(c) = &sent(&out)[0] else {
            panic!()
        };
        assert_eq!((c.target_system, c.target_component), (1, 1));
        // A vehicle whose first sender is another system's component keeps it (no autopilot
        // of that system heard).
        let mut t = LinkSetup::new(&[], &[]);
        t.offer((7, 42));
        t.offer((1, 1));
        assert_eq!(t.target(), (7, 42));
    }
}

/// Watches for the pump's current: a warning when none has come
/// [`PUMP_CURRENT_WITHIN_S`] after the link came up, naming the battery ids that did come.
#[derive(Debug, Clone, Default)]
pub struct PumpWatch {
    /// The BATTERY_STATUS id of the pump.
    pub id: u8,
    deadline: Option<f64>,
    seen: bool,
    ids: std::collections::BTreeSet<u8>,
    unmeasured: bool,
    told: bool,
}

impl PumpWatch {
    /// Watch for BATTERY_STATUS `id`.
    pub fn new(id: u8) -> Self {
        Self {
            id,
            ..Self::default()
        }
    }

    /// The link came up at vehicle time `v` (the first call counts).
    pub fn start(&mut self, v: f64) {
        self.deadline.get_or_insert(v + PUMP_CURRENT_WITHIN_S);
    }

    /// A `/vbs/pump` record came.
    pub fn pump(&mut self) {
        self.seen = true;
    }

    /// A BATTERY_STATUS of `id` without a pump current (another battery, or the pump's with
    /// its current not measured).
    pub fn battery(&mut self, id: u8) {
        self.ids.insert(id);
        if id == self.id {
            self.unmeasured = true;
        }
    }

    /// At vehicle time `v`: the warning, once, when it is due.
    pub fn poll(&mut self, v: f64) -> Option<String> {
        let deadline = self.deadline?;
        if self.seen || self.told || v < deadline {
            return None;
        }
        self.told = true;
        let seen = if self.ids.is_empty() {
            "no BATTERY_STATUS came at all".to_string()
        } else {
            format!(
                "BATTERY_STATUS came with id {}",
                self.ids
                    .iter()
                    .map(u8::to_string)
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        };
        let why = if self.unmeasured {
            format!(
                " (id {} without a current: its monitor measures the voltage only)",
                self.id
            )
        } else {
            String::new()
        };
        Some(format!(
            "no pump current after {PUMP_CURRENT_WITHIN_S} s: {seen}{why}, none with the pump's id {} (nor NAMED_VALUE_FLOAT PUMP_I); ArduSub numbers its battery monitors from 0 (BATT_MONITOR is id 0, BATT2_MONITOR id 1): set BATT2_MONITOR for the pump's current sensor (data/ardusub_vbs.parm) or give --pump-battery-id",
            self.id
        ))
    }
}
