//! The sweep's errors: a spec that cannot be run (the input's fault), a single run's input
//! refused, the work failed, or the rows that could not be written.

use std::path::{Path, PathBuf};
use vbs_figures::FigureError;
use vbs_model::analysis::AnalysisError;
use vbs_model::params::ParamError;

/// An error of the sweep engine (or of one analysis or scenario run through it).
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The spec cannot be run: the message names the key, why, and what is allowed.
    #[error("{}: {reason}", path.display())]
    Spec {
        /// The spec file.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// A run's input is refused (a flag's value, a design point).
    #[error("{0}")]
    BadInput(String),
    /// The work failed.
    #[error("{0}")]
    Failed(String),
    /// The rows could not be written.
    #[error("cannot write the rows: {0}")]
    Write(String),
    /// An analysis refused its input or failed.
    #[error(transparent)]
    Analysis(#[from] AnalysisError),
    /// A figure could not be made.
    #[error(transparent)]
    Figure(#[from] FigureError),
    /// A parameter set refused.
    #[error(transparent)]
    Params(#[from] ParamError),
}

impl SweepError {
    /// Whether the input is at fault (exit 2 at the command line), else the work (exit 1).
    pub fn is_bad_input(&self) -> bool {
        match self {
            SweepError::Spec { .. } | SweepError::BadInput(_) | SweepError::Params(_) => true,
            SweepError::Failed(_) | SweepError::Write(_) => false,
            SweepError::Analysis(e) => e.is_bad_input(),
            SweepError::Figure(e) => e.is_bad_input(),
        }
    }
}

/// A spec error at `spec`.
pub(crate) fn bad(spec: &Path, what: impl std::fmt::Display) -> SweepError {
    SweepError::Spec {
        path: spec.to_path_buf(),
        reason: what.to_string(),
    }
}

/// A message on one line (clap's errors span several, with usage).
pub(crate) fn one_line(s: &str) -> String {
    s.lines()
        .map(str::trim)
        .filter(|l| {
            !l.is_empty() && !l.starts_with("Usage:") && !l.starts_with("For more information")
        })
        .map(|l| l.strip_prefix("error: ").unwrap_or(l))
        .collect::<Vec<_>>()
        .join("; ")
}
