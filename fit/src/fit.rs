//! Weighted nonlinear least squares: the model of a parameter set driven by a log's inputs,
//! compared with its depth, pitch and pump current; Levenberg–Marquardt (the
//! `levenberg-marquardt` crate) on transformed parameters that keep each inside its physical
//! range; uncertainty from the Jacobian at the optimum.

use crate::log::{LogData, Series, noise_sigma};
pub use crate::problem::*;
pub use crate::uncertainty::{
    CORRELATED_SPREAD, CORRELATION_LIMIT, ERROR_MARGIN, RANK_FLOOR, RANK_TOLERANCE,
};
use crate::uncertainty::{uncertainty, unexcited_channel};
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::DVector;
use vbs_model::maneuver::{Start, Vehicle};
use vbs_model::params::{Channel, Key, Params, key_spec};

/// Noise floors (a noise-free log still gets finite weights) [m, rad, A].
pub const SIGMA_FLOOR: [f64; 3] = [1e-4, 1e-4, 1e-3];
/// Relative tolerance of the optimiser's stop on the cost and on the step (its default,
/// 30 ε, polishes the last digits through the simulations' round-off for hundreds of
/// evaluations; 1e-10 is far below any standard error and any change of the cost a
/// statistic sees).
pub const LM_TOLERANCE: f64 = 1e-10;

/// The estimate of one parameter.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct Estimate {
    /// Fitted value.
    pub value: f64,
    /// Value in the params file (for a start coordinate: the logged value).
    pub initial: f64,
    /// Standard error (null where the log cannot determine the parameter).
    pub std_error: Option<f64>,
    /// 95 % interval (null likewise).
    pub ci95: Option<[f64; 2]>,
}

/// What a fit found.
#[derive(Debug, Clone, PartialEq)]
pub struct FitResult {
    /// Estimates of the free parameters, in the order asked for.
    pub estimates: Vec<(String, Estimate)>,
    /// Estimates of the start coordinates fitted alongside ([`START_DEPTH`], [`START_PITCH`]);
    /// empty when the start was given.
    pub start: Vec<(String, Estimate)>,
    /// RMSE of depth [m], pitch [rad], current [A].
    pub rmse: [f64; 3],
    /// Whether the optimiser converged.
    pub converged: bool,
    /// Optimiser iterations (residual evaluations of the accepted path, best start).
    pub iterations: usize,
    /// Model simulations in all (every start, the Jacobians, the covariance).
    pub simulations: usize,
    /// Warnings, each naming the parameters concerned.
    pub warnings: Vec<String>,
    /// Correlation matrix of the free parameters (rows and columns in the order of
    /// `estimates`; NaN where undetermined).
    pub correlation: Vec<Vec<f64>>,
    /// The noise levels used [m, rad, A].
    pub sigma: [f64; 3],
    /// The best prediction.
    pub prediction: Prediction,
    /// The best parameter set.
    pub params: Params,
    /// Starts tried.
    pub starts: usize,
    /// The run started floating at rest (the start is each parameter set's floating
    /// equilibrium; `start` then holds the best set's pose, derived, without errors).
    pub floating: bool,
    /// Each signal's RMS residual over its noise level `[depth, pitch, current]`: about 1 where
    /// the model explains the log.
    pub noise_ratio: [f64; 3],
    /// Half the sum of squared weighted residuals at the optimum.
    pub cost: f64,
}

/// Residuals above this many times the noise on a signal: the model does not explain the log.
pub const EXPLAINS_LIMIT: f64 = 10.0;

impl FitResult {
    /// Whether the fitted model explains the log: on every signal the residuals within
    /// [`EXPLAINS_LIMIT`] times its noise level.
    pub fn explains_log(&self) -> bool {
        self.noise_ratio.iter().all(|r| *r <= EXPLAINS_LIMIT)
    }

    /// The signals the model does not explain, with their ratio of residuals to noise, for a
    /// message.
    pub fn unexplained(&self) -> Vec<String> {
        let names = [("depth", "m"), ("pitch", "rad"), ("pump current", "A")];
        self.noise_ratio
            .iter()
            .zip(names)
            .zip(self.rmse.iter().zip(self.sigma))
            .filter(|((r, _), _)| **r > EXPLAINS_LIMIT)
            .map(|((r, (name, unit)), (rmse, sigma))| {
                format!("{name}: residuals {r:.0} times the noise (RMSE {rmse:.3e} {unit} against a noise of {sigma:.1e} {unit})")
            })
            .collect()
    }
}

/// Fit options.
#[derive(Debug, Clone, PartialEq)]
pub struct FitOptions {
    /// Noise levels to use instead of estimating them [m, rad, A].
    pub sigma: [Option<f64>; 3],
    /// Largest number of starts.
    pub max_starts: usize,
    /// The initial depth [m] and pitch [rad], fixed, instead of fitting them from the log's
    /// first samples.
    pub start: Option<(f64, f64)>,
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

impl Default for FitOptions {
    fn default() -> Self {
        Self {
            sigma: [None; 3],
            max_starts: 4,
            start: None,
            initial_fill: InitialFill::Held,
            floating: None,
            search_fills: true,
            fit_fills: None,
        }
    }
}

fn mean_before(s: &Series, until: f64) -> Option<f64> {
    let v: Vec<f64> =
        s.t.iter()
            .zip(&s.v)
            .take_while(|(t, _)| **t < until)
            .map(|(_, v)| *v)
            .collect();
    if v.is_empty() {
        s.v.first().copied()
    } else {
        Some(v.iter().sum::<f64>() / v.len() as f64)
    }
}

/// The logged start: at rest at the first depth and pitch — averaged over the samples before
/// the first input change (at most the first second), which the noise would otherwise shift.
pub fn logged_start(data: &LogData, params: &Params) -> Start {
    let first_change = data.inputs.get(1).map_or(f64::INFINITY, |c| c.0).min(1.0);
    let h = params.actuator.initial_fill;
    Start {
        depth: mean_before(&data.depth, first_change).unwrap_or(0.0),
        pitch: mean_before(&data.pitch, first_change),
        fill: [h, h],
    }
}

/// Whether the vehicle of `params` at the logged start is at the surface (a buoyant
/// component not fully under water): then at rest it can only be floating.
pub fn starts_at_surface(params: &Params, start: &Start) -> bool {
    Vehicle::from_params(params).is_ok_and(|v| {
        !v.body
            .immersion(start.depth, start.pitch.unwrap_or(0.0))
            .submerged
    })
}

/// What a partial fit needs: the whole problem's pieces.
struct Stage<'a> {
    params: &'a Params,
    free: &'a [Free],
    start: StartSpec,
    progress: &'a dyn Fn(usize),
}

impl Stage<'_> {
    /// The coordinates `part` of `free` fitted alone (the others held at `x0`) with noise
    /// levels `sigma` (an infinite one leaves its signal out): `x0` with them replaced where
    /// the fit ran and ended finite, and the simulations it took.
    fn fit_part(
        &self,
        data: &LogData,
        x0: &[f64],
        part: &[usize],
        sigma: [f64; 3],
    ) -> (Vec<f64>, usize) {
        let mut base = self.params.clone();
        let mut start = self.start;
        for (k, f) in self.free.iter().enumerate() {
            if part.contains(&k) {
                continue;
            }
            match &f.target {
                Target::Param(key) => {
                    if base.set(key, f.transform.to_p(x0[k])).is_err() {
                        return (x0.to_vec(), 0);
                    }
                }
                Target::StartDepth => start.logged.depth = f.transform.to_p(x0[k]),
                Target::StartPitch => start.logged.pitch = Some(f.transform.to_p(x0[k])),
                Target::StartFill(i) => {
                    let mut fill = match start.initial_fill {
                        InitialFill::Fixed(fill) => fill,
                        _ => [f64::NAN; 2],
                    };
                    fill[*i] = f.transform.to_p(x0[k]);
                    start.initial_fill = InitialFill::Fixed(fill);
                }
            }
        }
        let sub: Vec<Free> = part.iter().map(|&k| self.free[k].clone()).collect();
        let mut problem = Problem::new(base, &sub, data, start, sigma, self.progress);
        problem.set_params(&DVector::from_iterator(
            part.len(),
            part.iter().map(|&k| x0[k]),
        ));
        if problem.residuals().is_none() {
            return (x0.to_vec(), problem.simulations.get());
        }
        let (problem, report) = LevenbergMarquardt::new()
            .with_patience(60)
            .with_ftol(LM_TOLERANCE)
            .with_xtol(LM_TOLERANCE)
            .minimize(problem);
        let sims = problem.simulations.get();
        let mut x = x0.to_vec();
        if report.objective_function.is_finite() {
            for (&k, v) in part.iter().zip(problem.params().iter()) {
                x[k] = *v;
            }
        }
        (x, sims)
    }
}
/// The free coordinates: the keys asked for, then the start unless it is given.
fn coordinates(
    params: &Params,
    free_keys: &[String],
    start: &Start,
    fixed_start: bool,
    fills: Option<[f64; 2]>,
) -> Result<Vec<Free>, String> {
    let mut free = Vec::new();
    for key in free_keys {
        if free_keys.iter().filter(|k| *k == key).count() > 1 {
            return Err(format!("--free {key}: named twice"));
        }
        free.push(Free::param(params, key)?);
    }
    if free.is_empty() {
        return Err("--free: no parameter to fit".into());
    }
    if !fixed_start {
        free.push(Free {
            key: START_DEPTH.into(),
            target: Target::StartDepth,
            transform: Transform::Linear(0.01),
            initial: start.depth,
        });
        let pitch = start.pitch.unwrap_or(0.0);
        free.push(Free {
            key: START_PITCH.into(),
            target: Target::StartPitch,
            transform: Transform::Linear(0.01),
            initial: pitch,
        });
    }
    if let Some(fills) = fills {
        for (k, name) in START_FILL.iter().enumerate() {
            free.push(Free {
                key: (*name).into(),
                target: Target::StartFill(k),
                transform: Transform::Logit,
                initial: fills[k],
            });
        }
    }
    Ok(free)
}

/// Fit the free parameters of `params` to `data`.
pub fn fit(
    params: &Params,
    free_keys: &[String],
    data: &LogData,
    opts: &FitOptions,
    progress: &dyn Fn(usize),
) -> Result<FitResult, String> {
    let first = fit_once(params, free_keys, data, opts, progress)?;
    if first.explains_log()
        || !opts.search_fills
        || opts.fit_fills.is_some()
        || !matches!(opts.initial_fill, InitialFill::Params | InitialFill::Held)
        || free_keys.iter().any(|k| *k == Key::InitialFill.full_key())
    {
        return Ok(first);
    }
    // The fills at the start are the one thing a pool log cannot say: where the model does not
    // explain the log with the params' (or, at rest under water, the neutral ones), fit both
    // alongside, from those that give the logged start's pose with the first fit's parameters.
    let guess = start_fills_guess(&first, data);
    let second_opts = FitOptions {
        fit_fills: Some(guess),
        ..opts.clone()
    };
    match fit_once(params, free_keys, data, &second_opts, progress) {
        // Kept only where it explains the log: a misfit that the fills do not cure is not theirs.
        Ok(mut second) if second.explains_log() && second.cost < first.cost => {
            second.simulations += first.simulations;
            let value = |name: &str| {
                second
                    .start
                    .iter()
                    .find(|e| e.0 == name)
                    .map_or(f64::NAN, |e| e.1.value)
            };
            let (hf, ha) = (value(START_FILL[0]), value(START_FILL[1]));
            second.warnings.push(format!(
                "the fills at the start: the model did not explain the log with {}; fitted alongside: fore {hf:.4}, aft {ha:.4} (give them with --initial-fill HF,HA if they are known)",
                match opts.initial_fill {
                    InitialFill::Held if !first.floating => "the fills that hold it neutral there".to_string(),
                    _ => format!("the params' ({})", params.actuator.initial_fill),
                }
            ));
            Ok(second)
        }
        _ => Ok(first),
    }
}

/// The fills to start a search of the fills at the start from: with the first fit's parameters,
/// those whose floating pose is the logged one (a floating start), or that hold it neutral at
/// the logged pitch (at rest under water); the params' where neither can be found.
fn start_fills_guess(first: &FitResult, data: &LogData) -> [f64; 2] {
    let h = first.params.actuator.initial_fill;
    let Ok(v) = Vehicle::from_params(&first.params) else {
        return [h, h];
    };
    let logged = logged_start(data, &first.params);
    let pitch = logged.pitch.unwrap_or(0.0);
    let found = if first.floating {
        crate::problem::fills_for_pose(&v, logged.depth, pitch, [h, h])
    } else {
        crate::problem::held_fills(&v, pitch)
    };
    found.unwrap_or([h, h])
}

/// A reduced chi-square at or above this is a poor fit: the search goes on from other starts.
pub const POOR_FIT: f64 = 4.0;
/// The fit has converged when the Gauss-Newton step on the accurate Jacobian predicts a
/// decrease of the cost (half the weighted sum of squares) below this: the estimate lies
/// within about a tenth of a standard error of the minimum in every direction.
pub const POLISH_DECREASE: f64 = 0.01;
/// At most this many polishing steps.
pub const POLISH_STEPS: usize = 4;
/// The optimiser's patience from the params file's values (its evaluations: this times the
/// coordinates plus one), where the other starts get 60.
pub const FIRST_START_PATIENCE: usize = 8;

/// One run of the optimiser: where it ended.
struct Candidate {
    cost: f64,
    x: DVector<f64>,
    converged: bool,
    iterations: usize,
}

/// The start a staged fit gives: the motor and pump constants fitted to the pump current
/// first (they show in the current almost alone), before the first vent opening where it runs
/// long enough, then the rest (vent, trim, start) on every signal with the pump held there.
/// For a start far from the answer: a fit of all at once from the file's values can land in a
/// local minimum where a wrong pump is made up for by a wrong trim. Returns the coordinates and
/// the simulations it took.
fn staged_start(
    stage: &Stage<'_>,
    data: &LogData,
    x_file: &[f64],
    sigma: [f64; 3],
) -> (Vec<f64>, usize) {
    let free = stage.free;
    let pump: Vec<usize> = (0..free.len())
        .filter(|&k| free[k].channel() == Some(Channel::Pump))
        .collect();
    let rest: Vec<usize> = (0..free.len()).filter(|k| !pump.contains(k)).collect();
    let mut x0 = x_file.to_vec();
    let mut simulations = 0;
    // The whole log's current: its pump runs at several voltages and tank pressures (before the
    // first vent opening it runs mostly at one: one steady current for three constants, a
    // direction along which the motor resistance ran off to 1e9 ohm); the vent moves the
    // current only through the fills.
    let window = data;
    if !pump.is_empty()
        && data.current.len() >= 2 * pump.len()
        && unexcited_channel(&free[pump[0]], data).is_none()
    {
        let (x, sims) =
            stage.fit_part(window, &x0, &pump, [f64::INFINITY, f64::INFINITY, sigma[2]]);
        simulations += sims;
        x0 = x;
        if !rest.is_empty() {
            let (x, sims) = stage.fit_part(data, &x0, &rest, sigma);
            simulations += sims;
            x0 = x;
        }
    }
    (x0, simulations)
}

/// Where polishing ended: the coordinates, the cost, the accurate Jacobian there with its
/// error estimate, and whether the point is settled: the next Gauss-Newton step predicts a
/// decrease below [`POLISH_DECREASE`], or no part of it lowers the cost (the cost as the
/// simulations compute it is at a minimum, whatever its quadratic model says).
struct Polished {
    x: DVector<f64>,
    cost: f64,
    jx: nalgebra::DMatrix<f64>,
    jerr: nalgebra::DMatrix<f64>,
    settled: bool,
}

/// Gauss-Newton steps from `x` (cost `cost`) on the accurate Jacobian
/// ([`Problem::covariance_jacobian`]), each shortened until it lowers the cost, until the
/// decrease the next predicts is below [`POLISH_DECREASE`] (or [`POLISH_STEPS`]). Directions
/// the log does not see (singular values of the weighted Jacobian below 1e-9 of the largest)
/// are not moved along. None if the model cannot be simulated around `x`.
fn polish(problem: &Problem<'_>, mut x: DVector<f64>, mut cost: f64) -> Option<Polished> {
    let mut steps = 0;
    loop {
        let (jx, jerr) = problem.covariance_jacobian(&x)?;
        let r = problem.residuals_at(&x)?;
        let g = jx.transpose() * &r;
        let svd = jx.clone().svd(true, true);
        let smax = svd.singular_values.max();
        let delta = svd.solve(&(-&r), 1e-9 * smax.max(f64::MIN_POSITIVE)).ok()?;
        // The quadratic model's decrease along the full step: −(gᵀδ + ½ δᵀJᵀJδ).
        let jd = &jx * &delta;
        let predicted_decrease = -(g.dot(&delta) + 0.5 * jd.norm_squared());
        if !predicted_decrease.is_finite() {
            return None;
        }
        if predicted_decrease <= POLISH_DECREASE || steps >= POLISH_STEPS {
            return Some(Polished {
                x,
                cost,
                jx,
                jerr,
                settled: predicted_decrease <= POLISH_DECREASE,
            });
        }
        steps += 1;
        let mut moved = false;
        for alpha in [1.0, 0.5, 0.25, 0.125, 0.0625] {
            let xt = &x + &delta * alpha;
            if let Some(rt) = problem.residuals_at(&xt) {
                let ct = 0.5 * rt.norm_squared();
                if ct < cost {
                    x = xt;
                    cost = ct;
                    moved = true;
                    break;
                }
            }
        }
        if !moved {
            // No part of the step lowers the cost: its quadratic model is off at this scale
            // (a dive's timing hangs on the last drop of water; the simulations' tolerance),
            // and the point is a minimum of the cost as computed.
            return Some(Polished {
                x,
                cost,
                jx,
                jerr,
                settled: true,
            });
        }
    }
}

/// One fit of `free_keys` (see [`fit`]).
fn fit_once(
    params: &Params,
    free_keys: &[String],
    data: &LogData,
    opts: &FitOptions,
    progress: &dyn Fn(usize),
) -> Result<FitResult, String> {
    let estimated = [
        noise_sigma(&data.depth),
        noise_sigma(&data.pitch),
        noise_sigma(&data.current),
    ];
    let mut sigma = [0.0; 3];
    for k in 0..3 {
        sigma[k] = opts.sigma[k].unwrap_or(estimated[k]).max(SIGMA_FLOOR[k]);
    }
    let mut start = logged_start(data, params);
    if let Some((z, th)) = opts.start {
        start.depth = z;
        start.pitch = Some(th);
    }
    let floating = opts
        .floating
        .unwrap_or_else(|| opts.start.is_none() && starts_at_surface(params, &start));
    if floating && opts.initial_fill == InitialFill::Neutral {
        return Err("--initial-fill neutral: the log starts floating at the surface, which a vehicle at its neutral fills (W = B) cannot do; give the fills (H or HF,HA), use the params' (`params`), or free actuator.initial_fill".into());
    }
    let free = coordinates(
        params,
        free_keys,
        &start,
        opts.start.is_some() || floating,
        opts.fit_fills,
    )?;
    let spec = StartSpec {
        logged: start,
        initial_fill: opts.initial_fill,
        floating,
    };
    let stage = Stage {
        params,
        free: &free,
        start: spec,
        progress,
    };
    let lm = LevenbergMarquardt::new()
        .with_patience(60)
        .with_ftol(LM_TOLERANCE)
        .with_xtol(LM_TOLERANCE);
    let mut best: Option<Candidate> = None;
    let mut simulations = 0;
    let mut starts = 0;
    let m = data.depth.len() + data.pitch.len() + data.current.len();
    let reduced = |cost: f64| 2.0 * cost / (m.saturating_sub(free.len()).max(1)) as f64;
    let new_problem = || Problem::new(params.clone(), &free, data, spec, sigma, progress);
    // One run of the optimiser from `x_start`, kept if it is the best so far; the reduced
    // chi-square of the best.
    let run_from = |x_start: DVector<f64>,
                    lm: &LevenbergMarquardt<f64>,
                    best: &mut Option<Candidate>,
                    simulations: &mut usize,
                    starts: &mut usize|
     -> f64 {
        *starts += 1;
        let mut problem = new_problem();
        problem.set_params(&x_start);
        if problem.residuals().is_some() {
            let (problem, report) = lm.minimize(problem);
            *simulations += problem.simulations.get();
            let cost = report.objective_function;
            if cost.is_finite() && best.as_ref().is_none_or(|b| cost < b.cost) {
                *best = Some(Candidate {
                    cost,
                    x: problem.params(),
                    converged: report.termination.was_successful(),
                    iterations: report.number_of_evaluations,
                });
            }
        } else {
            *simulations += problem.simulations.get();
        }
        best.as_ref().map_or(f64::INFINITY, |b| reduced(b.cost))
    };
    // First from the params file's values (with the logged start): a fit that starts at the
    // answer must end there. Then, while the fit stays poor (a reduced chi-square far above
    // 1: a local minimum, or a model that does not fit), from a staged start and from points
    // spread about it.
    let x_file: Vec<f64> = free.iter().map(|f| f.transform.to_x(f.initial)).collect();
    // A start at the answer converges in a few iterations; one far from it wanders for
    // hundreds of simulations before the staged start would have found the way: a short leash.
    let short = LevenbergMarquardt::new()
        .with_patience(FIRST_START_PATIENCE)
        .with_ftol(LM_TOLERANCE)
        .with_xtol(LM_TOLERANCE);
    let mut quality = run_from(
        DVector::from_column_slice(&x_file),
        &short,
        &mut best,
        &mut simulations,
        &mut starts,
    );
    if quality < POOR_FIT
        && let Some(b) = best.as_ref().filter(|b| !b.converged)
    {
        // Near the answer but out of patience: on from there with the full leash.
        let x = b.x.clone();
        quality = run_from(x, &lm, &mut best, &mut simulations, &mut starts);
    }
    let max_starts = opts.max_starts.max(1);
    if quality >= POOR_FIT && starts < max_starts {
        let (x0, sims) = staged_start(&stage, data, &x_file, sigma);
        simulations += sims;
        let spreads = [0.0, 0.3, -0.3, 0.6];
        for spread in spreads.iter().take(max_starts - starts) {
            let x_start = DVector::from_iterator(
                free.len(),
                free.iter().zip(&x0).enumerate().map(|(k, (f, x))| {
                    if !matches!(f.target, Target::Param(_)) {
                        return *x;
                    }
                    // Alternate the sign per parameter so starts spread in every direction.
                    let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
                    x + sign * spread * x.abs().max(1.0) * 0.5
                }),
            );
            quality = run_from(x_start, &lm, &mut best, &mut simulations, &mut starts);
            if quality < POOR_FIT {
                break;
            }
        }
    }
    let Candidate {
        cost,
        x,
        converged: lm_converged,
        iterations,
    } = best.ok_or("the model could not be simulated at any start (parameters out of range?)")?;
    // The optimiser's own Jacobian is a secant over a step far wider than the standard errors
    // of a nearly neutral trim, and it can stop short of the minimum there: from its result,
    // Gauss-Newton steps on the accurate Jacobian (the covariance's) until the decrease they
    // predict is below a hundredth (within a tenth of a standard error of the minimum in
    // every direction). Only then has the fit converged.
    let problem = new_problem();
    let polished =
        polish(&problem, x, cost).ok_or("the model could not be simulated around the optimum")?;
    let Polished {
        x,
        cost,
        jx,
        jerr,
        settled,
    } = polished;
    let converged = lm_converged && settled;
    simulations += problem.simulations.get();
    let best_params = problem
        .params_at(&x)
        .ok_or("the optimum is not a valid parameter set")?;
    let mut start_estimates_floating = Vec::new();
    let best_start = problem
        .start_at(&x, &best_params)
        .ok_or("the optimum has no floating equilibrium at its fills")?;
    let prediction = predict(&best_params, data, best_start)?;
    if floating {
        let logged = logged_start(data, params);
        for (key, value, initial) in [
            (START_DEPTH, best_start.depth, logged.depth),
            (
                START_PITCH,
                best_start.pitch.unwrap_or(0.0),
                logged.pitch.unwrap_or(0.0),
            ),
        ] {
            start_estimates_floating.push((
                key.to_string(),
                Estimate {
                    value,
                    initial,
                    std_error: None,
                    ci95: None,
                },
            ));
        }
    }
    simulations += 1;
    let n = free.len();
    let s2 = 2.0 * cost / m.saturating_sub(n).max(1) as f64;
    let unexcited: Vec<Option<String>> = free.iter().map(|f| unexcited_channel(f, data)).collect();
    let u = uncertainty(&free, &x, &jx, &jerr, s2, &unexcited);
    let mut warnings = u.warnings;
    let n_param = free
        .iter()
        .filter(|f| matches!(f.target, Target::Param(_)))
        .count();
    let mut estimates = Vec::new();
    let mut start_estimates = std::mem::take(&mut start_estimates_floating);
    for (k, f) in free.iter().enumerate() {
        let value = f.transform.to_p(x[k]);
        let (std_error, ci95) = match u.std_error[k] {
            Some(se) => (Some(se), Some([value - 1.96 * se, value + 1.96 * se])),
            None => (None, None),
        };
        if let Some(spec) = key_spec(&f.key) {
            let (lo, hi) = spec.rule.bounds();
            let near = |b: f64| (value - b).abs() <= 1e-6 * value.abs().max(b.abs()).max(1e-12);
            if lo.is_some_and(near) || hi.is_some_and(near) {
                warnings.push(format!(
                    "{}: at a bound of its physical range ({value})",
                    f.key
                ));
            }
        }
        let e = Estimate {
            value,
            initial: f.initial,
            std_error,
            ci95,
        };
        if matches!(f.target, Target::Param(_)) {
            estimates.push((f.key.clone(), e))
        } else {
            start_estimates.push((f.key.clone(), e))
        }
    }
    if !converged {
        warnings.push("the optimiser did not report convergence".into());
    }
    warnings.extend(data.notes.iter().cloned());
    if data.truncated {
        warnings
            .push("the log was cut short (a killed recording?): fitted on what it holds".into());
    }
    let reduced = 2.0 * cost / m.saturating_sub(n).max(1) as f64;
    if reduced > 4.0 {
        warnings.push(format!(
            "the residuals are {:.1} times the noise (reduced chi-square {reduced:.1}): the model does not explain the log well; the intervals assume it does",
            reduced.sqrt()
        ));
    }
    let correlation = (0..n_param)
        .map(|a| (0..n_param).map(|b| u.correlation[(a, b)]).collect())
        .collect();
    let noise_ratio = [
        rms(&prediction.depth, &data.depth.v) / sigma[0],
        rms(&prediction.pitch, &data.pitch.v) / sigma[1],
        rms(&prediction.current, &data.current.v) / sigma[2],
    ];
    let rmse = [
        rms(&prediction.depth, &data.depth.v),
        rms(&prediction.pitch, &data.pitch.v),
        rms(&prediction.current, &data.current.v),
    ];
    Ok(FitResult {
        estimates,
        start: start_estimates,
        rmse,
        converged,
        iterations,
        simulations,
        warnings,
        correlation,
        sigma,
        prediction,
        params: best_params,
        starts,
        floating,
        noise_ratio,
        cost,
    })
}

fn rms(a: &[f64], b: &[f64]) -> f64 {
    if a.is_empty() {
        return 0.0;
    }
    (a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / a.len() as f64).sqrt()
}
