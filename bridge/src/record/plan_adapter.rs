//! The plan inside a recording: its clock (vehicle time since the plan started), the copies
//! due, the acks matched, and the outcomes as typed actions for the recorder to send and log.
//!
//! The plan's clock is the vehicle's: the time the vehicle's own messages carry, since the
//! first fresh frame, run on between them by at most [`RUN_ON_S`] (two ATTITUDE intervals
//! at 20 Hz). A host that holds the recorder and the virtual prototype up together (a loaded
//! machine) then does not make the plan skip ahead of a vehicle that was held up too; and a
//! late message delays a command by no more than that. A vehicle that sends no timestamped
//! message is planned by the host's clock (times its speed).

use super::clock::VehicleClock;
use crate::plan::{CommandFailure, FailureKind, Plan, PlanEvent, PlanRunner, PlannedCommand};

/// How far the plan's clock runs on past the vehicle's last timestamped message [s of vehicle
/// time].
pub const RUN_ON_S: f64 = 0.1;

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
    /// The vehicle's time at the start (from its first timestamped message at or after it).
    start_v: Option<f64>,
    events: Vec<PlanEvent>,
    /// Refusals told once the vehicle's reason comes, or [`REASON_AFTER_S`] without one:
    /// (index, MAV_RESULT, host time of the ack).
    awaiting: Vec<(usize, u32, f64)>,
}

/// How long after a refusal the vehicle's STATUSTEXT about it may come [s of host time]
/// (ArduPilot sends the COMMAND_ACK at once and the text it queued right after).
pub const REASON_AFTER_S: f64 = 1.0;

impl PlanAdapter {
    /// The plan `plan` on a vehicle whose clock runs `vehicle_speed` times the host's.
    pub fn new(plan: Plan, vehicle_speed: f64) -> Self {
        Self {
            runner: PlanRunner::new(plan),
            vehicle_speed,
            start_s: None,
            start_v: None,
            events: Vec::new(),
            awaiting: Vec::new(),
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

    /// The plan's time at host time `t` with the vehicle's clock `clock` [s]: the vehicle's
    /// time since the start, or, with no timestamped message from it yet, the host's times the
    /// vehicle's speed.
    fn plan_time(&mut self, t: f64, clock: &VehicleClock) -> Option<f64> {
        let t0 = self.start_s?;
        if self.start_v.is_none()
            && let Some((host, v)) = clock.last()
            && host >= t0 - 1e-9
        {
            // The vehicle's time at the start: its first message at or after it.
            self.start_v = Some(v - (host - t0).max(0.0) * self.vehicle_speed);
        }
        match (self.start_v, clock.run_on(t, RUN_ON_S)) {
            (Some(v0), Some(v)) => Some(v - v0),
            _ => Some((t - t0) * self.vehicle_speed),
        }
    }

    /// The host time [s] at which the next command is due, if one is to come and the clock
    /// has started (the session wakes up for it).
    pub fn next_due_s(&self, clock: &VehicleClock) -> Option<f64> {
        let t0 = self.start_s?;
        let due = self.runner.next_due()?;
        Some(match (self.start_v, clock.last()) {
            (Some(v0), Some((host, v))) => host + (v0 + due - v).max(0.0) / self.vehicle_speed,
            _ => t0 + due / self.vehicle_speed,
        })
    }

    /// Time passes to host time `t`: the copies due.
    pub fn poll(&mut self, t: f64, clock: &VehicleClock, out: &mut Vec<PlanAction>) {
        self.tell_unexplained(t, false, out);
        let Some(now) = self.plan_time(t, clock) else {
            return;
        };
        let mut events = std::mem::take(&mut self.events);
        self.runner.poll(now, &mut events);
        for ev in events.drain(..) {
            self.act(&ev, out);
        }
        self.events = events;
    }

    /// A DO_SET_SERVO ack with `result` and `result_param2`; `reason` is what the vehicle said
    /// just before it (its STATUSTEXT), kept for a refusal.
    pub fn on_ack(
        &mut self,
        t: f64,
        result: u32,
        result_param2: i32,
        reason: Option<String>,
        out: &mut Vec<PlanAction>,
    ) {
        if let Some(ev) = self.runner.on_ack(result, result_param2) {
            match (&ev, reason) {
                (PlanEvent::Refused { index, .. }, Some(r)) => self.runner.set_reason(*index, r),
                (PlanEvent::Refused { index, result }, None) => {
                    // Its reason may come right after it.
                    self.awaiting.push((*index, *result, t));
                    return;
                }
                _ => {}
            }
            self.act(&ev, out);
        }
    }

    /// The vehicle said `text` at `t`: the reason of the refusal waiting for one.
    pub fn on_text(&mut self, t: f64, text: &str, out: &mut Vec<PlanAction>) {
        if let Some(k) = self
            .awaiting
            .iter()
            .position(|(_, _, at)| t - at <= REASON_AFTER_S)
        {
            let (index, result, _) = self.awaiting.remove(k);
            self.runner.set_reason(index, text.to_string());
            self.act(&PlanEvent::Refused { index, result }, out);
        }
    }

    /// Refusals whose reason did not come are told without one.
    fn tell_unexplained(&mut self, t: f64, all: bool, out: &mut Vec<PlanAction>) {
        let due: Vec<(usize, u32, f64)> = self
            .awaiting
            .iter()
            .copied()
            .filter(|(_, _, at)| all || t - at > REASON_AFTER_S)
            .collect();
        self.awaiting
            .retain(|(_, _, at)| !(all || t - at > REASON_AFTER_S));
        for (index, result, _) in due {
            self.act(&PlanEvent::Refused { index, result }, out);
        }
    }

    /// The recording ends: commands waiting for an ack are never acked, those whose time had
    /// not come never sent.
    pub fn finish(&mut self, out: &mut Vec<PlanAction>) {
        self.tell_unexplained(f64::INFINITY, true, out);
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
