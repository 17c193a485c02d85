//! The FMI call sequence: any order of the exported functions of FMI 2 or FMI 3, for any
//! model, with arbitrary value references, values, sizes and null pointers, called through
//! the C ABI as a master calls them. The harness keeps to the importer's side of the
//! contract the library cannot check (a component or state pointer is NULL or one it
//! returned and not yet freed; an array is as long as its count says) and varies
//! everything else. Every call must return a status; none may panic or misbehave.

use std::ffi::{CStr, CString, c_char, c_void};
use std::ptr::{null, null_mut};

use arbitrary::{Arbitrary, Unstructured};
use eps_testbed::fmi::Version;
use eps_testbed::fmi::description::token;
use eps_testbed::fmi::fmi2::*;
use eps_testbed::fmi::fmi2_types::fmi2CallbackFunctions;
use eps_testbed::fmi::fmi3::*;
use eps_testbed::models::MODEL_TYPES;

#[derive(Arbitrary, Debug)]
enum Text {
    Good,
    Null,
    Given(String),
}

#[derive(Arbitrary, Debug)]
enum Op {
    Instantiate {
        model: u8,
        token: Text,
        resources: Text,
        logging: bool,
    },
    Free,
    Setup {
        start: f64,
        stop: Option<f64>,
    },
    EnterInit,
    ExitInit,
    Terminate,
    Reset,
    SetReal {
        refs: Vec<u16>,
        values: Vec<f64>,
        null: u8,
    },
    GetReal {
        refs: Vec<u16>,
        null: u8,
    },
    SetInteger {
        refs: Vec<u16>,
        values: Vec<i32>,
        null: u8,
    },
    GetInteger {
        refs: Vec<u16>,
        null: u8,
    },
    SetBoolean {
        refs: Vec<u16>,
        values: Vec<bool>,
        null: u8,
    },
    GetBoolean {
        refs: Vec<u16>,
        null: u8,
    },
    SetString {
        refs: Vec<u16>,
        values: Vec<Option<String>>,
        null: u8,
    },
    GetString {
        refs: Vec<u16>,
        null: u8,
    },
    DoStep {
        at: Option<f64>,
        h: f64,
    },
    GetState {
        into: Option<u8>,
    },
    SetState(Option<u8>),
    FreeState(Option<u8>),
    Serialize(Option<u8>),
    Deserialize {
        saved: Option<u8>,
        bytes: Vec<u8>,
        flip: Option<(u16, u8)>,
    },
    Logging {
        on: bool,
        categories: Vec<Option<String>>,
    },
}

#[derive(Arbitrary, Debug)]
struct Input {
    fmi3: bool,
    model: u8,
    ops: Vec<Op>,
}

/// FMI 3's logger: reads the message as a master would.
unsafe extern "C" fn log3(
    _env: *mut c_void,
    _status: u32,
    category: *const c_char,
    message: *const c_char,
) {
    for s in [category, message] {
        if !s.is_null() {
            // SAFETY: the library passes NUL-terminated strings, valid during the call.
            let _ = unsafe { CStr::from_ptr(s) }.to_bytes().len();
        }
    }
}

fn resources_uri() -> String {
    format!("file://{}/../resources/", env!("CARGO_MANIFEST_DIR"))
}

fn text(t: &Text, good: &str) -> Option<CString> {
    match t {
        Text::Good => Some(CString::new(good).expect("no NUL")),
        Text::Null => None,
        Text::Given(s) => Some(CString::new(s.replace('\0', "")).expect("NULs removed")),
    }
}

fn ptr(s: &Option<CString>) -> *const c_char {
    s.as_ref().map_or(null(), |s| s.as_ptr())
}

/// (refs, whether the refs' and the values' arrays are passed as NULL): the value
/// references are indices into the model's variables and a little past them.
fn refs(refs: &[u16], n_vars: usize) -> Vec<u32> {
    refs.iter()
        .take(64)
        .map(|&r| u32::from(r) % (n_vars as u32 + 4))
        .collect()
}

fn or_null<T>(v: &[T], absent: bool) -> *const T {
    if absent { null() } else { v.as_ptr() }
}

fn or_null_mut<T>(v: &mut [T], absent: bool) -> *mut T {
    if absent { null_mut() } else { v.as_mut_ptr() }
}

struct Run {
    fmi3: bool,
    inst: *mut c_void,
    n_vars: usize,
    states: Vec<*mut c_void>,
    saved: Vec<Vec<u8>>,
    time: f64,
    stop: Option<f64>,
}

impl Run {
    fn free_states(&mut self) {
        for mut s in std::mem::take(&mut self.states) {
            // SAFETY: `s` is a state of this instance, not yet freed.
            unsafe {
                if self.fmi3 {
                    fmi3FreeFMUState(self.inst, &mut s);
                } else {
                    fmi2FreeFMUstate(self.inst, &mut s);
                }
            }
        }
    }

    fn free(&mut self) {
        if !self.inst.is_null() {
            self.free_states();
            // SAFETY: an instance of this library, freed once.
            unsafe {
                if self.fmi3 {
                    fmi3FreeInstance(self.inst);
                } else {
                    fmi2FreeInstance(self.inst);
                }
            }
            self.inst = null_mut();
        }
    }

    fn state(&self, i: Option<u8>) -> *mut c_void {
        match i {
            Some(k) if !self.states.is_empty() => self.states[usize::from(k) % self.states.len()],
            _ => null_mut(),
        }
    }

    fn instantiate(&mut self, model: u8, tok: &Text, res: &Text, logging: bool) {
        self.free();
        let m = MODEL_TYPES[usize::from(model) % MODEL_TYPES.len()];
        self.n_vars = m.variables.len();
        let version = if self.fmi3 {
            Version::Fmi3
        } else {
            Version::Fmi2
        };
        let name = CString::new("fuzz").expect("no NUL");
        let tok = text(tok, token(m, version));
        let uri = resources_uri();
        // FMI 3 takes a path, FMI 2 a URI
        let res = text(res, if self.fmi3 { &uri[7..] } else { &uri });
        // SAFETY: NUL-terminated strings or NULL, valid during the call; no callbacks but
        // FMI 3's logger, which is sound for any message.
        self.inst = unsafe {
            if self.fmi3 {
                fmi3InstantiateCoSimulation(
                    name.as_ptr(),
                    ptr(&tok),
                    ptr(&res),
                    false,
                    logging,
                    false,
                    false,
                    null(),
                    0,
                    null_mut(),
                    Some(log3),
                    None,
                )
            } else {
                let callbacks = fmi2CallbackFunctions {
                    logger: None,
                    allocateMemory: None,
                    freeMemory: None,
                    stepFinished: None,
                    componentEnvironment: null_mut(),
                };
                fmi2Instantiate(
                    name.as_ptr(),
                    1,
                    ptr(&tok),
                    ptr(&res),
                    &callbacks,
                    0,
                    i32::from(logging),
                )
            }
        };
        self.time = 0.0;
        self.stop = None;
    }

    fn call(&mut self, op: &Op) {
        if let Op::Instantiate {
            model,
            token,
            resources,
            logging,
        } = op
        {
            return self.instantiate(*model, token, resources, *logging);
        }
        if let Op::Free = op {
            return self.free();
        }
        let c = self.inst;
        let f3 = self.fmi3;
        let n = self.n_vars;
        // SAFETY: `c` is NULL or a live instance of this library; every array passed is as
        // long as the count beside it or NULL; state pointers are NULL or live states.
        unsafe {
            match op {
                Op::Setup { start, stop } => {
                    // FMI 3 takes the experiment with fmi3EnterInitializationMode
                    if !f3 {
                        fmi2SetupExperiment(
                            c,
                            0,
                            0.0,
                            *start,
                            i32::from(stop.is_some()),
                            stop.unwrap_or(0.0),
                        );
                    }
                    self.time = *start;
                    self.stop = *stop;
                }
                Op::EnterInit => {
                    if f3 {
                        let stop = self.stop;
                        fmi3EnterInitializationMode(
                            c,
                            false,
                            0.0,
                            self.time,
                            stop.is_some(),
                            stop.unwrap_or(0.0),
                        );
                    } else {
                        fmi2EnterInitializationMode(c);
                    }
                }
                Op::ExitInit => {
                    if f3 {
                        fmi3ExitInitializationMode(c);
                    } else {
                        fmi2ExitInitializationMode(c);
                    }
                }
                Op::Terminate => {
                    if f3 {
                        fmi3Terminate(c);
                    } else {
                        fmi2Terminate(c);
                    }
                }
                Op::Reset => {
                    if f3 {
                        fmi3Reset(c);
                    } else {
                        fmi2Reset(c);
                    }
                    self.time = 0.0;
                }
                Op::SetReal {
                    refs: r,
                    values,
                    null,
                } => {
                    let vr = refs(r, n);
                    let mut v: Vec<f64> = values.iter().copied().take(vr.len()).collect();
                    v.resize(vr.len(), 0.0);
                    let (nr, nv) = (null & 1 != 0, null & 2 != 0);
                    if f3 {
                        fmi3SetFloat64(c, or_null(&vr, nr), vr.len(), or_null(&v, nv), v.len());
                    } else {
                        fmi2SetReal(c, or_null(&vr, nr), vr.len(), or_null(&v, nv));
                    }
                }
                Op::GetReal { refs: r, null } => {
                    let vr = refs(r, n);
                    let mut v = vec![0.0f64; vr.len()];
                    let (nr, nv) = (null & 1 != 0, null & 2 != 0);
                    if f3 {
                        fmi3GetFloat64(
                            c,
                            or_null(&vr, nr),
                            vr.len(),
                            or_null_mut(&mut v, nv),
                            v.len(),
                        );
                    } else {
                        fmi2GetReal(c, or_null(&vr, nr), vr.len(), or_null_mut(&mut v, nv));
                    }
                }
                Op::SetInteger {
                    refs: r,
                    values,
                    null,
                } => {
                    let vr = refs(r, n);
                    let mut v: Vec<i32> = values.iter().copied().take(vr.len()).collect();
                    v.resize(vr.len(), 0);
                    let (nr, nv) = (null & 1 != 0, null & 2 != 0);
                    if f3 {
                        fmi3SetInt32(c, or_null(&vr, nr), vr.len(), or_null(&v, nv), v.len());
                    } else {
                        fmi2SetInteger(c, or_null(&vr, nr), vr.len(), or_null(&v, nv));
                    }
                }
                Op::GetInteger { refs: r, null } => {
                    let vr = refs(r, n);
                    let mut v = vec![0i32; vr.len()];
                    let (nr, nv) = (null & 1 != 0, null & 2 != 0);
                    if f3 {
                        fmi3GetInt32(
                            c,
                            or_null(&vr, nr),
                            vr.len(),
                            or_null_mut(&mut v, nv),
                            v.len(),
                        );
                    } else {
                        fmi2GetInteger(c, or_null(&vr, nr), vr.len(), or_null_mut(&mut v, nv));
                    }
                }
                Op::SetBoolean {
                    refs: r,
                    values,
                    null,
                } => {
                    let vr = refs(r, n);
                    let mut v: Vec<bool> = values.iter().copied().take(vr.len()).collect();
                    v.resize(vr.len(), false);
                    let (nr, nv) = (null & 1 != 0, null & 2 != 0);
                    if f3 {
                        fmi3SetBoolean(c, or_null(&vr, nr), vr.len(), or_null(&v, nv), v.len());
                    } else {
                        let v: Vec<i32> = v.iter().map(|&b| i32::from(b)).collect();
                        fmi2SetBoolean(c, or_null(&vr, nr), vr.len(), or_null(&v, nv));
                    }
                }
                Op::GetBoolean { refs: r, null } => {
                    let vr = refs(r, n);
                    let (nr, nv) = (null & 1 != 0, null & 2 != 0);
                    if f3 {
                        let mut v = vec![false; vr.len()];
                        fmi3GetBoolean(
                            c,
                            or_null(&vr, nr),
                            vr.len(),
                            or_null_mut(&mut v, nv),
                            v.len(),
                        );
                    } else {
                        let mut v = vec![0i32; vr.len()];
                        fmi2GetBoolean(c, or_null(&vr, nr), vr.len(), or_null_mut(&mut v, nv));
                    }
                }
                Op::SetString {
                    refs: r,
                    values,
                    null,
                } => {
                    let vr = refs(r, n);
                    let owned: Vec<Option<CString>> = (0..vr.len())
                        .map(|i| match values.get(i) {
                            Some(Some(s)) => {
                                Some(CString::new(s.replace('\0', "")).expect("NULs removed"))
                            }
                            Some(None) => None,
                            None => Some(CString::default()),
                        })
                        .collect();
                    let v: Vec<*const c_char> = owned.iter().map(ptr).collect();
                    let (nr, nv) = (null & 1 != 0, null & 2 != 0);
                    if f3 {
                        fmi3SetString(c, or_null(&vr, nr), vr.len(), or_null(&v, nv), v.len());
                    } else {
                        fmi2SetString(c, or_null(&vr, nr), vr.len(), or_null(&v, nv));
                    }
                }
                Op::GetString { refs: r, null } => {
                    let vr = refs(r, n);
                    let mut v: Vec<*const c_char> = vec![std::ptr::null(); vr.len()];
                    let (nr, nv) = (null & 1 != 0, null & 2 != 0);
                    let status = if f3 {
                        fmi3GetString(
                            c,
                            or_null(&vr, nr),
                            vr.len(),
                            or_null_mut(&mut v, nv),
                            v.len(),
                        )
                    } else {
                        fmi2GetString(c, or_null(&vr, nr), vr.len(), or_null_mut(&mut v, nv))
                    };
                    if status == 0 && !nv {
                        // the strings are the library's, valid until the next call: read them
                        for s in v.iter().filter(|s| !s.is_null()) {
                            let _ = CStr::from_ptr(*s).to_bytes().len();
                        }
                    }
                }
                Op::DoStep { at, h } => {
                    let t = at.unwrap_or(self.time);
                    // a finite step longer than a minute is honest work, every internal
                    // step of it (1 ms each, a microsecond or more under the sanitizer):
                    // kept to a minute so that a run's time is the library's, not h's
                    let h = &if h.is_finite() && h.abs() > 60.0 {
                        h % 60.0
                    } else {
                        *h
                    };
                    let status = if f3 {
                        let (mut a, mut b, mut e) = (false, false, false);
                        let mut last = 0.0;
                        fmi3DoStep(c, t, *h, false, &mut a, &mut b, &mut e, &mut last)
                    } else {
                        fmi2DoStep(c, t, *h, 1)
                    };
                    if status == 0 {
                        self.time = t + h;
                    }
                }
                Op::GetState { into } => {
                    let mut s = self.state(*into);
                    let new = s.is_null();
                    let status = if f3 {
                        fmi3GetFMUState(c, &mut s)
                    } else {
                        fmi2GetFMUstate(c, &mut s)
                    };
                    if status == 0 && new && !s.is_null() {
                        self.states.push(s);
                    }
                }
                Op::SetState(i) => {
                    let s = self.state(*i);
                    if f3 {
                        fmi3SetFMUState(c, s);
                    } else {
                        fmi2SetFMUstate(c, s);
                    }
                }
                Op::FreeState(i) => {
                    let mut s = self.state(*i);
                    let status = if f3 {
                        fmi3FreeFMUState(c, &mut s)
                    } else {
                        fmi2FreeFMUstate(c, &mut s)
                    };
                    if status == 0 && i.is_some() && !self.states.is_empty() {
                        let k = usize::from(i.expect("some")) % self.states.len();
                        self.states.remove(k);
                    }
                }
                Op::Serialize(i) => {
                    let s = self.state(*i);
                    let mut size = 0usize;
                    let status = if f3 {
                        fmi3SerializedFMUStateSize(c, s, &mut size)
                    } else {
                        fmi2SerializedFMUstateSize(c, s, &mut size)
                    };
                    if status == 0 && size < 1 << 24 {
                        let mut buf = vec![0u8; size];
                        let status = if f3 {
                            fmi3SerializeFMUState(c, s, buf.as_mut_ptr(), size)
                        } else {
                            fmi2SerializeFMUstate(c, s, buf.as_mut_ptr().cast(), size)
                        };
                        if status == 0 {
                            self.saved.push(buf);
                        }
                    }
                }
                Op::Deserialize { saved, bytes, flip } => {
                    let mut b = match saved {
                        Some(k) if !self.saved.is_empty() => {
                            self.saved[usize::from(*k) % self.saved.len()].clone()
                        }
                        _ => bytes.clone(),
                    };
                    if let Some((at, x)) = flip
                        && !b.is_empty()
                    {
                        let i = usize::from(*at) % b.len();
                        b[i] ^= x;
                    }
                    let mut s = null_mut();
                    let status = if f3 {
                        fmi3DeserializeFMUState(c, b.as_ptr(), b.len(), &mut s)
                    } else {
                        fmi2DeSerializeFMUstate(c, b.as_ptr().cast(), b.len(), &mut s)
                    };
                    if status == 0 && !s.is_null() {
                        self.states.push(s);
                    }
                }
                Op::Logging { on, categories } => {
                    let owned: Vec<Option<CString>> = categories
                        .iter()
                        .take(8)
                        .map(|c| {
                            c.as_ref()
                                .map(|s| CString::new(s.replace('\0', "")).expect("NULs removed"))
                        })
                        .collect();
                    let v: Vec<*const c_char> = owned.iter().map(ptr).collect();
                    if f3 {
                        fmi3SetDebugLogging(c, *on, v.len(), v.as_ptr());
                    } else {
                        fmi2SetDebugLogging(c, i32::from(*on), v.len(), v.as_ptr());
                    }
                }
                Op::Instantiate { .. } | Op::Free => unreachable!("handled above"),
            }
        }
    }
}

pub fn fmi(data: &[u8]) {
    let mut u = Unstructured::new(data);
    let Ok(input) = Input::arbitrary(&mut u) else {
        return;
    };
    let mut run = Run {
        fmi3: input.fmi3,
        inst: null_mut(),
        n_vars: 0,
        states: Vec::new(),
        saved: Vec::new(),
        time: 0.0,
        stop: None,
    };
    run.instantiate(input.model, &Text::Good, &Text::Good, false);
    for op in input.ops.iter().take(64) {
        run.call(op);
    }
    run.free();
}
