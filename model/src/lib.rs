//! # vbs-model
//!
//! The physics of a variable buoyancy system (VBS): a DC motor and pump pushing water into a
//! bladder inside a tank of precharged captive air, and a vent valve that lets the air push it
//! out again (MacLeod 2015, restated in the project's `MODEL.md`).
//!
//! This crate is pure: no I/O (it parses parameter *strings*), no `unsafe`, no FFI. Every
//! consumer — the `vbs` command line, the FMUs, the bridge's virtual vehicle and the fitting —
//! runs the equations from here; none has its own copy.
//!
//! - [`params`]: parameter files (TOML, values with units and provenance), validated once.
//! - [`ode`]: the stiff integrator (RODAS4) with dense output and state events.
//! - [`actuator`]: one tank with its motor, pump and vent valve (MODEL.md §1).
//! - [`analysis`]: the design analyses of MODEL.md §2–4 (fill limit, force, venting,
//!   efficiency, compressed-air comparison, tank sizing).
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod actuator;
pub mod analysis;
pub mod maneuver;
pub mod ode;
pub mod params;
pub mod scenario;
pub mod sim;
pub mod tank;
pub mod vehicle;
pub mod words;
