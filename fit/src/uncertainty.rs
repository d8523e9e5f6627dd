//! What the log determines: standard errors and correlations from the Jacobian at the
//! optimum, after setting aside the coordinates it does not determine (an unexcited channel, a
//! near-null direction, an interval wider than the value), and the warnings that name them.

use crate::coords::{Free, Transform};
use crate::log::LogData;
use nalgebra::{DMatrix, DVector};
use vbs_model::params::Channel;

/// Correlation above which two parameters are reported as barely separated, where the
/// correlation costs precision ([`CORRELATED_SPREAD`]).
pub const CORRELATION_LIMIT: f64 = 0.99;
/// Relative standard error above which a correlated pair is reported. At 0.99 a parameter's
/// interval is 7 times as wide as it would be with its partner known; that matters when the
/// interval is: two parameters each determined to 1e-4 of their value (the floating
/// identification maneuver's buoyancy and pump displacement, correlated 0.96-0.997 with the
/// recorder's command timing) are separated for any use, and the correlation is in the
/// result's matrix for whoever wants it.
pub const CORRELATED_SPREAD: f64 = 0.01;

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

/// Why the channel of `f` (the logged signal it shows in, from the parameter table) is not
/// excited by the inputs of any of the logs `data`, if it is not: the pump's and motor's
/// parameters show only while the pump runs, the vent's only while a vent is open.
pub(crate) fn unexcited_channel(f: &Free, data: &[&LogData]) -> Option<String> {
    let pump_runs = |d: &&LogData| {
        d.inputs
            .iter()
            .any(|(_, u)| u.voltage.iter().any(|v| *v > 0.0))
    };
    let vent_opens = |d: &&LogData| {
        d.inputs
            .iter()
            .any(|(_, u)| u.vent_ratio.iter().any(|k| *k > 0.0))
    };
    let sources = || {
        let mut s: Vec<&str> = data.iter().map(|d| d.input_source).collect();
        s.dedup();
        s.join(", ")
    };
    let logs = if data.len() == 1 {
        "this log".to_string()
    } else {
        format!("any of the {} logs", data.len())
    };
    match f.channel()? {
        Channel::Pump if !data.iter().any(pump_runs) => Some(format!(
            "the pump never runs in {logs} (every voltage in {} is 0), and the pump and motor show only while it runs",
            sources()
        )),
        Channel::Vent if !data.iter().any(vent_opens) => Some(format!(
            "no vent opens in {logs} (every vent ratio in {} is 0), and the vent shows only while one is open",
            sources()
        )),
        _ => None,
    }
}

/// Standard errors, correlations and identifiability warnings from the Jacobian.
pub(crate) struct Uncertainty {
    pub(crate) std_error: Vec<Option<f64>>,
    pub(crate) correlation: DMatrix<f64>,
    pub(crate) warnings: Vec<String>,
}

/// The Jacobian at the optimum as the uncertainty needs it: the coordinates, their values,
/// the columns (in the optimiser's coordinates) and their errors, each column's norm and its
/// coordinate's slope dp/dx.
struct Columns<'a> {
    free: &'a [Free],
    x: &'a DVector<f64>,
    jx: &'a DMatrix<f64>,
    jerr: &'a DMatrix<f64>,
    norms: Vec<f64>,
    slopes: Vec<f64>,
}

impl Columns<'_> {
    fn name(&self, k: usize) -> &str {
        &self.free[k].name
    }

    fn names(&self, ks: &[usize]) -> String {
        ks.iter()
            .map(|&k| self.name(k))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The coordinates whose channel is not excited, or whose column is zero: undetermined,
    /// each with its warning.
    fn unexcited(&self, unexcited: &[Option<String>], undetermined: &mut [bool]) -> Vec<String> {
        let mut warnings = Vec::new();
        let scale = self.norms.iter().cloned().fold(0.0, f64::max);
        for (k, norm) in self.norms.iter().enumerate() {
            if let Some(why) = &unexcited[k] {
                undetermined[k] = true;
                warnings.push(format!("{}: no excitation — {why}", self.name(k)));
                continue;
            }
            if *norm <= 1e-9 * scale.max(1e-300) || *norm == 0.0 {
                undetermined[k] = true;
                warnings.push(format!(
                    "{}: no excitation — the log's depth, pitch and current do not change with it (is its part of the system exercised?)",
                    self.name(k)
                ));
            }
        }
        warnings
    }

    /// The near-null directions of the column-scaled Jacobian of the coordinates still
    /// determined: the combinations the log does not determine (undetermined, a warning
    /// each), until none is left.
    fn inseparable(&self, undetermined: &mut [bool]) -> Vec<String> {
        let m = self.jx.nrows();
        let n = self.free.len();
        let mut warnings = Vec::new();
        loop {
            let live: Vec<usize> = (0..n).filter(|k| !undetermined[*k]).collect();
            if live.is_empty() {
                break;
            }
            let scaled = |j: &DMatrix<f64>| {
                DMatrix::from_fn(m, live.len(), |i, c| j[(i, live[c])] / self.norms[live[c]])
            };
            let (js, es) = (scaled(self.jx), scaled(self.jerr));
            let svd = js.svd(false, true);
            let smax = svd.singular_values.max();
            let Some(vt) = &svd.v_t else { break };
            let mut found = false;
            for (i, sv) in svd.singular_values.iter().enumerate() {
                // The log's sensitivity along this direction, against the Jacobian's error
                // along it.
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
                        self.names(&involved)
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
        warnings
    }

    /// The covariance in physical units, `s2 (JᵀJ)⁻¹` of the determined coordinates (NaN for
    /// the others); a coordinate whose standard error exceeds its value is undetermined too,
    /// and the rest is inverted again without it.
    fn covariance(&self, s2: f64, undetermined: &mut [bool]) -> (DMatrix<f64>, Vec<String>) {
        let m = self.jx.nrows();
        let n = self.free.len();
        let mut warnings = Vec::new();
        let mut cov = DMatrix::from_element(n, n, f64::NAN);
        loop {
            let det: Vec<usize> = (0..n).filter(|k| !undetermined[*k]).collect();
            cov.fill(f64::NAN);
            if det.is_empty() {
                break;
            }
            let jd = DMatrix::from_fn(m, det.len(), |i, j| {
                self.jx[(i, det[j])] / self.norms[det[j]]
            });
            let Some(inv) = (jd.transpose() * &jd).try_inverse() else {
                warnings.push(format!(
                    "{}: the normal matrix is singular — none of them is determined",
                    self.names(&det)
                ));
                for k in det {
                    undetermined[k] = true;
                }
                break;
            };
            for (a, &ka) in det.iter().enumerate() {
                for (b, &kb) in det.iter().enumerate() {
                    cov[(ka, kb)] = s2 * inv[(a, b)] / (self.norms[ka] * self.norms[kb])
                        * self.slopes[ka]
                        * self.slopes[kb];
                }
            }
            let mut dropped = false;
            for &k in &det {
                let se = cov[(k, k)].sqrt();
                let value = self.free[k].transform.to_p(self.x[k]);
                let vague = match self.free[k].transform {
                    Transform::Log | Transform::Logit => se > value.abs(),
                    Transform::Linear(_) => false,
                };
                if !se.is_finite() || vague {
                    warnings.push(format!(
                        "{}: the log does not determine it (standard error {se:.3e} against a value of {value:.4e})",
                        self.name(k)
                    ));
                    undetermined[k] = true;
                    dropped = true;
                }
            }
            if !dropped {
                break;
            }
        }
        (cov, warnings)
    }

    /// The correlations of the determined coordinates (NaN for the others), and warnings for
    /// those above [`CORRELATION_LIMIT`] that cost precision.
    fn correlations(
        &self,
        cov: &DMatrix<f64>,
        undetermined: &[bool],
    ) -> (DMatrix<f64>, Vec<String>) {
        let n = self.free.len();
        let mut warnings = Vec::new();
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
                let spread =
                    |k: usize| cov[(k, k)].sqrt() / self.free[k].transform.to_p(self.x[k]).abs();
                let worst = spread(a).max(spread(b));
                if correlation[(a, b)].abs() > CORRELATION_LIMIT
                    && (worst.is_nan() || worst > CORRELATED_SPREAD)
                {
                    warnings.push(format!(
                        "{} and {}: correlation {:.4} — the log barely separates them (relative standard error up to {:.2} %)",
                        self.name(a),
                        self.name(b),
                        correlation[(a, b)],
                        100.0 * worst
                    ));
                }
            }
        }
        (correlation, warnings)
    }
}

/// From the residuals' Jacobian in the optimiser's coordinates `jx` at `x` and the residual
/// variance `s2`: covariance `s2 (JᵀJ)⁻¹` in physical units, after setting aside the
/// coordinates the log does not determine (no excitation: a zero column; not separable: a
/// near-null direction of the column-scaled Jacobian; or a standard error larger than the
/// value itself).
pub(crate) fn uncertainty(
    free: &[Free],
    x: &DVector<f64>,
    jx: &DMatrix<f64>,
    jerr: &DMatrix<f64>,
    s2: f64,
    unexcited: &[Option<String>],
) -> Uncertainty {
    let n = jx.ncols();
    let c = Columns {
        free,
        x,
        jx,
        jerr,
        norms: (0..n).map(|k| jx.column(k).norm()).collect(),
        // Columns in physical units: J_p = J_x / (dp/dx).
        slopes: free
            .iter()
            .zip(x.iter())
            .map(|(f, xi)| f.transform.slope(*xi))
            .collect(),
    };
    let mut undetermined = vec![false; n];
    let mut warnings = c.unexcited(unexcited, &mut undetermined);
    warnings.extend(c.inseparable(&mut undetermined));
    let (cov, w) = c.covariance(s2, &mut undetermined);
    warnings.extend(w);
    let (correlation, w) = c.correlations(&cov, &undetermined);
    warnings.extend(w);
    let std_error = (0..n)
        .map(|k| (!undetermined[k]).then(|| cov[(k, k)].sqrt()))
        .collect();
    Uncertainty {
        std_error,
        correlation,
        warnings,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::coords::Target;
    use vbs_model::params::{Key, ParamKey};

    /// Two parameters of value 1 (log transform: x = 0) whose Jacobian columns are nearly
    /// parallel (correlation of the estimates about −0.9987), their residual variance `s2`.
    fn correlated_pair(s2: f64) -> Uncertainty {
        let free: Vec<Free> = [("a.one", Key::MotorResistance), ("a.two", Key::Inertia)]
            .iter()
            .map(|(k, param)| Free {
                key: k.to_string(),
                name: k.to_string(),
                target: Target::Param(ParamKey::Table(*param)),
                transform: Transform::Log,
                initial: 1.0,
                scope: crate::coords::Scope::Shared,
            })
            .collect();
        let m = 200;
        let jx = DMatrix::from_fn(m, 2, |i, j| {
            let u = (i as f64 * 0.1).sin();
            u + if j == 1 {
                0.05 * (i as f64 * 0.37).cos()
            } else {
                0.0
            }
        });
        let jerr = DMatrix::zeros(m, 2);
        uncertainty(&free, &DVector::zeros(2), &jx, &jerr, s2, &[None, None])
    }

    #[test]
    fn a_correlated_pair_is_warned_about_where_the_correlation_costs_precision() {
        // Each estimate's standard error scales with √s2: at 1e-8 they are ~1e-3 of the
        // values (below CORRELATED_SPREAD), at 1e-4 ~0.1 (above it, below the value itself).
        let precise = correlated_pair(1e-8);
        let vague = correlated_pair(1e-4);
        for u in [&precise, &vague] {
            let rho = u.correlation[(0, 1)];
            assert!(rho.abs() > CORRELATION_LIMIT, "{rho}");
            // The same correlation whatever the noise: it is the Jacobian's.
            assert!((rho - precise.correlation[(0, 1)]).abs() < 1e-12);
        }
        let spread = |u: &Uncertainty| u.std_error[0].unwrap().max(u.std_error[1].unwrap());
        assert!(spread(&precise) < CORRELATED_SPREAD, "{}", spread(&precise));
        assert!(
            spread(&vague) > CORRELATED_SPREAD && spread(&vague) < 1.0,
            "{}",
            spread(&vague)
        );
        assert!(precise.warnings.is_empty(), "{:?}", precise.warnings);
        assert_eq!(vague.warnings.len(), 1, "{:?}", vague.warnings);
        assert!(
            vague.warnings[0].contains("a.one and a.two: correlation")
                && vague.warnings[0].contains("barely separates them"),
            "{:?}",
            vague.warnings
        );
    }
}
