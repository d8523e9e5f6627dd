//! # vbs-control
//!
//! Depth and pitch hold with the VBS alone (docs/model.md §13): the controller of the two
//! tanks, pure (measurements and setpoints in, actuator commands out; no I/O, no `unsafe`),
//! designed from a parameter set; a plain PID baseline beside it; and the closed loop that
//! runs either with the vehicle model.
//!
//! - [`Controller`]: `new(&Params, Design)`, `step(&Measurement, &Setpoint) -> Command`, its
//!   [`State`] serialisable.
//! - [`plant`]: the numbers the law is designed from, from the params.
//! - [`observer`]: the water dead-reckoned, heave and pitch Kalman filters.
//! - [`law`]: the project's cascade; [`pid`]: the baseline; [`servo`]: the water servo both
//!   drive, within the actuator's limits.
//! - [`closed_loop`]: the vehicle model with the controller in the loop (sensors, noise,
//!   latency, disturbances); [`hold`]: scenario files with setpoints and the hold's figures.
#![forbid(unsafe_code)]
#![deny(missing_docs)]

pub mod closed_loop;
pub mod controller;
pub mod hold;
pub mod law;
pub mod observer;
pub mod pid;
pub mod plant;
pub mod servo;
pub mod types;

pub use controller::{Controller, Design, DesignError, LawKind, State, Status};
pub use types::{Command, Measurement, Setpoint};
