//! Test harness: loads the shipped FMU binaries (from `fmus/`) with libloading through the
//! fmi-sys bindings, like a C importer would, and captures what the FMU logs.
#![allow(dead_code)]

use std::ffi::{CStr, CString, c_char, c_void};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, OnceLock};

use sha2::Digest;

use fmi_sys::fmi2::{Fmi2Binding, fmi2CallbackFunctions, fmi2Component, fmi2Type_fmi2CoSimulation};
use fmi_sys::fmi3::{Fmi3Binding, fmi3Instance, fmi3InstanceEnvironment, fmi3Status, fmi3String};

pub const MODEL: &str = "EpsPlant";

/// The HardwareAdapter's applied and measured signals, as the Case 1 master reads them
/// (`python/eps/parking.py` ADAPTER_OUT).
pub const ADAPTER_OUT: [&str; 9] = [
    "loadCurrent",
    "assistCurrent",
    "steeringWheelAngleMeasured",
    "steeringWheelSpeedMeasured",
    "rackPositionMeasured",
    "rackSpeedMeasured",
    "torsionBarTorqueMeasured",
    "loadCurrentMeasured",
    "assistCurrentMeasured",
];

#[derive(Clone)]
pub struct Unpacked {
    pub dir: PathBuf,
    pub so: PathBuf,
    pub token: String,
}

/// Unpacks `fmus/fmi{version}/{model}.fmu` once for its content (rewriting a loaded binary
/// while another test runs it would crash that test).
pub fn unpack(model: &str, version: u32) -> Unpacked {
    static CACHE: Mutex<Vec<(String, u32, Unpacked)>> = Mutex::new(Vec::new());
    let mut cache = CACHE.lock().unwrap();
    if let Some((_, _, u)) = cache.iter().find(|(m, v, _)| m == model && *v == version) {
        return u.clone();
    }
    let u = unpack_now(model, version);
    cache.push((model.to_string(), version, u.clone()));
    u
}

fn unpack_now(model: &str, version: u32) -> Unpacked {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let fmu = root.join(format!("fmus/fmi{version}/{model}.fmu"));
    assert!(
        fmu.exists(),
        "{} is missing: run `cargo run --release --bin package` first",
        fmu.display()
    );
    // The FMU must hold the library as the packaging built it last, not an older one: the
    // portable build when there is one (a host build that the tests or benchmarks make on
    // the way is not what the packaging packs).
    let modified = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
    let portable = root.join("target/x86_64-unknown-linux-gnu/fmu/libeps_testbed.so");
    let lib = if portable.exists() {
        portable
    } else {
        root.join("target/fmu/libeps_testbed.so")
    };
    if let (Some(l), Some(f)) = (modified(&lib), modified(&fmu)) {
        assert!(
            l <= f,
            "{} is older than {}: run `cargo run --release --bin package` first",
            fmu.display(),
            lib.display()
        );
    }
    unpack_file(&fmu, model, version)
}

/// Unpacks an FMU file once for its content, under target/unpacked, which the next run of
/// the same build reuses (a copy per process in the temporary folder was never removed).
/// It is unzipped aside and renamed: no process loads a binary that is still being written.
pub fn unpack_file(fmu: &Path, model: &str, version: u32) -> Unpacked {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let bytes = std::fs::read(fmu).unwrap_or_else(|e| panic!("{}: {e}", fmu.display()));
    let digest: String = sha2::Sha256::digest(&bytes)[..16]
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect();
    let parent = root.join("target/unpacked");
    let dir = parent.join(format!("{model}_fmi{version}-{digest}"));
    if !dir.is_dir() {
        let part = parent.join(format!(
            ".{model}_fmi{version}-{digest}.{}",
            std::process::id()
        ));
        let _ = std::fs::remove_dir_all(&part);
        let mut zip =
            zip::ZipArchive::new(std::io::Cursor::new(&bytes)).expect("FMU is a zip archive");
        zip.extract(&part).unwrap();
        if std::fs::rename(&part, &dir).is_err() {
            // another test process made the same copy meanwhile
            assert!(
                dir.is_dir(),
                "could not rename {} to {}",
                part.display(),
                dir.display()
            );
            let _ = std::fs::remove_dir_all(&part);
        }
    }
    let xml = std::fs::read_to_string(dir.join("modelDescription.xml")).unwrap();
    unpacked(&dir, &xml, model, version)
}

/// The token (FMI 2 guid or FMI 3 instantiation token) and binary of an FMU unzipped in `dir`.
fn unpacked(dir: &Path, xml: &str, model: &str, version: u32) -> Unpacked {
    let key = if version == 2 {
        "guid=\""
    } else {
        "instantiationToken=\""
    };
    let start = xml.find(key).expect("token attribute") + key.len();
    let token = xml[start..start + xml[start..].find('"').unwrap()].to_string();
    let platform = if version == 2 {
        "linux64"
    } else {
        "x86_64-linux"
    };
    let so = dir.join(format!("binaries/{platform}/{model}.so"));
    Unpacked {
        dir: dir.to_path_buf(),
        so,
        token,
    }
}

pub fn fmi2(model: &str) -> (Fmi2Binding, Unpacked) {
    let u = unpack(model, 2);
    // SAFETY: loading our own FMU binary; its initialisers have no preconditions.
    let b = unsafe { Fmi2Binding::new(&u.so) }.expect("load FMI 2 binary");
    (b, u)
}

pub fn fmi3(model: &str) -> (Fmi3Binding, Unpacked) {
    let u = unpack(model, 3);
    // SAFETY: as above.
    let b = unsafe { Fmi3Binding::new(&u.so) }.expect("load FMI 3 binary");
    (b, u)
}

// ---- FMI 2 logging: fmi-sys' printf-style C handler forwards to the `log` crate ----------

struct Capture;

fn captured() -> &'static Mutex<Vec<(String, String)>> {
    static LOG: OnceLock<Mutex<Vec<(String, String)>>> = OnceLock::new();
    LOG.get_or_init(|| Mutex::new(Vec::new()))
}

impl log::Log for Capture {
    fn enabled(&self, _: &log::Metadata<'_>) -> bool {
        true
    }
    fn log(&self, record: &log::Record<'_>) {
        captured().lock().unwrap().push((
            record.target().to_string(),
            format!("[{}] {}", record.level(), record.args()),
        ));
    }
    fn flush(&self) {}
}

static CAPTURE: Capture = Capture;

/// Callbacks whose logger records messages by instance name (see [`messages2`]).
pub fn callbacks2() -> &'static fmi2CallbackFunctions {
    struct Wrapper(fmi2CallbackFunctions);
    // SAFETY: the struct holds function pointers and a null environment only.
    unsafe impl Sync for Wrapper {}
    // SAFETY: as above; nothing in it is tied to a thread.
    unsafe impl Send for Wrapper {}
    static CB: OnceLock<Wrapper> = OnceLock::new();
    &CB.get_or_init(|| {
        let _ = log::set_logger(&CAPTURE);
        log::set_max_level(log::LevelFilter::Trace);
        Wrapper(fmi2CallbackFunctions {
            logger: Some(fmi_sys::fmi2::logger::callback_logger_handler),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: std::ptr::null_mut(),
        })
    })
    .0
}

/// Messages logged so far by the FMI 2 instance named `instance`.
pub fn messages2(instance: &str) -> Vec<String> {
    captured()
        .lock()
        .unwrap()
        .iter()
        .filter(|(t, _)| t == instance)
        .map(|(_, m)| m.clone())
        .collect()
}

// ---- FMI 3 logging: the environment pointer is the message list ------------------------

pub type Log3 = Mutex<Vec<String>>;

/// # Safety
/// `env` is a `*const Log3` that outlives the instance.
pub unsafe extern "C" fn log3(
    env: fmi3InstanceEnvironment,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
) {
    // SAFETY: the test passes a pointer to a live `Log3` as the environment, and the FMU
    // passes NUL-terminated strings.
    unsafe {
        let log = &*(env as *const Log3);
        let cat = CStr::from_ptr(category).to_string_lossy();
        let msg = CStr::from_ptr(message).to_string_lossy();
        log.lock()
            .unwrap()
            .push(format!("[{status}] [{cat}] {msg}"));
    }
}

pub fn env3(log: &Log3) -> *mut c_void {
    log as *const Log3 as *mut c_void
}

pub fn cstr(s: &str) -> CString {
    CString::new(s).unwrap()
}

pub fn ptr(s: &CString) -> *const c_char {
    s.as_ptr()
}

/// `file://` URI of a directory, as masters pass it to FMI 2.
pub fn file_uri(p: &Path) -> String {
    format!("file://{}", p.display())
}

/// Value reference of a variable by name, read from the model declaration.
pub fn vr(name: &str) -> u32 {
    let m = eps_testbed::models::model_type(MODEL).unwrap();
    m.var_index(name)
        .unwrap_or_else(|| panic!("no variable {name}")) as u32
}

pub const OK: u32 = 0;

/// A co-simulation instance (logging on, resources as a file URI).
pub fn inst2(b: &Fmi2Binding, u: &Unpacked, name: &str) -> fmi2Component {
    let n = cstr(name);
    let g = cstr(&u.token);
    let r = cstr(&file_uri(&u.dir.join("resources")));
    // SAFETY: valid NUL-terminated strings and a static callback struct.
    let c = unsafe {
        b.fmi2Instantiate(
            ptr(&n),
            fmi2Type_fmi2CoSimulation,
            ptr(&g),
            ptr(&r),
            callbacks2(),
            0,
            1,
        )
    };
    assert!(!c.is_null(), "{:?}", messages2(name));
    c
}

/// setupExperiment, enter and exit initialization mode.
pub fn init2(b: &Fmi2Binding, c: fmi2Component) {
    // SAFETY: live instance from `inst2`.
    unsafe {
        assert_eq!(b.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!(b.fmi2EnterInitializationMode(c), OK);
        assert_eq!(b.fmi2ExitInitializationMode(c), OK);
    }
}

/// A co-simulation instance logging into `log` (resource path without the trailing separator).
pub fn inst3(b: &Fmi3Binding, u: &Unpacked, name: &str, log: &Log3) -> fmi3Instance {
    let n = cstr(name);
    let t = cstr(&u.token);
    // Resource path without the trailing separator (accepted).
    let r = cstr(&u.dir.join("resources").display().to_string());
    // SAFETY: valid strings; `log` outlives the instance.
    let c = unsafe {
        b.fmi3InstantiateCoSimulation(
            ptr(&n),
            ptr(&t),
            ptr(&r),
            false,
            true,
            false,
            false,
            std::ptr::null(),
            0,
            env3(log),
            Some(log3),
            None,
        )
    };
    assert!(!c.is_null(), "{:?}", log.lock().unwrap());
    c
}
