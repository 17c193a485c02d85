//! The FMI export layer, written once for all models: FMI 2.0 and FMI 3.0 C entry points,
//! the state machine, status mapping, logging, FMU state and resource locations.
//!
//! One shared library serves every model: the instantiation token (a hash of the model
//! description) selects the model, so each FMU's binary is the same file and the binary
//! and XML cannot drift apart unnoticed.

use std::any::Any;
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;

/// The entry points of functions this FMU does not support, from one table per FMI version:
/// `STATUS; REASON => { NAME(PARAMETERS); ... } ...`. Each logs that it is not supported
/// and why (through the calling module's `unsupported`) and returns Error; the C name is
/// written once, as the function's name.
macro_rules! unsupported_functions {
    ($status:ty; $($why:expr => {
        $($name:ident($instance:ident: $it:ty $(, $arg:ident: $ty:ty)* $(,)?);)*
    })*) => {
        $($(
            #[unsafe(no_mangle)]
            pub unsafe extern "C" fn $name($instance: $it $(, $arg: $ty)*) -> $status {
                unsupported($instance, stringify!($name), $why)
            }
        )*)*
    };
}

pub mod description;
mod ffi;
pub mod fmi2;
pub mod fmi2_types;
pub mod fmi3;
pub mod fmi3_types;
pub mod instance;
pub mod logger;
pub mod phase;
pub mod status;

pub use instance::Instance;
pub use phase::{Phase, Version};
pub use status::Status;

pub use description::model_for_token;

fn panic_message(p: &(dyn Any + Send)) -> &str {
    if let Some(s) = p.downcast_ref::<&str>() {
        s
    } else if let Some(s) = p.downcast_ref::<String>() {
        s
    } else {
        "unknown panic"
    }
}

/// Runs `f` on a live instance; a panic never crosses the C boundary: it is logged and
/// turns the instance Fatal.
///
/// Inlined into every entry point so that the common case (a valid instance, `f` returns
/// OK) costs two compares around `f`'s body; the rare outcomes are handled out of line.
///
/// # Safety
/// `ptr` is NULL or a pointer returned by this library's instantiate function and not
/// yet freed.
#[inline(always)]
pub unsafe fn with_instance(
    ptr: *mut std::ffi::c_void,
    func: &str,
    f: impl FnOnce(&mut Instance) -> Status,
) -> Status {
    if ptr.is_null() {
        return Status::Error;
    }
    // SAFETY: per the function contract, a non-null pointer is a live `Instance` created by
    // `Box::into_raw`; the FMI standard forbids concurrent calls on one instance.
    let inst = unsafe { &mut *(ptr as *mut Instance) };
    if !inst.is_valid() {
        return Status::Error;
    }
    match catch_unwind(AssertUnwindSafe(|| f(&mut *inst))) {
        Ok(Status::Error) => returned_error(inst, func),
        Ok(s) => s,
        Err(p) => panicked(inst, func, p),
    }
}

/// FMI 2.0.4 §2.1.3, FMI 3.0 §2.2.4: after Error the simulation cannot go on with this
/// instance; only getters, FMU state, reset and free remain.
#[cold]
#[inline(never)]
fn returned_error(inst: &mut Instance, func: &str) -> Status {
    inst.enter_error_state(func);
    Status::Error
}

#[cold]
#[inline(never)]
fn panicked(inst: &mut Instance, func: &str, p: Box<dyn Any + Send>) -> Status {
    inst.phase = Phase::Fatal;
    inst.logger.log(
        Status::Fatal,
        format_args!("{func}: internal error: {}", panic_message(&*p)),
    );
    Status::Fatal
}

/// Like [`with_instance`] for functions that do not return a status.
pub fn guard<T>(default: T, f: impl FnOnce() -> T) -> T {
    catch_unwind(AssertUnwindSafe(f)).unwrap_or(default)
}

/// Decodes `%XX` escapes of a URI path.
fn percent_decode(s: &str) -> Option<String> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let hex = s.get(i + 1..i + 3)?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

/// FMI 2 `fmuResourceLocation`: `file:///p`, `file:/p`, `file://localhost/p`, percent
/// escapes decoded. Anything else is an error message.
pub fn resource_dir_from_uri(uri: &str) -> Result<PathBuf, String> {
    let rest = uri
        .strip_prefix("file:")
        .ok_or_else(|| format!("resource location '{uri}' is not a file: URI"))?;
    let path = if let Some(r) = rest.strip_prefix("//") {
        // authority: empty or localhost
        let slash = r.find('/').unwrap_or(r.len());
        let host = &r[..slash];
        if !(host.is_empty() || host.eq_ignore_ascii_case("localhost")) {
            return Err(format!(
                "resource location '{uri}' names host '{host}'; only local files are supported"
            ));
        }
        &r[slash..]
    } else {
        rest
    };
    if !path.starts_with('/') {
        return Err(format!(
            "resource location '{uri}' is not an absolute file: URI"
        ));
    }
    percent_decode(path)
        .map(PathBuf::from)
        .ok_or_else(|| format!("resource location '{uri}' has an invalid percent escape"))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_panic_becomes_fatal_and_stays_fatal() {
        let logger = logger::Logger::new(logger::Callback::None, c"p".into(), false);
        let inst = Box::into_raw(Box::new(Instance::new(
            Version::Fmi2,
            crate::models::model_type("EpsPlant").unwrap(),
            logger,
            None,
        )));
        let p = inst as *mut std::ffi::c_void;
        // SAFETY: `p` is a live instance created just above.
        unsafe {
            let s = with_instance(p, "test", |_| panic!("boom"));
            assert_eq!(s, Status::Fatal);
            assert_eq!((*inst).phase, Phase::Fatal);
            let s = with_instance(p, "fmi2EnterInitializationMode", |i| {
                i.enter_initialization("fmi2EnterInitializationMode")
            });
            assert_eq!(s, Status::Fatal);
            drop(Box::from_raw(inst));
        }
    }

    #[test]
    fn resource_uris() {
        let want = PathBuf::from("/tmp/a b/resources");
        for uri in [
            "file:///tmp/a%20b/resources",
            "file:/tmp/a%20b/resources",
            "file://localhost/tmp/a%20b/resources",
        ] {
            assert_eq!(resource_dir_from_uri(uri).unwrap(), want, "{uri}");
        }
        assert!(resource_dir_from_uri("http://x/y").is_err());
        assert!(resource_dir_from_uri("file://server/y").is_err());
        assert!(resource_dir_from_uri("file:///a%zz").is_err());
    }
}
