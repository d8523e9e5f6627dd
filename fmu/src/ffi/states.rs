//! FMU states: get, set, free, serialise, deserialise.

use super::shim::{arr, arr_mut, call};
use super::types::{Fmi2Byte, Fmi2Component, Fmi2FmuState, Fmi2Status};
use crate::snapshot::Snapshot;
use crate::state::{Status, mask};

/// fmi2GetFMUstate.
///
/// # Safety
/// `c` a live instance; `state` NULL or pointing to NULL or to a state of this library not
/// yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status {
    // SAFETY: instance and pointers by the contract.
    unsafe {
        call(c, "fmi2GetFMUstate", mask::ANY, |inst| {
            if state.is_null() {
                return inst.fail("fmi2GetFMUstate", "FMUstate is NULL");
            }
            let snap = inst.snapshot();
            if (*state).is_null() {
                *state = Box::into_raw(Box::new(snap)) as Fmi2FmuState;
            } else {
                // Reuse a state handed out before (FMI 2.0 §2.1.8).
                *(*state as *mut Snapshot) = snap;
            }
            Status::Ok
        })
    }
}

/// fmi2SetFMUstate.
///
/// # Safety
/// `c` a live instance; `state` NULL or a state of this library not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: Fmi2Component, state: Fmi2FmuState) -> Fmi2Status {
    // SAFETY: instance and pointer by the contract.
    unsafe {
        call(c, "fmi2SetFMUstate", mask::ANY, |inst| {
            if state.is_null() {
                return inst.fail("fmi2SetFMUstate", "FMUstate is NULL");
            }
            let snap = &*(state as *const Snapshot);
            inst.restore(snap)
        })
    }
}

/// fmi2FreeFMUstate.
///
/// # Safety
/// `c` a live instance; `state` NULL or pointing to NULL or to a state not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: Fmi2Component,
    state: *mut Fmi2FmuState,
) -> Fmi2Status {
    // SAFETY: instance and pointers by the contract.
    unsafe {
        call(c, "fmi2FreeFMUstate", mask::ANY, |_| {
            if !state.is_null() && !(*state).is_null() {
                drop(Box::from_raw(*state as *mut Snapshot));
                *state = std::ptr::null_mut();
            }
            Status::Ok
        })
    }
}

/// fmi2SerializedFMUstateSize.
///
/// # Safety
/// `c` a live instance; `state` a state not yet freed; `size` writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: Fmi2Component,
    state: Fmi2FmuState,
    size: *mut usize,
) -> Fmi2Status {
    // SAFETY: instance and pointers by the contract.
    unsafe {
        call(c, "fmi2SerializedFMUstateSize", mask::ANY, |inst| {
            if state.is_null() || size.is_null() {
                return inst.fail("fmi2SerializedFMUstateSize", "FMUstate or size is NULL");
            }
            *size = (*(state as *const Snapshot)).to_bytes().len();
            Status::Ok
        })
    }
}

/// fmi2SerializeFMUstate.
///
/// # Safety
/// `c` a live instance; `state` a state not yet freed; `bytes` `size` writable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: Fmi2Component,
    state: Fmi2FmuState,
    bytes: *mut Fmi2Byte,
    size: usize,
) -> Fmi2Status {
    // SAFETY: instance and pointers by the contract.
    unsafe {
        call(c, "fmi2SerializeFMUstate", mask::ANY, |inst| {
            if state.is_null() {
                return inst.fail("fmi2SerializeFMUstate", "FMUstate is NULL");
            }
            let data = (*(state as *const Snapshot)).to_bytes();
            if size < data.len() {
                let msg = format!(
                    "buffer of {size} bytes for a state of {} bytes (ask fmi2SerializedFMUstateSize)",
                    data.len()
                );
                return inst.fail("fmi2SerializeFMUstate", &msg);
            }
            let Some(out) = arr_mut(bytes as *mut u8, data.len()) else {
                return inst.fail("fmi2SerializeFMUstate", "serializedState is NULL");
            };
            out.copy_from_slice(&data);
            Status::Ok
        })
    }
}

/// fmi2DeSerializeFMUstate.
///
/// # Safety
/// `c` a live instance; `bytes` `size` readable bytes; `state` writable, pointing to NULL or
/// to a state not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: Fmi2Component,
    bytes: *const Fmi2Byte,
    size: usize,
    state: *mut Fmi2FmuState,
) -> Fmi2Status {
    // SAFETY: instance and pointers by the contract.
    unsafe {
        call(c, "fmi2DeSerializeFMUstate", mask::ANY, |inst| {
            if state.is_null() {
                return inst.fail("fmi2DeSerializeFMUstate", "FMUstate is NULL");
            }
            let Some(data) = arr(bytes as *const u8, size) else {
                return inst.fail("fmi2DeSerializeFMUstate", "serializedState is NULL");
            };
            match inst.deserialize(data) {
                Ok(snap) => {
                    if (*state).is_null() {
                        *state = Box::into_raw(Box::new(snap)) as Fmi2FmuState;
                    } else {
                        *(*state as *mut Snapshot) = snap;
                    }
                    Status::Ok
                }
                Err(e) => inst.fail("fmi2DeSerializeFMUstate", &format!("refused: {e}")),
            }
        })
    }
}
