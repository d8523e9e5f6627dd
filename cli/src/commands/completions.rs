//! `vbs completions SHELL`: the shell's completion script, generated from the clap definitions.

use crate::cli::{Cli, CompletionsArgs};
use crate::error::CliError;
use clap::CommandFactory;

/// Run it.
pub fn run(args: &CompletionsArgs) -> Result<(), CliError> {
    // Generated into memory first: clap_complete panics on a failed write, and a reader that
    // stops early (`| head`) is no error here.
    let mut script = Vec::new();
    clap_complete::generate(args.shell, &mut Cli::command(), "vbs", &mut script);
    crate::out::text(&String::from_utf8_lossy(&script))
}
