//! The FMI 3.0 co-simulation calls.

use std::ffi::{CString, c_char, c_void};
use std::path::Path;

use fmi_sys::fmi3::Fmi3Binding;

use super::{FmiType, Variable, c_string, deliver, exported, require};
use eps_system::Value;

/// The FMU's log messages into the instance's inbox.
unsafe extern "C" fn log_message(
    environment: *mut c_void,
    status: u32,
    category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: the FMU passes back the environment given at instantiation (the instance's
    // Inbox) and NUL-terminated strings.
    unsafe { deliver(environment, status, category, message) }
}

/// The FMU's library and the functions the master calls.
pub struct Api {
    b: Fmi3Binding,
}

/// Sets one value of an FMI 3 type through its setter.
macro_rules! set_one {
    ($self:ident, $c:ident, $vr:ident, $f:ident, $ty:ty, $x:expr) => {{
        let x: [$ty; 1] = [$x];
        // SAFETY: a live instance; one reference, one value.
        let s = unsafe { $self.b.$f($c, $vr.as_ptr(), 1, x.as_ptr(), 1) };
        (stringify!($f), s)
    }};
}

impl Api {
    pub fn load(so: &Path) -> Result<Api, String> {
        // SAFETY: loading the FMU's library runs its initialisers, which the FMI standard
        // leaves to the exporter; the master loads only what it was asked to run.
        let b = unsafe { Fmi3Binding::new(so) }
            .map_err(|e| format!("cannot load {}: {e}", so.display()))?;
        require(
            so,
            &exported!(
                b,
                fmi3InstantiateCoSimulation,
                fmi3FreeInstance,
                fmi3EnterInitializationMode,
                fmi3ExitInitializationMode,
                fmi3Terminate,
                fmi3DoStep,
                fmi3GetFloat64,
                fmi3SetFloat64
            ),
        )?;
        Ok(Api { b })
    }

    pub fn instantiate(
        &self,
        name: &CString,
        token: &str,
        dir: &Path,
        environment: *mut c_void,
        logging_on: bool,
    ) -> *mut c_void {
        let token = c_string(token);
        // an absolute path with a trailing separator, as FMI 3 asks
        let resources = c_string(&format!("{}/", dir.join("resources").display()));
        // SAFETY: NUL-terminated strings that outlive the call; `environment` is the
        // instance's boxed Inbox, which outlives the instance; no intermediate update.
        unsafe {
            self.b.fmi3InstantiateCoSimulation(
                name.as_ptr(),
                token.as_ptr(),
                resources.as_ptr(),
                false,
                logging_on,
                false,
                false,
                std::ptr::null(),
                0,
                environment,
                Some(log_message),
                None,
            )
        }
    }

    pub fn enter_initialization(&self, c: *mut c_void, start: f64) -> u32 {
        // SAFETY: a live instance.
        unsafe {
            self.b
                .fmi3EnterInitializationMode(c, false, 0.0, start, false, 0.0)
        }
    }

    pub fn exit_initialization(&self, c: *mut c_void) -> u32 {
        // SAFETY: a live instance.
        unsafe { self.b.fmi3ExitInitializationMode(c) }
    }

    pub fn set_value(&self, c: *mut c_void, var: &Variable, value: &Value) -> (&'static str, u32) {
        let vr = [var.vr];
        match (var.ty, value) {
            (FmiType::Real, Value::Real(x)) => ("fmi3SetFloat64", self.set_reals(c, &vr, &[*x])),
            (FmiType::Float32, Value::Real(x)) => {
                set_one!(self, c, vr, fmi3SetFloat32, f32, *x as f32)
            }
            (FmiType::Enumeration, Value::Integer(n)) => {
                set_one!(self, c, vr, fmi3SetInt64, i64, *n)
            }
            (FmiType::Int { bits, signed }, Value::Integer(n)) => match (bits, signed) {
                (8, true) => set_one!(self, c, vr, fmi3SetInt8, i8, *n as i8),
                (16, true) => set_one!(self, c, vr, fmi3SetInt16, i16, *n as i16),
                (32, true) => set_one!(self, c, vr, fmi3SetInt32, i32, *n as i32),
                (64, true) => set_one!(self, c, vr, fmi3SetInt64, i64, *n),
                (8, false) => set_one!(self, c, vr, fmi3SetUInt8, u8, *n as u8),
                (16, false) => set_one!(self, c, vr, fmi3SetUInt16, u16, *n as u16),
                (32, false) => set_one!(self, c, vr, fmi3SetUInt32, u32, *n as u32),
                _ => set_one!(self, c, vr, fmi3SetUInt64, u64, *n as u64),
            },
            (FmiType::Boolean, Value::Boolean(b)) => {
                set_one!(self, c, vr, fmi3SetBoolean, bool, *b)
            }
            (FmiType::String, Value::String(text)) => {
                let text = c_string(text);
                set_one!(self, c, vr, fmi3SetString, *const c_char, text.as_ptr())
            }
            // the caller gives each variable a value of its type
            _ => ("fmi3Set (a value not of the variable's type)", 3),
        }
    }

    #[inline]
    pub fn get_reals(&self, c: *mut c_void, vrs: &[u32], values: &mut [f64]) -> u32 {
        // SAFETY: a live instance; `values` has one writable slot per (scalar) reference.
        unsafe {
            self.b.fmi3GetFloat64(
                c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_mut_ptr(),
                values.len(),
            )
        }
    }

    #[inline]
    pub fn set_reals(&self, c: *mut c_void, vrs: &[u32], values: &[f64]) -> u32 {
        // SAFETY: a live instance; one value per (scalar) reference.
        unsafe {
            self.b
                .fmi3SetFloat64(c, vrs.as_ptr(), vrs.len(), values.as_ptr(), values.len())
        }
    }

    /// (status, terminateSimulation)
    #[inline]
    pub fn do_step(&self, c: *mut c_void, t: f64, h: f64) -> (u32, bool) {
        let (mut event, mut terminate, mut early, mut last) = (false, false, false, 0.0);
        // SAFETY: a live instance; writable flags; no FMU state is set back before t.
        let s = unsafe {
            self.b.fmi3DoStep(
                c,
                t,
                h,
                true,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
        };
        (s, terminate)
    }

    pub fn terminate(&self, c: *mut c_void) -> u32 {
        // SAFETY: a live, initialised instance.
        unsafe { self.b.fmi3Terminate(c) }
    }

    pub fn free(&self, c: *mut c_void) {
        // SAFETY: a live instance, freed once (Instance's drop).
        unsafe { self.b.fmi3FreeInstance(c) }
    }
}
