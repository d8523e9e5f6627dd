//! The closed loop: the vehicle model (the one driver, `maneuver::Stepper`) stepped at the
//! control rate with the controller in the loop, its measurements sampled at the sensors'
//! rates with optional seeded noise and latency, and steps of net buoyancy as disturbances
//! (docs/model.md §13.7).

use crate::controller::{Controller, Design, DesignError, Status};
use crate::types::{Command, Measurement, Setpoint};
use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::SeedableRng;
use rand_distr::{Distribution, StandardNormal};
use std::collections::VecDeque;
use vbs_model::maneuver::{
    Change, Inputs, Q, RunResult, Sample, Start, Stepper, THETA, Vehicle, Z,
};
use vbs_model::ode::Options;
use vbs_model::params::Params;
use vbs_model::sim::SimError;

/// A setpoint from a time on.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimedSetpoint {
    /// From this time [s].
    pub t_s: f64,
    /// What to hold.
    pub setpoint: Setpoint,
}

/// A step of net buoyancy: from `t_s` on the vehicle is `buoyancy_n` lighter (negative:
/// heavier); steps add up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Disturbance {
    /// When [s].
    pub t_s: f64,
    /// The change of net buoyancy [N], up positive.
    pub buoyancy_n: f64,
}

/// What a closed-loop run does.
#[derive(Debug, Clone, PartialEq)]
pub struct HoldPlan {
    /// Where the vehicle starts (at rest).
    pub start: Start,
    /// The setpoints, in time order, the first at t = 0.
    pub setpoints: Vec<TimedSetpoint>,
    /// The disturbances, in time order.
    pub disturbances: Vec<Disturbance>,
    /// End time [s].
    pub duration: f64,
}

impl HoldPlan {
    /// The setpoint in force at `t`.
    pub fn setpoint_at(&self, t: f64) -> Setpoint {
        let mut sp = self.setpoints[0].setpoint;
        for s in &self.setpoints {
            if s.t_s <= t {
                sp = s.setpoint;
            }
        }
        sp
    }
}

/// Sensor noise (standard deviations; the virtual prototype's at `--noise 1`:
/// docs/interfaces.md §5.2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Noise {
    /// Depth [m] (20 Pa of pressure).
    pub depth_m: f64,
    /// Pitch [rad].
    pub pitch_rad: f64,
    /// Pitch rate [rad/s].
    pub rate_rad_s: f64,
    /// Pump current [A].
    pub current_a: f64,
}

impl Noise {
    /// No noise.
    pub const NONE: Self = Self {
        depth_m: 0.0,
        pitch_rad: 0.0,
        rate_rad_s: 0.0,
        current_a: 0.0,
    };

    /// The virtual prototype's noise scaled by `k` (pressure 20 Pa in water of density
    /// `rho` under gravity `g`, angles 0.1°, rates 0.005 rad/s, current 0.01 A).
    pub fn virtual_prototype(k: f64, rho: f64, g: f64) -> Self {
        Self {
            depth_m: k * 20.0 / (rho * g),
            pitch_rad: k * 0.1_f64.to_radians(),
            rate_rad_s: k * 0.005,
            current_a: k * 0.01,
        }
    }
}

/// The sensors: rates, noise, latency.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sensors {
    /// Depth samples per second (at most the control rate).
    pub depth_hz: f64,
    /// Pitch and pitch-rate samples per second (at most the control rate).
    pub attitude_hz: f64,
    /// Noise.
    pub noise: Noise,
    /// The noise's seed.
    pub seed: u64,
    /// Time from a measurement to the controller [s], rounded to whole control periods.
    pub latency_s: f64,
}

impl Default for Sensors {
    /// The pool vehicle's telemetry as the recorder asks for it: depth 10 Hz, attitude 20 Hz,
    /// no noise, no latency.
    fn default() -> Self {
        Self {
            depth_hz: 10.0,
            attitude_hz: 20.0,
            noise: Noise::NONE,
            seed: 0,
            latency_s: 0.0,
        }
    }
}

/// How to run the loop.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopOptions {
    /// The integrator's relative tolerance.
    pub rtol: f64,
    /// Sample the trajectory every this many seconds (None: only the control steps' record).
    pub output_interval: Option<f64>,
    /// The sensors.
    pub sensors: Sensors,
}

impl Default for LoopOptions {
    fn default() -> Self {
        Self {
            rtol: 1e-6,
            output_interval: None,
            sensors: Sensors::default(),
        }
    }
}

/// The record of one control step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tick {
    /// Time [s].
    pub t: f64,
    /// True depth [m].
    pub depth_m: f64,
    /// True pitch [rad].
    pub pitch_rad: f64,
    /// The setpoint in force.
    pub setpoint: Setpoint,
    /// Electrical energy of the pumps so far [J].
    pub energy_j: f64,
    /// The command given at this step (held until the next).
    pub command: Command,
    /// What the controller knew and did.
    pub status: Status,
}

/// A closed-loop run's outcome.
#[derive(Debug, Clone)]
pub struct LoopResult {
    /// The trajectory as a batch run gives it (samples at the output interval, the final
    /// sample, events, integrator work), for the same outputs as an open-loop run.
    pub run: RunResult,
    /// The setpoint beside each sample of `run.samples`.
    pub sample_setpoints: Vec<Setpoint>,
    /// Every control step.
    pub ticks: Vec<Tick>,
    /// Every change of the vehicle's inputs the controller made (time order), as a plan's
    /// changes (an open-loop replay of the run).
    pub changes: Vec<Change>,
    /// The control period [s].
    pub period_s: f64,
}

/// Why a closed-loop run failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LoopError {
    /// The design was refused.
    #[error(transparent)]
    Design(#[from] DesignError),
    /// The model could not go on.
    #[error(transparent)]
    Sim(#[from] SimError),
    /// The plan is not valid.
    #[error("{0}")]
    Plan(String),
}

struct Rng {
    rng: ChaCha8Rng,
}

impl Rng {
    fn gauss(&mut self, sigma: f64) -> f64 {
        if sigma == 0.0 {
            return 0.0;
        }
        let z: f64 = StandardNormal.sample(&mut self.rng);
        sigma * z
    }
}

/// The vehicle's sensors as the loop samples them: each at its rate (a multiple of the
/// control period), with seeded noise, seen by the controller `lag` control steps late.
struct SensorModel {
    depth_every: u64,
    attitude_every: u64,
    lag: usize,
    noise: Noise,
    rng: Rng,
    /// ρ and g: the depth sensor reads pressure.
    rho: f64,
    g: f64,
    pending: VecDeque<Measurement>,
}

impl SensorModel {
    fn new(sensors: &Sensors, period_s: f64, params: &Params) -> Self {
        let every = |hz: f64| ((1.0 / (hz * period_s)).round() as u64).max(1);
        Self {
            depth_every: every(sensors.depth_hz),
            attitude_every: every(sensors.attitude_hz),
            lag: (sensors.latency_s / period_s).round().max(0.0) as usize,
            noise: sensors.noise,
            rng: Rng {
                rng: ChaCha8Rng::seed_from_u64(sensors.seed),
            },
            rho: params.environment.rho,
            g: params.environment.g,
            pending: VecDeque::new(),
        }
    }

    /// The sensors read at control step `k` (state `y`, total pump current `current`), and
    /// what the controller sees now: the reading of `lag` steps ago (nothing before that).
    fn read(&mut self, k: u64, y: &[f64], current: f64) -> Measurement {
        let noise = self.noise;
        let mut m = Measurement::default();
        if k.is_multiple_of(self.depth_every) {
            // The sensor at the CB reads the atmosphere above the surface.
            let (rho, g) = (self.rho, self.g);
            let p = rho * g * y[Z].max(0.0) + self.rng.gauss(noise.depth_m) * rho * g;
            m.depth_m = Some((p / (rho * g)).max(0.0));
        }
        if k.is_multiple_of(self.attitude_every) {
            m.pitch_rad = Some(y[THETA] + self.rng.gauss(noise.pitch_rad));
            m.pitch_rate_rad_s = Some(y[Q] + self.rng.gauss(noise.rate_rad_s));
        }
        m.pump_current_a = Some(current + self.rng.gauss(noise.current_a));
        self.pending.push_back(m);
        if self.pending.len() > self.lag {
            self.pending.pop_front().unwrap_or_default()
        } else {
            Measurement::default()
        }
    }
}

/// The run's record as it grows: the samples on the output grid with their setpoints, every
/// control step, every change of inputs.
struct Record {
    samples: Vec<Sample>,
    sample_setpoints: Vec<Setpoint>,
    ticks: Vec<Tick>,
    changes: Vec<Change>,
    /// The next sample's index on the output grid.
    next_out: u64,
}

fn sample_at(st: &Stepper, t: f64) -> Sample {
    st.at(t, |v, y| Sample {
        t,
        y: *y,
        inputs: v.inputs,
        out: v.outputs(y),
    })
}

/// Cover the samples of the output grid and the disturbances up to the control step at `t`,
/// in time order (a sample at a disturbance's instant shows the vehicle before it; nothing at
/// `t` has changed yet).
fn cover_to_step<'a>(
    st: &mut Stepper,
    t: f64,
    dt: f64,
    plan: &HoldPlan,
    out_dt: Option<f64>,
    disturbances: &mut std::iter::Peekable<std::slice::Iter<'a, Disturbance>>,
    rec: &mut Record,
) -> Result<(), LoopError> {
    loop {
        let to = out_dt
            .map(|h| rec.next_out as f64 * h)
            .filter(|&to| to <= t + 1e-9 * dt);
        let td = disturbances.peek().map(|d| d.t_s).filter(|&td| td <= t);
        match (to, td) {
            (Some(to), td) if td.is_none_or(|td| to <= td) => {
                st.cover(to)?;
                rec.samples.push(sample_at(st, to));
                rec.sample_setpoints.push(plan.setpoint_at(to));
                rec.next_out += 1;
            }
            (_, Some(td)) => {
                if let Some(d) = disturbances.next() {
                    st.cover(td)?;
                    st.change_system(td, |v| v.body.external_buoyancy += d.buoyancy_n)?;
                }
            }
            _ => return Ok(()),
        }
    }
}

/// Run the vehicle of `plant_params` (the truth) from `plan.start` through `plan` with the
/// controller of `controller_params` and `design` in the loop; `progress(t)` now and then.
pub fn run(
    plant_params: &Params,
    controller_params: &Params,
    design: Design,
    plan: &HoldPlan,
    opts: &LoopOptions,
    mut progress: impl FnMut(f64),
) -> Result<LoopResult, LoopError> {
    check_plan(plan)?;
    let vehicle = Vehicle::from_params(plant_params)
        .map_err(|e| LoopError::Plan(format!("the vehicle: {e}")))?;
    let topology = vehicle.topology;
    let mut ctrl = Controller::new(controller_params, design)?;
    let dt = design.period_s;
    let mut st = Stepper::new(
        vehicle,
        plan.start,
        Inputs::default(),
        Options::with_rtol(opts.rtol),
    )?;
    let mut sensors = SensorModel::new(&opts.sensors, dt, plant_params);
    let mut rec = Record {
        samples: Vec::new(),
        sample_setpoints: Vec::new(),
        ticks: Vec::new(),
        changes: Vec::new(),
        next_out: 0,
    };
    let mut disturbances = plan.disturbances.iter().peekable();
    let out_dt = opts.output_interval;
    let n_ticks = (plan.duration / dt).floor() as u64;
    let mut last_inputs = Inputs::default();
    let clock = std::time::Instant::now();
    let mut last_progress = clock;
    for k in 0..=n_ticks {
        let t = (k as f64 * dt).min(plan.duration);
        cover_to_step(&mut st, t, dt, plan, out_dt, &mut disturbances, &mut rec)?;
        st.cover(t)?;
        let (y, out) = st.at(t, |v, y| (*y, v.outputs(y)));
        let seen = sensors.read(k, y.as_slice(), out.current[0] + out.current[1]);
        let sp = plan.setpoint_at(t);
        let cmd = ctrl.step(&seen, &sp);
        rec.ticks.push(Tick {
            t,
            depth_m: y[Z],
            pitch_rad: y[THETA],
            setpoint: sp,
            energy_j: out.energy,
            command: cmd,
            status: ctrl.status(),
        });
        if k == n_ticks {
            break;
        }
        let u = cmd.inputs(topology);
        if u != last_inputs {
            st.set_inputs(t, u)?;
            if t > 0.0 {
                rec.changes.push(Change { t, inputs: u });
            }
            last_inputs = u;
        }
        let now = std::time::Instant::now();
        if now.duration_since(last_progress).as_secs_f64() > 0.1 {
            last_progress = now;
            progress(t);
        }
    }
    let wall_time_s = clock.elapsed().as_secs_f64();
    st.cover(plan.duration)?;
    let last = sample_at(&st, plan.duration);
    if out_dt.is_some() && rec.samples.last().is_none_or(|s| s.t < last.t) {
        rec.samples.push(last);
        rec.sample_setpoints.push(plan.setpoint_at(last.t));
    }
    progress(plan.duration);
    let stats = st.stats();
    let events = st
        .system
        .events
        .iter()
        .filter(|e| e.t <= plan.duration)
        .copied()
        .collect();
    Ok(LoopResult {
        run: RunResult {
            samples: rec.samples,
            last,
            events,
            stats,
            wall_time_s,
            output_time_s: 0.0,
        },
        sample_setpoints: rec.sample_setpoints,
        ticks: rec.ticks,
        changes: rec.changes,
        period_s: dt,
    })
}

fn check_plan(plan: &HoldPlan) -> Result<(), LoopError> {
    if !(plan.duration.is_finite() && plan.duration > 0.0) {
        return Err(LoopError::Plan(format!(
            "duration {} s (allowed: > 0)",
            plan.duration
        )));
    }
    match plan.setpoints.first() {
        Some(s) if s.t_s == 0.0 => {}
        _ => {
            return Err(LoopError::Plan(
                "the first setpoint must be at t_s = 0".to_string(),
            ));
        }
    }
    Ok(())
}
