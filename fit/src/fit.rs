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
    /// not given), fit `actuator.initial_fill` alongside and keep that if it does better.
    pub search_fills: bool,
}

impl Default for FitOptions {
    fn default() -> Self {
        Self {
            sigma: [None; 3],
            max_starts: 4,
            start: None,
            initial_fill: InitialFill::Params,
            floating: None,
            search_fills: true,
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
    let fill_key_text = Key::InitialFill.full_key();
    let fill_key = fill_key_text.as_str();
    if first.explains_log()
        || !opts.search_fills
        || opts.initial_fill != InitialFill::Params
        || free_keys.iter().any(|k| k == fill_key)
    {
        return Ok(first);
    }
    // The fills at the start are the one thing a pool log cannot say: where the model does not
    // explain the log with the params' fill, fit it alongside.
    let mut keys = free_keys.to_vec();
    keys.push(fill_key.to_string());
    match fit_once(params, &keys, data, opts, progress) {
        // Kept only where it explains the log: a misfit that the fills do not cure is not theirs.
        Ok(mut second) if second.explains_log() && second.cost < first.cost => {
            second.simulations += first.simulations;
            let h = second
                .estimates
                .iter()
                .find(|e| e.0 == fill_key)
                .map_or(f64::NAN, |e| e.1.value);
            second.warnings.push(format!(
                "{fill_key}: the model did not explain the log with the params' fills at the start ({}); fitted alongside: {h:.4} (give the fills with --initial-fill if they are known)",
                params.actuator.initial_fill
            ));
            Ok(second)
        }
        _ => Ok(first),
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
    let free = coordinates(params, free_keys, &start, opts.start.is_some() || floating)?;
    let spec = StartSpec {
        logged: start,
        initial_fill: opts.initial_fill,
        floating,
    };
    let lm = LevenbergMarquardt::new()
        .with_patience(60)
        .with_ftol(LM_TOLERANCE)
        .with_xtol(LM_TOLERANCE);
    let mut best: Option<(f64, DVector<f64>, bool, usize)> = None;
    let mut simulations = 0;
    let mut starts = 0;
    let mut x0: Vec<f64> = free.iter().map(|f| f.transform.to_x(f.initial)).collect();
    let m = data.depth.len() + data.pitch.len() + data.current.len();
    // The pump's current first: the motor and pump show in the current almost alone (the
    // depth moves the ambient a little), so those parameters fitted to the current by
    // themselves start the whole fit near them; a fit from the file's values can otherwise
    // land in a local minimum where a wrong pump is made up for by a wrong trim.
    // Then the rest (vent, trim, start) on every signal with the pump held there, and only
    // then everything together.
    let pump: Vec<usize> = (0..free.len())
        .filter(|&k| free[k].channel() == Some(Channel::Pump))
        .collect();
    let rest: Vec<usize> = (0..free.len()).filter(|k| !pump.contains(k)).collect();
    let stage = Stage {
        params,
        free: &free,
        start: spec,
        progress,
    };
    // The current before the first vent opening depends on the motor, the pump and the fills
    // alone (not on the vent or the trim): fit the pump there where it runs long enough.
    let early = data.until(data.first_vent_opening());
    let window = if early.current.len() >= 20 * pump.len().max(1)
        && early
            .inputs
            .iter()
            .any(|(_, u)| u.voltage.iter().any(|v| *v > 0.0))
    {
        &early
    } else {
        data
    };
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
    // Start from the params file; restart from spread points while the fit stays poor (a
    // reduced chi-square far above 1: a local minimum, or a model that does not fit).
    let spreads = [0.0, 0.3, -0.3, 0.6];
    let new_problem = || Problem::new(params.clone(), &free, data, spec, sigma, progress);
    for (s, spread) in spreads.iter().enumerate().take(opts.max_starts.max(1)) {
        let mut problem = new_problem();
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
        problem.set_params(&x_start);
        if problem.residuals().is_none() {
            simulations += problem.simulations.get();
            continue;
        }
        let (problem, report) = lm.minimize(problem);
        starts = s + 1;
        simulations += problem.simulations.get();
        let cost = report.objective_function;
        if cost.is_finite() && best.as_ref().is_none_or(|b| cost < b.0) {
            best = Some((
                cost,
                problem.params(),
                report.termination.was_successful(),
                report.number_of_evaluations,
            ));
        }
        let reduced = 2.0 * cost / (m.saturating_sub(free.len()).max(1)) as f64;
        if reduced < 4.0 {
            break;
        }
    }
    let (cost, x, converged, iterations) =
        best.ok_or("the model could not be simulated at any start (parameters out of range?)")?;
    // Uncertainty at the optimum.
    let problem = new_problem();
    // With the Jacobian's own error (the simulations' tolerance over the step, and
    // truncation), which tells a direction the log truly does not see from one it sees weakly.
    let (jx, jerr) = problem
        .covariance_jacobian(&x)
        .ok_or("the model could not be simulated around the optimum")?;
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
