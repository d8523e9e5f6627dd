//! The C types of the FMI 3.0 headers (fmi3PlatformTypes.h, fmi3FunctionTypes.h), written
//! out (building needs no libclang) and checked against the `fmi` crate's bindings by
//! tests/abi3.rs.

use std::ffi::{c_char, c_uint, c_void};

/// fmi3Instance.
pub type Fmi3Instance = *mut c_void;
/// fmi3InstanceEnvironment.
pub type Fmi3InstanceEnvironment = *mut c_void;
/// fmi3FMUState.
pub type Fmi3FmuState = *mut c_void;
/// fmi3ValueReference.
pub type Fmi3ValueReference = u32;
/// fmi3Float32.
pub type Fmi3Float32 = f32;
/// fmi3Float64.
pub type Fmi3Float64 = f64;
/// fmi3Int8.
pub type Fmi3Int8 = i8;
/// fmi3UInt8.
pub type Fmi3UInt8 = u8;
/// fmi3Int16.
pub type Fmi3Int16 = i16;
/// fmi3UInt16.
pub type Fmi3UInt16 = u16;
/// fmi3Int32.
pub type Fmi3Int32 = i32;
/// fmi3UInt32.
pub type Fmi3UInt32 = u32;
/// fmi3Int64.
pub type Fmi3Int64 = i64;
/// fmi3UInt64.
pub type Fmi3UInt64 = u64;
/// fmi3Boolean: C `bool`. Arrays of it coming from the importer are read as bytes (any
/// non-zero byte true), never as Rust `bool`s.
pub type Fmi3Boolean = bool;
/// fmi3Char.
pub type Fmi3Char = c_char;
/// fmi3String.
pub type Fmi3String = *const Fmi3Char;
/// fmi3Byte.
pub type Fmi3Byte = u8;
/// fmi3Binary.
pub type Fmi3Binary = *const Fmi3Byte;
/// fmi3Clock.
pub type Fmi3Clock = bool;
/// fmi3Status. The C enums are `unsigned int` on the System V targets these FMUs are built
/// for (an enum without negative values), as the `fmi` crate's bindings see them.
pub type Fmi3Status = c_uint;
/// fmi3DependencyKind (the C enum, as [`Fmi3Status`]).
pub type Fmi3DependencyKind = c_uint;
/// fmi3IntervalQualifier (the C enum, as [`Fmi3Status`]).
pub type Fmi3IntervalQualifier = c_uint;

/// fmi3LogMessageCallback: `(instanceEnvironment, status, category, message)`.
pub type Fmi3LogMessageCallback =
    Option<unsafe extern "C" fn(Fmi3InstanceEnvironment, Fmi3Status, Fmi3String, Fmi3String)>;

/// fmi3IntermediateUpdateCallback (never called: providesIntermediateUpdate = false).
pub type Fmi3IntermediateUpdateCallback = Option<
    unsafe extern "C" fn(
        Fmi3InstanceEnvironment,
        Fmi3Float64,
        Fmi3Boolean,
        Fmi3Boolean,
        Fmi3Boolean,
        Fmi3Boolean,
        *mut Fmi3Boolean,
        *mut Fmi3Float64,
    ),
>;

/// fmi3ClockUpdateCallback (Scheduled Execution, which these FMUs do not support).
pub type Fmi3ClockUpdateCallback = Option<unsafe extern "C" fn(Fmi3InstanceEnvironment)>;
/// fmi3LockPreemptionCallback (Scheduled Execution).
pub type Fmi3LockPreemptionCallback = Option<unsafe extern "C" fn()>;
/// fmi3UnlockPreemptionCallback (Scheduled Execution).
pub type Fmi3UnlockPreemptionCallback = Option<unsafe extern "C" fn()>;
