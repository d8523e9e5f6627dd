//! Profile-likelihood intervals: each shared parameter's 95 % interval from the cost along it
//! with the others re-optimised (the χ²₁ threshold 3.84 on twice the cost over the residual
//! variance), where the linear intervals of a strongly nonlinear model lie; a parameter whose
//! profile stays below the threshold is not identifiable.

use crate::channels::Channels;
use crate::coords::{Free, Scope};
use crate::joint::Run;
use crate::problem::{Problem, RunSetup};
use crate::result::JointResult;
use crate::search::{PATIENCE, optimiser};
use crate::start::StartSpec;
use nalgebra::DVector;
use vbs_model::params::Params;

/// The χ²₁ quantile of 95 %: the profile's threshold on Δχ² = 2 ΔC / s².
pub const CHI2_95: f64 = 3.84;
/// A profile interval that differs from the linear one by more than this (either half-width,
/// relative) is warned about.
pub const NONLINEAR_LIMIT: f64 = 0.2;
/// The points of a profile on each side, in multiples of the linear standard error (in the
/// transformed coordinate): the threshold of a quadratic cost lies at 1.96.
const MULTIPLES: [f64; 9] = [1.0, 2.0, 3.0, 4.5, 7.0, 10.0, 15.0, 22.0, 32.0];
/// The step of a parameter without a linear standard error (in the transformed coordinate).
const UNDETERMINED_STEP: f64 = 0.25;

/// The optimum of a fit, as a profile needs it.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Optimum {
    /// The coordinates.
    pub free: Vec<Free>,
    /// Their values at the optimum.
    pub x: Vec<f64>,
    /// The residual variance (reduced chi-square).
    pub s2: f64,
    /// Each run's noise levels and start.
    pub setups: Vec<(Channels<f64>, StartSpec)>,
    /// The linear standard errors (None: undetermined).
    pub std_error: Vec<Option<f64>>,
}

/// What a parameter's profile found.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ProfileSummary {
    /// The 95 % interval of the profile (null: not identifiable on a side).
    pub ci95: Option<[f64; 2]>,
    /// The linear interval it replaced (null: none).
    pub linear_ci95: Option<[f64; 2]>,
    /// The profile: each point's value and Δχ² (the others re-optimised), in order.
    pub points: Vec<[f64; 2]>,
}

/// One point of a profile: the parameter's value and Δχ².
#[derive(Debug, Clone, Copy)]
struct Point {
    value: f64,
    chi2: f64,
}

impl JointResult {
    /// The residual variance of the fit (its reduced chi-square).
    pub fn reduced_chi_square(&self) -> f64 {
        self.optimum.s2
    }
}

/// Where √Δχ² reaches √3.84 between `(t0, q0)` and `(t1, q1)`, linearly (exact for a
/// quadratic cost).
fn interpolate(t0: f64, q0: f64, t1: f64, q1: f64) -> f64 {
    let q95 = CHI2_95.sqrt();
    let frac = if q1 > q0 { (q95 - q0) / (q1 - q0) } else { 1.0 };
    t0 + frac.clamp(0.0, 1.0) * (t1 - t0)
}

/// The profile of coordinate `k` on one side (`side` ±1) from the optimum: points out to the
/// first beyond the threshold, and the crossing (None: it stays below: flat on this side).
fn side(
    problem: &dyn Fn(usize, f64) -> Option<f64>,
    f: &Free,
    x0: f64,
    step: f64,
    k: usize,
    side: f64,
) -> (Vec<Point>, Option<f64>) {
    let mut points = Vec::new();
    let (mut t_prev, mut q_prev) = (0.0, 0.0);
    for m in MULTIPLES {
        let t = side * m * step;
        let Some(chi2) = problem(k, x0 + t) else {
            // Beyond what can be simulated: flat as far as it goes.
            return (points, None);
        };
        let chi2 = chi2.max(0.0);
        points.push(Point {
            value: f.value(x0 + t),
            chi2,
        });
        // √Δχ² is linear in the coordinate for a quadratic cost: interpolate there.
        let q = chi2.sqrt();
        let q95 = CHI2_95.sqrt();
        if q >= q95 {
            let mut t_cross = interpolate(t_prev, q_prev, t, q);
            // Far past the threshold (a profile much narrower than the linear error): once
            // more between the crossing and the nearer of its neighbours.
            if q > 1.5 * q95
                && let Some(chi2) = problem(k, x0 + t_cross)
            {
                let qc = chi2.max(0.0).sqrt();
                points.insert(
                    points.len() - 1,
                    Point {
                        value: f.value(x0 + t_cross),
                        chi2: qc * qc,
                    },
                );
                t_cross = if qc >= q95 {
                    interpolate(t_prev, q_prev, t_cross, qc)
                } else {
                    interpolate(t_cross, qc, t, q)
                };
            }
            return (points, Some(f.value(x0 + t_cross)));
        }
        (t_prev, q_prev) = (t, q);
    }
    (points, None)
}

/// Profile intervals of the shared parameters of `result` (the fit of `runs` with `params`):
/// each estimate's `ci95` replaced by its profile's (its linear one kept in `profile`), and
/// warnings where they differ by more than [`NONLINEAR_LIMIT`] or the profile is flat (not
/// identifiable: the interval null). The simulations it took.
pub fn profile_intervals(
    params: &Params,
    runs: &[Run<'_>],
    result: &mut JointResult,
    progress: &dyn Fn(usize),
) -> usize {
    let o = result.optimum.clone();
    let setups: Vec<RunSetup<'_>> = runs
        .iter()
        .zip(&o.setups)
        .map(|(run, (sigma, start))| RunSetup {
            data: run.data,
            sigma: *sigma,
            start: *start,
        })
        .collect();
    let simulations = std::cell::Cell::new(0);
    let cost0 = result.cost;
    // The lowest Δχ² any profile point found: (coordinate, its value, Δχ²).
    let lowest = std::cell::Cell::new(None::<(usize, f64, f64)>);
    // Δχ² at coordinate k fixed at xk, the others re-optimised from the optimum.
    let at = |k: usize, xk: f64| -> Option<f64> {
        let mut full = o.x.clone();
        full[k] = xk;
        let active: Vec<usize> = (0..o.free.len()).filter(|&j| j != k).collect();
        let mut problem =
            Problem::new(params, &o.free, &setups, progress).with_active(active.clone(), &full);
        let x_active = DVector::from_iterator(active.len(), active.iter().map(|&j| full[j]));
        let cost = if active.is_empty() {
            let r = problem.residuals_at(&x_active).ok();
            simulations.set(simulations.get() + problem.simulations.get());
            0.5 * r?.norm_squared()
        } else {
            if !problem.try_at(&x_active) {
                simulations.set(simulations.get() + problem.simulations.get());
                return None;
            }
            let (problem, report) = optimiser(PATIENCE).minimize(problem);
            simulations.set(simulations.get() + problem.simulations.get());
            if !problem.simulated_cost(report.objective_function) {
                return None;
            }
            report.objective_function
        };
        let chi2 = 2.0 * (cost - cost0) / o.s2;
        if lowest.get().is_none_or(|(_, _, c)| chi2 < c) {
            lowest.set(Some((k, xk, chi2)));
        }
        Some(chi2)
    };
    let mut warnings = Vec::new();
    for (k, f) in o.free.iter().enumerate() {
        if !(f.is_param() && f.scope == Scope::Shared) {
            continue;
        }
        let x0 = o.x[k];
        let step = o.std_error[k]
            .map(|se| se / f.transform.slope(x0))
            .filter(|s| s.is_finite() && *s > 0.0)
            .unwrap_or(UNDETERMINED_STEP);
        let (lo_points, lo) = side(&at, f, x0, step, k, -1.0);
        let (hi_points, hi) = side(&at, f, x0, step, k, 1.0);
        let mut points: Vec<[f64; 2]> = lo_points.iter().rev().map(|p| [p.value, p.chi2]).collect();
        points.push([f.value(x0), 0.0]);
        points.extend(hi_points.iter().map(|p| [p.value, p.chi2]));
        let Some(e) = result
            .shared
            .iter_mut()
            .find(|(key, _)| *key == f.key)
            .map(|(_, e)| e)
        else {
            continue;
        };
        let linear = e.ci95;
        let ci95 = lo.zip(hi).map(|(lo, hi)| [lo.min(hi), lo.max(hi)]);
        match (ci95, linear) {
            (None, _) => warnings.push(format!(
                "{}: not identifiable: its profile likelihood stays below the 95 % threshold (Δχ² {CHI2_95}) on the {} side, the others re-optimised: the logs do not determine it",
                f.name,
                match (lo, hi) {
                    (None, None) => "low and the high",
                    (None, _) => "low",
                    _ => "high",
                }
            )),
            (Some([plo, phi]), Some([llo, lhi])) => {
                let off = |p: f64, l: f64| ((p - e.value).abs() - (l - e.value).abs()).abs()
                    / (l - e.value).abs().max(f64::MIN_POSITIVE);
                if off(plo, llo) > NONLINEAR_LIMIT || off(phi, lhi) > NONLINEAR_LIMIT {
                    warnings.push(format!(
                        "{}: the profile interval [{plo:.6e}, {phi:.6e}] differs from the linear one [{llo:.6e}, {lhi:.6e}] by more than {:.0} %: the model is nonlinear there (the profile's holds)",
                        f.name,
                        100.0 * NONLINEAR_LIMIT
                    ));
                }
            }
            (Some(_), None) => {}
        }
        e.ci95 = ci95;
        e.profile = Some(ProfileSummary {
            ci95,
            linear_ci95: linear,
            points,
        });
    }
    if let Some((k, xk, chi2)) = lowest.get().filter(|(_, _, c)| *c < -1.0) {
        let f = &o.free[k];
        warnings.push(format!(
            "the profile of {} found a lower cost than the optimum's (Δχ² {chi2:.1} at {:.6e}, the others re-optimised): the optimum is not the minimum along it; the estimates lie in a long, flat valley and are uncertain by at least that much",
            f.name,
            f.value(xk)
        ));
    }
    result.warnings.extend(warnings);
    result.simulations += simulations.get();
    simulations.get()
}
