//! FMU states: get, set, free, serialise, deserialise — the same [`Snapshot`](crate::snapshot::Snapshot)
//! and the same versioned, checksummed bytes as FMI 2.0 (the shared functions of
//! `ffi/states.rs`).

use super::types::{Fmi3Byte, Fmi3FmuState, Fmi3Instance, Fmi3Status};
use crate::ffi::states;
use crate::state::mask3;

/// fmi3GetFMUState.
///
/// # Safety
/// `c` a live instance; `state` NULL or pointing to NULL or to a state of this library not
/// yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetFMUState(c: Fmi3Instance, state: *mut Fmi3FmuState) -> Fmi3Status {
    // SAFETY: forwarded contract.
    unsafe { states::get(c, "fmi3GetFMUState", mask3::ANY, state) }
}

/// fmi3SetFMUState.
///
/// # Safety
/// `c` a live instance; `state` NULL or a state of this library not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetFMUState(c: Fmi3Instance, state: Fmi3FmuState) -> Fmi3Status {
    // SAFETY: forwarded contract.
    unsafe { states::set(c, "fmi3SetFMUState", mask3::ANY, state) }
}

/// fmi3FreeFMUState.
///
/// # Safety
/// `c` a live instance; `state` NULL or pointing to NULL or to a state not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3FreeFMUState(c: Fmi3Instance, state: *mut Fmi3FmuState) -> Fmi3Status {
    // SAFETY: forwarded contract.
    unsafe { states::free(c, "fmi3FreeFMUState", mask3::ANY, state) }
}

/// fmi3SerializedFMUStateSize.
///
/// # Safety
/// `c` a live instance; `state` a state not yet freed; `size` writable.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    c: Fmi3Instance,
    state: Fmi3FmuState,
    size: *mut usize,
) -> Fmi3Status {
    // SAFETY: forwarded contract.
    unsafe { states::size(c, "fmi3SerializedFMUStateSize", mask3::ANY, state, size) }
}

/// fmi3SerializeFMUState.
///
/// # Safety
/// `c` a live instance; `state` a state not yet freed; `bytes` `size` writable bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    c: Fmi3Instance,
    state: Fmi3FmuState,
    bytes: *mut Fmi3Byte,
    size: usize,
) -> Fmi3Status {
    // SAFETY: forwarded contract.
    unsafe { states::serialize(c, "fmi3SerializeFMUState", mask3::ANY, state, bytes, size) }
}

/// fmi3DeserializeFMUState.
///
/// # Safety
/// `c` a live instance; `bytes` `size` readable bytes; `state` writable, pointing to NULL or
/// to a state not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    c: Fmi3Instance,
    bytes: *const Fmi3Byte,
    size: usize,
    state: *mut Fmi3FmuState,
) -> Fmi3Status {
    // SAFETY: forwarded contract.
    unsafe { states::deserialize(c, "fmi3DeserializeFMUState", mask3::ANY, bytes, size, state) }
}
