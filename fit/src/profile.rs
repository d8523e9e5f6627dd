//! Profile-likelihood intervals: each shared parameter's 95 % interval from the cost along it
//! with the others re-optimised (the χ²₁ threshold 3.84), where the linear intervals of a
//! strongly nonlinear model lie.

use crate::channels::Channels;
use crate::coords::Free;
use crate::start::StartSpec;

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
    /// The 95 % interval of the profile (null: not identifiable).
    pub ci95: Option<[f64; 2]>,
}
