//! The search for the minimum: Levenberg–Marquardt (the `levenberg-marquardt` crate) from the
//! parameter set's values and from a staged start, then — while the fit stays poor — from a
//! growing horizon and from points spread about the staged start; a best point that ran out
//! of patience is taken on from; starts that cannot be simulated are stepped back from.

use crate::channels::Channels;
use crate::coords::Free;
use crate::error::{FailedStage, Failure, FitError};
use crate::problem::{Problem, RunSetup};
use crate::uncertainty::unexcited_channel;
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::DVector;
use vbs_model::params::{Channel, Params};

/// Relative tolerance of the optimiser's stop on the cost and on the step (its default,
/// 30 ε, polishes the last digits through the simulations' round-off for hundreds of
/// evaluations; 1e-10 is far below any standard error and any change of the cost a
/// statistic sees).
pub const LM_TOLERANCE: f64 = 1e-10;
/// A reduced chi-square at or above this is a poor fit: the search goes on from other starts.
/// Over a log's thousands of samples a right model's spreads by a few hundredths about 1, so
/// 2 is already far off (a pool recording ended at 2.7, the nozzle efficiency 5 % off, where
/// 4 let it stand; the growing horizon found 1.0 and 0.02 %).
pub const POOR_FIT: f64 = 2.0;
/// The optimiser's patience from the params file's values (its evaluations: this times the
/// coordinates plus one), where the other starts get 60.
pub const FIRST_START_PATIENCE: usize = 8;
/// The optimiser's patience from the other starts.
pub const PATIENCE: usize = 60;
/// How often a start that cannot be simulated is stepped back (halfway towards the parameter
/// set's values each time) before it is given up.
pub const STEP_BACKS: usize = 4;
/// The spread starts, as fractions of each parameter's transformed value (alternating in sign
/// from one parameter to the next).
const SPREADS: [f64; 4] = [0.0, 0.3, -0.3, 0.6];
/// The horizons of the growing-horizon start, as fractions of each log (the last, the whole
/// log, is the search's own run from there).
const HORIZONS: [f64; 4] = [0.2, 0.35, 0.5, 0.75];
/// How often a best point that ran out of patience is taken on from, with a fresh trust
/// region, while that lowers the cost by more than the polishing's threshold.
const RESUMES: usize = 3;

/// The whole problem's pieces, for a search and its partial fits.
pub(crate) struct Search<'a> {
    pub params: &'a Params,
    pub free: &'a [Free],
    pub runs: &'a [RunSetup<'a>],
    pub progress: &'a dyn Fn(usize),
}

/// One run of the optimiser: where it ended.
#[derive(Debug, Clone)]
pub(crate) struct Candidate {
    pub cost: f64,
    pub x: DVector<f64>,
    pub converged: bool,
    pub iterations: usize,
}

/// What a search found: the best candidate, and the work it took.
pub(crate) struct Found {
    pub best: Candidate,
    pub simulations: usize,
    pub starts: usize,
}

pub(crate) fn optimiser(patience: usize) -> LevenbergMarquardt<f64> {
    LevenbergMarquardt::new()
        .with_patience(patience)
        .with_ftol(LM_TOLERANCE)
        .with_xtol(LM_TOLERANCE)
}

/// The search's state: the best candidate so far and the work done.
struct Progress {
    best: Option<Candidate>,
    simulations: usize,
    starts: usize,
    rows: usize,
    /// The best simulated point's coordinates when no optimiser run succeeded (for a failure's
    /// report).
    last_failure: Option<crate::error::SimFailure>,
}

impl Progress {
    /// The reduced chi-square of the best so far (infinite: none).
    fn quality(&self, n: usize) -> f64 {
        self.best.as_ref().map_or(f64::INFINITY, |b| {
            2.0 * b.cost / (self.rows.saturating_sub(n).max(1)) as f64
        })
    }
}

impl Search<'_> {
    fn problem(&self) -> Problem<'_> {
        Problem::new(self.params, self.free, self.runs, self.progress)
    }

    /// The coordinates at the parameter set's values (and the logged starts).
    pub fn x_file(&self) -> Vec<f64> {
        self.free
            .iter()
            .map(|f| f.transform.to_x(f.initial))
            .collect()
    }

    /// Move `problem` to `x` if it can be simulated there, else to the first of the points
    /// stepped back from it halfway towards `home` that can ([`STEP_BACKS`] at most): whether
    /// one could.
    fn simulable(problem: &mut Problem<'_>, x: DVector<f64>, home: &[f64]) -> bool {
        let home = DVector::from_column_slice(home);
        let mut x = x;
        for _ in 0..=STEP_BACKS {
            if problem.try_at(&x) {
                return true;
            }
            x = &home + (&x - &home) * 0.5;
        }
        false
    }

    /// One run of the optimiser from `x_start` (stepped back towards the file's values where
    /// it cannot be simulated), kept if it is the best so far.
    fn run_from(&self, x_start: DVector<f64>, lm: &LevenbergMarquardt<f64>, s: &mut Progress) {
        s.starts += 1;
        let mut problem = self.problem();
        if !Self::simulable(&mut problem, x_start, &self.x_file()) {
            s.simulations += problem.simulations.get();
            s.last_failure = problem.last_failure();
            return;
        }
        let (problem, report) = lm.minimize(problem);
        s.simulations += problem.simulations.get();
        let cost = report.objective_function;
        let simulated = problem.simulated_cost(cost);
        if simulated && s.best.as_ref().is_none_or(|b| cost < b.cost) {
            s.best = Some(Candidate {
                cost,
                x: problem.params(),
                converged: report.termination.was_successful(),
                iterations: report.number_of_evaluations,
            });
        }
    }

    /// One run of the optimiser from `x` (a hop off a polished point): where it ended, if it
    /// could be simulated there, and the simulations it took.
    pub fn descend(&self, x: DVector<f64>) -> (Option<Candidate>, usize) {
        let mut s = Progress {
            best: None,
            simulations: 0,
            starts: 0,
            rows: 0,
            last_failure: None,
        };
        self.run_from(x, &optimiser(PATIENCE), &mut s);
        (s.best, s.simulations)
    }

    /// The search: first from the params file's values (with the logged starts): a fit that
    /// starts at the answer must end there. Then from a staged start, always (the lower
    /// wins). Then, while the fit stays poor (a reduced chi-square far above 1: a local
    /// minimum, or a model that does not fit), cheapest first: from a growing horizon (from
    /// the file's values, then from the staged start), and from points spread about the
    /// staged start.
    pub fn run(&self, max_starts: usize) -> Result<Found, FitError> {
        let n = self.free.len();
        let mut s = Progress {
            best: None,
            simulations: 0,
            starts: 0,
            rows: self.problem().rows(),
            last_failure: None,
        };
        let x_file = self.x_file();
        // A start at the answer converges in a few iterations; one far from it wanders for
        // hundreds of simulations before the staged start would have found the way: a short
        // leash.
        self.run_from(
            DVector::from_column_slice(&x_file),
            &optimiser(FIRST_START_PATIENCE),
            &mut s,
        );
        if s.quality(n) < POOR_FIT
            && let Some(b) = s.best.as_ref().filter(|b| !b.converged)
        {
            // Near the answer but out of patience: on from there with the full leash.
            let x = b.x.clone();
            self.run_from(x, &optimiser(PATIENCE), &mut s);
        }
        let max_starts = max_starts.max(1);
        // The staged start (the pump's constants first fitted to the current), always: a few
        // hundred simulations, where a wrong pump made up for by a wrong trim can hold the
        // first start in a minimum no reduced chi-square tells from the right one (a pool
        // recording, 2 400 samples: χ² 2370 against 2320 at the staged start's end, 1.02 and
        // 1.00 per degree of freedom, both within the noise's spread of √(2ν) = 69; the
        // motor resistance 4.6 % and 10 standard errors off). The lower wins.
        let mut staged = None;
        if s.starts < max_starts {
            let (x0, sims) = self.staged_start(&x_file);
            s.simulations += sims;
            self.run_from(self.spread(&x0, SPREADS[0]), &optimiser(PATIENCE), &mut s);
            staged = Some(x0);
        }
        if s.quality(n) >= POOR_FIT && s.starts < max_starts {
            // A growing horizon: over the whole log, a vehicle that oscillates (pitching at
            // the surface) or drifts slowly has minima a period apart; over its first part the
            // basin is wide, and each longer horizon starts inside the next one's. Thousands
            // of simulations: only where the staged start stayed poor.
            let (x0, sims) = self.horizon_start(&x_file);
            s.simulations += sims;
            self.run_from(
                DVector::from_column_slice(&x0),
                &optimiser(PATIENCE),
                &mut s,
            );
        }
        if let Some(staged) = staged.filter(|_| s.quality(n) >= POOR_FIT && s.starts < max_starts) {
            // The horizon grown from the staged start instead: where the file's values put the
            // first horizon's pitch a period off already.
            let (x0, sims) = self.horizon_start(&staged);
            s.simulations += sims;
            self.run_from(
                DVector::from_column_slice(&x0),
                &optimiser(PATIENCE),
                &mut s,
            );
            // Then points spread about the staged start.
            for spread in SPREADS
                .iter()
                .skip(1)
                .take(max_starts.saturating_sub(s.starts))
            {
                if s.quality(n) < POOR_FIT {
                    break;
                }
                self.run_from(self.spread(&staged, *spread), &optimiser(PATIENCE), &mut s);
            }
        }
        // Out of patience in a long, flat valley (the motor resistance along the torque
        // constant): on from where it stopped, while that still lowers the cost.
        for _ in 0..RESUMES {
            let Some(b) = s.best.as_ref().filter(|b| !b.converged) else {
                break;
            };
            let (x, before) = (b.x.clone(), b.cost);
            self.run_from(x, &optimiser(PATIENCE), &mut s);
            let after = s.best.as_ref().map_or(before, |b| b.cost);
            if before - after < crate::polish::POLISH_DECREASE {
                break;
            }
        }
        match s.best {
            Some(best) => Ok(Found {
                best,
                simulations: s.simulations,
                starts: s.starts,
            }),
            None => Err(FitError::Failed(Box::new(Failure {
                stage: FailedStage::NoStart,
                estimates: self.named(&x_file),
                cost: None,
                simulation: s.last_failure,
            }))),
        }
    }

    /// The coordinates `x` by name, as values.
    pub fn named(&self, x: &[f64]) -> Vec<(String, f64)> {
        self.free
            .iter()
            .zip(x)
            .map(|(f, x)| (f.name.clone(), f.value(*x)))
            .collect()
    }

    /// `x0` spread by `spread`: each parameter moved by that fraction of its transformed
    /// value (at least 1), alternating in sign so starts spread in every direction; the starts
    /// as they are.
    fn spread(&self, x0: &[f64], spread: f64) -> DVector<f64> {
        DVector::from_iterator(
            self.free.len(),
            self.free.iter().zip(x0).enumerate().map(|(k, (f, x))| {
                if !f.is_param() {
                    return *x;
                }
                let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
                x + sign * spread * x.abs().max(1.0) * 0.5
            }),
        )
    }

    /// The coordinates `part` fitted alone (the others held at `x0`) with the runs' noise
    /// levels replaced by `sigma` where given (an infinite one leaves its signal out): `x0`
    /// with them replaced where the fit ran and ended finite, and the simulations it took.
    fn fit_part(
        &self,
        x0: &[f64],
        part: &[usize],
        sigma: Channels<Option<f64>>,
    ) -> (Vec<f64>, usize) {
        let runs: Vec<RunSetup<'_>> = self
            .runs
            .iter()
            .map(|r| RunSetup {
                sigma: r.sigma.zip(sigma).map(|(s, o)| o.unwrap_or(s)),
                ..*r
            })
            .collect();
        let mut problem = Problem::new(self.params, self.free, &runs, self.progress)
            .with_active(part.to_vec(), x0);
        let x_part = DVector::from_iterator(part.len(), part.iter().map(|&k| x0[k]));
        if !problem.try_at(&x_part) {
            return (x0.to_vec(), problem.simulations.get());
        }
        let (problem, report) = optimiser(PATIENCE).minimize(problem);
        let sims = problem.simulations.get();
        let mut x = x0.to_vec();
        if problem.simulated_cost(report.objective_function) {
            for (&k, v) in part.iter().zip(problem.params().iter()) {
                x[k] = *v;
            }
        }
        (x, sims)
    }

    /// The start a growing horizon gives from `x0`: every coordinate fitted to each log's
    /// first fifth, then from there to each longer horizon of [`HORIZONS`]. Returns the
    /// coordinates and the simulations it took.
    fn horizon_start(&self, x0: &[f64]) -> (Vec<f64>, usize) {
        let all: Vec<usize> = (0..self.free.len()).collect();
        let mut x = x0.to_vec();
        let mut simulations = 0;
        for frac in HORIZONS {
            let parts: Vec<crate::log::LogData> = self
                .runs
                .iter()
                .map(|r| r.data.until(r.data.t_end * frac))
                .collect();
            let runs: Vec<RunSetup<'_>> = self
                .runs
                .iter()
                .zip(&parts)
                .map(|(r, data)| RunSetup { data, ..*r })
                .collect();
            let mut problem = Problem::new(self.params, self.free, &runs, self.progress)
                .with_active(all.clone(), &x);
            if !problem.try_at(&DVector::from_column_slice(&x)) {
                simulations += problem.simulations.get();
                break;
            }
            let (problem, report) = optimiser(PATIENCE).minimize(problem);
            simulations += problem.simulations.get();
            if problem.simulated_cost(report.objective_function) {
                x = problem.params().iter().copied().collect();
            }
        }
        (x, simulations)
    }

    /// The start a staged fit gives: the motor and pump constants fitted to the pump current
    /// first (they show in the current almost alone), then the rest (vent, trim, start) on
    /// every signal with the pump held there. For a start far from the answer: a fit of all
    /// at once from the file's values can land in a local minimum where a wrong pump is made
    /// up for by a wrong trim. The whole log's current: its pump runs at several voltages and
    /// tank pressures (before the first vent opening it runs mostly at one: one steady current
    /// for three constants, a direction along which the motor resistance ran off to 1e9 ohm);
    /// the vent moves the current only through the fills. Returns the coordinates and the
    /// simulations it took.
    fn staged_start(&self, x_file: &[f64]) -> (Vec<f64>, usize) {
        let free = self.free;
        let pump: Vec<usize> = (0..free.len())
            .filter(|&k| free[k].channel() == Some(Channel::Pump))
            .collect();
        let rest: Vec<usize> = (0..free.len()).filter(|k| !pump.contains(k)).collect();
        let mut x0 = x_file.to_vec();
        let mut simulations = 0;
        let current: usize = self.runs.iter().map(|r| r.data.current.len()).sum();
        let data: Vec<&crate::log::LogData> = self.runs.iter().map(|r| r.data).collect();
        let excited = pump
            .first()
            .is_some_and(|&k| unexcited_channel(&free[k], &data).is_none());
        if !pump.is_empty() && current >= 2 * pump.len() && excited {
            let only_current = Channels::new(Some(f64::INFINITY), Some(f64::INFINITY), None);
            let (x, sims) = self.fit_part(&x0, &pump, only_current);
            simulations += sims;
            x0 = x;
            if !rest.is_empty() {
                let (x, sims) = self.fit_part(&x0, &rest, Channels::splat(None));
                simulations += sims;
                x0 = x;
            }
        }
        (x0, simulations)
    }
}
