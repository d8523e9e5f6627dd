//! A batch run of the vehicle: a plan of timed inputs from a start, sampled at an output
//! interval (what `vbs simulate`, the figures and the sweeps run).

use super::*;
use crate::ode::Dense;

/// One row of output.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Time [s].
    pub t: f64,
    /// The state.
    pub y: Vector<STATES>,
    /// Inputs in force.
    pub inputs: Inputs,
    /// Derived outputs.
    pub out: VehicleOutputs,
}

/// A timed change of inputs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Change {
    /// When [s].
    pub t: f64,
    /// The inputs from then on.
    pub inputs: Inputs,
}

/// What a run does: where it starts, its inputs over time, how long it lasts.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// Where it starts.
    pub start: Start,
    /// Inputs from t = 0.
    pub initial: Inputs,
    /// Later changes, in time order, each in `(0, duration]`.
    pub changes: Vec<Change>,
    /// End time [s].
    pub duration: f64,
}

/// Where a run starts (at rest).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Start {
    /// Depth of the CB [m].
    pub depth: f64,
    /// Pitch [rad]; None: the static pitch of the initial fills.
    pub pitch: Option<f64>,
    /// Fill fractions `[fore, aft]`.
    pub fill: [f64; 2],
}

impl Start {
    /// At rest floating at the surface with fills `fill`: the stable floating equilibrium of
    /// `body` (see [`Body::floating_equilibrium`]); refused when it is heavy at those fills.
    pub fn floating(
        body: &Body,
        tank_volume: [f64; 2],
        fill: [f64; 2],
    ) -> Result<Self, FloatError> {
        let vw = [fill[0] * tank_volume[0], fill[1] * tank_volume[1]];
        let (depth, pitch) = body.floating_equilibrium(vw)?;
        Ok(Self {
            depth,
            pitch: Some(pitch),
            fill,
        })
    }
}

/// The outcome of [`run`].
#[derive(Debug, Clone)]
pub struct RunResult {
    /// Samples at t = 0, every output interval and at the end (when asked for).
    pub samples: Vec<Sample>,
    /// The final sample.
    pub last: Sample,
    /// Every event.
    pub events: Vec<EventRecord>,
    /// Integrator work.
    pub stats: Stats,
    /// Wall time of the integration alone (not start-up, not output) [s].
    pub wall_time_s: f64,
    /// Wall time of the output: the derived outputs of every sample, computed after the
    /// integration from the states and modes it read off the dense output [s].
    pub output_time_s: f64,
}

/// Simulate `vehicle` through `plan`, sampling every `output_interval` if given;
/// `progress(t)` is called now and then (every 0.1 s of wall time) with the simulated time.
///
/// The integration only keeps each step's dense output (with the modes and inputs of the
/// step); the output grid is read off those afterwards, and the derived outputs computed
/// there, so that `wall_time_s` is the integration's and `output_time_s` the output's.
pub fn run(
    vehicle: Vehicle,
    plan: &Plan,
    opts: Options,
    output_interval: Option<f64>,
    mut progress: impl FnMut(f64),
) -> Result<RunResult, SimError> {
    let mut st = Stepper::new(vehicle, plan.start, plan.initial, opts)?;
    let sampled = output_interval.is_some();
    let first = (st.state_at(0.0), st.system.modes, st.system.inputs);
    let mut kept: Vec<(Dense<STATES>, Modes, Inputs)> = Vec::new();
    let clock = std::time::Instant::now();
    let mut last_progress = clock;
    let mut steps = 0u32;
    let changes = plan.changes.iter().map(|c| (c.t, c.inputs));
    st.run_plan(changes, plan.duration, |integ, v| {
        if sampled {
            kept.push((integ.dense(), v.modes, v.inputs));
        }
        // The clock now and then only: a step takes microseconds.
        steps = steps.wrapping_add(1);
        if steps.is_multiple_of(64) {
            let now = std::time::Instant::now();
            if now.duration_since(last_progress).as_secs_f64() > 0.1 {
                last_progress = now;
                progress(integ.t());
            }
        }
    })?;
    let wall_time_s = clock.elapsed().as_secs_f64();
    let t = st.horizon();
    progress(t);
    let clock = std::time::Instant::now();
    let mut sys = st.system.clone();
    let mut sample = |t: f64, y: Vector<STATES>, modes: Modes, inputs: Inputs| {
        sys.restore(modes, inputs);
        Sample {
            t,
            y,
            inputs,
            out: sys.outputs(&y),
        }
    };
    let mut samples = Vec::new();
    if let Some(dt) = output_interval {
        samples.reserve((t / dt).ceil().max(0.0) as usize + 2);
        samples.push(sample(0.0, first.0, first.1, first.2));
        let mut grid = Grid::new(dt);
        for (dense, modes, inputs) in &kept {
            grid.take_until(dense.t(), |t| {
                samples.push(sample(t, dense.interpolate(t), *modes, *inputs))
            });
        }
    }
    let last = sample(t, st.state_at(t), st.system.modes, st.system.inputs);
    if sampled && samples.last().is_none_or(|s| s.t < last.t) {
        samples.push(last);
    }
    let output_time_s = clock.elapsed().as_secs_f64();
    let stats = st.stats();
    Ok(RunResult {
        samples,
        last,
        events: st.system.events,
        stats,
        wall_time_s,
        output_time_s,
    })
}
