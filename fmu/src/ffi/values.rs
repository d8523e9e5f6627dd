//! fmi2Get* and fmi2Set* of values (Real, Integer and Boolean; the FMUs have no String
//! variables).

use super::shim::{arr, arr_mut, call};
use super::types::{
    Fmi2Boolean, Fmi2Component, Fmi2Integer, Fmi2Real, Fmi2Status, Fmi2String, Fmi2ValueReference,
};
use crate::instance::Instance;
use crate::state::{Status, mask};
use crate::vars::Type;
use std::ffi::c_int;

/// Shared by the typed getters and setters: after the state check, `f` gets the instance, the
/// function's name, the value references and the values (`value`: already a slice, None for
/// NULL); either NULL with n > 0 is an error.
///
/// # Safety
/// As the accessors.
#[inline]
unsafe fn with_values<A>(
    c: Fmi2Component,
    function: &str,
    allowed: u32,
    vr: *const Fmi2ValueReference,
    n: usize,
    value: Option<A>,
    f: impl FnOnce(&mut Instance, &str, &[Fmi2ValueReference], A) -> Status,
) -> Fmi2Status {
    // SAFETY: array by the contract.
    let vrs = unsafe { arr(vr, n) };
    // SAFETY: instance by the contract.
    unsafe {
        call(c, function, allowed, |inst| {
            let (Some(vrs), Some(value)) = (vrs, value) else {
                return inst.fail(function, "vr or value is NULL with nvr > 0");
            };
            f(inst, function, vrs, value)
        })
    }
}

/// A typed getter on checked slices: each value converted with `put`; `out` is written only
/// when the whole call succeeds.
#[inline]
fn get_into<T>(
    inst: &mut Instance,
    function: &str,
    ty: Type,
    vrs: &[Fmi2ValueReference],
    out: &mut [T],
    put: impl Fn(f64) -> T,
) -> Status {
    inst.get_each(function, ty, vrs, |k, x| out[k] = put(x))
}

/// A typed setter on checked slices: each value converted with `take`.
#[inline]
fn set_from<T: Copy>(
    inst: &mut Instance,
    function: &str,
    ty: Type,
    vrs: &[Fmi2ValueReference],
    vals: &[T],
    take: impl Fn(T) -> f64,
) -> Status {
    let v: Vec<f64> = vals.iter().map(|x| take(*x)).collect();
    inst.set(function, ty, vrs, &v)
}

/// One getter or setter of a type the FMUs have variables of: `$slice` makes `value` a slice
/// ([`arr_mut`] for a getter, [`arr`] for a setter), and `$body` runs on the instance, the
/// function's name, the value references and that slice, after the checks of [`with_values`].
macro_rules! accessor {
    ($name:ident, $value:ty, $allowed:expr, $slice:ident, $body:expr) => {
        #[doc = concat!(stringify!($name), ".")]
        ///
        /// # Safety
        /// `c` a live instance; `vr` and `value` NULL or `nvr` valid elements (written by a
        /// getter, read by a setter).
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(
            c: Fmi2Component,
            vr: *const Fmi2ValueReference,
            nvr: usize,
            value: $value,
        ) -> Fmi2Status {
            // SAFETY: forwarded contract.
            unsafe {
                with_values(
                    c,
                    stringify!($name),
                    $allowed,
                    vr,
                    nvr,
                    $slice(value, nvr),
                    $body,
                )
            }
        }
    };
}

accessor!(
    fmi2GetReal,
    *mut Fmi2Real,
    mask::GET,
    arr_mut,
    |i, f, vrs, out| { get_into(i, f, Type::Real, vrs, out, |x| x) }
);
accessor!(
    fmi2GetBoolean,
    *mut Fmi2Boolean,
    mask::GET,
    arr_mut,
    |i, f, vrs, out| { get_into(i, f, Type::Boolean, vrs, out, |x| c_int::from(x != 0.0)) }
);
accessor!(
    fmi2GetInteger,
    *mut Fmi2Integer,
    mask::GET,
    arr_mut,
    |i, f, vrs, out| { get_into(i, f, Type::Integer, vrs, out, |x| x as Fmi2Integer) }
);
accessor!(
    fmi2SetReal,
    *const Fmi2Real,
    mask::SET,
    arr,
    |i, f, vrs, vals| { set_from(i, f, Type::Real, vrs, vals, |x| x) }
);
accessor!(
    fmi2SetInteger,
    *const Fmi2Integer,
    mask::SET,
    arr,
    |i, f, vrs, vals| { set_from(i, f, Type::Integer, vrs, vals, f64::from) }
);
accessor!(
    fmi2SetBoolean,
    *const Fmi2Boolean,
    mask::SET,
    arr,
    |i, f, vrs, vals| {
        set_from(i, f, Type::Boolean, vrs, vals, |x| {
            if x != 0 { 1.0 } else { 0.0 }
        })
    }
);

/// The getter and setter of a type the FMUs have no variables of: any reference is unknown.
macro_rules! absent_accessors {
    ($get:ident, $set:ident, $c_type:ty) => {
        #[doc = concat!(stringify!($get), " (this FMU has no variables of its type: any reference is unknown).")]
        ///
        /// # Safety
        /// `c` a live instance; `vr` and `value` NULL or `nvr` valid elements.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $get(
            c: Fmi2Component,
            vr: *const Fmi2ValueReference,
            nvr: usize,
            value: *mut $c_type,
        ) -> Fmi2Status {
            // SAFETY: forwarded contract.
            unsafe { no_variables(c, stringify!($get), mask::GET, vr, nvr, value.is_null()) }
        }

        #[doc = concat!(stringify!($set), " (no variables of its type).")]
        ///
        /// # Safety
        #[doc = concat!("As [`", stringify!($get), "`], `value` read only.")]
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $set(
            c: Fmi2Component,
            vr: *const Fmi2ValueReference,
            nvr: usize,
            value: *const $c_type,
        ) -> Fmi2Status {
            // SAFETY: forwarded contract.
            unsafe { no_variables(c, stringify!($set), mask::SET, vr, nvr, value.is_null()) }
        }
    };
}

absent_accessors!(fmi2GetString, fmi2SetString, Fmi2String);

/// String accessors: every reference is unknown (n = 0 is a no-op).
///
/// # Safety
/// As the accessors.
unsafe fn no_variables(
    c: Fmi2Component,
    function: &str,
    allowed: u32,
    vr: *const Fmi2ValueReference,
    n: usize,
    value_null: bool,
) -> Fmi2Status {
    // SAFETY: array by the contract.
    let vrs = unsafe { arr(vr, n) };
    // SAFETY: instance by the contract.
    unsafe {
        call(c, function, allowed, |inst| match vrs {
            None => inst.fail(function, "vr is NULL with nvr > 0"),
            Some([]) => Status::Ok,
            Some(_) if value_null => inst.fail(function, "value is NULL with nvr > 0"),
            Some(v) => {
                let msg = format!(
                    "unknown value reference {} (this FMU has no variables of this type)",
                    v[0]
                );
                inst.fail(function, &msg)
            }
        })
    }
}
