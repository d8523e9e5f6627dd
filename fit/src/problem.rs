//! The fit's problem: free coordinates and their transforms, the prediction of a parameter
//! set driven by a log's inputs, the weighted residuals and their Jacobians by central
//! differences (the simulations of a Jacobian in parallel), as the optimiser sees them.

use crate::log::LogData;
use levenberg_marquardt::LeastSquaresProblem;
use nalgebra::{DMatrix, DVector, Dyn, Owned};
use rayon::prelude::*;
use std::cell::{Cell, RefCell};
use vbs_model::maneuver::{CURRENT0, STATES, Start, Stepper, THETA, Vehicle, Z};
use vbs_model::ode::Options;
use vbs_model::params::{Channel, ParamKey, Params, Rule};
use vbs_model::sim::Ended;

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
    /// The transform of a parameter, by its range: positive ones logarithmic, fractions
    /// logit, positions linear (a component's in 0.1 m, the table's in 1).
    pub(crate) fn of(key: &ParamKey) -> Self {
        match (key, key.rule()) {
            (_, Rule::Positive | Rule::NonNegative | Rule::AtLeastOne) => Transform::Log,
            (_, Rule::UnitInterval | Rule::Efficiency) => Transform::Logit,
            (ParamKey::Component { .. }, Rule::Finite) => Transform::Linear(0.1),
            (ParamKey::Table(_), Rule::Finite) => Transform::Linear(1.0),
        }
    }
    pub(crate) fn to_x(self, p: f64) -> f64 {
        match self {
            Transform::Log => p.max(1e-300).ln(),
            Transform::Logit => {
                let q = p.clamp(1e-12, 1.0 - 1e-12);
                (q / (1.0 - q)).ln()
            }
            Transform::Linear(s) => p / s,
        }
    }
    pub(crate) fn to_p(self, x: f64) -> f64 {
        match self {
            Transform::Log => x.exp(),
            Transform::Logit => 1.0 / (1.0 + (-x).exp()),
            Transform::Linear(s) => x * s,
        }
    }
    /// dp/dx at x.
    pub(crate) fn slope(self, x: f64) -> f64 {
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
    /// A parameter (`actuator.nozzle_efficiency`, `vehicle.enclosure.x`), its key parsed once.
    Param(ParamKey),
    /// The depth [m] the run starts at (a nuisance parameter: the logged first depth is noisy).
    StartDepth,
    /// The pitch [rad] the run starts at (likewise).
    StartPitch,
    /// A tank's fill at the start (0 fore, 1 aft): where nothing says what they were and the
    /// params' do not explain the log.
    StartFill(usize),
}

/// Names of the start coordinates, as the output reports them.
pub const START_DEPTH: &str = "start.depth_m";
/// See [`START_DEPTH`].
pub const START_PITCH: &str = "start.pitch_rad";
/// See [`START_DEPTH`]: the fills at the start, fore and aft.
pub const START_FILL: [&str; 2] = ["start.fill_fore", "start.fill_aft"];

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

impl Free {
    /// The parameter `key` of `params` (`section.key` or `vehicle.COMPONENT.FIELD`), at its
    /// value there; a key the set does not have is refused, naming it.
    pub fn param(params: &Params, key: &str) -> Result<Self, String> {
        let param = params.key(key).map_err(|e| format!("--free {key}: {e}"))?;
        let initial = params
            .get(&param)
            .map_err(|e| format!("--free {key}: {e}"))?;
        Ok(Self {
            key: key.to_string(),
            transform: Transform::of(&param),
            target: Target::Param(param),
            initial,
        })
    }

    /// The logged signal it shows in (None: a start coordinate).
    pub fn channel(&self) -> Option<Channel> {
        match &self.target {
            Target::Param(k) => Some(k.channel()),
            Target::StartDepth | Target::StartPitch | Target::StartFill(_) => None,
        }
    }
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
            s.set_inputs(s.horizon().max(t_change), inputs)
                .map_err(|e| e.to_string())?;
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
        let mut start = self.start.logged;
        for (f, xi) in self.free.iter().zip(x.iter()) {
            match f.target {
                Target::StartDepth => start.depth = f.transform.to_p(*xi),
                Target::StartPitch => start.pitch = Some(f.transform.to_p(*xi)),
                Target::Param(_) | Target::StartFill(_) => {}
            }
        }
        let vehicle = || Vehicle::from_params(p).ok();
        let mut fill = match self.start.initial_fill {
            InitialFill::Params => [h, h],
            InitialFill::Fixed(f) => f,
            InitialFill::Neutral => match vehicle() {
                Some(v) => {
                    let n = v.body.neutral_water_volume() / (2.0 * v.act.tank_volume);
                    [n, n]
                }
                None => [h, h],
            },
            InitialFill::Held if self.start.floating => [h, h],
            InitialFill::Held => held_fills(&vehicle()?, start.pitch.unwrap_or(0.0))?,
        };
        for (f, xi) in self.free.iter().zip(x.iter()) {
            if let Target::StartFill(k) = f.target {
                fill[k] = f.transform.to_p(*xi);
            }
        }
        if self.start.floating {
            return vehicle()?.floating_start(fill).ok();
        }
        Some(Start { fill, ..start })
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
    /// The fills that hold the vehicle where the log starts: at rest under water, neutral
    /// (W = B) and balanced at the start's pitch, for each parameter set tried (a vehicle at
    /// rest below the surface is neutral); floating, the params' `actuator.initial_fill`.
    Held,
}

/// The fills of the vehicle `v` at rest under water at pitch `pitch` [rad]: the neutral water
/// (W = B) split between the tanks so that its static pitch is `pitch` (the split found by
/// bisection; the nearer end where no split reaches that pitch). None where no fills can make
/// it neutral.
pub fn held_fills(v: &Vehicle, pitch: f64) -> Option<[f64; 2]> {
    let [vf, va] = v.tank_volumes();
    let total = v.body.neutral_water_volume();
    if !(total >= 0.0 && total <= vf + va) {
        return None;
    }
    // The fore tank's water from `lo` to `hi`, the aft tank's the rest.
    let (mut lo, mut hi) = ((total - va).max(0.0), total.min(vf));
    let miss = |w: f64| v.body.static_pitch([w, total - w]) - pitch;
    let (m_lo, m_hi) = (miss(lo), miss(hi));
    if m_lo.signum() == m_hi.signum() {
        let w = if m_lo.abs() <= m_hi.abs() { lo } else { hi };
        return Some([w / vf, (total - w) / va]);
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if miss(mid).signum() == m_lo.signum() {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let w = 0.5 * (lo + hi);
    Some([w / vf, (total - w) / va])
}

/// The fills at which the vehicle `v` floats at depth `depth` [m] and pitch `pitch` [rad]: the
/// floating equilibrium inverted by Newton's method from `guess` (finite differences; each
/// fill kept inside (0, 1)). None where it does not converge.
pub fn fills_for_pose(v: &Vehicle, depth: f64, pitch: f64, guess: [f64; 2]) -> Option<[f64; 2]> {
    let pose = |f: [f64; 2]| -> Option<[f64; 2]> {
        let s = v.floating_start(f).ok()?;
        Some([s.depth, s.pitch.unwrap_or(0.0)])
    };
    let mut f = guess.map(|h| h.clamp(0.01, 0.99));
    for _ in 0..30 {
        let p0 = pose(f)?;
        let r = [p0[0] - depth, p0[1] - pitch];
        if r[0].abs() < 1e-7 && r[1].abs() < 1e-7 {
            return Some(f);
        }
        let h = 1e-5;
        let pf = pose([f[0] + h, f[1]])?;
        let pa = pose([f[0], f[1] + h])?;
        let j = [
            [(pf[0] - p0[0]) / h, (pa[0] - p0[0]) / h],
            [(pf[1] - p0[1]) / h, (pa[1] - p0[1]) / h],
        ];
        let det = j[0][0] * j[1][1] - j[0][1] * j[1][0];
        if !det.is_finite() || det.abs() < 1e-300 {
            return None;
        }
        let d0 = (j[1][1] * r[0] - j[0][1] * r[1]) / det;
        let d1 = (-j[1][0] * r[0] + j[0][0] * r[1]) / det;
        f = [
            (f[0] - d0).clamp(0.001, 0.999),
            (f[1] - d1).clamp(0.001, 0.999),
        ];
    }
    None
}
