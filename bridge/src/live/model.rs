//! The vehicle model run beside the vehicle, on the inputs it echoes: pure (messages in,
//! messages out, no I/O, no clock of its own). [`LiveModel::on_message`] takes each message
//! the log is given and returns the model's: `/vbs/model/depth`, `/vbs/model/attitude`,
//! `/vbs/model/pump` at each measured sample, `/vbs/residual` (measured − predicted, with the
//! signal's noise level), and the warnings of [`super::divergence`] on `/vbs/event`.
//!
//! It is `vbs fit`'s prediction made incremental, and agrees with it (`vbs_fit::problem::
//! predict` of the log's inputs, tested to 1e-6 m):
//! - time is the vehicle's (the messages' publish times) from the first `/vbs/depth` sample;
//! - the inputs are read off `/vbs/actuators` as the fit reads them (`Link::inputs_of_echo`;
//!   a change first seen in an echo placed at the latest acknowledged command since the echo
//!   before, where that is earlier), the first echo's from the start;
//! - the start is the fit's ([`vbs_fit::fit::logged_start`]: at rest at the mean depth and
//!   pitch before the first input change, at most the first second; floating where that is at
//!   the surface, [`vbs_fit::fit::starts_at_surface`], with the params' fills; under water at
//!   rest, neutral and balanced at that pitch, [`vbs_fit::problem::held_fills`], as
//!   `--initial-fill held`, the fit's default): the model waits for it, then catches up on
//!   what it held;
//! - the integrator is the model's ([`vbs_model::maneuver::Stepper`], at the fit's tolerance
//!   [`vbs_fit::problem::FIT_RTOL`]), which answers for any time from its dense output;
//! - the noise level of each signal is the fit's estimate ([`vbs_fit::log::noise_sigma`], the
//!   second differences, floored at [`vbs_fit::fit::SIGMA_FLOOR`]) over its last
//!   [`NOISE_WINDOW`] samples.
//!
//! Messages of different topics arrive a little out of time order, and a change placed at its
//! ack lies up to an echo period back: what comes is held [`REORDER_S`] of vehicle time and
//! taken in time order, so the model's messages lag the vehicle's by that much.

use super::divergence::{Divergence, Warning};
use serde::Serialize;
use vbs_fit::fit::{logged_start, starts_at_surface};
use vbs_fit::log::{LogData, Series, noise_sigma};

/// The fit's noise floors (`vbs_fit::fit::SIGMA_FLOOR`) in the order of the three signals here.
const FLOOR: [f64; 3] = {
    let f = vbs_fit::fit::SIGMA_FLOOR;
    [f.depth, f.pitch, f.current]
};
use vbs_fit::problem::{FIT_RTOL, held_fills};
use vbs_link::Link;
use vbs_model::maneuver::{CURRENT0, Inputs, Q, Start, Stepper, THETA, Vehicle, Z};
use vbs_model::ode::Options;
use vbs_model::params::Params;
use vbs_telemetry::{
    Actuators, Extra, Level, ModelAttitude, ModelDepth, ModelPump, Residual, Signal, Topic,
};

/// How long what arrives is held to be taken in time order [s of vehicle time]: more than an
/// echo period of SERVO_OUTPUT_RAW at the pool (10 Hz), by which a change placed at its ack
/// goes back.
pub const REORDER_S: f64 = 0.25;
/// Samples of a signal its noise level is estimated over (the last ones).
pub const NOISE_WINDOW: usize = 300;
/// The start waits for this much of the log at most [s] (the fit's: the first second).
const START_WINDOW_S: f64 = 1.0;

#[derive(Debug, Clone, Copy, PartialEq)]
enum What {
    /// An input change (taken before a sample at its instant).
    Change(Inputs),
    /// A sample of a signal: its value, its vehicle time since boot [ms].
    Sample(Signal, f64, u64),
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Item {
    t: f64,
    pt: u64,
    what: What,
}

/// The model beside the vehicle.
pub struct LiveModel {
    params: Params,
    vehicle: Vehicle,
    link: Link,
    /// The first depth sample's publish time [ns]: t = 0.
    t0: Option<u64>,
    stepper: Option<Stepper>,
    /// Held back, in arrival order.
    held: Vec<Item>,
    /// The latest time seen [s].
    latest: f64,
    /// Messages before t = 0 is known.
    early: Vec<(Topic, u64, u64, Vec<u8>)>,
    /// The inputs of the last echo.
    current: Option<Inputs>,
    last_echo: f64,
    acks: Vec<f64>,
    first_change: Option<f64>,
    noise: [Vec<f64>; 3],
    sigma: [f64; 3],
    divergence: Divergence,
    /// The model stopped (its integrator failed): said once.
    failed: Option<String>,
    /// The start the model ran from, once known.
    pub start: Option<Start>,
}

fn json<T: Serialize>(m: &T) -> Vec<u8> {
    serde_json::to_vec(m).unwrap_or_default()
}

fn field(j: &serde_json::Value, k: &str) -> Option<f64> {
    j.get(k).and_then(serde_json::Value::as_f64)
}

impl LiveModel {
    /// The model of `params`.
    pub fn new(params: Params) -> Result<Self, String> {
        let vehicle = Vehicle::from_params(&params).map_err(|e| e.to_string())?;
        Ok(Self {
            link: Link::from_params(&params),
            vehicle,
            params,
            t0: None,
            stepper: None,
            held: Vec::new(),
            latest: f64::NEG_INFINITY,
            early: Vec::new(),
            current: None,
            last_echo: f64::NEG_INFINITY,
            acks: Vec::new(),
            first_change: None,
            noise: Default::default(),
            sigma: FLOOR,
            divergence: Divergence::default(),
            failed: None,
            start: None,
        })
    }

    fn t(&self, pt: u64) -> Option<f64> {
        self.t0.map(|t0| (pt as f64 - t0 as f64) * 1e-9)
    }

    /// A message the log was given (`lt`, `pt`: its log and publish times [ns]); the model's
    /// messages it releases, each (topic, log time, publish time, JSON).
    pub fn on_message(&mut self, topic: Topic, lt: u64, pt: u64, msg: &[u8]) -> Vec<Extra> {
        if self.failed.is_some() {
            return Vec::new();
        }
        let Ok(j) = serde_json::from_slice::<serde_json::Value>(msg) else {
            return Vec::new();
        };
        if self.t0.is_none() {
            if topic != Topic::Depth {
                // Before the first depth sample, which sets t = 0: kept to be read then (one
                // of its instant may come first).
                if self.early.len() < 1000 {
                    self.early.push((topic, lt, pt, msg.to_vec()));
                }
                return Vec::new();
            }
            self.t0 = Some(pt);
            let mut out = Vec::new();
            // Samples before t = 0 are left out (as the fit's samples are from t = 0 on: an
            // earlier one reads the start); an earlier echo gives the first inputs.
            for (topic, lt, ept, m) in std::mem::take(&mut self.early) {
                out.extend(self.on_message(topic, lt, ept, &m));
            }
            out.extend(self.on_message(topic, lt, pt, msg));
            return out;
        }
        let Some(t) = self.t(pt) else {
            return Vec::new();
        };
        let tbm = j.get("time_boot_ms").and_then(serde_json::Value::as_u64);
        let sample =
            |s: Signal, k: &str| field(&j, k).map(|v| What::Sample(s, v, tbm.unwrap_or(0)));
        let what = match topic {
            Topic::Depth => sample(Signal::Depth, "depth_m"),
            Topic::Attitude => sample(Signal::Pitch, "pitch_rad"),
            Topic::Pump => sample(Signal::Current, "current_a"),
            Topic::Command => {
                if j.get("acked").and_then(serde_json::Value::as_bool) == Some(true) {
                    self.acks.push(t);
                }
                None
            }
            Topic::Actuators => self.echo(t, &j),
            _ => None,
        };
        // A sample (an echo's change is held by `echo` itself, at its time).
        if let Some(what) = what
            && t >= 0.0
        {
            self.held.push(Item { t, pt, what });
        }
        self.latest = self.latest.max(t);
        self.release(lt, self.latest - REORDER_S)
    }

    /// An echo at `t`: the input change it shows, if any (the first echo's inputs hold from
    /// the start).
    fn echo(&mut self, t: f64, j: &serde_json::Value) -> Option<What> {
        let echo = Actuators {
            voltage_fore_v: field(j, "voltage_fore_v")?,
            voltage_aft_v: field(j, "voltage_aft_v")?,
            vent_ratio_fore: field(j, "vent_ratio_fore")?,
            vent_ratio_aft: field(j, "vent_ratio_aft")?,
            ..Actuators::default()
        };
        let previous = self.current.unwrap_or_default();
        let u = self.link.inputs_of_echo(&echo, &previous);
        let prev_echo = self.last_echo;
        self.last_echo = t;
        let Some(cur) = self.current else {
            // The first inputs: from t = 0.
            self.current = Some(u);
            self.held.push(Item {
                t: 0.0,
                pt: self.t0.unwrap_or(0),
                what: What::Change(u),
            });
            return None;
        };
        if cur == u {
            return None;
        }
        self.current = Some(u);
        // As the fit: at the latest ack since the echo before, where that is earlier.
        let when = self
            .acks
            .iter()
            .copied()
            .filter(|a| *a > prev_echo && *a < t)
            .fold(t, |_, a| a)
            .max(0.0);
        self.acks.retain(|a| *a >= t);
        if self.first_change.is_none() {
            self.first_change = Some(when);
        }
        let pt = self.t0.unwrap_or(0) + (when * 1e9).round() as u64;
        self.held.push(Item {
            t: when,
            pt,
            what: What::Change(u),
        });
        None
    }

    /// The log is over: everything held is taken.
    pub fn finish(&mut self, lt: u64) -> Vec<Extra> {
        if self.failed.is_some() {
            return Vec::new();
        }
        self.release(lt, f64::INFINITY)
    }

    /// Take what is held up to `until`, in time order; start the model first when its start
    /// is known.
    fn release(&mut self, lt: u64, until: f64) -> Vec<Extra> {
        let mut out = Vec::new();
        if self.stepper.is_none() && !self.try_start(until) {
            return out;
        }
        // In time order; a change before a sample at its instant; arrival order otherwise.
        self.held.sort_by(|a, b| {
            a.t.total_cmp(&b.t).then_with(|| {
                let rank = |w: &What| matches!(w, What::Sample(..)) as u8;
                rank(&a.what).cmp(&rank(&b.what))
            })
        });
        let n = self.held.partition_point(|i| i.t <= until);
        let ready: Vec<Item> = self.held.drain(..n).collect();
        for item in ready {
            if let Err(e) = self.take(item, lt, &mut out) {
                let text = format!(
                    "the model beside the vehicle stopped at t = {:.2} s: {e}; the recording goes on",
                    item.t
                );
                out.push(event(Level::Error, &text, lt, item.pt));
                self.failed = Some(text);
                break;
            }
        }
        out
    }

    /// Start the model once the start is known: the first inputs seen, and the samples before
    /// the first change (at most the first second) all in.
    fn try_start(&mut self, until: f64) -> bool {
        let Some(first_inputs) = self.held.iter().find_map(|i| match i.what {
            What::Change(u) if i.t == 0.0 => Some(u),
            _ => None,
        }) else {
            return false;
        };
        let window = self
            .first_change
            .unwrap_or(f64::INFINITY)
            .min(START_WINDOW_S);
        if until < window {
            return false;
        }
        let series = |s: Signal| {
            let mut out = Series::default();
            for i in &self.held {
                if let What::Sample(k, v, _) = i.what
                    && k == s
                {
                    out.t.push(i.t);
                    out.v.push(v);
                }
            }
            out
        };
        let data = LogData {
            depth: series(Signal::Depth),
            pitch: series(Signal::Pitch),
            current: series(Signal::Current),
            inputs: std::iter::once((0.0, first_inputs))
                .chain(self.first_change.map(|t| (t, first_inputs)))
                .collect(),
            t_end: until,
            truncated: false,
            input_source: "/vbs/actuators",
            notes: Vec::new(),
        };
        let mut start = logged_start(&data, &self.params);
        if starts_at_surface(&self.params, &start) {
            match self.vehicle.floating_start(start.fill) {
                Ok(s) => start = s,
                Err(e) => {
                    self.failed = Some(e.to_string());
                    return false;
                }
            }
        } else if let Some(fill) = held_fills(&self.vehicle, start.pitch.unwrap_or(0.0)) {
            // At rest under water: neutral, balanced at its pitch (the fit's default,
            // `--initial-fill held`).
            start.fill = fill;
        }
        match Stepper::new(
            self.vehicle.clone(),
            start,
            first_inputs,
            Options::with_rtol(FIT_RTOL),
        ) {
            Ok(s) => {
                self.stepper = Some(s);
                self.start = Some(start);
                // The first inputs are in: not taken again.
                if let Some(k) = self
                    .held
                    .iter()
                    .position(|i| i.t == 0.0 && matches!(i.what, What::Change(_)))
                {
                    self.held.remove(k);
                }
                true
            }
            Err(e) => {
                self.failed = Some(e.to_string());
                false
            }
        }
    }

    fn take(&mut self, item: Item, lt: u64, out: &mut Vec<Extra>) -> Result<(), String> {
        let Some(s) = self.stepper.as_mut() else {
            return Ok(());
        };
        match item.what {
            What::Change(u) => {
                s.cover(item.t).map_err(|e| e.to_string())?;
                s.set_inputs(item.t, u).map_err(|e| e.to_string())?;
            }
            What::Sample(signal, measured, tbm) => {
                s.cover(item.t).map_err(|e| e.to_string())?;
                let y = s.state_at(item.t);
                let k = signal as usize;
                let predicted = match signal {
                    // The depth sensor at the CB reads the atmosphere above the surface.
                    Signal::Depth => {
                        let m = ModelDepth {
                            time_boot_ms: tbm,
                            depth_m: y[Z].max(0.0),
                        };
                        out.push((Topic::ModelDepth, lt, item.pt, json(&m)));
                        m.depth_m
                    }
                    Signal::Pitch => {
                        let m = ModelAttitude {
                            time_boot_ms: tbm,
                            pitch_rad: y[THETA],
                            pitch_rate_rad_s: y[Q],
                        };
                        out.push((Topic::ModelAttitude, lt, item.pt, json(&m)));
                        m.pitch_rad
                    }
                    Signal::Current => {
                        let m = ModelPump {
                            current_a: y[CURRENT0] + y[CURRENT0 + 3],
                        };
                        out.push((Topic::ModelPump, lt, item.pt, json(&m)));
                        m.current_a
                    }
                };
                let w = &mut self.noise[k];
                w.push(measured);
                if w.len() > NOISE_WINDOW {
                    w.remove(0);
                }
                if w.len() >= 8 && w.len().is_multiple_of(4) {
                    // The estimate reads the values only (their second differences).
                    let series = Series {
                        t: vec![0.0; w.len()],
                        v: w.clone(),
                    };
                    self.sigma[k] = noise_sigma(&series).max(FLOOR[k]);
                }
                let r = Residual::new(signal, measured - predicted, self.sigma[k]);
                out.push((Topic::Residual, lt, item.pt, json(&r)));
                if let Some(w) = self
                    .divergence
                    .on_residual(item.t, signal, r.residual, r.sigma)
                {
                    out.push(event(Level::Warning, &warning_text(&w), lt, item.pt));
                }
            }
        }
        Ok(())
    }

    /// The noise levels in use [m, rad, A].
    pub fn sigma(&self) -> [f64; 3] {
        self.sigma
    }

    /// Why the model stopped, if it did.
    pub fn failure(&self) -> Option<&str> {
        self.failed.as_deref()
    }
}

fn event(level: Level, text: &str, lt: u64, pt: u64) -> Extra {
    let e = vbs_telemetry::Event {
        level,
        text: text.to_string(),
    };
    (Topic::Event, lt, pt, json(&e))
}

/// The warning's words.
pub fn warning_text(w: &Warning) -> String {
    w.describe()
}
