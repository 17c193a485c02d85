//! Serialized FMU states, as a master hands them back to `fmi2DeSerializeFMUstate` or
//! `fmi3DeserializeFMUState` (src/fmi/instance/state.rs). The harness saves a real state of
//! one of the models (after some steps), changes it as the input says (the model's own
//! state values, its parameters, its strings, the header, raw bytes) and seals it again
//! with a valid checksum, so that the reader behind the checksum, and each model's state
//! reader and parameter checks behind that, see the change. Restoring must answer Ok or
//! Error; a state it takes must save, restore and step again.

use std::cell::RefCell;
use std::collections::HashMap;
use std::path::PathBuf;

use arbitrary::{Arbitrary, Unstructured};
use eps_testbed::fmi::instance::Access;
use eps_testbed::fmi::logger::{Callback, Logger};
use eps_testbed::fmi::{Instance, Status, Version};
use eps_testbed::models::{Exported, MODEL_TYPES};

use crate::seal::sealed_state;

#[derive(Arbitrary, Debug)]
enum Change {
    /// the model's saved state replaced by these values
    Model(Vec<f64>),
    /// one of the model's saved values
    ModelValue(u16, f64),
    /// one of the variables' values (parameters among them)
    Value(u16, f64),
    /// one of the string variables
    Text(u8, String),
    Header {
        phase: u8,
        time: f64,
        start: f64,
        stop: f64,
        has_model: bool,
    },
    /// bytes written over the body at an offset, the checksum sealed again or not
    Bytes {
        at: u32,
        bytes: Vec<u8>,
        reseal: bool,
    },
    /// the input itself as the whole state
    Raw(Vec<u8>),
}

#[derive(Arbitrary, Debug)]
struct Input {
    model: u8,
    fmi3: bool,
    steps: u8,
    /// the model's parameters before the state is made (`PRESETS`)
    preset: u8,
    changes: Vec<Change>,
}

/// Parameters that give a model other parts to save (and so other state readers): the
/// Driver's path-following modes, whose followers save their own states.
pub const PRESETS: &[(&str, &[(&str, i32)])] = &[
    ("Driver", &[("driverMode", 2)]),
    ("Driver", &[("driverMode", 3)]),
];

/// An instance of `model` with `preset` (an index into the model's presets, 0: its
/// defaults), initialised and stepped `steps` times of 1 ms.
pub fn stepped(model: &'static Exported, version: Version, preset: u8, steps: u8) -> Instance {
    let logger = Logger::new(Callback::None, c"fuzz".into(), false);
    let mut inst = Instance::new(version, model, logger, Some(resources()));
    let mine: Vec<_> = PRESETS.iter().filter(|(m, _)| *m == model.name).collect();
    if preset > 0 && !mine.is_empty() {
        let access = if version == Version::Fmi3 {
            Access::Enumeration
        } else {
            Access::IntegerOrEnum
        };
        for (name, value) in mine[usize::from(preset - 1) % mine.len()].1 {
            let vr = model.var_index(name).expect("a preset's variable") as u32;
            assert_eq!(
                inst.set_numeric("fuzz", &[vr], access, &[*value], f64::from),
                Status::Ok
            );
        }
    }
    assert_eq!(
        inst.enter_initialization("fuzz"),
        Status::Ok,
        "{}",
        model.name
    );
    assert_eq!(
        inst.exit_initialization("fuzz"),
        Status::Ok,
        "{}",
        model.name
    );
    for k in 0..u32::from(steps) {
        assert_eq!(
            inst.do_step("fuzz", f64::from(k) * 1e-3, 1e-3),
            Status::Ok,
            "{}",
            model.name
        );
    }
    inst
}

/// The parts of a saved state, at their offsets (the format of Instance::save).
struct Layout {
    values: usize,
    n: usize,
    strings: Vec<(usize, usize)>,
    has_model: usize,
    model: usize,
    nm: usize,
}

fn u32_at(b: &[u8], at: usize) -> usize {
    u32::from_le_bytes(b[at..at + 4].try_into().expect("4 bytes")) as usize
}

/// The header's offsets: magic 8, format 4, model hash 8, then the phase (1 byte) and the
/// time, start and stop times (8 each).
const PHASE: usize = 8 + 4 + 8;
const TIME: usize = PHASE + 1;
const START: usize = TIME + 8;
const STOP: usize = START + 8;

fn layout(body: &[u8]) -> Layout {
    let mut at = STOP + 8;
    let n = u32_at(body, at);
    let values = at + 4;
    at = values + 8 * n;
    let ns = u32_at(body, at);
    at += 4;
    let mut strings = Vec::new();
    for _ in 0..ns {
        let len = u32_at(body, at);
        strings.push((at, len));
        at += 4 + len;
    }
    let has_model = at;
    let nm = u32_at(body, at + 1);
    Layout {
        values,
        n,
        strings,
        has_model,
        model: at + 5,
        nm,
    }
}

type Saved = HashMap<(&'static str, bool, u8, u8), Vec<u8>>;

thread_local! {
    static SAVED: RefCell<Saved> = RefCell::new(HashMap::new());
}

fn resources() -> PathBuf {
    // the FMU's resources folder has the layout of the repository's
    PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../resources"))
}

fn apply(saved: &[u8], change: &Change) -> Vec<u8> {
    let mut body = saved[..saved.len() - 8].to_vec();
    let l = layout(&body);
    let put =
        |body: &mut Vec<u8>, at: usize, x: f64| body[at..at + 8].copy_from_slice(&x.to_le_bytes());
    match change {
        Change::Model(values) => {
            body.truncate(l.model - 4);
            body.extend_from_slice(&(values.len() as u32).to_le_bytes());
            for x in values {
                body.extend_from_slice(&x.to_le_bytes());
            }
        }
        Change::ModelValue(i, x) if l.nm > 0 => {
            put(&mut body, l.model + 8 * (usize::from(*i) % l.nm), *x)
        }
        Change::Value(i, x) if l.n > 0 => {
            put(&mut body, l.values + 8 * (usize::from(*i) % l.n), *x)
        }
        Change::Text(i, text) if !l.strings.is_empty() => {
            let (at, len) = l.strings[usize::from(*i) % l.strings.len()];
            let mut out = body[..at].to_vec();
            out.extend_from_slice(&(text.len() as u32).to_le_bytes());
            out.extend_from_slice(text.as_bytes());
            out.extend_from_slice(&body[at + 4 + len..]);
            body = out;
        }
        Change::Header {
            phase,
            time,
            start,
            stop,
            has_model,
        } => {
            body[PHASE] = *phase;
            put(&mut body, TIME, *time);
            put(&mut body, START, *start);
            put(&mut body, STOP, *stop);
            body[l.has_model] = u8::from(*has_model);
        }
        Change::Bytes { at, bytes, reseal } => {
            let at = *at as usize % (body.len() + 1);
            for (k, b) in bytes.iter().enumerate() {
                match body.get_mut(at + k) {
                    Some(x) => *x = *b,
                    None => body.push(*b),
                }
            }
            if !reseal {
                body.extend_from_slice(&saved[saved.len() - 8..]);
                return body;
            }
        }
        Change::Raw(bytes) => return bytes.clone(),
        _ => {}
    }
    sealed_state(body)
}

/// The input: a first byte, even for a saved state as it is (the seeds' form: the model's
/// index, 1 for FMI 3, then the state's bytes), odd for the structured form.
pub fn state(data: &[u8]) {
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    let input = if mode % 2 == 0 {
        if rest.len() < 2 {
            return;
        }
        Input {
            model: rest[0],
            fmi3: rest[1] == 1,
            steps: 0,
            preset: 0,
            changes: vec![Change::Raw(rest[2..].to_vec())],
        }
    } else {
        match Input::arbitrary(&mut Unstructured::new(rest)) {
            Ok(i) => i,
            Err(_) => return,
        }
    };
    let model = MODEL_TYPES[usize::from(input.model) % MODEL_TYPES.len()];
    let version = if input.fmi3 {
        Version::Fmi3
    } else {
        Version::Fmi2
    };
    let logger = || Logger::new(Callback::None, c"fuzz".into(), false);
    let h = 1e-3;
    let steps = input.steps % 8;
    // the model's saved state after `steps` steps, made once per model, version, preset
    // and count
    let preset = input.preset % 3;
    let key = (model.name, input.fmi3, preset, steps);
    let saved = SAVED.with_borrow_mut(|cache| {
        cache
            .entry(key)
            .or_insert_with(|| stepped(model, version, preset, steps).save())
            .clone()
    });
    for change in input.changes.iter().take(4) {
        let bytes = apply(&saved, change);
        let mut other = Instance::new(version, model, logger(), Some(resources()));
        match other.restore("fuzz", &bytes) {
            Status::Ok => {
                // a state taken is a state: it saves and restores again, and the instance
                // answers the next call with a status
                let again = other.save();
                let mut third = Instance::new(version, model, logger(), Some(resources()));
                assert_eq!(third.restore("fuzz", &again), Status::Ok, "{}", model.name);
                let t = f64::from(u32::from(steps)) * h;
                let _ = other.do_step("fuzz", t, h);
            }
            Status::Error => {}
            other => panic!("{}: restoring answered {other:?}", model.name),
        }
    }
}
