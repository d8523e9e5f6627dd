//! # vbs-model
//!
//! The physics of a variable buoyancy system (VBS): a DC motor and pump pushing water into a
//! bladder inside a tank of precharged captive air, and a vent valve that lets the air push it
//! out again (MacLeod 2015; the model as implemented: `docs/model.md`).
//!
//! This crate is pure: no I/O (it parses parameter *strings*), no `unsafe`, no FFI. Every
//! consumer — the `vbs` command line, the FMUs, the bridge's virtual vehicle and the fitting —
//! runs the equations from here; none has its own copy.
//!
//! - [`params`]: parameter files (TOML, values with units and provenance), validated once.
//! - [`ode`]: the stiff integrator (Rodas5P) with dense output and state events.
//! - [`sim`]: the one hybrid-system driver (events, input changes, batch runs and runs
//!   stepped by a caller's clock).
//! - [`events`]: the kinds of event a run reports.
//! - [`actuator`]: one tank with its motor, pump and vent valve (docs/model.md §2–3).
//! - [`tank`]: one actuator on its own at a fixed depth, with its energy bookkeeping.
//! - [`vehicle`]: the 3-DOF body (mass, added mass, damping, restoring forces).
//! - [`surface`]: the free surface (buoyant components as spheres, their immersed fractions)
//!   and [`floating`]: the floating equilibrium.
//! - [`hull`]: the bare hull driven from outside (tank water masses in).
//! - [`maneuver`]: the whole vehicle, body and two actuators in either pump topology.
//! - [`scenario`]: scenario tables and files, turned into timed input plans.
//! - [`analysis`]: the design analyses of docs/model.md §4–6 (fill limit, force, venting,
//!   efficiency, compressed-air comparison, tank sizing).
//! - [`words`]: plain-data serialisation of a run's dynamic state (for FMU states).
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod actuator;
pub mod analysis;
pub mod events;
pub mod floating;
pub mod hull;
pub mod maneuver;
pub mod ode;
pub mod params;
pub mod scenario;
pub mod sim;
pub mod surface;
pub mod tank;
pub mod vehicle;
pub mod words;
