//! The FMUs as the master loads them: an FMU file unzipped (once for its content), its
//! model description read, its binary loaded through fmi-sys's bindings; instances of it
//! instantiated, initialised, stepped and freed through its C API, FMI 2 or FMI 3. Every
//! message an instance logs is kept, with its status, in the instance's inbox.
//!
//! The only `unsafe` code of the master is here, in this module and its two versions'
//! files: each FMI call, with its preconditions said beside it.

pub mod description;
mod fmi2;
mod fmi3;
mod unzip;

use std::ffi::{CString, c_char, c_void};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::Mutex;
use std::sync::atomic::{AtomicBool, Ordering};

pub use description::{FmiType, ModelDescription, Variable};
use eps_system::Value;
pub use unzip::unzip_root;

/// An FMU file, unzipped, described and loaded.
pub struct Fmu {
    /// the `.fmu` file
    pub path: PathBuf,
    /// where it is unzipped
    pub dir: PathBuf,
    pub md: ModelDescription,
    api: Api,
}

enum Api {
    V2(Box<fmi2::Api>),
    V3(Box<fmi3::Api>),
}

impl Fmu {
    /// Unzips, reads and loads an FMU file for FMI `version` (2 or 3) co-simulation; errors
    /// name the file and what is wrong with it.
    pub fn open(path: &Path, version: u32) -> Result<Fmu, String> {
        let shown = path.display();
        if !path.is_file() {
            return Err(if path.exists() {
                format!("{shown} is not a file")
            } else {
                format!("{shown} does not exist")
            });
        }
        let dir = unzip::unzipped(path)?;
        let xml_path = dir.join("modelDescription.xml");
        let xml = std::fs::read_to_string(&xml_path)
            .map_err(|e| format!("{shown} is not an FMU: no modelDescription.xml ({e})"))?;
        let md = ModelDescription::parse(&xml)
            .map_err(|e| format!("{shown}: modelDescription.xml: {e}"))?;
        if md.version != version {
            return Err(format!(
                "{shown} is an FMI {} FMU, where the run is FMI {version} (--fmi {})",
                md.fmi_version, md.version
            ));
        }
        let Some(id) = md.model_identifier.clone() else {
            return Err(format!(
                "{shown} has no co-simulation interface (only co-simulation FMUs run here)"
            ));
        };
        let platform = if version == 2 {
            "linux64"
        } else {
            "x86_64-linux"
        };
        let so = dir.join("binaries").join(platform).join(format!("{id}.so"));
        if !so.is_file() {
            let found: Vec<String> = std::fs::read_dir(dir.join("binaries"))
                .map(|d| {
                    d.flatten()
                        .map(|e| e.file_name().to_string_lossy().to_string())
                        .collect()
                })
                .unwrap_or_default();
            return Err(format!(
                "{shown} has no binary for this platform: binaries/{platform}/{id}.so is missing (binaries for: {})",
                if found.is_empty() {
                    "none".to_string()
                } else {
                    found.join(", ")
                }
            ));
        }
        let api = if version == 2 {
            Api::V2(Box::new(
                fmi2::Api::load(&so).map_err(|e| format!("{shown}: {e}"))?,
            ))
        } else {
            Api::V3(Box::new(
                fmi3::Api::load(&so).map_err(|e| format!("{shown}: {e}"))?,
            ))
        };
        Ok(Fmu {
            path: path.to_path_buf(),
            dir,
            md,
            api,
        })
    }

    /// The file's name, for messages.
    pub fn file_name(&self) -> String {
        self.path
            .file_name()
            .map(|n| n.to_string_lossy().to_string())
            .unwrap_or_else(|| self.path.display().to_string())
    }

    pub fn version(&self) -> u32 {
        self.md.version
    }
}

/// A message an FMU logged.
#[derive(Clone, Debug)]
pub struct Message {
    /// 0 OK, 1 Warning, 2 Discard, 3 Error, 4 Fatal (5 Pending in FMI 2)
    pub status: u32,
    pub category: String,
    pub text: String,
}

/// The messages an instance has logged, until taken; the FMU's logger callback writes here
/// (possibly from another thread of the FMU's).
#[derive(Default)]
pub struct Inbox {
    messages: Mutex<Vec<Message>>,
    fresh: AtomicBool,
}

impl Inbox {
    fn push(&self, status: u32, category: &str, text: &str) {
        if let Ok(mut m) = self.messages.lock() {
            m.push(Message {
                status,
                category: category.to_string(),
                text: text.to_string(),
            });
            self.fresh.store(true, Ordering::Release);
        }
    }

    /// Whether a message came since the last `take` (one load: cheap to ask every step).
    pub fn has_new(&self) -> bool {
        self.fresh.load(Ordering::Acquire)
    }

    pub fn take(&self) -> Vec<Message> {
        self.fresh.store(false, Ordering::Release);
        self.messages
            .lock()
            .map(|mut m| std::mem::take(&mut *m))
            .unwrap_or_default()
    }
}

/// The FMI call that failed and the status it returned.
#[derive(Clone, Debug)]
pub struct CallFailed {
    pub function: &'static str,
    pub status: u32,
}

pub fn status_name(status: u32) -> &'static str {
    match status {
        0 => "OK",
        1 => "Warning",
        2 => "Discard",
        3 => "Error",
        4 => "Fatal",
        5 => "Pending",
        _ => "an unknown status",
    }
}

/// The hot calls, for naming the one that failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Call {
    GetReal,
    SetReal,
    DoStep,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Phase {
    Instantiated,
    Initializing,
    Stepping,
    /// an Error or Fatal status was returned: the instance is only freed
    Failed,
    Terminated,
}

/// One instance of an FMU, for co-simulation.
pub struct Instance {
    pub fmu: Arc<Fmu>,
    handle: *mut c_void,
    // Boxed: the FMU keeps their addresses for the instance's life.
    inbox: Box<Inbox>,
    _callbacks: Option<Box<fmi2::Callbacks>>,
    _name: CString,
    phase: Phase,
}

impl Instance {
    /// Instantiates the FMU for co-simulation under `name`; `logging_on` also passes its
    /// information messages (warnings and errors come in any case).
    pub fn new(fmu: &Arc<Fmu>, name: &str, logging_on: bool) -> Result<Instance, CallFailed> {
        let cname = CString::new(name.replace('\0', "?")).unwrap_or_default();
        let inbox = Box::new(Inbox::default());
        let env = &*inbox as *const Inbox as *mut c_void;
        let (handle, callbacks) = match &fmu.api {
            Api::V2(api) => {
                let callbacks = Box::new(fmi2::callbacks(env));
                let h = api.instantiate(&cname, &fmu.md.token, &fmu.dir, &callbacks, logging_on);
                (h, Some(callbacks))
            }
            Api::V3(api) => (
                api.instantiate(&cname, &fmu.md.token, &fmu.dir, env, logging_on),
                None,
            ),
        };
        if handle.is_null() {
            return Err(CallFailed {
                function: match fmu.api {
                    Api::V2(_) => "fmi2Instantiate",
                    Api::V3(_) => "fmi3InstantiateCoSimulation",
                },
                status: 3,
            });
        }
        Ok(Instance {
            fmu: fmu.clone(),
            handle,
            inbox,
            _callbacks: callbacks,
            _name: cname,
            phase: Phase::Instantiated,
        })
    }

    pub fn inbox(&self) -> &Inbox {
        &self.inbox
    }

    fn check(&mut self, function: &'static str, status: u32) -> Result<(), CallFailed> {
        if status > 1 {
            if status >= 3 {
                self.phase = Phase::Failed;
            }
            return Err(CallFailed { function, status });
        }
        Ok(())
    }

    /// Into initialisation mode at `start_time` (FMI 2: setupExperiment first), with no
    /// tolerance and no stop time.
    pub fn enter_initialization(&mut self, start_time: f64) -> Result<(), CallFailed> {
        let (function, status) = match &self.fmu.api {
            Api::V2(api) => {
                let s = api.setup_experiment(self.handle, start_time);
                if s > 1 {
                    ("fmi2SetupExperiment", s)
                } else {
                    (
                        "fmi2EnterInitializationMode",
                        api.enter_initialization(self.handle),
                    )
                }
            }
            Api::V3(api) => (
                "fmi3EnterInitializationMode",
                api.enter_initialization(self.handle, start_time),
            ),
        };
        self.check(function, status)?;
        self.phase = Phase::Initializing;
        Ok(())
    }

    pub fn exit_initialization(&mut self) -> Result<(), CallFailed> {
        let (function, status) = match &self.fmu.api {
            Api::V2(api) => (
                "fmi2ExitInitializationMode",
                api.exit_initialization(self.handle),
            ),
            Api::V3(api) => (
                "fmi3ExitInitializationMode",
                api.exit_initialization(self.handle),
            ),
        };
        self.check(function, status)?;
        self.phase = Phase::Stepping;
        Ok(())
    }

    /// Sets one variable to a value of its type (the caller has checked that it is one).
    pub fn set_value(&mut self, var: &Variable, value: &Value) -> Result<(), CallFailed> {
        let (function, status) = match &self.fmu.api {
            Api::V2(api) => api.set_value(self.handle, var, value),
            Api::V3(api) => api.set_value(self.handle, var, value),
        };
        self.check(function, status)
    }

    /// The name of a hot call in this FMU's version.
    pub fn function(&self, call: Call) -> &'static str {
        match (&self.fmu.api, call) {
            (Api::V2(_), Call::GetReal) => "fmi2GetReal",
            (Api::V2(_), Call::SetReal) => "fmi2SetReal",
            (Api::V2(_), Call::DoStep) => "fmi2DoStep",
            (Api::V3(_), Call::GetReal) => "fmi3GetFloat64",
            (Api::V3(_), Call::SetReal) => "fmi3SetFloat64",
            (Api::V3(_), Call::DoStep) => "fmi3DoStep",
        }
    }

    /// Reads Real (Float64) variables; returns the status (above 1: failed).
    #[inline]
    pub fn get_reals(&mut self, vrs: &[u32], values: &mut [f64]) -> u32 {
        assert_eq!(vrs.len(), values.len());
        let s = match &self.fmu.api {
            Api::V2(api) => api.get_reals(self.handle, vrs, values),
            Api::V3(api) => api.get_reals(self.handle, vrs, values),
        };
        if s >= 3 {
            self.phase = Phase::Failed;
        }
        s
    }

    /// Sets Real (Float64) inputs; returns the status.
    #[inline]
    pub fn set_reals(&mut self, vrs: &[u32], values: &[f64]) -> u32 {
        assert_eq!(vrs.len(), values.len());
        let s = match &self.fmu.api {
            Api::V2(api) => api.set_reals(self.handle, vrs, values),
            Api::V3(api) => api.set_reals(self.handle, vrs, values),
        };
        if s >= 3 {
            self.phase = Phase::Failed;
        }
        s
    }

    /// One communication step from `t` by `h`; returns the status and whether the FMU
    /// asks the master to end the simulation (FMI 3 terminateSimulation).
    #[inline]
    pub fn do_step(&mut self, t: f64, h: f64) -> (u32, bool) {
        let r = match &self.fmu.api {
            Api::V2(api) => (api.do_step(self.handle, t, h), false),
            Api::V3(api) => api.do_step(self.handle, t, h),
        };
        if r.0 >= 3 {
            self.phase = Phase::Failed;
        }
        r
    }

    /// Terminates an initialised instance that has not failed (freeing follows on drop).
    pub fn terminate(&mut self) {
        if matches!(self.phase, Phase::Initializing | Phase::Stepping) {
            let s = match &self.fmu.api {
                Api::V2(api) => api.terminate(self.handle),
                Api::V3(api) => api.terminate(self.handle),
            };
            self.phase = if s >= 3 {
                Phase::Failed
            } else {
                Phase::Terminated
            };
        }
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        self.terminate();
        match &self.fmu.api {
            Api::V2(api) => api.free(self.handle),
            Api::V3(api) => api.free(self.handle),
        }
    }
}

/// The logger's message into the instance's inbox.
///
/// # Safety
/// `environment` is the `Inbox` of a live instance (the master passed it at
/// instantiation); the strings are NUL-terminated or NULL.
unsafe fn deliver(
    environment: *mut c_void,
    status: u32,
    category: *const c_char,
    message: *const c_char,
) {
    if environment.is_null() {
        return;
    }
    // SAFETY: as the function's contract says; the FMU passes back the environment pointer
    // it was given, which points at the boxed Inbox that outlives the instance's calls.
    let inbox = unsafe { &*(environment as *const Inbox) };
    let text = |p: *const c_char| {
        if p.is_null() {
            String::new()
        } else {
            // SAFETY: a NUL-terminated string from the FMU, read during the callback.
            unsafe { std::ffi::CStr::from_ptr(p) }
                .to_string_lossy()
                .into_owned()
        }
    };
    inbox.push(status, &text(category), &text(message));
}

/// Each function of a binding and whether the library exports it: `exported!(b, fmi2DoStep,
/// …)` gives `[("fmi2DoStep", b.fmi2DoStep.is_ok()), …]`, each name written once.
macro_rules! exported {
    ($b:ident, $($f:ident),+ $(,)?) => {
        [$((stringify!($f), $b.$f.is_ok())),+]
    };
}
pub(crate) use exported;

/// Refuses a library that lacks a function the master calls, naming every one it lacks.
fn require(so: &Path, present: &[(&str, bool)]) -> Result<(), String> {
    let missing: Vec<&str> = present
        .iter()
        .filter(|(_, ok)| !ok)
        .map(|(name, _)| *name)
        .collect();
    if missing.is_empty() {
        Ok(())
    } else {
        Err(format!(
            "{} does not export {}",
            so.display(),
            missing.join(", ")
        ))
    }
}

fn resource_uri(dir: &Path) -> String {
    // file:///abs/path/resources, each byte outside the unreserved set percent-encoded
    let mut s = String::from("file://");
    for b in dir.join("resources").to_string_lossy().bytes() {
        if b.is_ascii_alphanumeric() || b"/-._~".contains(&b) {
            s.push(b as char);
        } else {
            s.push_str(&format!("%{b:02X}"));
        }
    }
    s
}

fn c_string(s: &str) -> CString {
    CString::new(s.replace('\0', "?")).unwrap_or_default()
}
