//! The FMI 2.0 co-simulation calls.

use std::ffi::{CString, c_char, c_int, c_void};
use std::path::Path;

use fmi_sys::fmi2::{Fmi2Binding, fmi2CallbackFunctions, fmi2Type_fmi2CoSimulation};

use super::{FmiType, Variable, c_string, deliver, exported, require, resource_uri};
use eps_system::Value;

pub type Callbacks = fmi2CallbackFunctions;

unsafe extern "C" {
    /// src/fmu/logger.c: formats the printf-style message, then calls `eps_run_fmi2_message`.
    fn eps_run_fmi2_logger(
        environment: *mut c_void,
        instance: *const c_char,
        status: u32,
        category: *const c_char,
        format: *const c_char,
        ...
    );
    fn calloc(count: usize, size: usize) -> *mut c_void;
    fn free(pointer: *mut c_void);
}

/// logger.c's formatted message, with the environment the master gave the instance.
#[unsafe(no_mangle)]
extern "C" fn eps_run_fmi2_message(
    environment: *mut c_void,
    _instance: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: logger.c passes on the environment and strings the FMU gave it: the
    // environment is the instance's Inbox (set in `callbacks`), the strings NUL-terminated.
    unsafe { deliver(environment, status as u32, category, message) }
}

unsafe extern "C" fn allocate(count: usize, size: usize) -> *mut c_void {
    // SAFETY: the C library's calloc, as the standard's default memory callbacks.
    unsafe { calloc(count, size) }
}

unsafe extern "C" fn release(pointer: *mut c_void) {
    // SAFETY: frees what `allocate` returned, as the FMU promises.
    unsafe { free(pointer) }
}

/// The callbacks of one instance; `environment` is its Inbox.
pub fn callbacks(environment: *mut c_void) -> Callbacks {
    fmi2CallbackFunctions {
        logger: Some(eps_run_fmi2_logger),
        allocateMemory: Some(allocate),
        freeMemory: Some(release),
        stepFinished: None,
        componentEnvironment: environment,
    }
}

/// The FMU's library and the functions the master calls.
pub struct Api {
    b: Fmi2Binding,
}

impl Api {
    pub fn load(so: &Path) -> Result<Api, String> {
        // SAFETY: loading the FMU's library runs its initialisers, which the FMI standard
        // leaves to the exporter; the master loads only what it was asked to run.
        let b = unsafe { Fmi2Binding::new(so) }
            .map_err(|e| format!("cannot load {}: {e}", so.display()))?;
        require(
            so,
            &exported!(
                b,
                fmi2Instantiate,
                fmi2FreeInstance,
                fmi2SetupExperiment,
                fmi2EnterInitializationMode,
                fmi2ExitInitializationMode,
                fmi2Terminate,
                fmi2DoStep,
                fmi2GetReal,
                fmi2SetReal,
                fmi2SetInteger,
                fmi2SetBoolean,
                fmi2SetString
            ),
        )?;
        Ok(Api { b })
    }

    pub fn instantiate(
        &self,
        name: &CString,
        token: &str,
        dir: &Path,
        callbacks: &Callbacks,
        logging_on: bool,
    ) -> *mut c_void {
        let guid = c_string(token);
        let uri = c_string(&resource_uri(dir));
        // SAFETY: NUL-terminated strings that outlive the call; the callbacks struct is
        // boxed by the instance and outlives it, as FMI 2 requires.
        unsafe {
            self.b.fmi2Instantiate(
                name.as_ptr(),
                fmi2Type_fmi2CoSimulation,
                guid.as_ptr(),
                uri.as_ptr(),
                callbacks,
                0,
                c_int::from(logging_on),
            )
        }
    }

    pub fn setup_experiment(&self, c: *mut c_void, start: f64) -> u32 {
        // SAFETY: a live instance (not freed).
        unsafe { self.b.fmi2SetupExperiment(c, 0, 0.0, start, 0, 0.0) }
    }

    pub fn enter_initialization(&self, c: *mut c_void) -> u32 {
        // SAFETY: a live instance.
        unsafe { self.b.fmi2EnterInitializationMode(c) }
    }

    pub fn exit_initialization(&self, c: *mut c_void) -> u32 {
        // SAFETY: a live instance.
        unsafe { self.b.fmi2ExitInitializationMode(c) }
    }

    pub fn set_value(&self, c: *mut c_void, var: &Variable, value: &Value) -> (&'static str, u32) {
        let vr = [var.vr];
        match (var.ty, value) {
            (FmiType::Real, Value::Real(x)) => ("fmi2SetReal", self.set_reals(c, &vr, &[*x])),
            (FmiType::Int { .. } | FmiType::Enumeration, Value::Integer(n)) => {
                let n = [*n as i32];
                // SAFETY: a live instance; one reference, one value.
                let s = unsafe { self.b.fmi2SetInteger(c, vr.as_ptr(), 1, n.as_ptr()) };
                ("fmi2SetInteger", s)
            }
            (FmiType::Boolean, Value::Boolean(b)) => {
                let b = [c_int::from(*b)];
                // SAFETY: as above.
                let s = unsafe { self.b.fmi2SetBoolean(c, vr.as_ptr(), 1, b.as_ptr()) };
                ("fmi2SetBoolean", s)
            }
            (FmiType::String, Value::String(text)) => {
                let text = c_string(text);
                let p = [text.as_ptr()];
                // SAFETY: as above; the string outlives the call (the FMU copies it).
                let s = unsafe { self.b.fmi2SetString(c, vr.as_ptr(), 1, p.as_ptr()) };
                ("fmi2SetString", s)
            }
            // the caller gives each variable a value of its type
            _ => ("fmi2Set (a value not of the variable's type)", 3),
        }
    }

    #[inline]
    pub fn get_reals(&self, c: *mut c_void, vrs: &[u32], values: &mut [f64]) -> u32 {
        // SAFETY: a live instance; `values` has one writable slot per reference.
        unsafe {
            self.b
                .fmi2GetReal(c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr())
        }
    }

    #[inline]
    pub fn set_reals(&self, c: *mut c_void, vrs: &[u32], values: &[f64]) -> u32 {
        // SAFETY: a live instance; one value per reference.
        unsafe {
            self.b
                .fmi2SetReal(c, vrs.as_ptr(), vrs.len(), values.as_ptr())
        }
    }

    #[inline]
    pub fn do_step(&self, c: *mut c_void, t: f64, h: f64) -> u32 {
        // SAFETY: a live instance; no FMU state is set back before this point (1).
        unsafe { self.b.fmi2DoStep(c, t, h, 1) }
    }

    pub fn terminate(&self, c: *mut c_void) -> u32 {
        // SAFETY: a live, initialised instance.
        unsafe { self.b.fmi2Terminate(c) }
    }

    pub fn free(&self, c: *mut c_void) {
        // SAFETY: a live instance, freed once (Instance's drop).
        unsafe { self.b.fmi2FreeInstance(c) }
    }
}
