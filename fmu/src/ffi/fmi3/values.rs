//! fmi3Get* and fmi3Set* of values: Float64, Int32 and Boolean (the FMUs' three types); every
//! other type's accessors answer that the FMU has no variable of that type. Every variable is
//! a scalar, so `nValues` must equal `nValueReferences`.

use super::types::{
    Fmi3Binary, Fmi3Boolean, Fmi3Clock, Fmi3Float32, Fmi3Float64, Fmi3Instance, Fmi3Int8,
    Fmi3Int16, Fmi3Int32, Fmi3Int64, Fmi3Status, Fmi3String, Fmi3UInt8, Fmi3UInt16, Fmi3UInt32,
    Fmi3UInt64, Fmi3ValueReference,
};
use crate::ffi::shim::{arr, arr_mut, call};
use crate::instance::Instance;
use crate::state::{Status, mask3};
use crate::vars::Type;

/// Shared by the typed accessors: after the state check, the value references and the values
/// (`value`: already a slice, None for NULL) are checked — either NULL with a count > 0 is an
/// error, and `n_values` must equal `n_vr` — then `f` runs.
///
/// # Safety
/// As the accessors.
#[inline]
#[allow(clippy::too_many_arguments)] // the shape every accessor shares
unsafe fn with_values<A>(
    c: Fmi3Instance,
    function: &str,
    allowed: u32,
    vr: *const Fmi3ValueReference,
    n_vr: usize,
    n_values: usize,
    value: Option<A>,
    f: impl FnOnce(&mut Instance, &str, &[Fmi3ValueReference], A) -> Status,
) -> Fmi3Status {
    // SAFETY: array by the contract.
    let vrs = unsafe { arr(vr, n_vr) };
    // SAFETY: instance by the contract.
    unsafe {
        call(c, function, allowed, |inst| {
            if n_values != n_vr {
                let msg = format!(
                    "nValues = {n_values} for {n_vr} value references (every variable of this FMU is a scalar: they must be equal)"
                );
                return inst.fail(function, &msg);
            }
            let (Some(vrs), Some(value)) = (vrs, value) else {
                return inst.fail(
                    function,
                    "valueReferences or values is NULL with nValueReferences > 0",
                );
            };
            f(inst, function, vrs, value)
        })
    }
}

/// One getter or setter of a type the FMUs have variables of (see the FMI 2.0 shim's
/// `accessor!`): `$slice` makes the values a slice of `$elem`, `$body` runs on the checked
/// slices.
macro_rules! accessor {
    ($name:ident, $value:ty, $elem:ty, $allowed:expr, $slice:ident, $body:expr) => {
        #[doc = concat!(stringify!($name), ".")]
        ///
        /// # Safety
        /// `c` a live instance; `vr` NULL or `n_vr` valid elements, `value` NULL or `n_values`
        /// valid elements (written by a getter, read by a setter).
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(
            c: Fmi3Instance,
            vr: *const Fmi3ValueReference,
            n_vr: usize,
            value: $value,
            n_values: usize,
        ) -> Fmi3Status {
            // SAFETY: forwarded contract; Booleans are read and written as bytes.
            unsafe {
                with_values(
                    c,
                    stringify!($name),
                    $allowed,
                    vr,
                    n_vr,
                    n_values,
                    $slice(value as _, n_vr.min(n_values)),
                    |i: &mut Instance, f: &str, vrs: &[Fmi3ValueReference], v: $elem| {
                        $body(i, f, vrs, v)
                    },
                )
            }
        }
    };
}

accessor!(
    fmi3GetFloat64,
    *mut Fmi3Float64,
    &mut [f64],
    mask3::GET,
    arr_mut,
    |i: &mut Instance, f, vrs, out: &mut [f64]| i.get_each(f, Type::Real, vrs, |k, x| out[k] = x)
);
accessor!(
    fmi3GetInt32,
    *mut Fmi3Int32,
    &mut [i32],
    mask3::GET,
    arr_mut,
    |i: &mut Instance, f, vrs, out: &mut [i32]| {
        i.get_each(f, Type::Integer, vrs, |k, x| out[k] = x as i32)
    }
);
accessor!(
    fmi3GetBoolean,
    *mut Fmi3Boolean,
    &mut [u8],
    mask3::GET,
    arr_mut,
    |i: &mut Instance, f, vrs, out: &mut [u8]| {
        i.get_each(f, Type::Boolean, vrs, |k, x| out[k] = u8::from(x != 0.0))
    }
);
accessor!(
    fmi3SetFloat64,
    *const Fmi3Float64,
    &[f64],
    mask3::SET,
    arr,
    |i: &mut Instance, f, vrs, vals: &[f64]| i.set(f, Type::Real, vrs, vals)
);
accessor!(
    fmi3SetInt32,
    *const Fmi3Int32,
    &[i32],
    mask3::SET,
    arr,
    |i: &mut Instance, f, vrs, vals: &[i32]| {
        let v: Vec<f64> = vals.iter().map(|&x| f64::from(x)).collect();
        i.set(f, Type::Integer, vrs, &v)
    }
);
accessor!(
    fmi3SetBoolean,
    *const Fmi3Boolean,
    &[u8],
    mask3::SET,
    arr,
    |i: &mut Instance, f, vrs, vals: &[u8]| {
        let v: Vec<f64> = vals
            .iter()
            .map(|&b| if b != 0 { 1.0 } else { 0.0 })
            .collect();
        i.set(f, Type::Boolean, vrs, &v)
    }
);

/// The getter and setter of a type the FMUs have no variables of: any reference is unknown.
macro_rules! absent_accessors {
    ($($get:ident, $set:ident, $c_type:ty;)+) => {$(
        #[doc = concat!(stringify!($get), " (this FMU has no variables of its type: any reference is unknown).")]
        ///
        /// # Safety
        /// `c` a live instance; `vr` NULL or `n_vr` valid elements.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $get(
            c: Fmi3Instance,
            vr: *const Fmi3ValueReference,
            n_vr: usize,
            _value: *mut $c_type,
            _n_values: usize,
        ) -> Fmi3Status {
            // SAFETY: forwarded contract.
            unsafe { no_variables(c, stringify!($get), mask3::GET, vr, n_vr) }
        }

        #[doc = concat!(stringify!($set), " (no variables of its type).")]
        ///
        /// # Safety
        #[doc = concat!("As [`", stringify!($get), "`].")]
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $set(
            c: Fmi3Instance,
            vr: *const Fmi3ValueReference,
            n_vr: usize,
            _value: *const $c_type,
            _n_values: usize,
        ) -> Fmi3Status {
            // SAFETY: forwarded contract.
            unsafe { no_variables(c, stringify!($set), mask3::SET, vr, n_vr) }
        }
    )+};
}

absent_accessors! {
    fmi3GetFloat32, fmi3SetFloat32, Fmi3Float32;
    fmi3GetInt8, fmi3SetInt8, Fmi3Int8;
    fmi3GetUInt8, fmi3SetUInt8, Fmi3UInt8;
    fmi3GetInt16, fmi3SetInt16, Fmi3Int16;
    fmi3GetUInt16, fmi3SetUInt16, Fmi3UInt16;
    fmi3GetUInt32, fmi3SetUInt32, Fmi3UInt32;
    fmi3GetInt64, fmi3SetInt64, Fmi3Int64;
    fmi3GetUInt64, fmi3SetUInt64, Fmi3UInt64;
    fmi3GetString, fmi3SetString, Fmi3String;
}

/// fmi3GetBinary (no Binary variables).
///
/// # Safety
/// `c` a live instance; `vr` NULL or `n_vr` valid elements.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetBinary(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    n_vr: usize,
    _value_sizes: *mut usize,
    _values: *mut Fmi3Binary,
    _n_values: usize,
) -> Fmi3Status {
    // SAFETY: forwarded contract.
    unsafe { no_variables(c, "fmi3GetBinary", mask3::GET, vr, n_vr) }
}

/// fmi3SetBinary (no Binary variables).
///
/// # Safety
/// As [`fmi3GetBinary`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetBinary(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    n_vr: usize,
    _value_sizes: *const usize,
    _values: *const Fmi3Binary,
    _n_values: usize,
) -> Fmi3Status {
    // SAFETY: forwarded contract.
    unsafe { no_variables(c, "fmi3SetBinary", mask3::SET, vr, n_vr) }
}

/// fmi3GetClock (no clocks).
///
/// # Safety
/// As [`fmi3GetBinary`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3GetClock(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    n_vr: usize,
    _values: *mut Fmi3Clock,
) -> Fmi3Status {
    // SAFETY: forwarded contract.
    unsafe { no_variables(c, "fmi3GetClock", mask3::ANY, vr, n_vr) }
}

/// fmi3SetClock (no clocks).
///
/// # Safety
/// As [`fmi3GetBinary`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3SetClock(
    c: Fmi3Instance,
    vr: *const Fmi3ValueReference,
    n_vr: usize,
    _values: *const Fmi3Clock,
) -> Fmi3Status {
    // SAFETY: forwarded contract.
    unsafe { no_variables(c, "fmi3SetClock", mask3::ANY, vr, n_vr) }
}

/// An accessor of a type the FMUs have no variables of: n = 0 is a no-op, any reference is
/// unknown.
///
/// # Safety
/// As the accessors.
unsafe fn no_variables(
    c: Fmi3Instance,
    function: &str,
    allowed: u32,
    vr: *const Fmi3ValueReference,
    n: usize,
) -> Fmi3Status {
    // SAFETY: array by the contract.
    let vrs = unsafe { arr(vr, n) };
    // SAFETY: instance by the contract.
    unsafe {
        call(c, function, allowed, |inst| match vrs {
            None => inst.fail(
                function,
                "valueReferences is NULL with nValueReferences > 0",
            ),
            Some([]) => Status::Ok,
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
