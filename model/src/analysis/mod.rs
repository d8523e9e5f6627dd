//! The design analyses of docs/model.md §4–6 (thesis §2.3–5): each a pure function of an
//! [`Actuator`](crate::actuator::Actuator) (or parameters) and its options, returning a typed
//! result that serialises to the JSON of docs/interfaces.md §3.1.
//!
//! - [`fill_limit()`]: eq. 14, the stall fill-fraction limit (Fig. 3, 4).
//! - [`force`]: eq. 13, the maximum bidirectional force and what limits it (Fig. 2).
//! - [`vent`]: venting time from one fill to another (Fig. 5).
//! - [`efficiency`]: eqs. 15–16 along a fill at constant voltage (Figs. 6, 7).
//! - [`cabs`]: against a consumable compressed-air system, eqs. 19–21 (Figs. 8, 9).
//! - [`size`]: sizing the tank, eqs. 24–29 (Fig. 11).

pub mod cabs;
pub mod efficiency;
pub mod fill_limit;
pub mod force;
pub mod size;
pub mod vent;

pub use fill_limit::{FillLimit, fill_limit};

use crate::params::ParamError;
use crate::sim::SimError;

/// Why an analysis cannot be done.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AnalysisError {
    /// An input outside what the analysis allows.
    #[error("{name} = {value}: {why} (allowed: {allowed})")]
    BadInput {
        /// The option or quantity, e.g. `--vent-ratio`.
        name: String,
        /// The value given.
        value: f64,
        /// Why it is refused.
        why: String,
        /// What is allowed.
        allowed: String,
    },
    /// A combination of inputs that cannot go together.
    #[error("{0}")]
    Inconsistent(String),
    /// The parameters are not valid for this analysis.
    #[error(transparent)]
    Params(#[from] ParamError),
    /// The simulation failed.
    #[error("simulation failed: {0}")]
    Sim(#[from] SimError),
}

impl AnalysisError {
    /// A [`AnalysisError::BadInput`].
    pub fn bad(name: &str, value: f64, why: impl Into<String>, allowed: impl Into<String>) -> Self {
        Self::BadInput {
            name: name.to_string(),
            value,
            why: why.into(),
            allowed: allowed.into(),
        }
    }

    /// Whether the error is the user's input (exit code 2) rather than a failure of the work.
    pub fn is_bad_input(&self) -> bool {
        !matches!(self, AnalysisError::Sim(_))
    }
}

/// Require a finite value.
pub(crate) fn finite(name: &str, v: f64) -> Result<f64, AnalysisError> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(AnalysisError::bad(
            name,
            v,
            "not a finite number",
            "a finite number",
        ))
    }
}

/// Require a value in a range, described for the message.
pub(crate) fn in_range(
    name: &str,
    v: f64,
    ok: impl Fn(f64) -> bool,
    allowed: &str,
) -> Result<f64, AnalysisError> {
    let v = finite(name, v)?;
    if ok(v) {
        Ok(v)
    } else {
        Err(AnalysisError::bad(name, v, "out of range", allowed))
    }
}

/// `n` points evenly spaced from `a` to `b` inclusive.
pub fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    match n {
        0 => Vec::new(),
        1 => vec![a],
        _ => (0..n)
            .map(|k| a + (b - a) * k as f64 / (n - 1) as f64)
            .collect(),
    }
}

/// `n` points evenly spaced in log from `a` to `b` inclusive (both positive).
pub fn logspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    linspace(a.ln(), b.ln(), n)
        .into_iter()
        .map(f64::exp)
        .collect()
}
