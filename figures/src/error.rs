//! What can keep a figure from being made: the input (the parameter set or a design point
//! cannot make it) or the work (a computation behind it failed).

use vbs_model::analysis::AnalysisError;

/// An error of a figure builder.
#[derive(Debug, thiserror::Error)]
pub enum FigureError {
    /// The input cannot make this figure: the message names the value, why, and what is
    /// allowed.
    #[error("{0}")]
    BadInput(String),
    /// A computation behind the figure failed.
    #[error("{0}")]
    Failed(String),
    /// An analysis refused its input or failed.
    #[error(transparent)]
    Analysis(#[from] AnalysisError),
}

impl FigureError {
    /// Whether the input is at fault (else the work).
    pub fn is_bad_input(&self) -> bool {
        match self {
            FigureError::BadInput(_) => true,
            FigureError::Failed(_) => false,
            FigureError::Analysis(e) => e.is_bad_input(),
        }
    }
}
