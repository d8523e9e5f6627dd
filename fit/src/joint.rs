//! Several logs fitted together: the free parameters shared by every run, the per-run ones
//! (the trim) and each run's start fitted once per run, each run with its own noise levels
//! and inputs; the search, the polishing, the fills searched where a run's are unknown, and
//! the estimates with their uncertainty. One log is the special case (and the single-log fit
//! exactly as it always was).

use crate::channels::Channels;
use crate::coords::{
    Free, RunCoordinates, START_DEPTH, START_FILL, START_PITCH, Scope, coordinates,
};
use crate::error::{FailedStage, Failure, FitError};
use crate::log::{LogData, noise_sigma};
use crate::polish::{POLISH_DECREASE, Polished, polish};
use crate::predict::weighted;
use crate::problem::{Problem, RunSetup};
use crate::profile::Optimum;
use crate::result::{Estimate, JointResult, Named, Residuals, RunResult};
use crate::search::{Found, Search};
use crate::start::{
    InitialFill, Pose, StartSpec, logged_start, start_fills_guess, starts_at_surface,
};
use crate::uncertainty::{uncertainty, unexcited_channel};
use vbs_model::params::{Field, Key, ParamKey, Params, key_spec};

/// Noise floors (a noise-free log still gets finite weights) [m, rad, A].
pub const SIGMA_FLOOR: Channels<f64> = Channels {
    depth: 1e-4,
    pitch: 1e-4,
    current: 1e-3,
};

/// How a run is fitted.
#[derive(Debug, Clone, PartialEq)]
pub struct RunOptions {
    /// Noise levels to use instead of estimating them [m, rad, A].
    pub sigma: Channels<Option<f64>>,
    /// The initial depth and pitch, fixed, instead of fitting them from the log's first
    /// samples.
    pub start: Option<Pose>,
    /// The tanks' fills at the start.
    pub initial_fill: InitialFill,
    /// Whether the log starts with the vehicle floating at rest (then the start is the
    /// floating equilibrium of each parameter set tried and its fills); None: decided from
    /// the log (floating when the logged start has the vehicle at the surface).
    pub floating: Option<bool>,
    /// Where the model does not explain the log with the params' fills at the start (the fills
    /// not given), fit both fills at the start alongside and keep that if it does better.
    pub search_fills: bool,
    /// Fit the fills at the start (fore, aft) alongside, from these values.
    pub fit_fills: Option<[f64; 2]>,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            sigma: Channels::splat(None),
            start: None,
            initial_fill: InitialFill::Held,
            floating: None,
            search_fills: true,
            fit_fills: None,
        }
    }
}

/// A log to fit, and how.
#[derive(Debug, Clone)]
pub struct Run<'a> {
    /// Its name in messages and provenance (the log's file name).
    pub label: String,
    /// What the fit needs from it.
    pub data: &'a LogData,
    /// How it is fitted.
    pub options: RunOptions,
}

/// Options of a fit of several runs.
#[derive(Debug, Clone, PartialEq)]
pub struct JointOptions {
    /// Largest number of starts.
    pub max_starts: usize,
    /// The parameters fitted once per run (of one run: fitted with the free ones).
    pub per_run: Vec<String>,
}

impl Default for JointOptions {
    fn default() -> Self {
        Self {
            max_starts: 4,
            per_run: Vec::new(),
        }
    }
}

/// The trim, the default per-run parameters of several runs: the buoyancy and position along
/// the hull of the largest non-tank component (what a pool team's ballast changes between
/// runs).
pub fn default_per_run(params: &Params) -> Vec<String> {
    params
        .components
        .iter()
        .filter(|c| c.tank.is_none())
        .max_by(|a, b| a.buoyancy.total_cmp(&b.buoyancy))
        .map(|c| {
            [Field::Buoyancy, Field::X]
                .map(|field| {
                    ParamKey::Component {
                        name: c.name.clone(),
                        field,
                    }
                    .to_string()
                })
                .to_vec()
        })
        .unwrap_or_default()
}

/// A run made ready: its noise levels and start, and what its coordinates need.
struct Prepared {
    sigma: Channels<f64>,
    start: StartSpec,
    coordinates: RunCoordinates,
}

/// The noise levels, the logged start (or the one given), whether it floats, and the start's
/// coordinates of run `r`.
fn prepare(params: &Params, r: usize, run: &Run<'_>) -> Result<Prepared, FitError> {
    let o = &run.options;
    let estimated = run.data.signals().map(noise_sigma);
    let sigma = o
        .sigma
        .zip(estimated)
        .zip(SIGMA_FLOOR)
        .map(|((given, est), floor)| given.unwrap_or(est).max(floor));
    let mut start = logged_start(run.data, params);
    if let Some(pose) = o.start {
        start.depth = pose.depth;
        start.pitch = Some(pose.pitch);
    }
    let floating = o
        .floating
        .unwrap_or_else(|| o.start.is_none() && starts_at_surface(params, &start));
    if floating && o.initial_fill == InitialFill::Neutral {
        return Err(FitError::NeutralFloating { run: r });
    }
    Ok(Prepared {
        sigma,
        start: StartSpec {
            logged: start,
            initial_fill: o.initial_fill,
            floating,
        },
        coordinates: RunCoordinates {
            label: run.label.clone(),
            logged: Pose {
                depth: start.depth,
                pitch: start.pitch.unwrap_or(0.0),
            },
            fixed_start: o.start.is_some() || floating,
            fills: o.fit_fills,
        },
    })
}

/// Fit `free` (shared by every run) and `opts.per_run` (once per run) to the runs. Where a
/// run's fills at the start are unknown and the model does not explain it with the params'
/// (or, at rest under water, the neutral ones), both are fitted alongside for that run, from
/// those that give its logged pose with the first fit's parameters; kept where that explains
/// those runs and lowers the cost (a misfit that the fills do not cure is not theirs).
pub fn fit_runs(
    params: &Params,
    free: &[String],
    runs: &[Run<'_>],
    opts: &JointOptions,
    progress: &dyn Fn(usize),
) -> Result<JointResult, FitError> {
    let first = fit_once(params, free, runs, opts, progress)?;
    let fill_key = Key::InitialFill.full_key();
    let fill_free = free.iter().chain(&opts.per_run).any(|k| *k == fill_key);
    let searched: Vec<usize> = (0..runs.len())
        .filter(|&r| {
            let o = &runs[r].options;
            !first.runs[r].explains_log()
                && o.search_fills
                && o.fit_fills.is_none()
                && matches!(o.initial_fill, InitialFill::Params | InitialFill::Held)
                && !fill_free
        })
        .collect();
    if searched.is_empty() {
        return Ok(first);
    }
    let mut again: Vec<Run<'_>> = runs.to_vec();
    for &r in &searched {
        let fr = &first.runs[r];
        again[r].options.fit_fills = Some(start_fills_guess(&fr.params, runs[r].data, fr.floating));
    }
    match fit_once(params, free, &again, opts, progress) {
        Ok(mut second)
            if searched.iter().all(|&r| second.runs[r].explains_log())
                && second.cost < first.cost =>
        {
            second.simulations += first.simulations;
            for &r in &searched {
                let note = fills_note(params, &runs[r], &first.runs[r], &second.runs[r]);
                second.warnings.push(if runs.len() == 1 {
                    note
                } else {
                    format!("{}: {note}", runs[r].label)
                });
            }
            Ok(second)
        }
        _ => Ok(first),
    }
}

/// The warning for fills fitted alongside.
fn fills_note(params: &Params, run: &Run<'_>, first: &RunResult, second: &RunResult) -> String {
    let value = |name: &str| {
        second
            .start
            .iter()
            .find(|e| e.0 == name)
            .map_or(f64::NAN, |e| e.1.value)
    };
    let (hf, ha) = (value(START_FILL[0]), value(START_FILL[1]));
    let with = match run.options.initial_fill {
        InitialFill::Held if !first.floating => "the fills that hold it neutral there".to_string(),
        _ => format!("the params' ({})", params.actuator.initial_fill),
    };
    format!(
        "the fills at the start: the model did not explain the log with {with}; fitted alongside: fore {hf:.4}, aft {ha:.4} (give them as the run's initial fills if they are known)"
    )
}

/// The shared keys of a fit: `free` less the per-run ones (of several runs).
fn shared_keys(free: &[String], per_run: &[String], runs: usize) -> Vec<String> {
    if runs == 1 {
        return free.to_vec();
    }
    free.iter()
        .filter(|k| !per_run.contains(k))
        .cloned()
        .collect()
}

/// One fit of the runs (see [`fit_runs`]).
fn fit_once(
    params: &Params,
    free_keys: &[String],
    runs: &[Run<'_>],
    opts: &JointOptions,
    progress: &dyn Fn(usize),
) -> Result<JointResult, FitError> {
    if runs.is_empty() {
        return Err(FitError::NoRuns);
    }
    let prepared: Vec<Prepared> = runs
        .iter()
        .enumerate()
        .map(|(r, run)| prepare(params, r, run))
        .collect::<Result<_, _>>()?;
    let run_coords: Vec<RunCoordinates> = prepared.iter().map(|p| p.coordinates.clone()).collect();
    // Of one run the per-run keys are fitted with the free ones, in order, once each.
    let per_run: Vec<String> = if runs.len() == 1 {
        opts.per_run
            .iter()
            .filter(|k| !free_keys.contains(k))
            .cloned()
            .collect()
    } else {
        opts.per_run.clone()
    };
    let shared = shared_keys(free_keys, &per_run, runs.len());
    let free = coordinates(params, &shared, &per_run, &run_coords)?;
    let setups: Vec<RunSetup<'_>> = runs
        .iter()
        .zip(&prepared)
        .map(|(run, p)| RunSetup {
            data: run.data,
            sigma: p.sigma,
            start: p.start,
        })
        .collect();
    let search = Search {
        params,
        free: &free,
        runs: &setups,
        progress,
    };
    let mut found = search.run(opts.max_starts)?;
    let (optimum, simulations) = settle(&search, &mut found)?;
    found.simulations += simulations;
    Ok(summarise(&search, runs, found, optimum))
}

/// How often a polished point whose Gauss-Newton step promised a decrease it did not give is
/// hopped off (see [`settle`]).
const HOPS: usize = 4;
/// The fractions of such a step the optimiser is restarted from, in turn.
const HOP_FRACTIONS: [f64; 3] = [0.25, 0.5, 1.0];

/// The polished optimum of a search (see [`polish`]); where the accurate Jacobian cannot be
/// simulated around the optimum even stepped back, the failure with what was reached. With
/// the simulations it took.
///
/// Where the polishing's last Gauss-Newton step promised a decrease of the cost that no part
/// of it gave ([`crate::polish::UNMET_DECREASE`]), the point may sit in a long valley whose
/// floor the Jacobian does not resolve (a drawn vehicle floating at the start: the buoyancy
/// and the pump's displacement along one another, where every point of the valley stopped
/// the optimiser, 36 standard errors off the truth and a Δχ² of 3.4 above its minimum): the
/// optimiser is restarted from a quarter, a half and the whole of that step, and the first
/// that ends lower is polished in turn ([`HOPS`] at most). `found` takes the new best.
fn settle(search: &Search<'_>, found: &mut Found) -> Result<(Polished, usize), FitError> {
    let problem = Problem::new(search.params, search.free, search.runs, search.progress);
    let mut simulations = 0;
    let mut hops = 0;
    loop {
        let b = &found.best;
        let Some(polished) = polish(&problem, b.x.clone(), b.cost) else {
            return Err(FitError::Failed(Box::new(Failure {
                stage: FailedStage::AroundOptimum,
                estimates: search.named(b.x.as_slice()),
                cost: Some(b.cost),
                simulation: problem.last_failure(),
            })));
        };
        let lower = match polished.unmet.as_ref() {
            Some((delta, _)) if hops < HOPS => HOP_FRACTIONS.iter().find_map(|alpha| {
                let (c, sims) = search.descend(&polished.x + delta * *alpha);
                simulations += sims;
                c.filter(|c| c.cost < polished.cost - POLISH_DECREASE)
            }),
            _ => None,
        };
        match lower {
            Some(c) => {
                found.best = c;
                hops += 1;
            }
            None => return Ok((polished, simulations + problem.simulations.get())),
        }
    }
}

/// The estimates with their uncertainty, each run's prediction and residuals, the warnings.
fn summarise(
    search: &Search<'_>,
    runs: &[Run<'_>],
    found: Found,
    optimum: Polished,
) -> JointResult {
    let problem = Problem::new(search.params, search.free, search.runs, search.progress);
    let free = search.free;
    let x = optimum.x.as_slice().to_vec();
    let m = problem.rows();
    let n = free.len();
    let s2 = 2.0 * optimum.cost / m.saturating_sub(n).max(1) as f64;
    let unexcited: Vec<Option<String>> = free
        .iter()
        .map(|f| {
            let data: Vec<&LogData> = runs
                .iter()
                .enumerate()
                .filter(|(r, _)| f.scope.acts_in(*r))
                .map(|(_, run)| run.data)
                .collect();
            unexcited_channel(f, &data)
        })
        .collect();
    let u = uncertainty(free, &optimum.x, &optimum.jx, &optimum.jerr, s2, &unexcited);
    let estimates: Vec<Estimate> = free
        .iter()
        .zip(&x)
        .zip(&u.std_error)
        .map(|((f, xi), se)| Estimate::linear(f.value(*xi), f.initial, *se))
        .collect();
    let mut warnings = u.warnings.clone();
    warnings.extend(bound_warnings(free, &estimates));
    let converged = found.best.converged && optimum.settled;
    if !converged {
        warnings.push("the optimiser did not report convergence".into());
    }
    warnings.extend(log_notes(runs));
    let quadratic_mismatch = optimum.unmet.as_ref().map(|(_, p)| 2.0 * p / s2);
    if let Some(d) = quadratic_mismatch {
        warnings.push(format!(
            "the cost's quadratic model is off at the optimum (a Gauss-Newton step predicted a fall of Δχ² {d:.1} that no part of it gave): a long, flat valley the Jacobian does not resolve, along which the linear intervals are too narrow (by 10x and more where the soak met it); --intervals profile explores the valley (slow)"
        ));
    }
    let reduced = s2;
    if reduced > 4.0 {
        warnings.push(format!(
            "the residuals are {:.1} times the noise (reduced chi-square {reduced:.1}): the model does not explain the log well; the intervals assume it does",
            reduced.sqrt()
        ));
    }
    let results: Vec<RunResult> = (0..runs.len())
        .map(|r| run_result(&problem, runs, free, &x, &estimates, r))
        .collect();
    let simulations = found.simulations + problem.simulations.get() + runs.len();
    let params_k: Vec<usize> = (0..n).filter(|&k| free[k].is_param()).collect();
    let correlation = (
        params_k.iter().map(|&k| free[k].name.clone()).collect(),
        params_k
            .iter()
            .map(|&a| params_k.iter().map(|&b| u.correlation[(a, b)]).collect())
            .collect(),
    );
    JointResult {
        shared: named(free, &estimates, |f| {
            f.is_param() && f.scope == Scope::Shared
        }),
        runs: results,
        converged,
        iterations: found.best.iterations,
        simulations,
        starts: found.starts,
        warnings,
        correlation,
        cost: optimum.cost,
        quadratic_mismatch,
        optimum: Optimum {
            free: free.to_vec(),
            x,
            s2,
            setups: search.runs.iter().map(|s| (s.sigma, s.start)).collect(),
            std_error: u.std_error,
        },
    }
}

/// The estimates of the coordinates that `pick` picks, by key.
fn named(free: &[Free], estimates: &[Estimate], pick: impl Fn(&Free) -> bool) -> Vec<Named> {
    free.iter()
        .zip(estimates)
        .filter(|(f, _)| pick(f))
        .map(|(f, e)| (f.key.clone(), e.clone()))
        .collect()
}

/// An estimate at a bound of its parameter's physical range.
fn bound_warnings(free: &[Free], estimates: &[Estimate]) -> Vec<String> {
    let mut out = Vec::new();
    for (f, e) in free.iter().zip(estimates) {
        let Some(spec) = key_spec(&f.key) else {
            continue;
        };
        let value = e.value;
        let (lo, hi) = spec.rule.bounds();
        let near = |b: f64| (value - b).abs() <= 1e-6 * value.abs().max(b.abs()).max(1e-12);
        if lo.is_some_and(near) || hi.is_some_and(near) {
            out.push(format!(
                "{}: at a bound of its physical range ({value})",
                f.name
            ));
        }
    }
    out
}

/// What the logs' reading left out, split or cut (each named where there are several).
fn log_notes(runs: &[Run<'_>]) -> Vec<String> {
    let mut out = Vec::new();
    for run in runs {
        let mut notes: Vec<String> = run.data.notes.clone();
        if run.data.truncated {
            notes.push(
                "the log was cut short (a killed recording?): fitted on what it holds".into(),
            );
        }
        for note in notes {
            out.push(if runs.len() == 1 {
                note
            } else {
                format!("{}: {note}", run.label)
            });
        }
    }
    out
}

/// Run `r`'s result at the optimum `x`: its own estimates, its start, its prediction.
fn run_result(
    problem: &Problem<'_>,
    runs: &[Run<'_>],
    free: &[Free],
    x: &[f64],
    estimates: &[Estimate],
    r: usize,
) -> RunResult {
    let setup = problem.setup(r);
    let data = runs[r].data;
    // The optimum was simulated: its set, start and prediction exist (should one fail all
    // the same: the parameter set as given, and a prediction of NaN that explains nothing).
    let params = problem
        .params_of_run(x, r)
        .unwrap_or_else(|_| problem.base().clone());
    let start = problem.start_of_run(x, r, &params).ok();
    let prediction = problem
        .predict_run(x, r)
        .unwrap_or_else(|_| data.signals().map(|s| vec![f64::NAN; s.len()]));
    let residuals = Residuals::of(&prediction, data, setup.sigma);
    let cost = 0.5 * weighted(&prediction, data, setup.sigma).norm_squared();
    let mut start_estimates = Vec::new();
    if let Some(start) = start.filter(|_| setup.start.floating) {
        let logged = logged_start(data, problem.base());
        for (key, value, initial) in [
            (START_DEPTH, start.depth, logged.depth),
            (
                START_PITCH,
                start.pitch.unwrap_or(0.0),
                logged.pitch.unwrap_or(0.0),
            ),
        ] {
            start_estimates.push((key.to_string(), Estimate::linear(value, initial, None)));
        }
    }
    start_estimates.extend(named(free, estimates, |f| {
        !f.is_param() && f.scope == Scope::Run(r)
    }));
    let per_run = if runs.len() == 1 {
        Vec::new()
    } else {
        named(free, estimates, |f| {
            f.is_param() && f.scope == Scope::Run(r)
        })
    };
    RunResult {
        label: runs[r].label.clone(),
        per_run,
        start: start_estimates,
        residuals,
        prediction,
        params,
        floating: setup.start.floating,
        cost,
    }
}
