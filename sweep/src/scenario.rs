//! A scenario as `vbs simulate` runs it: the scenario looked up by name or read from a file,
//! and the report of a run (docs/interfaces.md §3.2: the final state, energy, events and the
//! solver's statistics), which `vbs simulate --json` prints and a scenario sweep's rows hold.

use serde::Serialize;
use vbs_model::maneuver::{Q, RunResult, Sample, THETA, U, W, X, Z};
use vbs_model::params::Params;
use vbs_model::scenario::Scenario;

/// A scenario's outputs in a sweep's row (`vbs simulate --json`'s final state, energy and
/// events).
pub const OUTPUTS: [&str; 7] = [
    "depth_m",
    "pitch_deg",
    "fill_fore",
    "fill_aft",
    "heave_velocity_m_s",
    "energy_j",
    "events",
];

/// The outputs a `[trace]` can sample over time.
pub const TRACE_OUTPUTS: [&str; 6] = [
    "depth_m",
    "pitch_deg",
    "fill_fore",
    "fill_aft",
    "heave_velocity_m_s",
    "energy_j",
];

/// The JSON of docs/interfaces.md §3.2.
#[derive(Debug, Serialize)]
pub struct Report {
    /// The scenario's name.
    pub scenario: String,
    /// The state at the end of the run.
    #[serde(rename = "final")]
    pub final_: Final,
    /// Energy drawn by the pumps [J].
    pub energy_j: f64,
    /// The events, in time order.
    pub events: Vec<EventJson>,
    /// How the integration went.
    pub solver: Solver,
    /// The file the trajectory was written to, if any.
    pub output: Option<String>,
}

/// The final state.
#[derive(Debug, Serialize)]
pub struct Final {
    /// Time [s].
    pub t_s: f64,
    /// Depth of the CB [m].
    pub depth_m: f64,
    /// Pitch [deg].
    pub pitch_deg: f64,
    /// Fore fill fraction.
    pub fill_fore: f64,
    /// Aft fill fraction.
    pub fill_aft: f64,
    /// Heave velocity dZ/dt [m/s].
    pub heave_velocity_m_s: f64,
    /// Horizontal position [m].
    pub x_m: f64,
    /// Surge velocity [m/s].
    pub u_m_s: f64,
    /// Heave velocity in the body frame [m/s].
    pub w_m_s: f64,
    /// Pitch rate [rad/s].
    pub q_rad_s: f64,
}

/// One event.
#[derive(Debug, Serialize)]
pub struct EventJson {
    /// When [s].
    pub t_s: f64,
    /// What happened.
    pub kind: &'static str,
    /// Which tank, if one.
    pub tank: Option<&'static str>,
    /// `info` or `warning`.
    pub level: &'static str,
}

/// The solver's statistics.
#[derive(Debug, Serialize)]
pub struct Solver {
    /// The method.
    pub name: &'static str,
    /// Relative tolerance.
    pub rtol: f64,
    /// Accepted steps.
    pub steps: u64,
    /// Rejected steps.
    pub rejected_steps: u64,
    /// Right-hand side evaluations.
    pub rhs_evaluations: u64,
    /// Jacobian evaluations.
    pub jacobians: u64,
    /// Wall time of the integration [s].
    pub wall_time_s: f64,
    /// The outputs derived at the samples, after the integration (0 without `--out`).
    pub output_time_s: f64,
}

/// The report of run `r` of scenario `s` at tolerance `rtol`, written to `output`.
pub fn report(s: &Scenario, r: &RunResult, rtol: f64, output: Option<String>) -> Report {
    let y = &r.last.y;
    Report {
        scenario: s.name.clone(),
        final_: Final {
            t_s: r.last.t,
            depth_m: y[Z],
            pitch_deg: y[THETA].to_degrees(),
            fill_fore: r.last.out.fill[0],
            fill_aft: r.last.out.fill[1],
            heave_velocity_m_s: r.last.out.heave_velocity,
            x_m: y[X],
            u_m_s: y[U],
            w_m_s: y[W],
            q_rad_s: y[Q],
        },
        energy_j: r.last.out.energy,
        events: r
            .events
            .iter()
            .map(|e| EventJson {
                t_s: e.t,
                kind: e.kind.name(),
                tank: e.tank.map(|t| t.name()),
                level: if e.kind.is_warning() {
                    "warning"
                } else {
                    "info"
                },
            })
            .collect(),
        solver: Solver {
            name: "Rodas5P (Rosenbrock-Wanner, order 5, stiffly accurate, dense output, state events)",
            rtol,
            steps: r.stats.steps,
            rejected_steps: r.stats.rejected,
            rhs_evaluations: r.stats.rhs_evaluations,
            jacobians: r.stats.jacobians,
            wall_time_s: r.wall_time_s,
            output_time_s: r.output_time_s,
        },
        output,
    }
}

/// The scenario of a sweep: a name or a file read once.
#[derive(Debug, Clone)]
pub enum ScenarioRef {
    /// A `[scenario.NAME]` of the parameter set.
    Named(String),
    /// A scenario file, read once: its path (as named in messages) and text.
    File {
        /// The path, as `vbs simulate` would name it.
        name: String,
        /// Its text.
        text: String,
    },
}

/// The scenario on parameter set `params`, as `vbs simulate --scenario` loads it.
pub fn load(s: &ScenarioRef, params: &Params) -> Result<Scenario, String> {
    match s {
        ScenarioRef::Named(name) => Scenario::named(params, name)
            .map_err(|e| format!("scenario {name}: {e} (or give a scenario file FILE.toml)")),
        ScenarioRef::File { name, text } => {
            Scenario::parse(text, name, params).map_err(|e| e.to_string())
        }
    }
}

/// Output `name` (one of [`TRACE_OUTPUTS`]) of a sample, as `vbs simulate`'s CSV has it.
pub fn traced(name: &str, s: &Sample) -> f64 {
    debug_assert!(TRACE_OUTPUTS.contains(&name));
    match name {
        "depth_m" => s.y[Z],
        "pitch_deg" => s.y[THETA].to_degrees(),
        "fill_fore" => s.out.fill[0],
        "fill_aft" => s.out.fill[1],
        "heave_velocity_m_s" => s.out.heave_velocity,
        _ => s.out.energy,
    }
}
