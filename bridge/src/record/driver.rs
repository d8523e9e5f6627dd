//! What drives the vehicle during a recording: a timed plan ([`PlanAdapter`]) or the hold's
//! controller ([`HoldAdapter`]). The recorder's core talks to either through [`Driver`]: the
//! start, the measurements, the acks and texts, time passing, the end; each answers with
//! [`PlanAction`]s for the core to send and log.

use super::clock::VehicleClock;
use super::hold_adapter::{HoldAdapter, HoldOutcome};
use super::plan_adapter::{PlanAction, PlanAdapter};
use crate::decode::Decoded;
use crate::plan::CommandFailure;

/// A plan or a hold.
#[derive(Debug, Clone)]
pub enum Driver {
    /// A timed command plan.
    Plan(PlanAdapter),
    /// The depth and pitch hold.
    Hold(Box<HoldAdapter>),
}

impl Driver {
    /// The first frame came at `t`: the driver's clock starts.
    pub fn start(&mut self, t: f64) {
        match self {
            Self::Plan(p) => p.start(t),
            Self::Hold(h) => h.start(t),
        }
    }

    /// A decoded message in the log at `t` (the hold takes its measurements).
    pub fn observe(&mut self, t: f64, d: &Decoded) {
        let Self::Hold(h) = self else {
            return;
        };
        match d {
            Decoded::Depth(d) => h.on_depth(t, d.depth_m),
            Decoded::Attitude(a) => h.on_attitude(t, a.pitch_rad, a.pitch_rate_rad_s),
            Decoded::Pump(p, _) => h.on_pump(p.current_a),
            _ => {}
        }
    }

    /// A DO_SET_SERVO ack (a plan's refusal waits for the vehicle's reason).
    pub fn on_ack(&mut self, t: f64, result: u32, result_param2: i32, out: &mut Vec<PlanAction>) {
        match self {
            Self::Plan(p) => p.on_ack(t, result, result_param2, None, out),
            Self::Hold(h) => h.on_ack(result, result_param2, out),
        }
    }

    /// The vehicle said `text` (a plan's refusal's reason).
    pub fn on_text(&mut self, t: f64, text: &str, out: &mut Vec<PlanAction>) {
        if let Self::Plan(p) = self {
            p.on_text(t, text, out);
        }
    }

    /// Time passes to `t`.
    pub fn poll(&mut self, t: f64, clock: &VehicleClock, out: &mut Vec<PlanAction>) {
        match self {
            Self::Plan(p) => p.poll(t, clock, out),
            Self::Hold(h) => h.poll(t, clock, out),
        }
    }

    /// The host time [s] at which the driver next has something to do.
    pub fn next_due_s(&self, clock: &VehicleClock) -> Option<f64> {
        match self {
            Self::Plan(p) => p.next_due_s(clock),
            Self::Hold(h) => h.next_due_s(clock),
        }
    }

    /// The recording is asked to end at `t` (`signal`: by a signal, else its duration is
    /// over); whether it may end now. A plan may; a hold first stops (the safe state) and
    /// may end once that is answered.
    pub fn wind_down(
        &mut self,
        t: f64,
        signal: bool,
        clock: &VehicleClock,
        out: &mut Vec<PlanAction>,
    ) -> bool {
        match self {
            Self::Plan(_) => true,
            Self::Hold(h) => {
                h.wind_down(t, signal, clock, out);
                h.ended(t)
            }
        }
    }

    /// Whether the driver has ended the recording by itself (a hold stopped for safety,
    /// its safe state answered).
    pub fn ended(&self, t: f64) -> bool {
        match self {
            Self::Plan(_) => false,
            Self::Hold(h) => h.ended(t),
        }
    }

    /// The recording ends: what is open fails.
    pub fn finish(&mut self, out: &mut Vec<PlanAction>) {
        match self {
            Self::Plan(p) => p.finish(out),
            Self::Hold(h) => h.finish(out),
        }
    }

    /// Every command is sent and answered or given up (a hold: never before it ends).
    pub fn done(&self) -> bool {
        match self {
            Self::Plan(p) => p.done(),
            Self::Hold(h) => h.ended(f64::INFINITY),
        }
    }

    /// Commands acked, failed, in all.
    pub fn counts(&self) -> (usize, usize, usize) {
        match self {
            Self::Plan(p) => p.counts(),
            Self::Hold(h) => h.counts(),
        }
    }

    /// The commands that did not succeed.
    pub fn failed(&self) -> Vec<CommandFailure> {
        match self {
            Self::Plan(p) => p.failed(),
            Self::Hold(h) => h.failed(),
        }
    }

    /// How the hold ended (None for a plan).
    pub fn hold_outcome(&self) -> Option<HoldOutcome> {
        match self {
            Self::Plan(_) => None,
            Self::Hold(h) => Some(h.outcome()),
        }
    }
}
