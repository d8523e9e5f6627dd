//! The speed yardstick of issue 27: the vehicle of `vbs simulate` integrated by SUNDIALS CVODE
//! (BDF, Newton iteration, the dense direct linear solver), driving the model's own right-hand
//! side, analytic Jacobian and event functions, with the hybrid driver's mode changes applied
//! at CVODE's roots and CVODE restarted there (`CVodeReInit`), and the same tolerances as vbs
//! (`rtol`, and `rtol × scale_i` absolute per state). Only the integrators differ.
//!
//! - [`sundials`]: the thin FFI layer (the crate's only `unsafe`);
//! - [`driver`]: a plan of inputs through CVODE, as [`vbs_model::sim::Stepper::run_plan`]
//!   runs it through Rodas5P;
//! - [`runs`]: the five runs of the speed bench, their reference and the error measure of the
//!   SciPy comparison (tests/bench/compare.py), the choice of a tolerance from a grid.
//!
//! The benchmark is `cargo run --release -p vbs-cvode-bench -- [--json]` (scripts/bench.sh
//! runs it).

pub mod driver;
pub mod runs;
pub mod sundials;
