//! `vbs analyze …`: the design analyses, as JSON or a summary, each with an optional plot.
//! The evaluation is `vbs_sweep::analysis::evaluate`, the function a sweep's rows come from.

use crate::cli::Analyze;
use crate::commands::{load_params, plot_error, print_result};
use crate::error::CliError;
use vbs_figures::plot;
use vbs_sweep::analysis::evaluate;

/// Run one analysis.
pub fn run(a: Analyze) -> Result<(), CliError> {
    let (analysis, params, out) = a.parts();
    // A plot file the command cannot write is refused before any work.
    if let Some(path) = &out.plot {
        plot::check_extension(path).map_err(|e| plot_error(path, e))?;
    }
    let params = load_params(params)?;
    let done = evaluate(&analysis, &params)?;
    if let Some(path) = &out.plot {
        let fig = (done.figure)()?;
        plot::render_to(&fig, path).map_err(|e| plot_error(path, e))?;
    }
    print_result(&done.json, out.json)
}
