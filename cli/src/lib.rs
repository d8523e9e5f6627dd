//! `vbs`'s command-line definitions (clap types), as a library: the `vbs` binary parses them,
//! and `cargo xtask man` writes the man pages from them. The commands themselves are the
//! binary's.

pub mod cli;
