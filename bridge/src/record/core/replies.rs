//! The vehicle's answers to the link's setup, the actions the setup asks for, the reason of a
//! refusal and the rates achieved.

use super::Recorder;
use crate::decode::Decoded;
use crate::record::Achieved;
use crate::record::setup::SetupAction;
use std::io::{Seek, Write};
use vbs_telemetry::Level;

impl<W: Write + Seek> Recorder<W> {
    /// An answer to the link's setup; true when it was one.
    pub(super) fn reply(&mut self, t: f64, d: Decoded) -> bool {
        let mut out = Vec::new();
        let was = match d {
            Decoded::CommandAck {
                command, result, ..
            } => self.setup.on_ack(t, command, result, None, &mut out),
            Decoded::ParamValue { name, value } => {
                self.setup.on_param_value(&name, value, &mut out);
                true
            }
            Decoded::MessageInterval { id, interval_us } => {
                self.setup.on_message_interval(id, interval_us);
                true
            }
            _ => false,
        };
        self.setup_actions(t, out);
        was
    }

    pub(super) fn setup_actions(&mut self, t: f64, out: Vec<SetupAction>) {
        for a in out {
            match a {
                SetupAction::Send(m) => {
                    let frame = self.encoder.encode(m.as_ref());
                    self.outbox.push(frame);
                }
                SetupAction::Event(level, text) => self.event(t, level, &text, None),
            }
        }
    }

    pub(super) fn rates_event(&mut self, t: f64, a: &Achieved) {
        let mut low = Vec::new();
        let parts: Vec<String> = self
            .setup
            .rates
            .iter()
            .map(|r| {
                let hz = a
                    .rates
                    .iter()
                    .find(|(m, _)| *m == r.msg)
                    .map_or(0.0, |(_, hz)| *hz);
                if hz < 0.8 * r.hz {
                    low.push(r.msg.name());
                }
                format!("{} {hz:.1} Hz (asked {})", r.msg.name(), r.hz)
            })
            .collect();
        let text = format!(
            "rates achieved over {:.0} s of vehicle time: {}; pump current (BATTERY_STATUS id {} or PUMP_I) {:.1} Hz{}",
            a.span_s,
            parts.join(", "),
            self.cfg.pump_battery_id,
            a.pump_hz,
            if low.is_empty() {
                String::new()
            } else {
                format!("; below 80 % of the rate asked: {}", low.join(", "))
            }
        );
        let level = if low.is_empty() {
            Level::Info
        } else {
            Level::Warning
        };
        self.event(t, level, &text, None);
    }
}
