//! The plan inside a recording: its clock (vehicle time since the plan started, from the
//! host's clock and the vehicle's speed), the copies due, the acks matched, and the
//! outcomes as typed actions for the recorder to send and log.

use crate::plan::{CommandFailure, FailureKind, Plan, PlanEvent, PlanRunner, PlannedCommand};

/// What the recorder must do for the plan.
#[derive(Debug, Clone, PartialEq)]
pub enum PlanAction {
    /// Send copy `copy` (from 0) of `command`.
    Send {
        /// The command.
        command: PlannedCommand,
        /// Copy number.
        copy: u32,
    },
    /// `command` was acknowledged as accepted.
    Acked {
        /// The command.
        command: PlannedCommand,
    },
    /// A command failed: the text of a warning.
    Failed(String),
}

/// The plan being carried out during a recording.
#[derive(Debug, Clone)]
pub struct PlanAdapter {
    runner: PlanRunner,
    vehicle_speed: f64,
    start_s: Option<f64>,
    events: Vec<PlanEvent>,
}

impl PlanAdapter {
    /// The plan `plan` on a vehicle whose clock runs `vehicle_speed` times the host's.
    pub fn new(plan: Plan, vehicle_speed: f64) -> Self {
        Self {
            runner: PlanRunner::new(plan),
            vehicle_speed,
            start_s: None,
            events: Vec::new(),
        }
    }

    /// The plan's clock starts at host time `t` (its `t_s` count from there); only the first
    /// call counts.
    pub fn start(&mut self, t: f64) {
        self.start_s.get_or_insert(t);
    }

    /// The plan's clock has started.
    pub fn started(&self) -> bool {
        self.start_s.is_some()
    }

    /// The number of commands.
    pub fn len(&self) -> usize {
        self.runner.plan.commands.len()
    }

    /// The plan has no commands.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The host time [s] at which the next command is due, if one is to come and the clock
    /// has started.
    pub fn next_due_s(&self) -> Option<f64> {
        let t0 = self.start_s?;
        self.runner.next_due().map(|t| t0 + t / self.vehicle_speed)
    }

    /// Time passes to host time `t`: the copies due.
    pub fn poll(&mut self, t: f64, out: &mut Vec<PlanAction>) {
        let Some(t0) = self.start_s else {
            return;
        };
        let mut events = std::mem::take(&mut self.events);
        self.runner.poll((t - t0) * self.vehicle_speed, &mut events);
        for ev in events.drain(..) {
            self.act(&ev, out);
        }
        self.events = events;
    }

    /// A DO_SET_SERVO ack with `result` and `result_param2`; `reason` is what the vehicle said
    /// just before it (its STATUSTEXT), kept for a refusal.
    pub fn on_ack(
        &mut self,
        result: u32,
        result_param2: i32,
        reason: Option<String>,
        out: &mut Vec<PlanAction>,
    ) {
        if let Some(ev) = self.runner.on_ack(result, result_param2) {
            if let (PlanEvent::Refused { index, .. }, Some(r)) = (&ev, reason) {
                self.runner.set_reason(*index, r);
            }
            self.act(&ev, out);
        }
    }

    /// The recording ends: commands waiting for an ack are never acked, those whose time had
    /// not come never sent.
    pub fn finish(&mut self, out: &mut Vec<PlanAction>) {
        for ev in self.runner.finish() {
            self.act(&ev, out);
        }
        for f in self.runner.failed() {
            if f.kind == FailureKind::NeverSent {
                out.push(PlanAction::Failed(f.to_string()));
            }
        }
    }

    /// Every command is sent and answered or given up.
    pub fn done(&self) -> bool {
        self.runner.done()
    }

    /// Commands acked, failed, in all.
    pub fn counts(&self) -> (usize, usize, usize) {
        (
            self.runner.acked(),
            self.runner.failed().len(),
            self.runner.states.len(),
        )
    }

    /// The commands that did not succeed.
    pub fn failed(&self) -> Vec<CommandFailure> {
        self.runner.failed()
    }

    fn act(&self, ev: &PlanEvent, out: &mut Vec<PlanAction>) {
        let commands = &self.runner.plan.commands;
        match *ev {
            PlanEvent::Send { index, copy } => out.push(PlanAction::Send {
                command: commands[index].clone(),
                copy,
            }),
            PlanEvent::Acked { index } => out.push(PlanAction::Acked {
                command: commands[index].clone(),
            }),
            PlanEvent::GaveUp { index } => {
                let c = &commands[index];
                out.push(PlanAction::Failed(format!(
                    "command {} ({} = servo {} at {} us, t_s = {}) never acked",
                    index + 1,
                    c.name,
                    c.servo,
                    c.pwm_us,
                    c.t_s
                )));
            }
            PlanEvent::Refused { index, result } => {
                let c = &commands[index];
                let reason = self
                    .runner
                    .failed()
                    .into_iter()
                    .find(|f| f.index == index)
                    .and_then(|f| match f.kind {
                        FailureKind::Refused { reason, .. } => reason,
                        _ => None,
                    });
                out.push(PlanAction::Failed(format!(
                    "command {} ({} = servo {} at {} us) refused by the vehicle: MAV_RESULT {result} ({}){}",
                    index + 1,
                    c.name,
                    c.servo,
                    c.pwm_us,
                    crate::plan::result_name(result),
                    reason.map(|r| format!(": \"{r}\"")).unwrap_or_default()
                )));
            }
        }
    }
}
