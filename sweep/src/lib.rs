//! The sweep engine: a design over params keys and analysis flags, each case a scenario or an
//! analysis run exactly as the single command runs it, one row per case.
//!
//! * [`spec::Spec`] reads and checks a sweep's TOML spec (the parameter set, what each case
//!   runs, the fixed flags, a `[grid]` or `[random]` [`design::Design`], a `[trace]`);
//! * [`Spec::row`](spec::Spec) runs one case: [`analysis::evaluate`] (what `vbs analyze`
//!   prints) or a scenario and its [`scenario::report`] (what `vbs simulate --json` prints),
//!   so a row equals the single command's JSON bit for bit;
//! * [`run::run`] runs a range of cases on a thread pool in batches, writing the rows in case
//!   order ([`output::Rows`]) and collecting what a summary and a plot need;
//! * [`band`] and [`grid`] draw a random design's band over time and a grid's outputs over
//!   its keys (as [`vbs_figures::plot::Figure`]s).
//!
//! The modules depend one way: `value` ← `design` ← `spec` (← `analysis`, `scenario`) ←
//! `case` ← `output` ← `band`, `grid` ← `run`.

pub mod analysis;
pub mod band;
pub mod case;
pub mod design;
mod error;
pub mod grid;
pub mod output;
pub mod run;
pub mod scenario;
pub mod spec;
pub mod value;

pub use error::SweepError;
