//! The C types of the FMI 2.0 headers (fmi2TypesPlatform.h, fmi2FunctionTypes.h), written
//! out (building needs no libclang) and checked against the `fmi` crate's bindings by
//! tests/abi.rs.

use crate::state::Status;
use std::ffi::{c_char, c_int, c_uint, c_void};

/// fmi2Component.
pub type Fmi2Component = *mut c_void;
/// fmi2ComponentEnvironment.
pub type Fmi2ComponentEnvironment = *mut c_void;
/// fmi2FMUstate.
pub type Fmi2FmuState = *mut c_void;
/// fmi2ValueReference.
pub type Fmi2ValueReference = u32;
/// fmi2Real.
pub type Fmi2Real = f64;
/// fmi2Integer.
pub type Fmi2Integer = c_int;
/// fmi2Boolean.
pub type Fmi2Boolean = c_int;
/// fmi2String.
pub type Fmi2String = *const c_char;
/// fmi2Byte.
pub type Fmi2Byte = c_char;
/// fmi2Status. The C enums are `unsigned int` on the System V targets these FMUs are built
/// for (an enum without negative values), as the `fmi` crate's bindings see them.
pub type Fmi2Status = c_uint;
/// fmi2Type (the C enum, as [`Fmi2Status`]).
pub type Fmi2Type = c_uint;
/// fmi2StatusKind (the C enum, as [`Fmi2Status`]).
pub type Fmi2StatusKind = c_uint;

/// fmi2CallbackLogger: `(env, instanceName, status, category, message, ...)`.
pub type Fmi2CallbackLogger = Option<
    unsafe extern "C" fn(
        Fmi2ComponentEnvironment,
        Fmi2String,
        Fmi2Status,
        Fmi2String,
        Fmi2String,
        ...
    ),
>;

/// fmi2CallbackFunctions.
#[repr(C)]
pub struct Fmi2CallbackFunctions {
    /// The logger.
    pub logger: Fmi2CallbackLogger,
    /// allocateMemory (never used: canNotUseMemoryManagementFunctions).
    pub allocate_memory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    /// freeMemory (never used).
    pub free_memory: Option<unsafe extern "C" fn(*mut c_void)>,
    /// stepFinished (asynchronous steps are not supported).
    pub step_finished: Option<unsafe extern "C" fn(Fmi2ComponentEnvironment, Fmi2Status)>,
    /// The environment pointer handed back to the logger.
    pub component_environment: Fmi2ComponentEnvironment,
}

/// fmi2CoSimulation.
pub const FMI2_CO_SIMULATION: Fmi2Type = 1;
pub(super) const ERROR: Fmi2Status = Status::Error as Fmi2Status;
pub(super) const OK: Fmi2Status = Status::Ok as Fmi2Status;
