//! Timed command plans (`--script PLAN.toml`, docs/interfaces.md §5.3) and their execution: each
//! command goes out at its time as COMMAND_LONG DO_SET_SERVO, is sent again every 0.5 s until
//! its COMMAND_ACK arrives, at most 5 times in all, and is given up 0.5 s after the last copy.
//!
//! ```toml
//! [[command]]
//! t_s = 1.0          # seconds after the first frame received from the vehicle
//! output = "pump"    # a name of the topology's output map, or a servo number 9-16
//! value = 0.5        # 0-1 of 1100-1900 us (selector: 1 = fore, 0 = aft) ...
//! # pwm_us = 1500    # ... or the pulse width itself
//! ```

use crate::decode::LinkModel;
use vbs_telemetry::output_map::pwm;

/// Interval between copies of an unacknowledged command [s].
pub const RESEND_INTERVAL_S: f64 = 0.5;
/// Copies of a command sent at most.
pub const MAX_COPIES: u32 = 5;
/// Pulse widths a plan may ask for [µs].
pub const PWM_RANGE_US: (f64, f64) = (800.0, 2200.0);
/// Servo numbers a plan may name.
pub const SERVO_RANGE: (i64, i64) = (9, 16);

/// Why a plan is refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("--script {path}: {message}")]
pub struct PlanError {
    /// The plan file.
    pub path: String,
    /// What is wrong, naming the command and key, why, and what is allowed.
    pub message: String,
}

/// One command of a plan.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedCommand {
    /// Seconds after the first frame received from the vehicle.
    pub t_s: f64,
    /// Servo output number.
    pub servo: u32,
    /// Pulse width [µs], whole.
    pub pwm_us: f64,
    /// The output's name (the map's, or `servoN`).
    pub name: String,
}

/// A validated plan.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Plan {
    /// The commands in time order.
    pub commands: Vec<PlannedCommand>,
}

impl Plan {
    /// Parse and validate a plan's text for the link model's output map.
    pub fn parse(text: &str, path: &str, model: &LinkModel) -> Result<Self, PlanError> {
        let err = |message: String| PlanError {
            path: path.to_string(),
            message,
        };
        let doc: toml::Table = text.parse().map_err(|e: toml::de::Error| {
            err(format!("not valid TOML: {}", e.to_string().trim()))
        })?;
        for key in doc.keys() {
            if key != "command" {
                return Err(err(format!(
                    "unknown key `{key}` (allowed at the top level: [[command]] tables)"
                )));
            }
        }
        let Some(list) = doc.get("command") else {
            return Ok(Self::default());
        };
        let Some(list) = list.as_array() else {
            return Err(err(
                "`command` must be an array of tables, [[command]]".into()
            ));
        };
        let names = model.output_names();
        let mut commands = Vec::with_capacity(list.len());
        let mut last_t = f64::NEG_INFINITY;
        for (k, c) in list.iter().enumerate() {
            let n = k + 1;
            let Some(c) = c.as_table() else {
                return Err(err(format!("command {n}: must be a table ([[command]])")));
            };
            for key in c.keys() {
                if !["t_s", "output", "value", "pwm_us"].contains(&key.as_str()) {
                    return Err(err(format!(
                        "command {n}: unknown key `{key}` (allowed: t_s, output, value, pwm_us)"
                    )));
                }
            }
            let t_s = number(c.get("t_s"))
                .ok_or_else(|| err(format!("command {n}: t_s missing or not a number (seconds after the first frame from the vehicle, ≥ 0)")))?;
            if !(t_s.is_finite() && t_s >= 0.0) {
                return Err(err(format!(
                    "command {n}: t_s = {t_s}: must be a finite number ≥ 0 [s]"
                )));
            }
            if t_s < last_t {
                return Err(err(format!(
                    "command {n}: t_s = {t_s} comes before the previous command's {last_t}: commands must be in time order"
                )));
            }
            last_t = t_s;
            let (servo, name) = match c.get("output") {
                Some(toml::Value::String(s)) => {
                    let servo = model
                        .map
                        .outputs
                        .iter()
                        .find(|(_, o)| o.name() == s)
                        .map(|(n, _)| *n)
                        .ok_or_else(|| {
                            err(format!(
                                "command {n}: output = \"{s}\": not an output of the {} topology (allowed: {}, or a servo number {}-{})",
                                model.topology.name(),
                                names.join(", "),
                                SERVO_RANGE.0,
                                SERVO_RANGE.1
                            ))
                        })?;
                    (servo, s.clone())
                }
                Some(toml::Value::Integer(i)) if (SERVO_RANGE.0..=SERVO_RANGE.1).contains(i) => {
                    let servo = *i as u32;
                    let name = model
                        .map
                        .output(servo)
                        .map(|o| o.name().to_string())
                        .unwrap_or_else(|| format!("servo{servo}"));
                    (servo, name)
                }
                Some(v) => {
                    return Err(err(format!(
                        "command {n}: output = {v}: not an output (allowed: {}, or a servo number {}-{})",
                        names.join(", "),
                        SERVO_RANGE.0,
                        SERVO_RANGE.1
                    )));
                }
                None => {
                    return Err(err(format!(
                        "command {n}: output missing (allowed: {}, or a servo number {}-{})",
                        names.join(", "),
                        SERVO_RANGE.0,
                        SERVO_RANGE.1
                    )));
                }
            };
            let pwm_us = match (c.get("value"), c.get("pwm_us")) {
                (Some(v), None) => {
                    let v = number(Some(v)).ok_or_else(|| {
                        err(format!(
                            "command {n}: value = {v}: not a number (allowed: 0-1)"
                        ))
                    })?;
                    if !(0.0..=1.0).contains(&v) {
                        return Err(err(format!(
                            "command {n}: value = {v}: outside the output's range (allowed: 0-1, i.e. 1100-1900 us; selector 1 = fore, 0 = aft)"
                        )));
                    }
                    pwm(v).round()
                }
                (None, Some(p)) => {
                    let p = number(Some(p))
                        .ok_or_else(|| err(format!("command {n}: pwm_us = {p}: not a number")))?;
                    if !(PWM_RANGE_US.0..=PWM_RANGE_US.1).contains(&p) {
                        return Err(err(format!(
                            "command {n}: pwm_us = {p}: outside {}-{} us",
                            PWM_RANGE_US.0, PWM_RANGE_US.1
                        )));
                    }
                    p.round()
                }
                (Some(_), Some(_)) => {
                    return Err(err(format!(
                        "command {n}: both value and pwm_us given (allowed: one of them)"
                    )));
                }
                (None, None) => {
                    return Err(err(format!(
                        "command {n}: neither value (0-1) nor pwm_us given (allowed: one of them)"
                    )));
                }
            };
            commands.push(PlannedCommand {
                t_s,
                servo,
                pwm_us,
                name,
            });
        }
        Ok(Self { commands })
    }

    /// Read and validate a plan file.
    pub fn from_file(path: &std::path::Path, model: &LinkModel) -> Result<Self, PlanError> {
        let text = std::fs::read_to_string(path).map_err(|e| PlanError {
            path: path.display().to_string(),
            message: format!("cannot read it: {e}"),
        })?;
        Self::parse(&text, &path.display().to_string(), model)
    }
}

fn number(v: Option<&toml::Value>) -> Option<f64> {
    match v? {
        toml::Value::Float(f) => Some(*f),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

/// Where a command stands.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CommandState {
    /// Its time has not come.
    Waiting,
    /// Sent `copies` times, the last at `last_s`; no ack yet.
    Sent {
        /// Copies sent.
        copies: u32,
        /// When the last went out [s after the first frame].
        last_s: f64,
    },
    /// Acknowledged as accepted.
    Acked {
        /// Copies sent.
        copies: u32,
    },
    /// Acknowledged with a result other than accepted.
    Refused {
        /// The MAV_RESULT value.
        result: u32,
    },
    /// No ack after the last copy.
    NeverAcked,
    /// The recording ended before its time (or before any frame from the vehicle).
    NeverSent,
}

/// Something the recorder must do or record.
#[derive(Debug, Clone, PartialEq)]
pub enum PlanEvent {
    /// Send a copy of command `index` (`copy` counts from 0: the COMMAND_LONG confirmation).
    Send {
        /// Index in the plan.
        index: usize,
        /// Copy number, 0 for the first.
        copy: u32,
    },
    /// Command `index` was acknowledged.
    Acked {
        /// Index in the plan.
        index: usize,
    },
    /// Command `index` was refused with MAV_RESULT `result`.
    Refused {
        /// Index in the plan.
        index: usize,
        /// The MAV_RESULT value.
        result: u32,
    },
    /// Command `index` was given up: no ack after `MAX_COPIES` copies.
    GaveUp {
        /// Index in the plan.
        index: usize,
    },
}

/// A plan being carried out.
#[derive(Debug, Clone)]
pub struct PlanRunner {
    /// The plan.
    pub plan: Plan,
    /// The state of each command.
    pub states: Vec<CommandState>,
    next: usize,
}

impl PlanRunner {
    /// Start a plan.
    pub fn new(plan: Plan) -> Self {
        let states = vec![CommandState::Waiting; plan.commands.len()];
        Self {
            plan,
            states,
            next: 0,
        }
    }

    /// When the next command not yet sent is due [s after the first frame], if any.
    pub fn next_due(&self) -> Option<f64> {
        self.plan.commands.get(self.next).map(|c| c.t_s)
    }

    /// What is due at `t` [s after the first frame from the vehicle].
    pub fn poll(&mut self, t: f64, out: &mut Vec<PlanEvent>) {
        while self.next < self.plan.commands.len() && self.plan.commands[self.next].t_s <= t {
            self.states[self.next] = CommandState::Sent {
                copies: 1,
                last_s: t,
            };
            out.push(PlanEvent::Send {
                index: self.next,
                copy: 0,
            });
            self.next += 1;
        }
        for (index, s) in self.states.iter_mut().enumerate() {
            if let CommandState::Sent { copies, last_s } = *s
                && t - last_s >= RESEND_INTERVAL_S - 1e-9
            {
                if copies < MAX_COPIES {
                    *s = CommandState::Sent {
                        copies: copies + 1,
                        last_s: t,
                    };
                    out.push(PlanEvent::Send {
                        index,
                        copy: copies,
                    });
                } else {
                    *s = CommandState::NeverAcked;
                    out.push(PlanEvent::GaveUp { index });
                }
            }
        }
    }

    /// A DO_SET_SERVO ack arrived: it answers the command whose servo is `result_param2` if
    /// one such is waiting (the virtual vehicle says so), else the oldest waiting command
    /// (acks come in the order of the commands on a serial link).
    pub fn on_ack(&mut self, result: u32, result_param2: i32) -> Option<PlanEvent> {
        let waiting = |s: &CommandState| matches!(s, CommandState::Sent { .. });
        let by_servo = self.states.iter().enumerate().position(|(i, s)| {
            waiting(s) && i64::from(self.plan.commands[i].servo) == i64::from(result_param2)
        });
        let index = by_servo.or_else(|| self.states.iter().position(waiting))?;
        let CommandState::Sent { copies, .. } = self.states[index] else {
            return None;
        };
        if result == 0 {
            self.states[index] = CommandState::Acked { copies };
            Some(PlanEvent::Acked { index })
        } else {
            self.states[index] = CommandState::Refused { result };
            Some(PlanEvent::Refused { index, result })
        }
    }

    /// Every command is sent and answered or given up.
    pub fn done(&self) -> bool {
        self.next == self.plan.commands.len()
            && !self
                .states
                .iter()
                .any(|s| matches!(s, CommandState::Sent { .. }))
    }

    /// The recording ends: commands still waiting for an ack are never acked, those whose time
    /// has not come never sent. Returns the events of those changes.
    pub fn finish(&mut self) -> Vec<PlanEvent> {
        let mut out = Vec::new();
        for (index, s) in self.states.iter_mut().enumerate() {
            match s {
                CommandState::Sent { .. } => {
                    *s = CommandState::NeverAcked;
                    out.push(PlanEvent::GaveUp { index });
                }
                CommandState::Waiting => *s = CommandState::NeverSent,
                _ => {}
            }
        }
        out
    }

    /// The commands that did not succeed, each described.
    pub fn failures(&self) -> Vec<String> {
        self.states
            .iter()
            .enumerate()
            .filter_map(|(i, s)| {
                let c = &self.plan.commands[i];
                let what = format!(
                    "command {} (t_s = {}, {} = servo {} at {} us)",
                    i + 1,
                    c.t_s,
                    c.name,
                    c.servo,
                    c.pwm_us
                );
                match s {
                    CommandState::NeverAcked => Some(format!("{what}: never acked")),
                    CommandState::NeverSent => Some(format!("{what}: never sent")),
                    CommandState::Refused { result } => Some(format!(
                        "{what}: refused by the vehicle (MAV_RESULT {result})"
                    )),
                    _ => None,
                }
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use vbs_model::params::Params;

    fn model() -> LinkModel {
        LinkModel::from_params(&Params::demo_platform().unwrap(), None)
    }

    const PLAN: &str = r#"
[[command]]
t_s = 0.5
output = "selector"
value = 1
[[command]]
t_s = 1
output = "pump"
value = 0.75
[[command]]
t_s = 1
output = 13
pwm_us = 1234.4
"#;

    #[test]
    fn parses_names_numbers_values_and_pulse_widths() {
        let p = Plan::parse(PLAN, "p.toml", &model()).unwrap();
        let c = &p.commands;
        assert_eq!(
            (c[0].servo, c[0].pwm_us, c[0].name.as_str()),
            (10, 1900.0, "selector")
        );
        assert_eq!((c[1].servo, c[1].pwm_us), (9, 1700.0));
        assert_eq!(
            (c[2].servo, c[2].pwm_us, c[2].name.as_str()),
            (13, 1234.0, "servo13")
        );
    }

    #[test]
    fn bad_plans_name_the_command_the_value_and_what_is_allowed() {
        let m = model();
        let cases = [
            (
                "[[command]]\nt_s = 1\noutput = \"pump_fore\"\nvalue = 1",
                "pump_fore",
            ),
            (
                "[[command]]\nt_s = 1\noutput = 3\nvalue = 1",
                "servo number 9-16",
            ),
            (
                "[[command]]\nt_s = 1\noutput = \"pump\"\nvalue = 1.5",
                "allowed: 0-1",
            ),
            (
                "[[command]]\nt_s = 1\noutput = \"pump\"\npwm_us = 3000",
                "800-2200",
            ),
            ("[[command]]\nt_s = 1\noutput = \"pump\"", "neither value"),
            (
                "[[command]]\nt_s = 1\noutput = \"pump\"\nvalue = 1\npwm_us = 1500",
                "both",
            ),
            ("[[command]]\nt_s = -1\noutput = \"pump\"\nvalue = 1", "≥ 0"),
            (
                "[[command]]\nt_s = 2\noutput = \"pump\"\nvalue = 1\n[[command]]\nt_s = 1\noutput = \"pump\"\nvalue = 0",
                "time order",
            ),
            (
                "[[command]]\nt_s = 1\noutput = \"pump\"\nvalue = 1\ncolour = 2",
                "unknown key `colour`",
            ),
            ("[[cmd]]\nt_s = 1", "unknown key `cmd`"),
            ("[[command]\n", "not valid TOML"),
        ];
        for (text, want) in cases {
            let e = Plan::parse(text, "p.toml", &m).unwrap_err().to_string();
            assert!(e.contains(want), "{text:?}: {e}");
            assert!(e.starts_with("--script p.toml: "), "{e}");
        }
    }

    #[test]
    fn resends_every_half_second_five_times_then_gives_up() {
        let p = Plan::parse(
            "[[command]]\nt_s = 1\noutput = \"pump\"\nvalue = 1",
            "p",
            &model(),
        )
        .unwrap();
        let mut r = PlanRunner::new(p);
        let mut ev = Vec::new();
        let mut t = 0.0;
        while t < 10.0 {
            r.poll(t, &mut ev);
            t += 0.01;
        }
        let sends: Vec<_> = ev
            .iter()
            .filter(|e| matches!(e, PlanEvent::Send { .. }))
            .collect();
        assert_eq!(sends.len(), MAX_COPIES as usize);
        assert_eq!(ev.last(), Some(&PlanEvent::GaveUp { index: 0 }));
        assert_eq!(r.failures().len(), 1);
        assert!(r.failures()[0].contains("never acked"));
    }

    #[test]
    fn acks_match_by_servo_then_in_order() {
        let p = Plan::parse(PLAN, "p", &model()).unwrap();
        let mut r = PlanRunner::new(p);
        let mut ev = Vec::new();
        r.poll(1.0, &mut ev);
        assert_eq!(ev.len(), 3);
        assert_eq!(r.on_ack(0, 13), Some(PlanEvent::Acked { index: 2 }));
        assert_eq!(r.on_ack(0, 0), Some(PlanEvent::Acked { index: 0 }));
        assert_eq!(
            r.on_ack(4, 0),
            Some(PlanEvent::Refused {
                index: 1,
                result: 4
            })
        );
        assert_eq!(r.on_ack(0, 0), None);
        assert!(r.done());
        assert_eq!(r.failures().len(), 1);
    }
}
