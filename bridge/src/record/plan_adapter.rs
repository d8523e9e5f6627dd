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
    /// An event of the driver's (the hold's: why it stopped).
    Note(vbs_telemetry::Level, String),
    /// A message of the driver's on `topic` (the hold's `/vbs/setpoint`, `/vbs/control`) at
    /// vehicle time `vehicle_s` on the log's clock.
    Record {
        /// The topic.
        topic: vbs_telemetry::Topic,
        /// Its time on the log's clock [s].
        vehicle_s: f64,
        /// The message.
        json: serde_json::Value,
    },
}

/// A driver's clock: vehicle time since it started, from the vehicle's own messages (see
/// the module's text).
#[derive(Debug, Clone, Copy)]
pub struct StartClock {
    vehicle_speed: f64,
    /// The host time of the start.
    pub start_s: Option<f64>,
    /// The vehicle's time at the start (from its first timestamped message at or after it).
    pub start_v: Option<f64>,
}

impl StartClock {
    /// Not started, on a vehicle whose clock runs `vehicle_speed` times the host's.
    pub fn new(vehicle_speed: f64) -> Self {
        Self {
            vehicle_speed,
            start_s: None,
            start_v: None,
        }
    }

    /// Start at host time `t` (only the first call counts).
    pub fn start(&mut self, t: f64) {
        self.start_s.get_or_insert(t);
    }

    /// The time since the start at host time `t` with the vehicle's clock `clock` [s]: the
    /// vehicle's time since the start run on by at most `run_on_s`, or, with no timestamped
    /// message from it yet, the host's times the vehicle's speed. None before the start.
    pub fn time(&mut self, t: f64, clock: &VehicleClock, run_on_s: f64) -> Option<f64> {
        let t0 = self.start_s?;
        if self.start_v.is_none()
            && let Some((host, v)) = clock.last()
            && host >= t0 - 1e-9
        {
            // The vehicle's time at the start: its first message at or after it.
            self.start_v = Some(v - (host - t0).max(0.0) * self.vehicle_speed);
        }
        match (self.start_v, clock.run_on(t, run_on_s)) {
            (Some(v0), Some(v)) => Some(v - v0),
            _ => Some((t - t0) * self.vehicle_speed),
        }
    }

    /// The host time [s] at which the time since the start reaches `due` (None before the
    /// start).
    pub fn host_of(&self, due: f64, clock: &VehicleClock) -> Option<f64> {
        let t0 = self.start_s?;
        Some(match (self.start_v, clock.last()) {
            (Some(v0), Some((host, v))) => host + (v0 + due - v).max(0.0) / self.vehicle_speed,
            _ => t0 + due / self.vehicle_speed,
        })
    }

    /// The vehicle's time at the start on the log's clock [s], once known.
    pub fn start_vehicle_s(&self) -> Option<f64> {
        self.start_v
    }
}

/// The plan being carried out during a recording.
#[derive(Debug, Clone)]
pub struct PlanAdapter {
    runner: PlanRunner,
    clock: StartClock,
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
            clock: StartClock::new(vehicle_speed),
            events: Vec::new(),
            awaiting: Vec::new(),
        }
    }

    /// The plan's clock starts at host time `t` (its `t_s` count from there); only the first
    /// call counts.
    pub fn start(&mut self, t: f64) {
        self.clock.start(t);
    }

    /// The plan's clock has started.
    pub fn started(&self) -> bool {
        self.clock.start_s.is_some()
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
    /// has started (the session wakes up for it).
    pub fn next_due_s(&self, clock: &VehicleClock) -> Option<f64> {
        self.clock.host_of(self.runner.next_due()?, clock)
    }

    /// Time passes to host time `t`: the copies due.
    pub fn poll(&mut self, t: f64, clock: &VehicleClock, out: &mut Vec<PlanAction>) {
        self.tell_unexplained(t, false, out);
        let Some(now) = self.clock.time(t, clock, RUN_ON_S) else {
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
        plan_action(&self.runner, ev, out);
    }
}

/// The action of a runner's event: a copy to send, an ack to log, a failure to tell.
pub fn plan_action(runner: &PlanRunner, ev: &PlanEvent, out: &mut Vec<PlanAction>) {
    let commands = &runner.plan.commands;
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
            let reason = runner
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
