//! Results to stdout, and a reader that stops reading (`vbs params | head -1`) is no error:
//! [`outln!`] writes a line and turns a closed pipe into [`CliError::Closed`], which `main`
//! ends quietly with exit 0 (Rust's `println!` would panic there).

use crate::error::CliError;
use std::io::Write;

/// Write formatted text and a newline to stdout (`?` on the result).
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::out::line(format_args!($($arg)*))
    };
}
pub(crate) use outln;

/// Write one line to stdout.
pub fn line(args: std::fmt::Arguments<'_>) -> Result<(), CliError> {
    let mut out = std::io::stdout().lock();
    out.write_fmt(args)
        .and_then(|()| out.write_all(b"\n"))
        .map_err(write_error)
}

/// Write text as it is (its own newlines) to stdout.
pub fn text(s: &str) -> Result<(), CliError> {
    let mut out = std::io::stdout().lock();
    out.write_all(s.as_bytes())
        .and_then(|()| out.flush())
        .map_err(write_error)
}

fn write_error(e: std::io::Error) -> CliError {
    match e.kind() {
        std::io::ErrorKind::BrokenPipe => CliError::Closed,
        _ => CliError::Failed(format!("cannot write the result to stdout: {e}")),
    }
}
