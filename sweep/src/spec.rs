//! The sweep's spec: a TOML file naming the parameter set, what each case runs, the fixed
//! analysis flags, the design (`[grid]` or `[random]`) and, for a scenario, what to trace over
//! time. Everything a case needs is read and checked here, once: a bad spec is exit 2 naming
//! the problem before any case runs.

use crate::analysis::{self, ANALYSES};
use crate::design::{Design, Key, Target};
use crate::error::{SweepError, bad};
use crate::scenario::{self, ScenarioRef, TRACE_OUTPUTS};
use crate::value::{Value, texts, value_of};
use std::path::{Path, PathBuf};
use vbs_model::ode::RTOL_RANGE;
use vbs_model::params::{BuiltIn, ParamError, Params};
use vbs_model::scenario::Scenario;

/// The flags of `vbs simulate` a scenario sweep takes in `args`.
const SCENARIO_FLAGS: [&str; 2] = ["duration", "rtol"];

/// What each case runs.
#[derive(Debug, Clone)]
pub enum Run {
    /// `analyze:NAME`: a `vbs analyze` subcommand.
    Analysis(&'static str),
    /// `scenario:NAME` (a scenario of the params) or `scenario:FILE.toml`.
    Scenario(ScenarioRef),
}

/// A scenario's outputs sampled over time: extra columns `OUTPUT@T`.
#[derive(Debug, Clone)]
pub struct Trace {
    /// Spacing of the samples [s] (the `--output-interval` of `vbs simulate`).
    pub every: f64,
    /// How many samples after t = 0.
    pub steps: usize,
    /// Which outputs (among [`TRACE_OUTPUTS`]).
    pub outputs: Vec<&'static str>,
}

impl Trace {
    /// The sample times: 0, every, 2 every, …
    pub fn times(&self) -> Vec<f64> {
        (0..=self.steps).map(|k| k as f64 * self.every).collect()
    }

    /// The column names, output by output, time by time.
    pub fn columns(&self) -> Vec<String> {
        let mut out = Vec::new();
        for o in &self.outputs {
            for t in self.times() {
                // Nine decimals are far below any sample spacing: 0.1 * 3 is named 0.3.
                let t = (t * 1e9).round() / 1e9;
                out.push(format!("{o}@{t}"));
            }
        }
        out
    }
}

/// A loaded, checked sweep.
#[derive(Debug)]
pub struct Spec {
    /// The parameter set before the swept values (`params`, then `set`), validated.
    pub base: Params,
    /// What each case runs.
    pub run: Run,
    /// The fixed flags of `args`, by long name (`depth-limit`), in the order written.
    pub args: Vec<(String, Value)>,
    /// The cases.
    pub design: Design,
    /// A scenario's outputs over time, if asked for.
    pub trace: Option<Trace>,
    /// The output columns, after the swept keys.
    pub outputs: Vec<String>,
}

impl Spec {
    /// Read and check the spec at `path`; `warn`: say on stderr what is overridden.
    pub fn load(path: &Path, warn: bool) -> Result<Spec, SweepError> {
        let text =
            std::fs::read_to_string(path).map_err(|e| bad(path, format!("cannot read it: {e}")))?;
        let doc: toml::Table = text.parse().map_err(|e: toml::de::Error| {
            bad(path, format!("not a TOML spec: {}", e.to_string().trim()))
        })?;
        let dir = path.parent().unwrap_or(Path::new(".")).to_path_buf();
        const TOP: [&str; 7] = ["params", "set", "run", "args", "grid", "random", "trace"];
        for k in doc.keys() {
            if !TOP.contains(&k.as_str()) {
                return Err(bad(
                    path,
                    format!("unknown key `{k}` (allowed: {})", TOP.join(", ")),
                ));
            }
        }
        let run_text = match doc.get("run") {
            Some(toml::Value::String(s)) => s.clone(),
            Some(other) => {
                return Err(bad(
                    path,
                    format!(
                        "run = {other}: not a string (allowed: scenario:NAME, scenario:FILE.toml, analyze:{})",
                        ANALYSES.join("|analyze:")
                    ),
                ));
            }
            None => {
                return Err(bad(
                    path,
                    format!(
                        "no `run` (allowed: scenario:NAME, scenario:FILE.toml, analyze:{})",
                        ANALYSES.join("|analyze:")
                    ),
                ));
            }
        };
        let (run, scenario_params) = parse_run(path, &dir, &run_text)?;
        let params_path = match doc.get("params") {
            None => None,
            Some(toml::Value::String(s)) => Some(dir.join(s)),
            Some(other) => return Err(bad(path, format!("params = {other}: not a file name"))),
        };
        let params_path = match (params_path, scenario_params) {
            (Some(p), Some(sp)) => {
                let same = match (p.canonicalize(), sp.canonicalize()) {
                    (Ok(a), Ok(b)) => a == b,
                    _ => p == sp,
                };
                if warn && !same {
                    eprintln!(
                        "vbs sweep: warning: the spec's params ({}) overrides the scenario's params = \"{}\"",
                        p.display(),
                        sp.display()
                    );
                }
                Some(p)
            }
            (p, sp) => p.or(sp),
        };
        let set = match doc.get("set") {
            None => Vec::new(),
            Some(toml::Value::Array(a)) => a
                .iter()
                .map(|v| v.as_str().map(str::to_string))
                .collect::<Option<Vec<_>>>()
                .ok_or_else(|| {
                    bad(
                        path,
                        "set: each entry must be a string \"section.key=value\"",
                    )
                })?,
            Some(_) => {
                return Err(bad(
                    path,
                    "set: must be a list of \"section.key=value\" strings",
                ));
            }
        };
        let (base, _) = Params::load(
            params_path.as_deref(),
            BuiltIn::NotionalVehicle,
            &set,
            |p| std::fs::read_to_string(p),
        )
        .map_err(|e| bad(path, format!("the parameter set (params, set): {e}")))?;
        let flags = allowed_flags(&run);
        let args = match doc.get("args") {
            None => Vec::new(),
            Some(toml::Value::Table(t)) => {
                let mut out = Vec::new();
                for (k, v) in t {
                    let flag = flag_name(path, &run, &flags, k)?;
                    let v = value_of(v).ok_or_else(|| {
                        bad(path, format!("args.{k} = {v}: not a number or a string"))
                    })?;
                    out.push((flag, v));
                }
                out
            }
            Some(_) => {
                return Err(bad(
                    path,
                    "args: must be a table, e.g. args = { voltage = 18.0 }",
                ));
            }
        };
        let mut design = Design::load(path, &dir, &text, &doc)?;
        for key in design.keys_mut() {
            check_key(path, &base, &run, &flags, key)?;
        }
        let trace = match doc.get("trace") {
            None => None,
            Some(t) => Some(parse_trace(path, &run, t)?),
        };
        let mut spec = Spec {
            base,
            run,
            args,
            design,
            trace,
            outputs: Vec::new(),
        };
        spec.check_run(path)?;
        spec.outputs = match &spec.run {
            Run::Analysis(name) => analysis::columns(name)
                .iter()
                .map(|c| c.to_string())
                .collect(),
            Run::Scenario(_) => {
                let mut c: Vec<String> = scenario::OUTPUTS.iter().map(|c| c.to_string()).collect();
                if let Some(t) = &spec.trace {
                    c.extend(t.columns());
                }
                c
            }
        };
        let mut seen = std::collections::BTreeSet::new();
        for k in spec.design.keys() {
            if !seen.insert(k.written.as_str()) {
                return Err(bad(path, format!("`{}` is swept twice", k.written)));
            }
        }
        Ok(spec)
    }

    /// What can be checked of the run before any case: an analysis' required flags and
    /// conflicts (with the swept flags present); a scenario that loads on the base set; the
    /// trace fits the scenario's duration.
    fn check_run(&mut self, path: &Path) -> Result<(), SweepError> {
        let swept: Vec<String> = self
            .design
            .keys()
            .iter()
            .filter_map(|k| match &k.target {
                Target::Arg(f) => Some(f.clone()),
                Target::Param(_) => None,
            })
            .collect();
        match &self.run {
            Run::Analysis(name) => {
                // Swept flags stand in with a placeholder: only presence is checked here.
                let mut args = self.args.clone();
                for f in swept {
                    args.retain(|(g, _)| *g != f);
                    args.push((f, Value::Int(1)));
                }
                analysis::parse(name, &texts(&args)).map_err(|e| {
                    bad(
                        path,
                        format!("run = \"analyze:{name}\" with these args: {e}"),
                    )
                })?;
                if *name == "size" {
                    let given = ["neutral-volume", "max-force", "tank-volume"]
                        .iter()
                        .filter(|f| args.iter().any(|(g, _)| g == *f))
                        .count();
                    if given != 2 {
                        return Err(bad(
                            path,
                            format!(
                                "run = \"analyze:size\": {given} of neutral_volume, max_force, tank_volume given, in args or swept (allowed: exactly two)"
                            ),
                        ));
                    }
                }
            }
            Run::Scenario(s) => {
                let scenario = scenario::load(s, &self.base).map_err(|e| {
                    bad(
                        path,
                        format!("the scenario on the spec's own parameter set: {e}"),
                    )
                })?;
                let duration = match self.args.iter().find(|(f, _)| f == "duration") {
                    Some((_, v)) if v.as_f64().is_some_and(|d| d.is_finite() && d > 0.0) => {
                        v.as_f64().unwrap_or_default()
                    }
                    Some((_, v)) => {
                        return Err(bad(
                            path,
                            format!("args.duration = {}: not a number of seconds", v.text()),
                        ));
                    }
                    None => scenario.plan.duration,
                };
                if let Some((_, v)) = self.args.iter().find(|(f, _)| f == "rtol") {
                    match v.as_f64() {
                        Some(r) if RTOL_RANGE.contains(&r) => {}
                        _ => {
                            return Err(bad(
                                path,
                                format!(
                                    "args.rtol = {}: outside what the integrator accepts (allowed: {:e} <= rtol <= {:e})",
                                    v.text(),
                                    RTOL_RANGE.start(),
                                    RTOL_RANGE.end()
                                ),
                            ));
                        }
                    }
                }
                if let Some(t) = &mut self.trace
                    && t.steps == usize::MAX
                {
                    // `until` not given: the scenario's duration.
                    t.steps = (duration / t.every * (1.0 + 1e-12)).floor() as usize;
                }
            }
        }
        Ok(())
    }
}

/// `run = "…"` → what runs, and the params file a scenario file names (relative to it).
fn parse_run(path: &Path, dir: &Path, run: &str) -> Result<(Run, Option<PathBuf>), SweepError> {
    let allowed = || {
        format!(
            "allowed: scenario:NAME, scenario:FILE.toml, analyze:{}",
            ANALYSES.join("|analyze:")
        )
    };
    if let Some(name) = run.strip_prefix("analyze:") {
        let Some(a) = ANALYSES.iter().find(|a| **a == name) else {
            return Err(bad(
                path,
                format!("run = \"{run}\": no such analysis ({})", allowed()),
            ));
        };
        return Ok((Run::Analysis(a), None));
    }
    let Some(name) = run.strip_prefix("scenario:") else {
        return Err(bad(
            path,
            format!("run = \"{run}\": not a run ({})", allowed()),
        ));
    };
    if !name.ends_with(".toml") {
        return Ok((Run::Scenario(ScenarioRef::Named(name.to_string())), None));
    }
    let file = dir.join(name);
    let text = std::fs::read_to_string(&file).map_err(|e| {
        bad(
            path,
            format!("run = \"{run}\": cannot read {}: {e}", file.display()),
        )
    })?;
    let params =
        Scenario::params_key(&text).map(|p| file.parent().unwrap_or(Path::new(".")).join(p));
    Ok((
        Run::Scenario(ScenarioRef::File {
            name: file.display().to_string(),
            text,
        }),
        params,
    ))
}

/// The flags `args` may hold for this run, by long name.
fn allowed_flags(run: &Run) -> Vec<String> {
    match run {
        Run::Analysis(name) => analysis::flags(name),
        Run::Scenario(_) => SCENARIO_FLAGS.iter().map(|s| s.to_string()).collect(),
    }
}

/// `args.NAME` (or an `args` key): the flag's long name, `depth_limit` and `depth-limit` alike.
fn flag_name(path: &Path, run: &Run, flags: &[String], name: &str) -> Result<String, SweepError> {
    let flag = name.replace('_', "-");
    if flags.contains(&flag) {
        return Ok(flag);
    }
    let what = match run {
        Run::Analysis(a) => format!("vbs analyze {a}"),
        Run::Scenario(_) => "a scenario run".to_string(),
    };
    Err(bad(
        path,
        format!(
            "args.{name}: {what} has no flag --{flag} (allowed: {})",
            flags
                .iter()
                .map(|f| f.replace('-', "_"))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    ))
}

/// A swept key must name a parameter of the set (or a flag of the run).
fn check_key(
    path: &Path,
    base: &Params,
    run: &Run,
    flags: &[String],
    key: &mut Key,
) -> Result<(), SweepError> {
    if let Some(name) = key.written.strip_prefix("args.") {
        key.target = Target::Arg(flag_name(path, run, flags, name)?);
        return Ok(());
    }
    if key.written == "actuator.topology" {
        return Ok(());
    }
    match base.get(&key.written) {
        Ok(_) => Ok(()),
        // A key the set may leave out (e.g. a supply voltage): known, settable.
        Err(ParamError::Missing { .. }) if base.clone().set(&key.written, 0.0).is_ok() => Ok(()),
        Err(e) => Err(bad(path, format!("swept key `{}`: {e}", key.written))),
    }
}

fn parse_trace(path: &Path, run: &Run, t: &toml::Value) -> Result<Trace, SweepError> {
    if !matches!(run, Run::Scenario(_)) {
        return Err(bad(
            path,
            "[trace]: only a scenario run has outputs over time",
        ));
    }
    let Some(t) = t.as_table() else {
        return Err(bad(path, "trace: must be a table ([trace] every = 1.0)"));
    };
    for k in t.keys() {
        if !["every", "until", "outputs"].contains(&k.as_str()) {
            return Err(bad(
                path,
                format!("[trace] {k}: unknown key (allowed: every, until, outputs)"),
            ));
        }
    }
    let num = |k: &str| -> Result<Option<f64>, SweepError> {
        match t.get(k).map(|v| value_of(v).and_then(|v| v.as_f64())) {
            None => Ok(None),
            Some(Some(x)) if x.is_finite() && x > 0.0 => Ok(Some(x)),
            Some(_) => Err(bad(
                path,
                format!("[trace] {k}: must be a positive number of seconds"),
            )),
        }
    };
    let every =
        num("every")?.ok_or_else(|| bad(path, "[trace]: no `every` (the sample spacing [s])"))?;
    let steps = match num("until")? {
        Some(u) => (u / every * (1.0 + 1e-12)).floor() as usize,
        None => usize::MAX,
    };
    let outputs = match t.get("outputs") {
        None => vec!["depth_m"],
        Some(toml::Value::Array(a)) => {
            let mut out = Vec::new();
            for v in a {
                let name = v.as_str().unwrap_or_default();
                let Some(o) = TRACE_OUTPUTS.iter().find(|o| **o == name) else {
                    return Err(bad(
                        path,
                        format!(
                            "[trace] outputs: {v} is not an output over time (allowed: {})",
                            TRACE_OUTPUTS.join(", ")
                        ),
                    ));
                };
                out.push(*o);
            }
            if out.is_empty() {
                return Err(bad(path, "[trace] outputs: empty"));
            }
            out
        }
        Some(_) => return Err(bad(path, "[trace] outputs: must be a list of output names")),
    };
    Ok(Trace {
        every,
        steps,
        outputs,
    })
}
