//! The fit's problem as the optimiser sees it: the runs (each a log, its noise levels and its
//! start), the coordinates it moves (some held), the weighted residuals of every run stacked,
//! and their Jacobians by central differences — every simulation of a Jacobian (each run at
//! each point a coordinate acts in) in parallel.

use crate::channels::Channels;
use crate::coords::{Free, Target, start_coordinates};
use crate::error::SimFailure;
use crate::log::LogData;
use crate::predict::{predict, weighted};
use crate::start::StartSpec;
use levenberg_marquardt::LeastSquaresProblem;
use nalgebra::{DMatrix, DVector, Dyn, Owned};
use rayon::prelude::*;
use std::cell::{Cell, RefCell};
use vbs_model::maneuver::Start;
use vbs_model::params::Params;

pub use crate::coords::{START_DEPTH, START_FILL, START_PITCH, Scope, Transform};
pub use crate::predict::{FIT_RTOL, Prediction};
pub use crate::start::{InitialFill, fills_for_pose, held_fills};

/// Relative step of the optimiser's central-difference Jacobian: √[`FIT_RTOL`], where a
/// forward difference would balance truncation and the simulations' tolerance; central, its
/// truncation is second order and far below (a forward difference's, first order, stalled the
/// final joint stage on noise-free logs for hundreds of iterations; a central difference at
/// [`CENTRAL_STEP`] stops short of the minimum in the narrow valley of a nearly neutral trim).
pub const ITERATION_STEP: f64 = 1e-4;
/// Relative step of the central-difference Jacobian to start from (≈ ∛[`FIT_RTOL`]).
pub const CENTRAL_STEP: f64 = 2e-3;

/// One run of the fit: its log, the noise levels its signals are weighted with, its start.
#[derive(Debug, Clone, Copy)]
pub struct RunSetup<'a> {
    /// The log.
    pub data: &'a LogData,
    /// Noise levels (an infinite one leaves its signal out).
    pub sigma: Channels<f64>,
    /// How it starts.
    pub start: StartSpec,
}

/// One simulation of a Jacobian or a residual evaluation: run `run` at point `point`.
#[derive(Debug, Clone, Copy)]
struct Job {
    point: usize,
    run: usize,
}

/// The problem as the optimiser sees it.
pub struct Problem<'a> {
    base: &'a Params,
    free: &'a [Free],
    runs: &'a [RunSetup<'a>],
    /// Every coordinate's value; the active ones are replaced by the optimiser's.
    held: Vec<f64>,
    /// The coordinates the optimiser moves (indices into `free`).
    active: Vec<usize>,
    /// The first row of each run's block of residuals, and the number of rows in all.
    offsets: Vec<usize>,
    rows: usize,
    x: DVector<f64>,
    /// Residuals at `x` (cached: the optimiser asks for them and then the Jacobian).
    r: RefCell<Option<Result<DVector<f64>, SimFailure>>>,
    /// Model simulations run (one run at one point each).
    pub simulations: Cell<usize>,
    /// The last simulation that failed.
    failure: RefCell<Option<SimFailure>>,
    progress: &'a dyn Fn(usize),
}

impl<'a> Problem<'a> {
    /// Set up at the coordinates' initial values, all of them moved by the optimiser.
    pub fn new(
        base: &'a Params,
        free: &'a [Free],
        runs: &'a [RunSetup<'a>],
        progress: &'a dyn Fn(usize),
    ) -> Self {
        let held: Vec<f64> = free.iter().map(|f| f.transform.to_x(f.initial)).collect();
        let mut offsets = Vec::with_capacity(runs.len());
        let mut rows = 0;
        for run in runs {
            offsets.push(rows);
            rows += run.data.samples();
        }
        Self {
            base,
            free,
            runs,
            x: DVector::from_column_slice(&held),
            active: (0..free.len()).collect(),
            held,
            offsets,
            rows,
            r: RefCell::new(None),
            simulations: Cell::new(0),
            failure: RefCell::new(None),
            progress,
        }
    }

    /// The same problem moving only the coordinates `active`, the others held at `full`.
    pub fn with_active(mut self, active: Vec<usize>, full: &[f64]) -> Self {
        self.held = full.to_vec();
        self.x = DVector::from_iterator(active.len(), active.iter().map(|&k| full[k]));
        self.active = active;
        self.r.replace(None);
        self
    }

    /// The parameter set the coordinates are applied to.
    pub fn base(&self) -> &Params {
        self.base
    }

    /// Run `r`'s setup.
    pub fn setup(&self, r: usize) -> &RunSetup<'a> {
        &self.runs[r]
    }

    /// The number of residuals (every run's samples).
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// The full coordinates at the optimiser's `x`.
    pub fn full(&self, x: &DVector<f64>) -> Vec<f64> {
        let mut full = self.held.clone();
        for (&k, v) in self.active.iter().zip(x.iter()) {
            full[k] = *v;
        }
        full
    }

    /// Move the optimiser's point to `x` and simulate there (kept for the optimiser, which asks
    /// for the residuals there first): whether it can be simulated.
    pub fn try_at(&mut self, x: &DVector<f64>) -> bool {
        self.set_params(x);
        let r = self.residuals_at(x);
        let ok = r.is_ok();
        self.r.replace(Some(r));
        ok
    }

    /// Whether `cost` (an optimiser's objective: half the sum of squared residuals) is that
    /// of a point that was simulated.
    pub fn simulated_cost(&self, cost: f64) -> bool {
        cost.is_finite()
    }

    /// The last simulation that failed, if any did.
    pub fn last_failure(&self) -> Option<SimFailure> {
        self.failure.borrow().clone()
    }

    fn failed(&self, f: SimFailure) -> SimFailure {
        self.failure.replace(Some(f.clone()));
        f
    }

    /// The parameter set of run `r` at the full coordinates `full` (the shared parameters and
    /// the run's own), or why it is not a valid set.
    pub fn params_of_run(&self, full: &[f64], r: usize) -> Result<Params, SimFailure> {
        let invalid = |reason: String| SimFailure {
            run: r,
            t: None,
            reason,
        };
        let mut p = self.base.clone();
        for (f, xi) in self.free.iter().zip(full) {
            let Target::Param(key) = &f.target else {
                continue;
            };
            if !f.scope.acts_in(r) {
                continue;
            }
            let v = f.value(*xi);
            if !v.is_finite() {
                return Err(invalid(format!("{} is not finite", f.name)));
            }
            p.set(key, v).map_err(|e| invalid(e.to_string()))?;
        }
        p.validate().map_err(|e| invalid(e.to_string()))?;
        Ok(p)
    }

    /// The start of run `r` at the full coordinates `full` with its parameter set `p`.
    pub fn start_of_run(&self, full: &[f64], r: usize, p: &Params) -> Result<Start, SimFailure> {
        let c = start_coordinates(self.free, full, r);
        self.runs[r]
            .start
            .start_of(p, &c)
            .map_err(|reason| SimFailure {
                run: r,
                t: None,
                reason,
            })
    }

    /// The prediction of run `r` at the full coordinates `full`.
    pub fn predict_run(&self, full: &[f64], r: usize) -> Result<Prediction, SimFailure> {
        let p = self.params_of_run(full, r)?;
        let start = self.start_of_run(full, r, &p)?;
        predict(&p, self.runs[r].data, start).map_err(|f| SimFailure { run: r, ..f })
    }

    /// Simulate each job (a run at a point): the parameter sets and starts built here in
    /// order (the simulations counted and reported), then simulated on every core.
    fn simulate(&self, points: &[Vec<f64>], jobs: &[Job]) -> Vec<Result<DVector<f64>, SimFailure>> {
        let prepared: Vec<Result<(Params, Start), SimFailure>> = jobs
            .iter()
            .map(|j| {
                let p = self.params_of_run(&points[j.point], j.run)?;
                let n = self.simulations.get() + 1;
                self.simulations.set(n);
                (self.progress)(n);
                let start = self.start_of_run(&points[j.point], j.run, &p)?;
                Ok((p, start))
            })
            .collect();
        let one = |(j, prep): (&Job, &Result<(Params, Start), SimFailure>)| {
            let (p, start) = prep.as_ref().map_err(Clone::clone)?;
            let run = &self.runs[j.run];
            let pred = predict(p, run.data, *start).map_err(|f| SimFailure { run: j.run, ..f })?;
            Ok(weighted(&pred, run.data, run.sigma))
        };
        if jobs.len() == 1 {
            return jobs.iter().zip(&prepared).map(one).collect();
        }
        jobs.par_iter().zip(prepared.par_iter()).map(one).collect()
    }

    /// Every run's weighted residuals at the full coordinates `full`, stacked.
    pub fn residuals_full(&self, full: &[f64]) -> Result<DVector<f64>, SimFailure> {
        let jobs: Vec<Job> = (0..self.runs.len())
            .map(|run| Job { point: 0, run })
            .collect();
        let blocks = self.simulate(std::slice::from_ref(&full.to_vec()), &jobs);
        let mut r = DVector::zeros(self.rows);
        for (run, block) in blocks.into_iter().enumerate() {
            let block = block.map_err(|f| self.failed(f))?;
            r.rows_mut(self.offsets[run], block.len()).copy_from(&block);
        }
        Ok(r)
    }

    /// Weighted residuals at the optimiser's `x`.
    pub fn residuals_at(&self, x: &DVector<f64>) -> Result<DVector<f64>, SimFailure> {
        self.residuals_full(&self.full(x))
    }

    /// Jacobian of the residuals in x by central differences (for the optimiser's
    /// iterations), steps [`ITERATION_STEP`] relative to x (at least absolute), the columns'
    /// simulations in parallel. Twice the simulations of forward differences a Jacobian, in
    /// 1.5 times their time on two cores for three parameters; and far fewer iterations:
    /// 24 → 5 for the 3-parameter fit of the bench, 261 → 4 for the noise-free 6-parameter one.
    pub fn jacobian_at(&self, x: &DVector<f64>) -> Option<DMatrix<f64>> {
        let columns: Vec<(usize, f64)> = (0..x.len())
            .map(|k| (k, ITERATION_STEP * x[k].abs().max(1.0)))
            .collect();
        let mut j = DMatrix::zeros(self.rows, x.len());
        for (k, col) in self.central(x, &columns).into_iter().enumerate() {
            j.set_column(k, &col?);
        }
        Some(j)
    }

    /// Central-difference columns: for each `(k, h)` (k among the optimiser's coordinates),
    /// `(r(x + h e_k) − r(x − h e_k)) / 2h`, only the runs the coordinate acts in simulated
    /// (the others' rows are zero), all in parallel. Where one side cannot be simulated (a set
    /// a step off that is heavy at a floating start's fills), the one-sided difference of the
    /// side that can.
    fn central(&self, x: &DVector<f64>, columns: &[(usize, f64)]) -> Vec<Option<DVector<f64>>> {
        let mut points = Vec::with_capacity(2 * columns.len());
        let mut jobs = Vec::new();
        for &(k, h) in columns {
            let scope = self.free[self.active[k]].scope;
            for sign in [1.0, -1.0] {
                let mut xp = x.clone();
                xp[k] += sign * h;
                let point = points.len();
                points.push(self.full(&xp));
                jobs.extend(
                    (0..self.runs.len())
                        .filter(|r| scope.acts_in(*r))
                        .map(|run| Job { point, run }),
                );
            }
        }
        let mut results = self.simulate(&points, &jobs).into_iter();
        let mut side: Vec<Option<DVector<f64>>> = Vec::with_capacity(points.len());
        let mut jobs = jobs.iter().peekable();
        for point in 0..points.len() {
            let mut r = Some(DVector::zeros(self.rows));
            while let Some(job) = jobs.next_if(|j| j.point == point) {
                match (results.next(), r.as_mut()) {
                    (Some(Ok(block)), Some(r)) => {
                        r.rows_mut(self.offsets[job.run], block.len())
                            .copy_from(&block);
                    }
                    (Some(Err(f)), _) => {
                        self.failed(f);
                        r = None;
                    }
                    _ => {}
                }
            }
            side.push(r);
        }
        let mut at_x: Option<Option<DVector<f64>>> = None;
        let mut centre = || {
            at_x.get_or_insert_with(|| self.residuals_at(x).ok())
                .clone()
        };
        columns
            .iter()
            .zip(side.chunks(2))
            .map(|(&(k, h), pair)| {
                let scope = self.free[self.active[k]].scope;
                let mask = |r: DVector<f64>| self.masked(r, scope);
                match pair {
                    [Some(rp), Some(rm)] => Some((rp - rm) / (2.0 * h)),
                    [Some(rp), None] => Some((rp - mask(centre()?)) / h),
                    [None, Some(rm)] => Some((mask(centre()?) - rm) / h),
                    _ => None,
                }
            })
            .collect()
    }

    /// `r` with the rows of the runs outside `scope` zeroed.
    fn masked(&self, mut r: DVector<f64>, scope: Scope) -> DVector<f64> {
        for (run, &offset) in self.offsets.iter().enumerate() {
            if !scope.acts_in(run) {
                let n = self.runs[run].data.samples();
                r.rows_mut(offset, n).fill(0.0);
            }
        }
        r
    }

    /// The Jacobian at the optimum for the covariance, by central differences with a step
    /// chosen per column, and an estimate of each column's error. A step of
    /// [`CENTRAL_STEP`] is compared with one twice as long; while the two disagree by more
    /// than 1e-4 (truncation, as where the buoyancy moves a nearly neutral vehicle) the step
    /// is quartered, as long as that brings successive columns closer (below that the
    /// simulations' tolerance takes over). The columns are refined together, their
    /// simulations in parallel.
    pub fn covariance_jacobian(&self, x: &DVector<f64>) -> Option<(DMatrix<f64>, DMatrix<f64>)> {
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
        let mut j = DMatrix::zeros(self.rows, n);
        let mut e = DMatrix::zeros(self.rows, n);
        for k in 0..n {
            j.set_column(k, &cols[k]);
            e.set_column(k, &errs[k]);
        }
        Some((j, e))
    }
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
    /// The residuals at the current point; None where it cannot be simulated: the optimiser
    /// stops there with the best point it had (as the fit always did; a start that cannot be
    /// simulated is stepped back from before the optimiser runs).
    fn residuals(&self) -> Option<DVector<f64>> {
        if self.r.borrow().is_none() {
            let r = self.residuals_at(&self.x);
            self.r.replace(Some(r));
        }
        match self.r.borrow().as_ref() {
            Some(Ok(r)) => Some(r.clone()),
            _ => None,
        }
    }
    fn jacobian(&self) -> Option<DMatrix<f64>> {
        self.jacobian_at(&self.x)
    }
}
