//! One case of a sweep: its parameter set (the spec's, then the swept values as `--set`
//! overrides), its flags, and the run: `vbs analyze`'s own evaluation or `vbs simulate`'s
//! integration and final state. A case that cannot run is a row with the reason.

use super::design::{Target, Value, number};
use super::spec::{Run, ScenarioRef, Spec};
use super::{SCENARIO_OUTPUTS, TRACE_OUTPUTS};
use crate::cli::Analyze;
use crate::commands::{analyze, simulate};
use clap::{CommandFactory, Parser};
use vbs_model::maneuver::{self, Sample, THETA, Vehicle, Z};
use vbs_model::ode::{Options, RTOL_RANGE};
use vbs_model::params::Params;
use vbs_model::scenario::Scenario;

/// A cell of a row.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    /// A number.
    Num(f64),
    /// Text (a scenario's events).
    Text(String),
    /// Nothing (null, not given, or the case failed).
    Empty,
}

/// One row: the case index, its swept values, its outputs (as many as the spec's output
/// columns) and `ok` or the reason it could not run.
#[derive(Debug, Clone)]
pub struct Row {
    /// Case index (0-based, the same in every shard).
    pub case: usize,
    /// The swept values, in key order.
    pub values: Vec<Value>,
    /// The outputs, in column order.
    pub outputs: Vec<Cell>,
    /// `ok`, or the message.
    pub status: String,
    /// Wall time of the scenario's integration alone [s] (`solver.wall_time_s`; 0 for an
    /// analysis).
    pub integration_s: f64,
}

/// `vbs analyze` parsed alone (the subcommand and its flags), as the sweep hands it its args.
#[derive(Debug, Parser)]
#[command(name = "analyze", no_binary_name = false)]
struct AnalyzeLine {
    #[command(subcommand)]
    a: Analyze,
}

/// Flags of `vbs analyze` that are not the analysis' own.
const NOT_ARGS: [&str; 5] = ["params", "set", "json", "plot", "help"];

/// The long names of analysis `name`'s own flags.
pub fn analysis_flags(name: &str) -> Vec<String> {
    let cmd = AnalyzeLine::command();
    cmd.find_subcommand(name)
        .map(|s| {
            s.get_arguments()
                .filter_map(|a| a.get_long())
                .filter(|l| !NOT_ARGS.contains(l))
                .map(str::to_string)
                .collect()
        })
        .unwrap_or_default()
}

/// Analysis `name` with flags `args`, exactly as `vbs analyze NAME --FLAG=VALUE …` parses it
/// (defaults, ranges of integer flags, required flags and conflicts).
pub fn parse_analysis(name: &str, args: &[(String, Value)]) -> Result<Analyze, String> {
    let mut argv = vec!["analyze".to_string(), name.to_string()];
    argv.extend(args.iter().map(|(f, v)| format!("--{f}={}", v.text())));
    AnalyzeLine::try_parse_from(argv)
        .map(|l| l.a)
        .map_err(|e| one_line(&e.to_string()))
}

/// A message on one line (clap's errors span several, with usage).
fn one_line(s: &str) -> String {
    s.lines()
        .map(str::trim)
        .filter(|l| {
            !l.is_empty() && !l.starts_with("Usage:") && !l.starts_with("For more information")
        })
        .map(|l| l.strip_prefix("error: ").unwrap_or(l))
        .collect::<Vec<_>>()
        .join("; ")
}

/// The scenario on parameter set `params`, as `vbs simulate --scenario` loads it.
pub fn scenario(s: &ScenarioRef, params: &Params) -> Result<Scenario, String> {
    match s {
        ScenarioRef::Named(name) => Scenario::named(params, name)
            .map_err(|e| format!("scenario {name}: {e} (or give a scenario file FILE.toml)")),
        ScenarioRef::File { name, text } => {
            Scenario::parse(text, name, params).map_err(|e| e.to_string())
        }
    }
}

impl Spec {
    /// Run case `i`.
    pub fn row(&self, i: usize) -> Row {
        let values = self.design.values(i);
        let (outputs, status, integration_s) = match self.outputs_of(&values) {
            Ok((out, t)) => (out, "ok".to_string(), t),
            Err(e) => (vec![Cell::Empty; self.outputs.len()], one_line(&e), 0.0),
        };
        Row {
            case: i,
            values,
            outputs,
            status,
            integration_s,
        }
    }

    fn outputs_of(&self, values: &[Value]) -> Result<(Vec<Cell>, f64), String> {
        let mut params = self.base.clone();
        let mut args = self.args.clone();
        for (key, v) in self.design.keys().iter().zip(values) {
            match &key.target {
                Target::Param(k) => params
                    .apply_override(&format!("{k}={}", v.text()))
                    .map_err(|e| e.to_string())?,
                Target::Arg(f) => {
                    args.retain(|(g, _)| g != f);
                    args.push((f.clone(), v.clone()));
                }
            }
        }
        params.validate().map_err(|e| e.to_string())?;
        match &self.run {
            Run::Analysis(name) => {
                let a = parse_analysis(name, &args)?;
                let done = analyze::evaluate(&a, &params).map_err(|e| e.to_string())?;
                let cells = self
                    .outputs
                    .iter()
                    .map(|c| {
                        done.json
                            .get(c)
                            .and_then(serde_json::Value::as_f64)
                            .map_or(Cell::Empty, Cell::Num)
                    })
                    .collect();
                Ok((cells, 0.0))
            }
            Run::Scenario(s) => self.simulate(s, &params, &args),
        }
    }

    /// `vbs simulate --scenario S [--duration D] [--rtol R] --json`'s final state, energy and
    /// events, and the trace's samples.
    fn simulate(
        &self,
        s: &ScenarioRef,
        params: &Params,
        args: &[(String, Value)],
    ) -> Result<(Vec<Cell>, f64), String> {
        let flag = |name: &str| -> Result<Option<f64>, String> {
            match args.iter().find(|(f, _)| f == name) {
                None => Ok(None),
                Some((_, v)) if v.as_f64().is_some() => Ok(v.as_f64()),
                Some((_, v)) => Err(format!("--{name} {}: not a number", v.text())),
            }
        };
        let rtol = flag("rtol")?.unwrap_or(1e-8);
        if !RTOL_RANGE.contains(&rtol) {
            return Err(format!(
                "--rtol {rtol}: outside what the integrator accepts (allowed: {:e} <= rtol <= {:e})",
                RTOL_RANGE.start(),
                RTOL_RANGE.end()
            ));
        }
        let mut scenario = scenario(s, params)?;
        if let Some(d) = flag("duration")? {
            scenario = scenario.with_duration(d).map_err(|e| e.to_string())?;
        }
        let vehicle = Vehicle::from_params(params).map_err(|e| e.to_string())?;
        let every = self.trace.as_ref().map(|t| t.every);
        let result = maneuver::run(
            vehicle,
            &scenario.plan,
            Options::with_rtol(rtol),
            every,
            |_| {},
        )
        .map_err(|e| format!("scenario {}: {e}", scenario.name))?;
        let report = simulate::report(&scenario, &result, rtol, None);
        let f = &report.final_;
        let events = report
            .events
            .iter()
            .map(|e| match e.tank {
                Some(t) => format!("{}({t})@{}", e.kind, number(e.t_s)),
                None => format!("{}@{}", e.kind, number(e.t_s)),
            })
            .collect::<Vec<_>>()
            .join(";");
        let mut out: Vec<Cell> = [
            f.depth_m,
            f.pitch_deg,
            f.fill_fore,
            f.fill_aft,
            f.heave_velocity_m_s,
            report.energy_j,
        ]
        .into_iter()
        .map(Cell::Num)
        .chain([Cell::Text(events)])
        .collect();
        debug_assert_eq!(out.len(), SCENARIO_OUTPUTS.len());
        if let Some(t) = &self.trace {
            for o in &t.outputs {
                for (k, tk) in t.times().into_iter().enumerate() {
                    let s = result
                        .samples
                        .get(k)
                        .filter(|s| (s.t - tk).abs() <= 1e-9 * tk.max(1.0));
                    out.push(s.map_or(Cell::Empty, |s| Cell::Num(traced(o, s))));
                }
            }
        }
        Ok((out, result.wall_time_s))
    }
}

/// Output `name` (one of [`TRACE_OUTPUTS`]) of a sample, as `vbs simulate`'s CSV has it.
fn traced(name: &str, s: &Sample) -> f64 {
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
