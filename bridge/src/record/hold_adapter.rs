//! The hold inside a recording (`vbs-bridge hold`, docs/interfaces.md §5.1b): the vbs-control
//! controller in place of a plan. It takes the depth, attitude and pump current the recorder
//! decodes, steps the controller at its rate on the vehicle's clock (vehicle time since the
//! first frame, as a plan's: see [`super::plan_adapter`]), and turns each command into
//! DO_SET_SERVO through the output map with the plan's copies and acks ([`PlanRunner`], each
//! new command to an output superseding the one before). Commands go out only when an output
//! changes: a stop (a pump or vent back to off) at once, any other change at most every
//! [`HoldConfig::min_interval_s`] of vehicle time and only by [`HoldConfig::min_step_us`] or
//! more (a held vehicle stops pumping, and the link is not flooded).
//!
//! Safety first: a depth below `max_depth_m`, no depth or attitude for the link timeout, a
//! signal and the end of the duration each stop the hold: the pump stopped and the vents
//! opened (the vehicle surfaces), an event saying why; the hold ends once those commands are
//! answered or given up.

use super::clock::VehicleClock;
use super::plan_adapter::{PlanAction, RUN_ON_S, StartClock, plan_action};
use crate::plan::{CommandFailure, Plan, PlanRunner, PlannedCommand};
use serde::Serialize;
use vbs_control::closed_loop::HoldPlan;
use vbs_control::servo::Why;
use vbs_control::{Command, Controller, Design, DesignError, Measurement, Setpoint};
use vbs_link::Link;
use vbs_model::params::Params;
use vbs_telemetry::output_map::{Output, PWM_MIN, pwm};
use vbs_telemetry::{Control, Level, Sent, Topic};

/// The longest a stopped hold waits for its safe state's acks [s of host time].
pub const WIND_DOWN_MAX_S: f64 = 5.0;

/// What the hold does.
#[derive(Debug, Clone)]
pub struct HoldConfig {
    /// The parameters the controller is designed from.
    pub params: Params,
    /// The design (law, rate, the water it starts with).
    pub design: Design,
    /// The setpoints (their times in vehicle seconds since the first frame) and the
    /// duration.
    pub plan: HoldPlan,
    /// A depth below this stops the hold [m].
    pub max_depth_m: f64,
    /// Two commands of one output, other than a stop, at least this far apart [s of vehicle
    /// time].
    pub min_interval_s: f64,
    /// A change of a running pump's or an open vent's pulse width smaller than this is not
    /// sent [µs].
    pub min_step_us: f64,
}

impl HoldConfig {
    /// A hold of `plan` with the controller `design` of `params`, stopped below
    /// `max_depth_m`; commands at most every 0.2 s per output, by 4 µs (0.5 % of the range)
    /// or more.
    pub fn new(params: Params, design: Design, plan: HoldPlan, max_depth_m: f64) -> Self {
        Self {
            params,
            design,
            plan,
            max_depth_m,
            min_interval_s: 0.2,
            min_step_us: 4.0,
        }
    }
}

/// Why a hold stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum StopKind {
    /// Its duration was over.
    Duration,
    /// A signal (Ctrl-C, SIGTERM, SIGHUP).
    Signal,
    /// The vehicle went below the floor limit.
    Floor,
    /// No fresh telemetry for the link timeout.
    LinkLost,
}

impl StopKind {
    /// Whether the stop is a failure of the hold (exit 1).
    pub fn is_failure(self) -> bool {
        matches!(self, Self::Floor | Self::LinkLost)
    }
}

/// How the hold ended.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct HoldOutcome {
    /// Why it stopped (None: the recording ended before it started).
    pub stopped: Option<StopKind>,
    /// The event's text.
    pub reason: Option<String>,
    /// When, in vehicle time since the first frame [s].
    pub stopped_at_s: Option<f64>,
    /// Control steps taken.
    pub control_steps: u64,
    /// Output commands made (each sent with its copies until acked).
    pub output_commands: u64,
    /// The vehicle's time at the start on the log's clock [s] (the setpoints' zero).
    pub start_vehicle_s: Option<f64>,
}

#[derive(Debug, Clone)]
struct OutputState {
    servo: u32,
    output: Output,
    /// The pulse width last commanded, and when [s of hold time].
    pwm: Option<f64>,
    at: f64,
}

impl OutputState {
    fn is_selector(&self) -> bool {
        self.output == Output::Selector
    }
}

#[derive(Debug, Clone)]
struct Stop {
    kind: StopKind,
    text: String,
    host_s: f64,
    at_s: f64,
}

/// The hold being carried out during a recording.
#[derive(Debug, Clone)]
pub struct HoldAdapter {
    cfg: HoldConfig,
    ctrl: Controller,
    link: Link,
    runner: PlanRunner,
    clock: StartClock,
    link_timeout_s: f64,
    outputs: Vec<OutputState>,
    /// Control steps taken; the next is at `(steps + 1) · period`.
    steps: u64,
    /// The hold's time so far (never back) [s].
    now_s: f64,
    pending: Measurement,
    last_depth: Option<f64>,
    last_pitch: Option<f64>,
    /// When each stream last came [host s]: depth, attitude.
    fresh: [Option<f64>; 2],
    floor_hit: Option<f64>,
    segment: Option<usize>,
    next_setpoint_s: f64,
    stop: Option<Stop>,
    commands: u64,
}

fn why_name(w: Why) -> &'static str {
    match w {
        Why::Holding => "holding",
        Why::Pumping => "pumping",
        Why::Venting => "venting",
        Why::PumpingAndVenting => "pumping_and_venting",
        Why::Switching => "switching",
        Why::AtFillLimit => "at_fill_limit",
    }
}

impl HoldAdapter {
    /// The hold of `cfg` on the vehicle of `link` whose clock runs `vehicle_speed` times the
    /// host's; no depth or attitude for `link_timeout_s` of host time stops it.
    pub fn new(
        cfg: HoldConfig,
        link: Link,
        vehicle_speed: f64,
        link_timeout_s: f64,
    ) -> Result<Self, DesignError> {
        let ctrl = Controller::new(&cfg.params, cfg.design)?;
        // Stops first, then the selector, then the rest: the order of `command`.
        let mut outputs: Vec<OutputState> = link
            .outputs()
            .map(|(servo, output)| OutputState {
                servo,
                output,
                pwm: None,
                at: f64::NEG_INFINITY,
            })
            .collect();
        outputs.sort_by_key(|o| (!o.is_selector(), o.servo));
        Ok(Self {
            ctrl,
            link,
            runner: PlanRunner::new(Plan::default()),
            clock: StartClock::new(vehicle_speed),
            link_timeout_s,
            outputs,
            steps: 0,
            now_s: 0.0,
            pending: Measurement::default(),
            last_depth: None,
            last_pitch: None,
            fresh: [None; 2],
            floor_hit: None,
            segment: None,
            next_setpoint_s: 0.0,
            stop: None,
            commands: 0,
            cfg,
        })
    }

    /// The hold's clock starts at host time `t` (the first frame).
    pub fn start(&mut self, t: f64) {
        self.clock.start(t);
        self.fresh = self.fresh.map(|f| f.or(Some(t)));
    }

    /// A depth sample came at host time `t` [m, 0 above the surface].
    pub fn on_depth(&mut self, t: f64, depth_m: f64) {
        let z = depth_m.max(0.0);
        self.pending.depth_m = Some(z);
        self.last_depth = Some(z);
        self.fresh[0] = Some(t);
        if z > self.cfg.max_depth_m && self.floor_hit.is_none() {
            self.floor_hit = Some(z);
        }
    }

    /// An attitude sample came at host time `t`.
    pub fn on_attitude(&mut self, t: f64, pitch_rad: f64, pitch_rate_rad_s: f64) {
        self.pending.pitch_rad = Some(pitch_rad);
        self.pending.pitch_rate_rad_s = Some(pitch_rate_rad_s);
        self.last_pitch = Some(pitch_rad);
        self.fresh[1] = Some(t);
    }

    /// A pump current sample [A] (total).
    pub fn on_pump(&mut self, current_a: f64) {
        self.pending.pump_current_a = Some(current_a);
    }

    /// A DO_SET_SERVO ack.
    pub fn on_ack(&mut self, result: u32, result_param2: i32, out: &mut Vec<PlanAction>) {
        if let Some(ev) = self.runner.on_ack(result, result_param2) {
            plan_action(&self.runner, &ev, out);
        }
    }

    /// The host time [s] of the next control step (the session wakes up for it).
    pub fn next_due_s(&self, clock: &VehicleClock) -> Option<f64> {
        if self.stop.is_some() {
            return None;
        }
        let next = (self.steps + 1) as f64 * self.ctrl.design().period_s;
        self.clock.host_of(next, clock)
    }

    /// Time passes to host time `t`: the safety checks, the control steps due, the copies
    /// due.
    pub fn poll(&mut self, t: f64, clock: &VehicleClock, out: &mut Vec<PlanAction>) {
        let Some(now) = self.clock.time(t, clock, RUN_ON_S) else {
            return;
        };
        self.now_s = self.now_s.max(now);
        let now = self.now_s;
        if let Some(z) = self.floor_hit.take() {
            let text = format!(
                "hold stopped: depth {z:.3} m is below the floor limit (--max-depth {} m): pump stopped, vents opened, the vehicle surfaces",
                self.cfg.max_depth_m
            );
            self.trip(t, StopKind::Floor, text, out);
        }
        let stale = [("depth", self.fresh[0]), ("attitude", self.fresh[1])]
            .into_iter()
            .find(|(_, f)| f.is_some_and(|f| t - f > self.link_timeout_s));
        if let Some((what, Some(f))) = stale {
            let text = format!(
                "hold stopped: no {what} from the vehicle for {:.1} s (the link timeout {} s): pump stopped, vents opened, the vehicle surfaces (the commands go out while the port is open; without a link the vehicle's own failsafe must surface it)",
                t - f,
                self.link_timeout_s
            );
            self.trip(t, StopKind::LinkLost, text, out);
        }
        let dt = self.ctrl.design().period_s;
        while self.stop.is_none() {
            let next = (self.steps + 1) as f64 * dt;
            if next > now + 1e-9 || next > self.cfg.plan.duration + 1e-9 {
                break;
            }
            self.steps += 1;
            self.step(next, out);
        }
        // The copies run on the vehicle's clock without the run-on's bound: a lost link's
        // safe state is resent and given up in its time.
        let free = self
            .clock
            .time(t, clock, f64::INFINITY)
            .unwrap_or(now)
            .max(now);
        let mut events = Vec::new();
        self.runner.poll(free, &mut events);
        for ev in &events {
            plan_action(&self.runner, ev, out);
        }
    }

    /// The setpoint in force at hold time `t`, and its index.
    fn setpoint_at(&self, t: f64) -> (usize, Setpoint) {
        let sps = &self.cfg.plan.setpoints;
        let i = sps.iter().rposition(|s| s.t_s <= t + 1e-9).unwrap_or(0);
        (i, sps[i].setpoint)
    }

    fn step(&mut self, t: f64, out: &mut Vec<PlanAction>) {
        let (i, sp) = self.setpoint_at(t);
        let v0 = self.clock.start_vehicle_s().unwrap_or(0.0);
        if self.segment != Some(i) || t >= self.next_setpoint_s - 1e-9 {
            self.segment = Some(i);
            self.next_setpoint_s = t + 1.0;
            let msg = vbs_telemetry::Setpoint {
                t_s: t,
                segment: i as u32 + 1,
                depth_m: sp.depth_m,
                pitch_rad: sp.pitch_rad,
                pitch_deg: sp.pitch_rad.to_degrees(),
            };
            out.push(PlanAction::Record {
                topic: Topic::Setpoint,
                vehicle_s: v0 + t,
                json: serde_json::to_value(msg).unwrap_or_default(),
            });
        }
        let m = std::mem::take(&mut self.pending);
        let cmd = self.ctrl.step(&m, &sp);
        let sent = self.command(&cmd, t, false);
        self.log_control(
            t,
            &sp,
            &cmd,
            "hold",
            why_name(self.ctrl.status().why),
            sent,
            out,
        );
    }

    /// The outputs for `cmd`, each changed one commanded (all of them with `surface`).
    fn command(&mut self, cmd: &Command, t: f64, surface: bool) -> Vec<Sent> {
        let f = self.link.fractions(&cmd.inputs(self.link.topology));
        let mut wanted: Vec<(usize, f64)> = Vec::new();
        for (k, o) in self.outputs.iter().enumerate() {
            let want = pwm(self.link.get(&f, o.output)).round();
            let off = !o.is_selector() && want == PWM_MIN;
            let due = match o.pwm {
                _ if surface => true,
                None => true,
                Some(p) if p == want => false,
                Some(_) if off || o.is_selector() => true,
                Some(p) if p == PWM_MIN => t - o.at >= self.cfg.min_interval_s - 1e-9,
                Some(p) => {
                    t - o.at >= self.cfg.min_interval_s - 1e-9
                        && (want - p).abs() >= self.cfg.min_step_us
                }
            };
            if due {
                wanted.push((k, want));
            }
        }
        // Pumps and vents going off first, then the selector, then the rest.
        wanted.sort_by_key(|&(k, want)| {
            let o = &self.outputs[k];
            match (o.is_selector(), want == PWM_MIN) {
                (false, true) => 0,
                (true, _) => 1,
                _ => 2,
            }
        });
        let mut sent = Vec::new();
        for (k, want) in wanted {
            let o = &mut self.outputs[k];
            let reason = if surface {
                "surface"
            } else if !o.is_selector() && want == PWM_MIN && o.pwm.is_some() {
                "stop"
            } else {
                "change"
            };
            o.pwm = Some(want);
            o.at = t;
            let name = o.output.name().to_string();
            self.runner.push(PlannedCommand {
                t_s: t,
                servo: o.servo,
                pwm_us: want,
                name: name.clone(),
            });
            self.commands += 1;
            sent.push(Sent {
                name,
                pwm_us: want,
                reason: reason.to_string(),
            });
        }
        sent
    }

    #[allow(clippy::too_many_arguments)]
    fn log_control(
        &self,
        t: f64,
        sp: &Setpoint,
        cmd: &Command,
        mode: &str,
        why: &str,
        sent: Vec<Sent>,
        out: &mut Vec<PlanAction>,
    ) {
        let (Some(z), Some(th)) = (self.last_depth, self.last_pitch) else {
            return;
        };
        let s = self.ctrl.status();
        let msg = Control {
            t_s: t,
            mode: mode.to_string(),
            depth_m: z,
            pitch_rad: th,
            depth_error_m: z - sp.depth_m,
            pitch_error_rad: th - sp.pitch_rad,
            depth_est_m: s.heave[0],
            descent_rate_est_m_s: s.heave[1],
            buoyancy_est_n: s.heave[2],
            pitch_est_rad: s.pitch[0],
            pitch_rate_est_rad_s: s.pitch[1],
            moment_est_nm: s.pitch[2],
            water_fore_m3: s.water[0],
            water_aft_m3: s.water[1],
            target_fore_m3: s.target[0],
            target_aft_m3: s.target[1],
            force_n: s.force_n,
            reference_depth_m: s.reference[0],
            reference_speed_m_s: s.reference[1],
            reference_pitch_rad: s.reference[2],
            why: why.to_string(),
            voltage_fore_v: cmd.voltage[0],
            voltage_aft_v: cmd.voltage[1],
            vent_ratio_fore: cmd.vent_ratio[0],
            vent_ratio_aft: cmd.vent_ratio[1],
            selector: cmd.selector.name().to_string(),
            sent,
        };
        let v0 = self.clock.start_vehicle_s().unwrap_or(0.0);
        out.push(PlanAction::Record {
            topic: Topic::Control,
            vehicle_s: v0 + t,
            json: serde_json::to_value(msg).unwrap_or_default(),
        });
    }

    /// Stop the hold at host time `t` for `kind`: the pump stopped and the vents opened (the
    /// safe state, each output commanded), an event saying why. Only the first stop counts.
    fn trip(&mut self, t: f64, kind: StopKind, text: String, out: &mut Vec<PlanAction>) {
        if self.stop.is_some() {
            return;
        }
        let at = self.now_s;
        let level = match kind {
            StopKind::Duration => Level::Info,
            StopKind::Signal => Level::Warning,
            StopKind::Floor | StopKind::LinkLost => Level::Error,
        };
        out.push(PlanAction::Note(level, text.clone()));
        self.stop = Some(Stop {
            kind,
            text,
            host_s: t,
            at_s: at,
        });
        if self.clock.start_s.is_none() {
            return; // nothing was ever commanded
        }
        let selector = self.ctrl.state().command.selector;
        let vent = self.link.vent_ratio_max;
        let safe = Command {
            voltage: [0.0; 2],
            vent_ratio: [vent; 2],
            selector,
        };
        let (_, sp) = self.setpoint_at(at);
        let sent = self.command(&safe, at, true);
        self.log_control(at, &sp, &safe, "surfacing", "surfacing", sent, out);
    }

    /// The recording is asked to end at `t` (`signal`: by a signal, else its duration is
    /// over): the hold stops (the safe state).
    pub fn wind_down(
        &mut self,
        t: f64,
        signal: bool,
        clock: &VehicleClock,
        out: &mut Vec<PlanAction>,
    ) {
        let (kind, text) = if signal {
            (
                StopKind::Signal,
                "hold stopped by a signal (Ctrl-C, SIGTERM or SIGHUP): pump stopped, vents opened, the vehicle surfaces".to_string(),
            )
        } else {
            (
                StopKind::Duration,
                "hold ended (--duration over): pump stopped, vents opened, the vehicle surfaces"
                    .to_string(),
            )
        };
        // The time and the steps up to now first.
        self.poll(t, clock, out);
        self.trip(t, kind, text, out);
        self.poll(t, clock, out);
    }

    /// The hold has stopped and its safe state is answered (or given up, or waited for long
    /// enough): the recording may end.
    pub fn ended(&self, t: f64) -> bool {
        self.stop
            .as_ref()
            .is_some_and(|s| self.runner.done() || t - s.host_s > WIND_DOWN_MAX_S)
    }

    /// The recording ends: commands waiting for an ack are never acked.
    pub fn finish(&mut self, out: &mut Vec<PlanAction>) {
        for ev in self.runner.finish() {
            plan_action(&self.runner, &ev, out);
        }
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

    /// How it ended.
    pub fn outcome(&self) -> HoldOutcome {
        HoldOutcome {
            stopped: self.stop.as_ref().map(|s| s.kind),
            reason: self.stop.as_ref().map(|s| s.text.clone()),
            stopped_at_s: self.stop.as_ref().map(|s| s.at_s),
            control_steps: self.steps,
            output_commands: self.commands,
            start_vehicle_s: self.clock.start_vehicle_s(),
        }
    }
}
