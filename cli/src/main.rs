//! `vbs`: the VBS model on the desktop.
//!
//! Results go to stdout (JSON with `--json`), diagnostics and progress to stderr. Exit codes:
//! 0 success, 1 a failure of the work, 2 bad usage or bad input.

mod cli;
mod commands;
mod error;
mod out;
mod progress;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args = cli::Cli::parse();
    let outcome = match args.command {
        cli::Command::Analyze(a) => commands::analyze::run(a),
        cli::Command::Simulate(s) => commands::simulate::run(&s),
        cli::Command::Figures(f) => commands::figures::run(&f),
        cli::Command::Params(p) => commands::params::run(&p),
        cli::Command::Fit(f) => commands::fit::run(&f),
        cli::Command::Sweep(s) => commands::sweep::run(&s),
    };
    match outcome {
        Ok(()) | Err(error::CliError::Closed) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("vbs: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}
