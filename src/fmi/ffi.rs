//! Pointer handling shared by the FMI 2 and FMI 3 entry points: array arguments, the
//! FMU-state functions, debug-logging categories and freeing instances. Both standards use
//! `void*` for instances and FMU states, so one implementation serves both.

use std::ffi::{c_char, c_void};

use super::instance::{Access, Instance};
use super::logger::{CATEGORIES, opt_str};
use super::phase::{Phase, STATE_ACCESS};
use super::{Status, with_instance};

/// Builds a slice from an FMI array argument; `None` for a NULL pointer with n > 0.
///
/// # Safety
/// A non-null `p` points to `n` valid elements.
#[inline(always)]
pub unsafe fn arr<'a, T>(p: *const T, n: usize) -> Option<&'a [T]> {
    if n == 0 {
        Some(&[])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: non-null and, per the FMI contract, `n` elements long.
        Some(unsafe { std::slice::from_raw_parts(p, n) })
    }
}

/// # Safety
/// A non-null `p` points to `n` writable elements.
#[inline(always)]
pub unsafe fn arr_mut<'a, T>(p: *mut T, n: usize) -> Option<&'a mut [T]> {
    if n == 0 {
        Some(&mut [])
    } else if p.is_null() {
        None
    } else {
        // SAFETY: non-null and, per the FMI contract, `n` writable elements.
        Some(unsafe { std::slice::from_raw_parts_mut(p, n) })
    }
}

#[cold]
#[inline(never)]
pub fn null_arg(inst: &Instance, func: &str, what: &str) -> Status {
    inst.error(format_args!("{func}: the {what} argument is NULL"))
}

/// The state behind `p` if this instance handed it out and has not freed it.
fn owned_state(inst: &Instance, p: *mut c_void) -> Option<*mut Vec<u8>> {
    let p = p as *mut Vec<u8>;
    inst.fmu_states.contains(&p).then_some(p)
}

fn not_owned(inst: &Instance, func: &str, p: *mut c_void) -> Status {
    inst.error(format_args!(
        "{func}: FMU state {p:p} was not created by this instance (or was freed)"
    ))
}

/// Get{FMU}state: a new state, or overwrite the one `*slot` names.
///
/// # Safety
/// `slot` is NULL or a writable pointer.
pub unsafe fn get_state(inst: &mut Instance, func: &str, slot: *mut *mut c_void) -> Status {
    if let Err(s) = inst.require(func, STATE_ACCESS) {
        return s;
    }
    // SAFETY: NULL-checked; writable per the function contract.
    let Some(slot) = (unsafe { slot.as_mut() }) else {
        return null_arg(inst, func, "FMUstate");
    };
    let bytes = inst.save();
    if let Some(p) = owned_state(inst, *slot) {
        // SAFETY: owned states are live boxes of this instance.
        unsafe { *p = bytes };
    } else {
        let p = Box::into_raw(Box::new(bytes));
        inst.fmu_states.push(p);
        *slot = p as *mut c_void;
    }
    Status::Ok
}

pub fn set_state(inst: &mut Instance, func: &str, p: *mut c_void) -> Status {
    if let Err(s) = inst.require(func, STATE_ACCESS) {
        return s;
    }
    let Some(p) = owned_state(inst, p) else {
        return not_owned(inst, func, p);
    };
    // SAFETY: owned states are live boxes of this instance; copied because restoring
    // replaces the instance's values.
    let bytes = unsafe { (*p).clone() };
    inst.restore(func, &bytes)
}

/// # Safety
/// `slot` is NULL or a writable pointer.
pub unsafe fn free_state(inst: &mut Instance, func: &str, slot: *mut *mut c_void) -> Status {
    // SAFETY: NULL-checked; writable per the function contract.
    let Some(slot) = (unsafe { slot.as_mut() }) else {
        return null_arg(inst, func, "FMUstate");
    };
    if slot.is_null() {
        return Status::Ok;
    }
    let Some(p) = owned_state(inst, *slot) else {
        return not_owned(inst, func, *slot);
    };
    inst.fmu_states.retain(|&q| q != p);
    // SAFETY: `p` came from Box::into_raw and was just removed from the owned list.
    drop(unsafe { Box::from_raw(p) });
    *slot = std::ptr::null_mut();
    Status::Ok
}

/// # Safety
/// `size` is NULL or writable.
pub unsafe fn state_size(
    inst: &mut Instance,
    func: &str,
    p: *mut c_void,
    size: *mut usize,
) -> Status {
    let Some(p) = owned_state(inst, p) else {
        return not_owned(inst, func, p);
    };
    // SAFETY: NULL-checked; writable per the function contract.
    let Some(size) = (unsafe { size.as_mut() }) else {
        return null_arg(inst, func, "size");
    };
    // SAFETY: owned states are live boxes of this instance.
    *size = unsafe { (*p).len() };
    Status::Ok
}

/// # Safety
/// `buf` is NULL or has `size` writable bytes.
pub unsafe fn serialize_state(
    inst: &mut Instance,
    func: &str,
    p: *mut c_void,
    buf: *mut u8,
    size: usize,
) -> Status {
    let Some(p) = owned_state(inst, p) else {
        return not_owned(inst, func, p);
    };
    // SAFETY: owned states are live boxes of this instance.
    let bytes = unsafe { &*p };
    if size != bytes.len() {
        return inst.error(format_args!(
            "{func}: buffer size {size} differs from the serialized size {}",
            bytes.len()
        ));
    }
    // SAFETY: `buf` has `size` writable bytes per the function contract.
    let Some(out) = (unsafe { arr_mut(buf, size) }) else {
        return null_arg(inst, func, "serializedState");
    };
    out.copy_from_slice(bytes);
    Status::Ok
}

/// Validates a serialized state and hands out an FMU state holding it.
///
/// # Safety
/// `buf` is NULL or has `size` readable bytes; `slot` is NULL or writable.
pub unsafe fn deserialize_state(
    inst: &mut Instance,
    func: &str,
    buf: *const u8,
    size: usize,
    slot: *mut *mut c_void,
) -> Status {
    // SAFETY: per the function contract.
    let Some(bytes) = (unsafe { arr(buf, size) }) else {
        return null_arg(inst, func, "serializedState");
    };
    // SAFETY: NULL-checked; writable per the function contract.
    let Some(slot) = (unsafe { slot.as_mut() }) else {
        return null_arg(inst, func, "FMUstate");
    };
    if let Err(why) = inst.check_state(bytes) {
        return inst.error(format_args!("{func}: rejected serialized state: {why}"));
    }
    let p = Box::into_raw(Box::new(bytes.to_vec()));
    inst.fmu_states.push(p);
    *slot = p as *mut c_void;
    Status::Ok
}

/// SetDebugLogging: `categories` (none = all) enabled when `on`; all reported again when off.
///
/// # Safety
/// `categories` is NULL or has `n` NUL-terminated strings.
pub unsafe fn set_debug_logging(
    inst: &mut Instance,
    func: &str,
    on: bool,
    n: usize,
    categories: *const *const c_char,
) -> Status {
    if inst.phase == Phase::Fatal {
        return Status::Fatal;
    }
    // SAFETY: per the function contract.
    let Some(cats) = (unsafe { arr(categories, n) }) else {
        return null_arg(inst, func, "categories");
    };
    let mut enabled = [n == 0; CATEGORIES.len()];
    for &p in cats {
        // SAFETY: each entry is NULL or NUL-terminated per the function contract.
        let name = unsafe { opt_str(p) }.unwrap_or("(null)");
        match CATEGORIES.iter().position(|(c, _)| *c == name) {
            Some(i) => enabled[i] = true,
            None => {
                let known: Vec<&str> = CATEGORIES.iter().map(|c| c.0).collect();
                return inst.error(format_args!(
                    "{func}: unknown log category '{name}'; known: {}",
                    known.join(", ")
                ));
            }
        }
    }
    inst.logger.debug_logging = on;
    inst.logger.enabled = if on {
        enabled
    } else {
        [true; CATEGORIES.len()]
    };
    Status::Ok
}

/// Frees an instance and the FMU states it still owns.
///
/// # Safety
/// `ptr` is NULL or was returned by an instantiate function of this library and is
/// freed once.
pub unsafe fn free_instance(ptr: *mut c_void) {
    if ptr.is_null() {
        return;
    }
    // SAFETY: per the function contract, a Box<Instance> turned into a raw pointer.
    let mut inst = unsafe { Box::from_raw(ptr as *mut Instance) };
    if !inst.is_valid() {
        // Not ours or already freed: leave it alone rather than free twice.
        std::mem::forget(inst);
        return;
    }
    inst.invalidate();
    for p in inst.fmu_states.drain(..) {
        // SAFETY: every pointer in `fmu_states` came from Box::into_raw and is live.
        drop(unsafe { Box::from_raw(p) });
    }
}

/// GetString body: pointers into the instance's string buffer, valid until the next call.
///
/// # Safety
/// `vr` and `out` are NULL or have `n` elements.
pub unsafe fn get_strings(
    inst: &mut Instance,
    func: &str,
    vr: *const u32,
    n: usize,
    out: *mut *const c_char,
) -> Status {
    // SAFETY: per the function contract.
    let Some(vrs) = (unsafe { arr(vr, n) }) else {
        return null_arg(inst, func, "value references");
    };
    // SAFETY: per the function contract.
    let Some(out) = (unsafe { arr_mut(out, n) }) else {
        return null_arg(inst, func, "values");
    };
    match inst.get_strings(func, vrs) {
        Ok(strings) => {
            for (o, s) in out.iter_mut().zip(strings) {
                *o = s.as_ptr();
            }
            Status::Ok
        }
        Err(s) => s,
    }
}

/// SetString body.
///
/// # Safety
/// `vr` and `values` are NULL or have `n` elements; strings are NULL or NUL-terminated.
pub unsafe fn set_strings(
    inst: &mut Instance,
    func: &str,
    vr: *const u32,
    n: usize,
    values: *const *const c_char,
) -> Status {
    // SAFETY: per the function contract.
    let Some(vrs) = (unsafe { arr(vr, n) }) else {
        return null_arg(inst, func, "value references");
    };
    // SAFETY: per the function contract.
    let Some(vals) = (unsafe { arr(values, n) }) else {
        return null_arg(inst, func, "values");
    };
    // SAFETY: each entry is NULL or NUL-terminated per the function contract.
    let strs: Vec<Option<&str>> = vals.iter().map(|&p| unsafe { opt_str(p) }).collect();
    inst.set_strings(func, vrs, &strs)
}

/// Numeric getter body shared by both versions (`n_values`: FMI 3's element count).
///
/// # Safety
/// `c` is NULL or a live instance; `vr` has `nvr` elements and `values` `nvr` writable
/// elements (or they are NULL, which is reported).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub unsafe fn get_num<T>(
    c: *mut c_void,
    func: &str,
    vr: *const u32,
    nvr: usize,
    values: *mut T,
    n_values: Option<usize>,
    access: Access,
    conv: impl Fn(f64) -> T,
) -> Status {
    // SAFETY: see `with_instance`; arrays as per this function's contract.
    unsafe {
        with_instance(c, func, |inst| {
            let Some(vrs) = arr(vr, nvr) else {
                return null_arg(inst, func, "value references");
            };
            if let Err(s) = check_n_values(inst, func, nvr, n_values) {
                return s;
            }
            let Some(out) = arr_mut(values, nvr) else {
                return null_arg(inst, func, "values");
            };
            inst.get_numeric(func, vrs, access, out, conv)
        })
    }
}

/// Numeric setter body shared by both versions.
///
/// # Safety
/// As for [`get_num`], with `values` readable.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
pub unsafe fn set_num<T: Copy>(
    c: *mut c_void,
    func: &str,
    vr: *const u32,
    nvr: usize,
    values: *const T,
    n_values: Option<usize>,
    access: Access,
    conv: impl Fn(T) -> f64,
) -> Status {
    // SAFETY: see `with_instance`; arrays as per this function's contract.
    unsafe {
        with_instance(c, func, |inst| {
            let Some(vrs) = arr(vr, nvr) else {
                return null_arg(inst, func, "value references");
            };
            if let Err(s) = check_n_values(inst, func, nvr, n_values) {
                return s;
            }
            let Some(vals) = arr(values, nvr) else {
                return null_arg(inst, func, "values");
            };
            inst.set_numeric(func, vrs, access, vals, conv)
        })
    }
}

/// All variables are scalars: FMI 3's nValues must equal nValueReferences.
#[inline(always)]
fn check_n_values(
    inst: &Instance,
    func: &str,
    nvr: usize,
    n_values: Option<usize>,
) -> Result<(), Status> {
    match n_values {
        Some(n) if n != nvr => Err(wrong_n_values(inst, func, nvr, n)),
        _ => Ok(()),
    }
}

#[cold]
#[inline(never)]
fn wrong_n_values(inst: &Instance, func: &str, nvr: usize, n: usize) -> Status {
    inst.error(format_args!(
        "{func}: nValues = {n} but the {nvr} scalar variables need {nvr}"
    ))
}

/// A function this FMU does not implement: Error with the reason.
///
/// # Safety
/// `c` is NULL or a live instance of this library.
pub unsafe fn unsupported(c: *mut c_void, func: &str, why: &str) -> Status {
    // SAFETY: `c` comes from the importer; `with_instance` checks NULL and the magic tag.
    unsafe {
        with_instance(c, func, |inst| {
            inst.error(format_args!("{func} is not supported: {why}"))
        })
    }
}
