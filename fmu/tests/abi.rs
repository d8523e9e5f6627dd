//! The 34 exported functions against the FMI 2.0 headers as the `fmi` crate's bindings see
//! them (bindgen of the standard's fmi2Functions.h, feature fmi2). Each export is assigned to
//! the binding's function-pointer type, so an export whose parameter or return types differ
//! from the header's fails to build this test. The one struct the exports take,
//! fmi2CallbackFunctions, is ours (building the FMU needs no libclang): it is checked field by
//! field against the binding's, in type and in layout.
#![allow(non_snake_case, unsafe_code)] // the binding's field names; C strings read back

use fmi::fmi2::binding as b;
use std::ffi::CStr;
use std::mem::{align_of, offset_of, size_of};
use vbs_fmu::ffi;

/// Each `export: binding type` pair is checked at compile time; the names are kept for the
/// completeness test.
macro_rules! exports_of_binding_types {
    ($($f:ident: $ty:ident),+ $(,)?) => {
        /// Every export, each of its binding's type (assigned, so a mismatch does not build).
        const CHECKED: &[(&str, fn())] = &[$((stringify!($f), || {
            let _: b::$ty = Some(ffi::$f);
        })),+];
    };
}

exports_of_binding_types! {
    fmi2GetTypesPlatform: fmi2GetTypesPlatformTYPE,
    fmi2GetVersion: fmi2GetVersionTYPE,
    fmi2SetDebugLogging: fmi2SetDebugLoggingTYPE,
    fmi2FreeInstance: fmi2FreeInstanceTYPE,
    fmi2SetupExperiment: fmi2SetupExperimentTYPE,
    fmi2EnterInitializationMode: fmi2EnterInitializationModeTYPE,
    fmi2ExitInitializationMode: fmi2ExitInitializationModeTYPE,
    fmi2Terminate: fmi2TerminateTYPE,
    fmi2Reset: fmi2ResetTYPE,
    fmi2GetReal: fmi2GetRealTYPE,
    fmi2GetInteger: fmi2GetIntegerTYPE,
    fmi2GetBoolean: fmi2GetBooleanTYPE,
    fmi2GetString: fmi2GetStringTYPE,
    fmi2SetReal: fmi2SetRealTYPE,
    fmi2SetInteger: fmi2SetIntegerTYPE,
    fmi2SetBoolean: fmi2SetBooleanTYPE,
    fmi2SetString: fmi2SetStringTYPE,
    fmi2GetFMUstate: fmi2GetFMUstateTYPE,
    fmi2SetFMUstate: fmi2SetFMUstateTYPE,
    fmi2FreeFMUstate: fmi2FreeFMUstateTYPE,
    fmi2SerializedFMUstateSize: fmi2SerializedFMUstateSizeTYPE,
    fmi2SerializeFMUstate: fmi2SerializeFMUstateTYPE,
    fmi2DeSerializeFMUstate: fmi2DeSerializeFMUstateTYPE,
    fmi2GetDirectionalDerivative: fmi2GetDirectionalDerivativeTYPE,
    fmi2SetRealInputDerivatives: fmi2SetRealInputDerivativesTYPE,
    fmi2GetRealOutputDerivatives: fmi2GetRealOutputDerivativesTYPE,
    fmi2DoStep: fmi2DoStepTYPE,
    fmi2CancelStep: fmi2CancelStepTYPE,
    fmi2GetStatus: fmi2GetStatusTYPE,
    fmi2GetRealStatus: fmi2GetRealStatusTYPE,
    fmi2GetIntegerStatus: fmi2GetIntegerStatusTYPE,
    fmi2GetBooleanStatus: fmi2GetBooleanStatusTYPE,
    fmi2GetStringStatus: fmi2GetStringStatusTYPE,
}

/// fmi2InstantiateTYPE with the binding's fmi2CallbackFunctions replaced by ours, which
/// [`callbacks_are_the_bindings`] and [`LAYOUT`] prove to be the same struct.
type InstantiateTYPE = unsafe extern "C" fn(
    instanceName: b::fmi2String,
    fmuType: b::fmi2Type,
    fmuGUID: b::fmi2String,
    fmuResourceLocation: b::fmi2String,
    functions: *const ffi::Fmi2CallbackFunctions,
    visible: b::fmi2Boolean,
    loggingOn: b::fmi2Boolean,
) -> b::fmi2Component;

const INSTANTIATE: (&str, InstantiateTYPE) = ("fmi2Instantiate", ffi::fmi2Instantiate);

/// The binding's callbacks as ours: every field named (no `..`: the binding has no other),
/// each moved into a field of ours (so of the same type), ours built whole (so it has no other).
fn callbacks_are_the_bindings(c: b::fmi2CallbackFunctions) -> ffi::Fmi2CallbackFunctions {
    let b::fmi2CallbackFunctions {
        logger,
        allocateMemory,
        freeMemory,
        stepFinished,
        componentEnvironment,
    } = c;
    ffi::Fmi2CallbackFunctions {
        logger,
        allocate_memory: allocateMemory,
        free_memory: freeMemory,
        step_finished: stepFinished,
        component_environment: componentEnvironment,
    }
}

/// Size, alignment and the offset of every field agree (checked when this test builds).
const LAYOUT: () = {
    type B = b::fmi2CallbackFunctions;
    type O = ffi::Fmi2CallbackFunctions;
    assert!(size_of::<B>() == size_of::<O>());
    assert!(align_of::<B>() == align_of::<O>());
    assert!(offset_of!(B, logger) == offset_of!(O, logger));
    assert!(offset_of!(B, allocateMemory) == offset_of!(O, allocate_memory));
    assert!(offset_of!(B, freeMemory) == offset_of!(O, free_memory));
    assert!(offset_of!(B, stepFinished) == offset_of!(O, step_finished));
    assert!(offset_of!(B, componentEnvironment) == offset_of!(O, component_environment));
};

#[test]
fn every_export_is_checked_once_against_its_binding_type() {
    let () = LAYOUT;
    for (_, check) in CHECKED {
        check();
    }
    let mut names: Vec<&str> = CHECKED.iter().map(|(n, _)| *n).collect();
    names.push(INSTANTIATE.0);
    names.sort_unstable();
    names.dedup();
    let mut exported = ffi::EXPORTED.to_vec();
    exported.sort_unstable();
    assert_eq!(names, exported, "each of the 34 exports, once");
    assert_eq!(names.len(), 34);
}

#[test]
fn the_binding_callbacks_pass_through_unchanged() {
    let env = 0x5eed_usize as *mut std::ffi::c_void;
    let c = b::fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: env,
    };
    let ours = callbacks_are_the_bindings(c);
    assert_eq!(ours.component_environment, env);
    assert!(ours.logger.is_none() && ours.step_finished.is_none());
}

#[test]
fn constants_and_strings_are_the_headers() {
    use vbs_fmu::state::Status;
    assert_eq!(ffi::FMI2_CO_SIMULATION, b::fmi2Type_fmi2CoSimulation);
    for (ours, theirs) in [
        (Status::Ok, b::fmi2Status_fmi2OK),
        (Status::Warning, b::fmi2Status_fmi2Warning),
        (Status::Discard, b::fmi2Status_fmi2Discard),
        (Status::Error, b::fmi2Status_fmi2Error),
        (Status::Fatal, b::fmi2Status_fmi2Fatal),
    ] {
        assert_eq!(ours as ffi::Fmi2Status, theirs, "{ours:?}");
    }
    // SAFETY: both return pointers to static NUL-terminated strings.
    let (platform, version) = unsafe {
        (
            CStr::from_ptr(ffi::fmi2GetTypesPlatform()),
            CStr::from_ptr(ffi::fmi2GetVersion()),
        )
    };
    assert_eq!(platform.to_bytes_with_nul(), b::fmi2TypesPlatform);
    assert_eq!(version.to_bytes_with_nul(), b::fmi2Version);
}
