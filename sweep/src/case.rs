//! One case of a sweep: its parameter set (the spec's, then the swept values as `--set`
//! overrides), its flags, and the run: `vbs analyze`'s own evaluation or `vbs simulate`'s
//! integration and final state. A case that cannot run is a row with the reason.

use crate::analysis;
use crate::design::Target;
use crate::error::one_line;
use crate::scenario::{self, ScenarioRef};
use crate::spec::{Run, Spec};
use crate::value::{Value, number, texts};
use vbs_model::maneuver::{self, Vehicle};
use vbs_model::ode::{Options, RTOL_RANGE};
use vbs_model::params::Params;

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
                let a = analysis::parse(name, &texts(&args))?;
                let done = analysis::evaluate(&a, &params).map_err(|e| e.to_string())?;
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
        let mut scenario = scenario::load(s, params)?;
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
        let report = scenario::report(&scenario, &result, rtol, None);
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
        debug_assert_eq!(out.len(), scenario::OUTPUTS.len());
        if let Some(t) = &self.trace {
            for o in &t.outputs {
                for (k, tk) in t.times().into_iter().enumerate() {
                    let s = result
                        .samples
                        .get(k)
                        .filter(|s| (s.t - tk).abs() <= 1e-9 * tk.max(1.0));
                    out.push(s.map_or(Cell::Empty, |s| Cell::Num(scenario::traced(o, s))));
                }
            }
        }
        Ok((out, result.wall_time_s))
    }
}
