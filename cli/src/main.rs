//! `vbs`: the VBS model on the desktop.
mod plot;
fn main() {}
