//! FMU states: get, set, free, serialise, deserialise. The work is shared by FMI 2.0 and 3.0
//! (the same [`Snapshot`], the same bytes): the `fmi2*` exports here and the `fmi3*` ones in
//! [`super::fmi3`] call the same functions with their names and masks.

use super::shim::{arr, arr_mut, call};
use super::types::{Fmi2Byte, Fmi2Component, Fmi2FmuState, Fmi2Status};
use crate::snapshot::Snapshot;
use crate::state::{Status, mask};
use std::ffi::{c_uint, c_void};

/// The message for a NULL state, in the standard's spelling of the function `f`'s version
/// (FMI 2.0 `FMUstate`, FMI 3.0 `FMUState`).
fn null_state(f: &str) -> &'static str {
    if f.starts_with("fmi3") {
        "FMUState is NULL"
    } else {
        "FMUstate is NULL"
    }
}

/// Get a state into `*state` (a new one, or the one it points to reused).
///
/// # Safety
/// `c` a live instance; `state` NULL or pointing to NULL or to a state of this library not
/// yet freed.
pub(crate) unsafe fn get(c: *mut c_void, f: &str, allowed: u32, state: *mut *mut c_void) -> c_uint {
    // SAFETY: instance and pointers by the contract.
    unsafe {
        call(c, f, allowed, |inst| {
            if state.is_null() {
                return inst.fail(f, null_state(f));
            }
            let snap = inst.snapshot();
            if (*state).is_null() {
                *state = Box::into_raw(Box::new(snap)) as *mut c_void;
            } else {
                // Reuse a state handed out before (FMI 2.0 §2.1.8, FMI 3.0 §2.3.8).
                *(*state as *mut Snapshot) = snap;
            }
            Status::Ok
        })
    }
}

/// Restore `state`.
///
/// # Safety
/// `c` a live instance; `state` NULL or a state of this library not yet freed.
pub(crate) unsafe fn set(c: *mut c_void, f: &str, allowed: u32, state: *mut c_void) -> c_uint {
    // SAFETY: instance and pointer by the contract.
    unsafe {
        call(c, f, allowed, |inst| {
            if state.is_null() {
                return inst.fail(f, null_state(f));
            }
            inst.restore(&*(state as *const Snapshot))
        })
    }
}

/// Free `*state` and set it to NULL.
///
/// # Safety
/// `c` a live instance; `state` NULL or pointing to NULL or to a state not yet freed.
pub(crate) unsafe fn free(
    c: *mut c_void,
    f: &str,
    allowed: u32,
    state: *mut *mut c_void,
) -> c_uint {
    // SAFETY: instance and pointers by the contract.
    unsafe {
        call(c, f, allowed, |_| {
            if !state.is_null() && !(*state).is_null() {
                drop(Box::from_raw(*state as *mut Snapshot));
                *state = std::ptr::null_mut();
            }
            Status::Ok
        })
    }
}

/// The serialised size of `state` into `*size`.
///
/// # Safety
/// `c` a live instance; `state` a state not yet freed; `size` writable.
pub(crate) unsafe fn size(
    c: *mut c_void,
    f: &str,
    allowed: u32,
    state: *mut c_void,
    size: *mut usize,
) -> c_uint {
    // SAFETY: instance and pointers by the contract.
    unsafe {
        call(c, f, allowed, |inst| {
            if state.is_null() || size.is_null() {
                return inst.fail(f, "FMUstate or size is NULL");
            }
            *size = (*(state as *const Snapshot)).to_bytes().len();
            Status::Ok
        })
    }
}

/// Serialise `state` into the `size` bytes at `bytes`.
///
/// # Safety
/// `c` a live instance; `state` a state not yet freed; `bytes` `size` writable bytes.
pub(crate) unsafe fn serialize(
    c: *mut c_void,
    f: &str,
    allowed: u32,
    state: *mut c_void,
    bytes: *mut u8,
    size: usize,
) -> c_uint {
    // SAFETY: instance and pointers by the contract.
    unsafe {
        call(c, f, allowed, |inst| {
            if state.is_null() {
                return inst.fail(f, null_state(f));
            }
            let data = (*(state as *const Snapshot)).to_bytes();
            if size < data.len() {
                let msg = format!(
                    "buffer of {size} bytes for a state of {} bytes (ask for the serialized size first)",
                    data.len()
                );
                return inst.fail(f, &msg);
            }
            let Some(out) = arr_mut(bytes, data.len()) else {
                return inst.fail(f, "serializedState is NULL");
            };
            out.copy_from_slice(&data);
            Status::Ok
        })
    }
}

/// Deserialise the `size` bytes at `bytes` into `*state` (a new one, or the one it points
/// to reused).
///
/// # Safety
/// `c` a live instance; `bytes` `size` readable bytes; `state` writable, pointing to NULL or
/// to a state not yet freed.
pub(crate) unsafe fn deserialize(
    c: *mut c_void,
    f: &str,
    allowed: u32,
    bytes: *const u8,
    size: usize,
    state: *mut *mut c_void,
) -> c_uint {
    // SAFETY: instance and pointers by the contract.
    unsafe {
        call(c, f, allowed, |inst| {
            if state.is_null() {
                return inst.fail(f, null_state(f));
            }
            let Some(data) = arr(bytes, size) else {
                return inst.fail(f, "serializedState is NULL");
            };
            match inst.deserialize(data) {
                Ok(snap) => {
                    if (*state).is_null() {
                        *state = Box::into_raw(Box::new(snap)) as *mut c_void;
                    } else {
                        *(*state as *mut Snapshot) = snap;
                    }
                    Status::Ok
                }
                Err(e) => inst.fail(f, &format!("refused: {e}")),
            }
        })
    }
}

/// fmi2GetFMUstate.
///
/// # Safety
/// `c` a live instance; `state` NULL or pointing to NULL or to a state of this library not
/// yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(c: Fmi2Component, state: *mut Fmi2FmuState) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { get(c, "fmi2GetFMUstate", mask::ANY, state) }
}

/// fmi2SetFMUstate.
///
/// # Safety
/// `c` a live instance; `state` NULL or a state of this library not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: Fmi2Component, state: Fmi2FmuState) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { set(c, "fmi2SetFMUstate", mask::ANY, state) }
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
    // SAFETY: forwarded contract.
    unsafe { free(c, "fmi2FreeFMUstate", mask::ANY, state) }
}

/// fmi2SerializedFMUstateSize.
///
/// # Safety
/// `c` a live instance; `state` a state not yet freed; `size` writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: Fmi2Component,
    state: Fmi2FmuState,
    size_out: *mut usize,
) -> Fmi2Status {
    // SAFETY: forwarded contract.
    unsafe { size(c, "fmi2SerializedFMUstateSize", mask::ANY, state, size_out) }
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
    // SAFETY: forwarded contract.
    unsafe {
        serialize(
            c,
            "fmi2SerializeFMUstate",
            mask::ANY,
            state,
            bytes as *mut u8,
            size,
        )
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
    // SAFETY: forwarded contract.
    unsafe {
        deserialize(
            c,
            "fmi2DeSerializeFMUstate",
            mask::ANY,
            bytes as *const u8,
            size,
            state,
        )
    }
}
