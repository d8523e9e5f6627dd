//! Gauss-Newton polishing on the accurate Jacobian after the optimiser: its own Jacobian is a
//! secant over a step far wider than the standard errors of a nearly neutral trim, and it can
//! stop short of the minimum there.

use crate::problem::Problem;
use nalgebra::{DMatrix, DVector};

/// The fit has converged when the Gauss-Newton step on the accurate Jacobian predicts a
/// decrease of the cost (half the weighted sum of squares) below this: the estimate lies
/// within about a tenth of a standard error of the minimum in every direction.
pub const POLISH_DECREASE: f64 = 0.01;
/// At most this many polishing steps.
pub const POLISH_STEPS: usize = 4;
/// A Gauss-Newton step that predicts at least this decrease of the cost (Δχ² of one: a
/// standard error along it) and no part of which lowers it says the quadratic model is off
/// at the point: the accurate Jacobian is not accurate along some direction (a dive's timing
/// that hangs on the last drop of water), and the linear intervals are not to be trusted.
pub const UNMET_DECREASE: f64 = 0.5;

/// Where polishing ended: the coordinates, the cost, the accurate Jacobian there with its
/// error estimate, and whether the point is settled: the next Gauss-Newton step predicts a
/// decrease below [`POLISH_DECREASE`], or no part of it lowers the cost (the cost as the
/// simulations compute it is at a minimum along it, whatever its quadratic model says).
pub(crate) struct Polished {
    pub x: DVector<f64>,
    pub cost: f64,
    pub jx: DMatrix<f64>,
    pub jerr: DMatrix<f64>,
    pub settled: bool,
    /// The last Gauss-Newton step and the decrease it predicted, where that was at least
    /// [`UNMET_DECREASE`] and no part of the step lowered the cost.
    pub unmet: Option<(DVector<f64>, f64)>,
}

/// The Gauss-Newton step at `x` with residuals `r` and Jacobian `jx`, and the decrease of the
/// cost its quadratic model predicts, −(gᵀδ + ½ δᵀJᵀJδ). Directions the log does not see
/// (singular values of the weighted Jacobian below 1e-9 of the largest) are not moved along.
fn gauss_newton(jx: &DMatrix<f64>, r: &DVector<f64>) -> Option<(DVector<f64>, f64)> {
    let g = jx.transpose() * r;
    let svd = jx.clone().svd(true, true);
    let smax = svd.singular_values.max();
    let delta = svd.solve(&(-r), 1e-9 * smax.max(f64::MIN_POSITIVE)).ok()?;
    let jd = jx * &delta;
    let predicted = -(g.dot(&delta) + 0.5 * jd.norm_squared());
    predicted.is_finite().then_some((delta, predicted))
}

/// The first of the step `delta` from `x`, halved up to four times, that lowers the cost
/// below `cost`: the point and its cost.
fn shortened(
    problem: &Problem<'_>,
    x: &DVector<f64>,
    delta: &DVector<f64>,
    cost: f64,
) -> Option<(DVector<f64>, f64)> {
    [1.0, 0.5, 0.25, 0.125, 0.0625]
        .into_iter()
        .find_map(|alpha| {
            let xt = x + delta * alpha;
            let rt = problem.residuals_at(&xt).ok()?;
            let ct = 0.5 * rt.norm_squared();
            (ct < cost).then_some((xt, ct))
        })
}

/// Gauss-Newton steps from `x` (cost `cost`) on the accurate Jacobian
/// ([`Problem::covariance_jacobian`]), each shortened until it lowers the cost, until the
/// decrease the next predicts is below [`POLISH_DECREASE`] (or [`POLISH_STEPS`]). Where a
/// later step's neighbourhood cannot be simulated, the last point whose could (not settled);
/// None if that of `x` cannot.
pub(crate) fn polish(
    problem: &Problem<'_>,
    mut x: DVector<f64>,
    mut cost: f64,
) -> Option<Polished> {
    let mut last: Option<Polished> = None;
    let mut steps = 0;
    loop {
        let here = problem
            .covariance_jacobian(&x)
            .zip(problem.residuals_at(&x).ok());
        let Some(((jx, jerr), r)) = here else {
            return last;
        };
        let Some((delta, predicted)) = gauss_newton(&jx, &r) else {
            return last;
        };
        let done = predicted <= POLISH_DECREASE;
        if done || steps >= POLISH_STEPS {
            return Some(Polished {
                x,
                cost,
                jx,
                jerr,
                settled: done,
                unmet: None,
            });
        }
        steps += 1;
        match shortened(problem, &x, &delta, cost) {
            Some((xt, ct)) => {
                last = Some(Polished {
                    x: x.clone(),
                    cost,
                    jx,
                    jerr,
                    settled: false,
                    unmet: None,
                });
                x = xt;
                cost = ct;
            }
            // No part of the step lowers the cost: its quadratic model is off at this scale
            // (a dive's timing hangs on the last drop of water; the simulations' tolerance),
            // and the point is a minimum of the cost as computed along it. Where the step
            // promised much, the Jacobian is off along it: said, for the caller to look on.
            None => {
                return Some(Polished {
                    x,
                    cost,
                    jx,
                    jerr,
                    settled: true,
                    unmet: (predicted >= UNMET_DECREASE).then_some((delta, predicted)),
                });
            }
        }
    }
}
