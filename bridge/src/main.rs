//! `vbs-bridge` (being written: issue #4).
fn main() {}
