//! A plan being carried out: each command's state, the copies to send, the acks matched to
//! them, and what did not succeed, typed.

use super::{MAX_COPIES, Plan, PlannedCommand, RESEND_INTERVAL_S};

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
    /// A later command to the same servo took its place before its ack (a driver's command
    /// made as it goes: the hold's); no more copies of it. `awaiting`: sent and not yet
    /// answered, so the next ack of its servo is its own.
    Superseded {
        /// Its ack may still come.
        awaiting: bool,
    },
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

/// Why a command did not succeed.
#[derive(Debug, Clone, PartialEq)]
pub enum FailureKind {
    /// No ack after the last copy (or the recording ended while waiting for one).
    NeverAcked,
    /// The recording ended before its time.
    NeverSent,
    /// Answered with a result other than accepted.
    Refused {
        /// The MAV_RESULT value.
        result: u32,
        /// What the vehicle said about it (its STATUSTEXT), if it said anything.
        reason: Option<String>,
    },
}

/// A command that did not succeed.
#[derive(Debug, Clone, PartialEq)]
pub struct CommandFailure {
    /// Its index in the plan.
    pub index: usize,
    /// The command.
    pub command: PlannedCommand,
    /// Why.
    pub kind: FailureKind,
}

/// The name of a MAV_RESULT value.
pub fn result_name(result: u32) -> &'static str {
    match result {
        0 => "ACCEPTED",
        1 => "TEMPORARILY_REJECTED",
        2 => "DENIED",
        3 => "UNSUPPORTED",
        4 => "FAILED",
        5 => "IN_PROGRESS",
        6 => "CANCELLED",
        _ => "unknown",
    }
}

impl std::fmt::Display for CommandFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let c = &self.command;
        write!(
            f,
            "command {} (t_s = {}, {} = servo {} at {} us): ",
            self.index + 1,
            c.t_s,
            c.name,
            c.servo,
            c.pwm_us
        )?;
        match &self.kind {
            FailureKind::NeverAcked => write!(f, "never acked"),
            FailureKind::NeverSent => write!(f, "never sent"),
            FailureKind::Refused { result, reason } => {
                write!(
                    f,
                    "refused by the vehicle (MAV_RESULT {result}, {})",
                    result_name(*result)
                )?;
                match reason {
                    Some(r) => write!(f, ": \"{r}\""),
                    None => Ok(()),
                }
            }
        }
    }
}

/// A plan being carried out.
#[derive(Debug, Clone)]
pub struct PlanRunner {
    /// The plan.
    pub plan: Plan,
    /// The state of each command.
    pub states: Vec<CommandState>,
    /// What the vehicle said about each refused command.
    reasons: Vec<Option<String>>,
    next: usize,
}

impl PlanRunner {
    /// Start a plan.
    pub fn new(plan: Plan) -> Self {
        let states = vec![CommandState::Waiting; plan.commands.len()];
        let reasons = vec![None; plan.commands.len()];
        Self {
            plan,
            states,
            reasons,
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
            if matches!(self.states[self.next], CommandState::Superseded { .. }) {
                self.next += 1;
                continue;
            }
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
    /// A command superseded while it waited for its ack takes the first ack of its servo
    /// (the order of a serial link) and nothing comes of it.
    pub fn on_ack(&mut self, result: u32, result_param2: i32) -> Option<PlanEvent> {
        let waiting = |s: &CommandState| {
            matches!(
                s,
                CommandState::Sent { .. } | CommandState::Superseded { awaiting: true }
            )
        };
        let by_servo = self.states.iter().enumerate().position(|(i, s)| {
            waiting(s) && i64::from(self.plan.commands[i].servo) == i64::from(result_param2)
        });
        let index = by_servo.or_else(|| self.states.iter().position(waiting))?;
        let CommandState::Sent { copies, .. } = self.states[index] else {
            self.states[index] = CommandState::Superseded { awaiting: false };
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

    /// Append `c`, due at its time (not before the last command's): a driver's command made
    /// as it goes (the hold's). The commands to the same servo not yet answered are
    /// superseded: no more copies of them, and none counts as failed.
    pub fn push(&mut self, c: PlannedCommand) {
        for (i, s) in self.states.iter_mut().enumerate() {
            if self.plan.commands[i].servo != c.servo {
                continue;
            }
            match s {
                CommandState::Sent { .. } => *s = CommandState::Superseded { awaiting: true },
                CommandState::Waiting => *s = CommandState::Superseded { awaiting: false },
                _ => {}
            }
        }
        self.plan.commands.push(c);
        self.states.push(CommandState::Waiting);
        self.reasons.push(None);
    }

    /// Whether a command to `servo` is sent and not yet answered.
    pub fn awaiting(&self, servo: u32) -> bool {
        self.states.iter().enumerate().any(|(i, s)| {
            self.plan.commands[i].servo == servo && matches!(s, CommandState::Sent { .. })
        })
    }

    /// Record what the vehicle said about refused command `index` (its STATUSTEXT).
    pub fn set_reason(&mut self, index: usize, reason: String) {
        if let Some(r) = self.reasons.get_mut(index) {
            *r = Some(reason);
        }
    }

    /// The commands acknowledged as accepted.
    pub fn acked(&self) -> usize {
        self.states
            .iter()
            .filter(|s| matches!(s, CommandState::Acked { .. }))
            .count()
    }

    /// The commands that did not succeed.
    pub fn failed(&self) -> Vec<CommandFailure> {
        self.states
            .iter()
            .enumerate()
            .filter_map(|(index, s)| {
                let kind = match *s {
                    CommandState::NeverAcked => FailureKind::NeverAcked,
                    CommandState::NeverSent => FailureKind::NeverSent,
                    CommandState::Refused { result } => FailureKind::Refused {
                        result,
                        reason: self.reasons[index].clone(),
                    },
                    _ => return None,
                };
                Some(CommandFailure {
                    index,
                    command: self.plan.commands[index].clone(),
                    kind,
                })
            })
            .collect()
    }

    /// The commands that did not succeed, each described.
    pub fn failures(&self) -> Vec<String> {
        self.failed().iter().map(ToString::to_string).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn plan() -> Plan {
        let c = |t_s: f64, servo: u32, name: &str| PlannedCommand {
            t_s,
            servo,
            pwm_us: 1900.0,
            name: name.into(),
        };
        Plan {
            commands: vec![
                c(0.0, 10, "selector"),
                c(0.0, 9, "pump"),
                c(9.0, 11, "vent_fore"),
            ],
        }
    }

    #[test]
    fn failures_are_typed_and_a_refusal_keeps_the_vehicle_s_reason() {
        let mut r = PlanRunner::new(plan());
        let mut ev = Vec::new();
        r.poll(0.0, &mut ev);
        assert_eq!(
            r.on_ack(4, 10),
            Some(PlanEvent::Refused {
                index: 0,
                result: 4
            })
        );
        r.set_reason(0, "ServoRelayEvent: Channel 10 is already in use".into());
        assert_eq!(r.on_ack(0, 9), Some(PlanEvent::Acked { index: 1 }));
        r.finish();
        let f = r.failed();
        assert_eq!(f.len(), 2);
        assert_eq!(
            f[0].kind,
            FailureKind::Refused {
                result: 4,
                reason: Some("ServoRelayEvent: Channel 10 is already in use".into())
            }
        );
        assert_eq!(
            f[0].to_string(),
            "command 1 (t_s = 0, selector = servo 10 at 1900 us): refused by the vehicle (MAV_RESULT 4, FAILED): \"ServoRelayEvent: Channel 10 is already in use\""
        );
        assert_eq!((f[1].index, &f[1].kind), (2, &FailureKind::NeverSent));
        assert!(f[1].to_string().ends_with("never sent"));
        assert_eq!(r.acked(), 1);
        assert_eq!(
            r.failures(),
            f.iter().map(ToString::to_string).collect::<Vec<_>>()
        );
    }

    #[test]
    fn a_pushed_command_supersedes_its_servo_s_unanswered_one_whose_late_ack_is_its_own() {
        let c = |t_s: f64, servo: u32, pwm_us: f64| PlannedCommand {
            t_s,
            servo,
            pwm_us,
            name: format!("servo{servo}"),
        };
        let mut r = PlanRunner::new(Plan::default());
        let mut ev = Vec::new();
        r.push(c(0.0, 9, 1500.0));
        r.push(c(0.0, 11, 1200.0));
        r.poll(0.0, &mut ev);
        assert_eq!(ev.len(), 2);
        // A new pump command before the first's ack: no more copies of the first.
        r.push(c(0.1, 9, 1100.0));
        assert_eq!(r.states[0], CommandState::Superseded { awaiting: true });
        ev.clear();
        r.poll(0.1, &mut ev);
        assert_eq!(ev, vec![PlanEvent::Send { index: 2, copy: 0 }]);
        // The first's ack comes late: it is the first's, not the new one's.
        assert_eq!(r.on_ack(0, 9), None);
        assert_eq!(r.states[0], CommandState::Superseded { awaiting: false });
        assert!(r.awaiting(9));
        assert_eq!(r.on_ack(0, 9), Some(PlanEvent::Acked { index: 2 }));
        assert!(!r.awaiting(9));
        // The vent, never answered, is resent and given up as a plan's would be.
        for k in 1..=5 {
            ev.clear();
            r.poll(0.5 * k as f64, &mut ev);
        }
        assert_eq!(ev, vec![PlanEvent::GaveUp { index: 1 }]);
        // Superseded commands are neither acked nor failed.
        assert_eq!(r.acked(), 1);
        assert_eq!(r.failed().len(), 1);
        assert!(r.done());
    }
}
