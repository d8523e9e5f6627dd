//! Weighted nonlinear least squares: the model of a parameter set driven by a log's inputs,
//! compared with its depth, pitch and pump current; Levenberg–Marquardt (the
//! `levenberg-marquardt` crate) on transformed parameters that keep each inside its physical
//! range; uncertainty from the Jacobian at the optimum.

use crate::log::{LogData, Series, noise_sigma};
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{DMatrix, DVector, Dyn, Owned};
use rayon::prelude::*;
use std::cell::{Cell, RefCell};
use vbs_model::maneuver::{CURRENT0, STATES, Start, Stepper, THETA, Vehicle, Z};
use vbs_model::ode::Options;
use vbs_model::params::{Params, Rule, key_spec};
use vbs_model::sim::Ended;

/// Noise floors (a noise-free log still gets finite weights) [m, rad, A].
pub const SIGMA_FLOOR: [f64; 3] = [1e-4, 1e-4, 1e-3];
/// Relative tolerance of the simulations inside the fit.
pub const FIT_RTOL: f64 = 1e-8;
/// Relative step of the optimiser's central-difference Jacobian: √[`FIT_RTOL`], where a
/// forward difference would balance truncation and the simulations' tolerance; central, its
/// truncation is second order and far below (a forward difference's, first order, stalled the
/// final joint stage on noise-free logs for hundreds of iterations; a central difference at
/// [`CENTRAL_STEP`] stops short of the minimum in the narrow valley of a nearly neutral trim).
pub const ITERATION_STEP: f64 = 1e-4;
/// Relative step of the central-difference Jacobian to start from (≈ ∛[`FIT_RTOL`]).
pub const CENTRAL_STEP: f64 = 2e-3;
/// Relative tolerance of the optimiser's stop on the cost and on the step (its default,
/// 30 ε, polishes the last digits through the simulations' round-off for hundreds of
/// evaluations; 1e-10 is far below any standard error and any change of the cost a
/// statistic sees).
pub const LM_TOLERANCE: f64 = 1e-10;
/// Correlation above which two parameters are reported as not separable.
pub const CORRELATION_LIMIT: f64 = 0.99;

/// How a free parameter is mapped to the unbounded coordinate the optimiser moves.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Transform {
    /// `x = ln p` (positive parameters).
    Log,
    /// `x = ln(p / (1 − p))` (fractions and efficiencies).
    Logit,
    /// `x = p / scale` (positions).
    Linear(f64),
}

impl Transform {
    fn of(key: &str) -> Result<Self, String> {
        if let Some(rest) = key.strip_prefix("vehicle.") {
            return Ok(match rest.rsplit('.').next() {
                Some("mass") | Some("buoyancy") => Transform::Log,
                _ => Transform::Linear(0.1),
            });
        }
        let spec = key_spec(key)
            .ok_or_else(|| format!("--free {key}: not a parameter (see `vbs params`)"))?;
        Ok(match spec.rule {
            Rule::Positive | Rule::NonNegative | Rule::AtLeastOne => Transform::Log,
            Rule::UnitInterval | Rule::Efficiency => Transform::Logit,
            Rule::Finite => Transform::Linear(1.0),
        })
    }
    fn to_x(self, p: f64) -> f64 {
        match self {
            Transform::Log => p.max(1e-300).ln(),
            Transform::Logit => {
                let q = p.clamp(1e-12, 1.0 - 1e-12);
                (q / (1.0 - q)).ln()
            }
            Transform::Linear(s) => p / s,
        }
    }
    fn to_p(self, x: f64) -> f64 {
        match self {
            Transform::Log => x.exp(),
            Transform::Logit => 1.0 / (1.0 + (-x).exp()),
            Transform::Linear(s) => x * s,
        }
    }
    /// dp/dx at x.
    fn slope(self, x: f64) -> f64 {
        match self {
            Transform::Log => x.exp(),
            Transform::Logit => {
                let p = self.to_p(x);
                p * (1.0 - p)
            }
            Transform::Linear(s) => s,
        }
    }
}

/// What a coordinate of the fit moves.
#[derive(Debug, Clone, PartialEq)]
pub enum Target {
    /// A key of the params file (`actuator.nozzle_efficiency`, `vehicle.enclosure.x`).
    Param(String),
    /// The depth [m] the run starts at (a nuisance parameter: the logged first depth is noisy).
    StartDepth,
    /// The pitch [rad] the run starts at (likewise).
    StartPitch,
}

/// Names of the start coordinates, as the output reports them.
pub const START_DEPTH: &str = "start.depth_m";
/// See [`START_DEPTH`].
pub const START_PITCH: &str = "start.pitch_rad";

/// A free coordinate of the fit.
#[derive(Debug, Clone, PartialEq)]
pub struct Free {
    /// Its name: the params key, or [`START_DEPTH`] / [`START_PITCH`].
    pub key: String,
    /// What it moves.
    pub target: Target,
    /// Its transform.
    pub transform: Transform,
    /// Its initial value (the params file's, or the logged start).
    pub initial: f64,
}

/// The model's predictions at the log's sample times.
#[derive(Debug, Clone, PartialEq)]
pub struct Prediction {
    /// Depth [m] at the depth samples.
    pub depth: Vec<f64>,
    /// Pitch [rad] at the attitude samples.
    pub pitch: Vec<f64>,
    /// Pump current [A] at the pump samples.
    pub current: Vec<f64>,
}

/// Simulate `params` through the log's inputs, sampled where the log was: the integrator
/// stops exactly at each input change (never steps past one and goes back) and reads every
/// sample off the dense output of the step that covers it, so the samples cost no steps and
/// do not shorten any.
pub fn predict(params: &Params, data: &LogData, start: Start) -> Result<Prediction, String> {
    let vehicle = Vehicle::from_params(params).map_err(|e| e.to_string())?;
    let first = data.inputs.first().map(|c| c.1).unwrap_or_default();
    let mut s = Stepper::new(vehicle, start, first, Options::with_rtol(FIT_RTOL))
        .map_err(|e| e.to_string())?;
    // Every sample, in time order (signal by signal at one instant).
    let mut samples: Vec<(f64, u8, usize)> =
        Vec::with_capacity(data.depth.len() + data.pitch.len() + data.current.len());
    for (kind, series) in [(1u8, &data.depth), (2, &data.pitch), (3, &data.current)] {
        samples.extend(series.t.iter().enumerate().map(|(i, t)| (*t, kind, i)));
    }
    samples.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let mut p = Prediction {
        depth: vec![0.0; data.depth.len()],
        pitch: vec![0.0; data.pitch.len()],
        current: vec![0.0; data.current.len()],
    };
    let record = |p: &mut Prediction, kind: u8, i: usize, y: &vbs_model::ode::Vector<STATES>| {
        match kind {
            // The depth sensor at the CB reads the atmosphere above the surface.
            1 => p.depth[i] = y[Z].max(0.0),
            2 => p.pitch[i] = y[THETA],
            _ => p.current[i] = y[CURRENT0] + y[CURRENT0 + 3],
        }
    };
    let Some(&(t_last, _, _)) = samples.last() else {
        return Ok(p);
    };
    let mut next = 0;
    // Segments between input changes; a change comes before a sample at its instant.
    let changes = data.inputs.iter().skip(1).map(|c| (c.0, Some(c.1)));
    for (t_change, inputs) in changes.chain(std::iter::once((f64::INFINITY, None))) {
        // Samples at or before where the integrator stands (the start, a change's instant).
        while next < samples.len() && samples[next].0 <= s.horizon() && samples[next].0 < t_change {
            let (t, kind, i) = samples[next];
            record(&mut p, kind, i, &s.state_at(t));
            next += 1;
        }
        if next == samples.len() {
            break;
        }
        let until = t_change.min(t_last);
        if until > s.horizon() {
            let ended = s
                .advance(until, |integ, _| {
                    while next < samples.len()
                        && samples[next].0 <= integ.t()
                        && samples[next].0 < t_change
                    {
                        let (t, kind, i) = samples[next];
                        record(&mut p, kind, i, &integ.interpolate(t));
                        next += 1;
                    }
                })
                .map_err(|e| e.to_string())?;
            if ended == Ended::Stopped {
                break;
            }
        }
        if let Some(inputs) = inputs {
            s.set_inputs(s.horizon().max(t_change), inputs);
        }
    }
    // Anything left (a run stopped early) reads the last state.
    for &(t, kind, i) in &samples[next..] {
        record(&mut p, kind, i, &s.state_at(t));
    }
    Ok(p)
}

/// How the logged run starts.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StartSpec {
    /// At rest at the logged depth and pitch (the start coordinates, when free, move them).
    pub logged: Start,
    /// The tanks' fills.
    pub initial_fill: InitialFill,
    /// Floating at rest instead: the floating equilibrium of each parameter set's fills.
    pub floating: bool,
}

/// The problem as the optimiser sees it.
pub struct Problem<'a> {
    base: Params,
    free: &'a [Free],
    data: &'a LogData,
    start: StartSpec,
    sigma: [f64; 3],
    x: DVector<f64>,
    /// Residuals at `x` (cached: the optimiser asks for them and then the Jacobian).
    r: RefCell<Option<Option<DVector<f64>>>>,
    /// Model simulations run.
    pub simulations: Cell<usize>,
    progress: &'a dyn Fn(usize),
}

impl<'a> Problem<'a> {
    /// Set up at the free parameters' initial values.
    pub fn new(
        base: Params,
        free: &'a [Free],
        data: &'a LogData,
        start: StartSpec,
        sigma: [f64; 3],
        progress: &'a dyn Fn(usize),
    ) -> Self {
        let x =
            DVector::from_iterator(free.len(), free.iter().map(|f| f.transform.to_x(f.initial)));
        Self {
            base,
            free,
            data,
            start,
            sigma,
            x,
            r: RefCell::new(None),
            simulations: Cell::new(0),
            progress,
        }
    }

    /// The parameter set at coordinates `x` (None if it is not a valid set).
    pub fn params_at(&self, x: &DVector<f64>) -> Option<Params> {
        let mut p = self.base.clone();
        for (f, xi) in self.free.iter().zip(x.iter()) {
            let Target::Param(key) = &f.target else {
                continue;
            };
            let v = f.transform.to_p(*xi);
            if !v.is_finite() {
                return None;
            }
            p.set(key, v).ok()?;
        }
        p.validate().ok()?;
        Some(p)
    }

    /// The start at coordinates `x` and their parameter set (the fills follow
    /// `actuator.initial_fill` or the option; a floating start is the floating equilibrium of
    /// those fills, None where the set is heavy at them).
    pub fn start_at(&self, x: &DVector<f64>, p: &Params) -> Option<Start> {
        let h = p.actuator.initial_fill;
        let fill = match self.start.initial_fill {
            InitialFill::Params => [h, h],
            InitialFill::Fixed(f) => f,
            InitialFill::Neutral => match Vehicle::from_params(p) {
                Ok(v) => {
                    let n = v.body.neutral_water_volume() / (2.0 * v.act.tank_volume);
                    [n, n]
                }
                Err(_) => [h, h],
            },
        };
        if self.start.floating {
            return Vehicle::from_params(p).ok()?.floating_start(fill).ok();
        }
        let mut start = Start {
            fill,
            ..self.start.logged
        };
        for (f, xi) in self.free.iter().zip(x.iter()) {
            match f.target {
                Target::StartDepth => start.depth = f.transform.to_p(*xi),
                Target::StartPitch => start.pitch = Some(f.transform.to_p(*xi)),
                Target::Param(_) => {}
            }
        }
        Some(start)
    }

    /// Weighted residuals at `x`.
    pub fn residuals_at(&self, x: &DVector<f64>) -> Option<DVector<f64>> {
        let p = self.params_at(x)?;
        let n = self.simulations.get() + 1;
        self.simulations.set(n);
        (self.progress)(n);
        let pred = predict(&p, self.data, self.start_at(x, &p)?).ok()?;
        Some(weighted(&pred, self.data, self.sigma))
    }

    /// Jacobian of the residuals in x by central differences (for the optimiser's
    /// iterations), steps [`ITERATION_STEP`] relative to x (at least absolute), the columns'
    /// simulations in parallel ([`Problem::residuals_many`]). Twice the simulations of forward
    /// differences a Jacobian, in 1.5 times their time on two cores for three parameters; and
    /// far fewer iterations: 24 → 5 for the 3-parameter fit of the bench, 261 → 4 for the
    /// noise-free 6-parameter one (`r0` is not needed).
    pub fn jacobian_at(&self, x: &DVector<f64>, r0: &DVector<f64>) -> Option<DMatrix<f64>> {
        let columns: Vec<(usize, f64)> = (0..x.len())
            .map(|k| (k, ITERATION_STEP * x[k].abs().max(1.0)))
            .collect();
        let mut j = DMatrix::zeros(r0.len(), x.len());
        for (k, col) in self.central(x, &columns).into_iter().enumerate() {
            j.set_column(k, &col?);
        }
        Some(j)
    }

    /// Weighted residuals at each of `points`, the simulations in parallel (rayon): the
    /// parameter sets and starts are built here (a floating start solves for its pose), the
    /// simulations counted and reported in order, then simulated on every core.
    pub fn residuals_many(&self, points: &[DVector<f64>]) -> Vec<Option<DVector<f64>>> {
        let runs: Vec<Option<(Params, Start)>> = points
            .iter()
            .map(|x| {
                let p = self.params_at(x)?;
                let n = self.simulations.get() + 1;
                self.simulations.set(n);
                (self.progress)(n);
                let start = self.start_at(x, &p)?;
                Some((p, start))
            })
            .collect();
        let (data, sigma) = (self.data, self.sigma);
        runs.par_iter()
            .map(|run| {
                let (p, start) = run.as_ref()?;
                let pred = predict(p, data, *start).ok()?;
                Some(weighted(&pred, data, sigma))
            })
            .collect()
    }
}

impl Problem<'_> {
    /// Central-difference columns: for each `(k, h)`, `(r(x + h e_k) − r(x − h e_k)) / 2h`,
    /// all the simulations in parallel. Where one side cannot be simulated (a set a step off
    /// that is heavy at a floating start's fills), the one-sided difference of the side that can.
    fn central(&self, x: &DVector<f64>, columns: &[(usize, f64)]) -> Vec<Option<DVector<f64>>> {
        let mut points = Vec::with_capacity(2 * columns.len());
        for &(k, h) in columns {
            for sign in [1.0, -1.0] {
                let mut xp = x.clone();
                xp[k] += sign * h;
                points.push(xp);
            }
        }
        let rs = self.residuals_many(&points);
        let mut at_x: Option<Option<DVector<f64>>> = None;
        let mut centre = || at_x.get_or_insert_with(|| self.residuals_at(x)).clone();
        columns
            .iter()
            .zip(rs.chunks(2))
            .map(|(&(_, h), pair)| match pair {
                [Some(rp), Some(rm)] => Some((rp - rm) / (2.0 * h)),
                [Some(rp), None] => Some((rp - centre()?) / h),
                [None, Some(rm)] => Some((centre()? - rm) / h),
                _ => None,
            })
            .collect()
    }

    /// The Jacobian at the optimum for the covariance, by central differences with a step
    /// chosen per column, and an estimate of each column's error. A step of
    /// [`CENTRAL_STEP`] is compared with one twice as long; while the two disagree by more
    /// than 1e-4 (truncation, as where the buoyancy moves a nearly neutral vehicle) the step
    /// is quartered, as long as that brings successive columns closer (below that the
    /// simulations' tolerance takes over). The columns are refined together, their
    /// simulations in parallel.
    pub fn covariance_jacobian(&self, x: &DVector<f64>) -> Option<(DMatrix<f64>, DMatrix<f64>)> {
        let m = self.data.depth.len() + self.data.pitch.len() + self.data.current.len();
        let n = x.len();
        let mut h: Vec<f64> = x
            .iter()
            .map(|xk| CENTRAL_STEP * xk.abs().max(1.0))
            .collect();
        let first: Vec<(usize, f64)> = (0..n).flat_map(|k| [(k, h[k]), (k, 2.0 * h[k])]).collect();
        let mut cols = Vec::with_capacity(n);
        let mut errs = Vec::with_capacity(n);
        let mut r = self.central(x, &first).into_iter();
        for _ in 0..n {
            let (col, wide) = (r.next()??, r.next()??);
            errs.push((&col - wide) / 3.0);
            cols.push(col);
        }
        // Columns still being refined.
        let mut open: Vec<usize> = (0..n)
            .filter(|&k| errs[k].norm() > 1e-4 * cols[k].norm())
            .collect();
        for _ in 0..5 {
            if open.is_empty() {
                break;
            }
            let finer: Vec<(usize, f64)> = open.iter().map(|&k| (k, h[k] / 4.0)).collect();
            let results = self.central(x, &finer);
            let mut still = Vec::new();
            for (&k, finer) in open.iter().zip(results) {
                let finer = finer?;
                let d = (&finer - &cols[k]) / 3.0;
                if d.norm() >= errs[k].norm() {
                    continue;
                }
                h[k] /= 4.0;
                cols[k] = finer;
                errs[k] = d;
                if errs[k].norm() > 1e-4 * cols[k].norm() {
                    still.push(k);
                }
            }
            open = still;
        }
        let mut j = DMatrix::zeros(m, n);
        let mut e = DMatrix::zeros(m, n);
        for k in 0..n {
            j.set_column(k, &cols[k]);
            e.set_column(k, &errs[k]);
        }
        Some((j, e))
    }
}

/// `(prediction − measurement)/σ` for the three signals, stacked.
pub fn weighted(pred: &Prediction, data: &LogData, sigma: [f64; 3]) -> DVector<f64> {
    let m = pred.depth.len() + pred.pitch.len() + pred.current.len();
    let mut r = DVector::zeros(m);
    let mut k = 0;
    for (p, s, sg) in [
        (&pred.depth, &data.depth, sigma[0]),
        (&pred.pitch, &data.pitch, sigma[1]),
        (&pred.current, &data.current, sigma[2]),
    ] {
        for (a, b) in p.iter().zip(&s.v) {
            r[k] = (a - b) / sg;
            k += 1;
        }
    }
    r
}

impl LeastSquaresProblem<f64, Dyn, Dyn> for Problem<'_> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, x: &DVector<f64>) {
        self.x.copy_from(x);
        self.r.replace(None);
    }
    fn params(&self) -> DVector<f64> {
        self.x.clone()
    }
    fn residuals(&self) -> Option<DVector<f64>> {
        if let Some(r) = self.r.borrow().as_ref() {
            return r.clone();
        }
        let r = self.residuals_at(&self.x);
        self.r.replace(Some(r.clone()));
        r
    }
    fn jacobian(&self) -> Option<DMatrix<f64>> {
        let r0 = self.residuals()?;
        self.jacobian_at(&self.x, &r0)
    }
}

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

/// The tanks' fills at the start of the logged run (a log does not carry them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum InitialFill {
    /// Both at the params' `actuator.initial_fill` (freed with it, if it is free).
    Params,
    /// Both at the neutral fill of each parameter set tried (W = B: a log that starts at rest,
    /// as `vbs-bridge sim-vehicle` does by default).
    Neutral,
    /// Fore and aft as given.
    Fixed([f64; 2]),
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

/// Relative singular value (of the column-scaled Jacobian) below which a direction of the
/// parameters is a candidate for "undetermined" (a pair correlated at 0.99 gives ~0.07, at
/// 0.999999 ~7e-4): it is
/// undetermined when the Jacobian's sensitivity along it is within [`ERROR_MARGIN`] times the
/// Jacobian's own numerical error along it (a product of parameters the equations only see
/// together leaves nothing but that error).
pub const RANK_TOLERANCE: f64 = 1e-3;
/// See [`RANK_TOLERANCE`].
pub const ERROR_MARGIN: f64 = 3.0;
/// Relative singular value below which a direction is undetermined in any case.
pub const RANK_FLOOR: f64 = 1e-8;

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
        let initial = params.get(key).map_err(|e| format!("--free {key}: {e}"))?;
        free.push(Free {
            key: key.clone(),
            target: Target::Param(key.clone()),
            transform: Transform::of(key)?,
            initial,
        });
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
    let fill_key = "actuator.initial_fill";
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
        .filter(|&k| PUMP_KEYS.contains(&free[k].key.as_str()))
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
        && unexcited_channel(&free[pump[0]].key, data).is_none()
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
    let unexcited: Vec<Option<String>> = free
        .iter()
        .map(|f| unexcited_channel(&f.key, data))
        .collect();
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

/// Parameters of the pump and motor: seen only while the pump runs.
const PUMP_KEYS: [&str; 9] = [
    "actuator.motor_torque_constant",
    "actuator.motor_speed_constant",
    "actuator.motor_resistance",
    "actuator.motor_inductance",
    "actuator.inertia",
    "actuator.viscous_damping",
    "actuator.pump_displacement",
    "actuator.volumetric_efficiency",
    "actuator.tubing_area",
];
/// Parameters of the vent: seen only while a vent is open.
const VENT_KEYS: [&str; 3] = [
    "actuator.nozzle_efficiency",
    "actuator.vent_ratio_max",
    "actuator.tank_area",
];

/// Why `key`'s channel is not excited by the log's inputs, if it is not.
fn unexcited_channel(key: &str, data: &LogData) -> Option<String> {
    let pump_runs = data
        .inputs
        .iter()
        .any(|(_, u)| u.voltage.iter().any(|v| *v > 0.0));
    let vent_opens = data
        .inputs
        .iter()
        .any(|(_, u)| u.vent_ratio.iter().any(|k| *k > 0.0));
    if PUMP_KEYS.contains(&key) && !pump_runs {
        return Some(format!(
            "the pump never runs in this log (every voltage in {} is 0), and the pump and motor show only while it runs",
            data.input_source
        ));
    }
    if VENT_KEYS.contains(&key) && !vent_opens {
        return Some(format!(
            "no vent opens in this log (every vent ratio in {} is 0), and the vent shows only while one is open",
            data.input_source
        ));
    }
    None
}

/// Standard errors, correlations and identifiability warnings from the Jacobian.
struct Uncertainty {
    std_error: Vec<Option<f64>>,
    correlation: DMatrix<f64>,
    warnings: Vec<String>,
}

/// From the residuals' Jacobian in the optimiser's coordinates `jx` at `x` and the residual
/// variance `s2`: covariance `s2 (JᵀJ)⁻¹` in physical units, after setting aside the
/// coordinates the log does not determine (no excitation: a zero column; not separable: a
/// near-null direction of the column-scaled Jacobian; or a standard error larger than the
/// value itself).
fn uncertainty(
    free: &[Free],
    x: &DVector<f64>,
    jx: &DMatrix<f64>,
    jerr: &DMatrix<f64>,
    s2: f64,
    unexcited: &[Option<String>],
) -> Uncertainty {
    let (m, n) = jx.shape();
    let names: Vec<&str> = free.iter().map(|f| f.key.as_str()).collect();
    // Columns in physical units: J_p = J_x / (dp/dx).
    let slopes: Vec<f64> = free
        .iter()
        .zip(x.iter())
        .map(|(f, xi)| f.transform.slope(*xi))
        .collect();
    let mut warnings = Vec::new();
    let norms: Vec<f64> = (0..n).map(|k| jx.column(k).norm()).collect();
    let scale = norms.iter().cloned().fold(0.0, f64::max);
    let mut undetermined = vec![false; n];
    for k in 0..n {
        if let Some(why) = &unexcited[k] {
            undetermined[k] = true;
            warnings.push(format!("{}: no excitation — {why}", names[k]));
            continue;
        }
        if norms[k] <= 1e-9 * scale.max(1e-300) || norms[k] == 0.0 {
            undetermined[k] = true;
            warnings.push(format!(
                "{}: no excitation — the log's depth, pitch and current do not change with it (is its part of the system exercised?)",
                names[k]
            ));
        }
    }
    // Column-scaled Jacobian of the excited coordinates; its near-null directions are the
    // combinations the log does not determine.
    loop {
        let live: Vec<usize> = (0..n).filter(|k| !undetermined[*k]).collect();
        if live.is_empty() {
            break;
        }
        let js = DMatrix::from_fn(m, live.len(), |i, j| jx[(i, live[j])] / norms[live[j]]);
        let es = DMatrix::from_fn(m, live.len(), |i, j| jerr[(i, live[j])] / norms[live[j]]);
        let svd = js.svd(false, true);
        let smax = svd.singular_values.max();
        let Some(vt) = &svd.v_t else { break };
        let mut found = false;
        for (i, sv) in svd.singular_values.iter().enumerate() {
            // The log's sensitivity along this direction, against the Jacobian's error along it.
            let v = vt.row(i).transpose();
            let error = (&es * &v).norm();
            if *sv < RANK_FLOOR * smax
                || (*sv < RANK_TOLERANCE * smax && *sv < ERROR_MARGIN * error)
            {
                let involved: Vec<usize> = (0..live.len())
                    .filter(|&j| vt[(i, j)].abs() > 0.1)
                    .map(|j| live[j])
                    .collect();
                if involved.is_empty() {
                    continue;
                }
                warnings.push(format!(
                    "{}: not separable from this log — only a combination of them is determined (the Jacobian is rank-deficient)",
                    involved.iter().map(|&k| names[k]).collect::<Vec<_>>().join(", ")
                ));
                for k in involved {
                    undetermined[k] = true;
                }
                found = true;
            }
        }
        if !found {
            break;
        }
    }
    let mut cov = DMatrix::from_element(n, n, f64::NAN);
    // Invert the normal matrix of the determined coordinates; a coordinate whose standard
    // error exceeds its value (or its whole range) is undetermined too, and the rest is
    // inverted again without it.
    loop {
        let det: Vec<usize> = (0..n).filter(|k| !undetermined[*k]).collect();
        cov.fill(f64::NAN);
        if det.is_empty() {
            break;
        }
        let jd = DMatrix::from_fn(m, det.len(), |i, j| jx[(i, det[j])] / norms[det[j]]);
        let Some(inv) = (jd.transpose() * &jd).try_inverse() else {
            warnings.push(format!(
                "{}: the normal matrix is singular — none of them is determined",
                det.iter().map(|&k| names[k]).collect::<Vec<_>>().join(", ")
            ));
            for k in det {
                undetermined[k] = true;
            }
            break;
        };
        for (a, &ka) in det.iter().enumerate() {
            for (b, &kb) in det.iter().enumerate() {
                cov[(ka, kb)] =
                    s2 * inv[(a, b)] / (norms[ka] * norms[kb]) * slopes[ka] * slopes[kb];
            }
        }
        let mut dropped = false;
        for &k in &det {
            let se = cov[(k, k)].sqrt();
            let value = free[k].transform.to_p(x[k]);
            let vague = match free[k].transform {
                Transform::Log | Transform::Logit => se > value.abs(),
                Transform::Linear(_) => false,
            };
            if !se.is_finite() || vague {
                warnings.push(format!(
                    "{}: the log does not determine it (standard error {se:.3e} against a value of {value:.4e})",
                    names[k]
                ));
                undetermined[k] = true;
                dropped = true;
            }
        }
        if !dropped {
            break;
        }
    }
    let mut correlation = DMatrix::from_element(n, n, f64::NAN);
    for a in 0..n {
        for b in 0..n {
            if !undetermined[a] && !undetermined[b] {
                correlation[(a, b)] = cov[(a, b)] / (cov[(a, a)] * cov[(b, b)]).sqrt();
            }
        }
    }
    for a in 0..n {
        for b in a + 1..n {
            if correlation[(a, b)].abs() > CORRELATION_LIMIT {
                warnings.push(format!(
                    "{} and {}: correlation {:.4} — the log barely separates them",
                    names[a],
                    names[b],
                    correlation[(a, b)]
                ));
            }
        }
    }
    let std_error = (0..n)
        .map(|k| {
            if undetermined[k] {
                None
            } else {
                Some(cov[(k, k)].sqrt())
            }
        })
        .collect();
    Uncertainty {
        std_error,
        correlation,
        warnings,
    }
}

fn rms(a: &[f64], b: &[f64]) -> f64 {
    if a.is_empty() {
        return 0.0;
    }
    (a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / a.len() as f64).sqrt()
}
