//! What every exported function shares: C strings and arrays checked into Rust values, the
//! instance looked up, its state checked and the call run inside `catch_unwind`, and the
//! host's logger wrapped as a log sink.

use super::types::{ERROR, Fmi2CallbackFunctions, Fmi2Component, Fmi2Status, Fmi2String};
use crate::instance::Instance;
use crate::logging::LogSink;
use crate::state::Status;
use std::ffi::{CStr, CString};
use std::panic::{AssertUnwindSafe, catch_unwind};

/// A C string argument as `&str` (NULL or invalid UTF-8 is None).
///
/// # Safety
/// `p` is NULL or points to a NUL-terminated string valid for the call.
pub(crate) unsafe fn str_arg<'a>(p: Fmi2String) -> Option<&'a str> {
    if p.is_null() {
        return None;
    }
    // SAFETY: non-NULL and NUL-terminated by the caller's contract (FMI 2.0 §2.1.2).
    unsafe { CStr::from_ptr(p) }.to_str().ok()
}

/// An input array: None for NULL with n > 0 (an error), empty for n = 0.
///
/// # Safety
/// `p` is NULL or points to `n` valid elements for the duration of the call.
pub(crate) unsafe fn arr<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        return Some(&[]);
    }
    if p.is_null() {
        return None;
    }
    // SAFETY: non-NULL, `n` elements by the caller's contract.
    Some(unsafe { std::slice::from_raw_parts(p, n) })
}

/// An output array (see [`arr`]).
///
/// # Safety
/// `p` is NULL or points to `n` writable elements for the duration of the call.
pub(crate) unsafe fn arr_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        return Some(&mut []);
    }
    if p.is_null() {
        return None;
    }
    // SAFETY: non-NULL, `n` writable elements by the caller's contract.
    Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
}

/// Run `f` on the instance behind `c` after checking its state against `allowed`; catch
/// panics.
///
/// # Safety
/// `c` is NULL or a pointer returned by [`fmi2Instantiate`] and not yet freed, used by one
/// thread at a time (FMI 2.0 §2.1.5).
#[inline]
pub(crate) unsafe fn call(
    c: Fmi2Component,
    function: &str,
    allowed: u32,
    f: impl FnOnce(&mut Instance) -> Status,
) -> Fmi2Status {
    if c.is_null() {
        return ERROR;
    }
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: see the function's contract; the pointer came from Box::into_raw.
        let inst = unsafe { &mut *(c as *mut Instance) };
        match inst.check_state(function, allowed) {
            Ok(()) => f(inst),
            Err(s) => s,
        }
    }));
    match outcome {
        Ok(s) => s as Fmi2Status,
        Err(_) => {
            let _ = catch_unwind(AssertUnwindSafe(|| {
                // SAFETY: as above; the instance's data is plain Rust and still valid.
                let inst = unsafe { &mut *(c as *mut Instance) };
                inst.fail(
                    function,
                    "internal error: a panic was caught at the FMI boundary",
                );
            }));
            ERROR
        }
    }
}

/// Build the log sink calling the host's logger with a `"%s"` format only.
pub(super) fn sink(functions: &Fmi2CallbackFunctions, name: &str) -> Option<LogSink> {
    let logger = functions.logger?;
    let env = functions.component_environment;
    let name = CString::new(name.replace('\0', " ")).ok()?;
    Some(Box::new(
        move |status: Status, category: &str, msg: &str| {
            let (Ok(cat), Ok(m)) = (
                CString::new(category.replace('\0', " ")),
                CString::new(msg.replace('\0', " ")),
            ) else {
                return;
            };
            // SAFETY: the host gave this logger and environment at fmi2Instantiate, valid for the
            // instance's life; every string passed is NUL-terminated and outlives the call; the
            // format is a literal "%s" with exactly one string argument.
            unsafe {
                logger(
                    env,
                    name.as_ptr(),
                    status as Fmi2Status,
                    cat.as_ptr(),
                    c"%s".as_ptr(),
                    m.as_ptr(),
                )
            };
        },
    ))
}
