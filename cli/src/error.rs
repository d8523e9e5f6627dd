//! The command line's error: what went wrong, and whether it was the input (exit 2) or the
//! work (exit 1).

use vbs_figures::FigureError;
use vbs_figures::plot::PlotError;
use vbs_model::analysis::AnalysisError;
use vbs_model::params::ParamError;
use vbs_sweep::SweepError;

/// An error to report on stderr.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// Bad usage or bad input: the message names the value, why, and what is allowed.
    #[error("{0}")]
    BadInput(String),
    /// The work failed.
    #[error("{0}")]
    Failed(String),
    /// Stdout was closed by its reader (`| head`): nothing more to say, exit 0.
    #[error("stdout closed")]
    Closed,
}

impl CliError {
    /// The process exit code.
    pub fn exit_code(&self) -> u8 {
        match self {
            CliError::BadInput(_) => 2,
            CliError::Failed(_) => 1,
            CliError::Closed => 0,
        }
    }
}

impl From<ParamError> for CliError {
    fn from(e: ParamError) -> Self {
        CliError::BadInput(e.to_string())
    }
}

impl CliError {
    /// The input's fault (exit 2) or the work's (exit 1), as the error says.
    fn by_fault(bad_input: bool, e: &dyn std::fmt::Display) -> Self {
        if bad_input {
            CliError::BadInput(e.to_string())
        } else {
            CliError::Failed(e.to_string())
        }
    }
}

impl From<AnalysisError> for CliError {
    fn from(e: AnalysisError) -> Self {
        CliError::by_fault(e.is_bad_input(), &e)
    }
}

impl From<PlotError> for CliError {
    fn from(e: PlotError) -> Self {
        CliError::Failed(e.to_string())
    }
}

impl From<FigureError> for CliError {
    fn from(e: FigureError) -> Self {
        CliError::by_fault(e.is_bad_input(), &e)
    }
}

impl From<SweepError> for CliError {
    fn from(e: SweepError) -> Self {
        CliError::by_fault(e.is_bad_input(), &e)
    }
}
