//! `vbs-bridge completions SHELL`: the shell's completion script, from the clap definitions.

use super::{Failure, work};
use crate::cli::{Cli, CompletionsArgs};
use clap::CommandFactory;
use std::io::Write;

/// Run it.
pub fn run(args: &CompletionsArgs) -> Result<(), Failure> {
    // Into memory first: clap_complete panics on a failed write; a reader that stops early
    // (`| head`) is no error.
    let mut script = Vec::new();
    clap_complete::generate(args.shell, &mut Cli::command(), "vbs-bridge", &mut script);
    let mut out = std::io::stdout().lock();
    match out.write_all(&script).and_then(|()| out.flush()) {
        Err(e) if e.kind() != std::io::ErrorKind::BrokenPipe => {
            Err(work(format!("cannot write the completions to stdout: {e}")))
        }
        _ => Ok(()),
    }
}
