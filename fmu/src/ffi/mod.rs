//! The FMI 2.0 C interface: all 34 common and Co-Simulation `fmi2*` functions; the FMI 3.0
//! one in [`fmi3`], over the same instance and sharing this shim.
//!
//! This is the crate's only `unsafe` code, and it is thin: each function checks its pointers
//! (a NULL instance or a NULL array with n > 0 is fmi2Error; a NULL array with n = 0 reads or
//! writes nothing), turns C arguments into Rust values, and calls the safe [`Instance`](crate::instance::Instance) method
//! inside `catch_unwind`, so that no panic crosses the boundary (a caught panic is logged and
//! returned as fmi2Error). The allowed states of every call are checked by the instance.
//!
//! The C types are written out from the FMI 2.0 headers in [`types`] rather than generated, so
//! building needs no libclang; tests/abi.rs checks every exported signature against the `fmi`
//! crate's generated bindings. What every function shares (pointer checks, the state check,
//! `catch_unwind`, the logger) is in `shim.rs`; the functions are in `lifecycle.rs`,
//! `values.rs`, `states.rs` and `step.rs`.
#![allow(unsafe_code)]

pub mod fmi3;
mod lifecycle;
mod shim;
pub(crate) mod states;
mod step;
pub mod types;
mod values;

pub use lifecycle::*;
pub use states::*;
pub use step::*;
pub use types::*;
pub use values::*;

/// The names of the exported functions (tests compare them with the binary's symbols).
pub const EXPORTED: [&str; 34] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];
