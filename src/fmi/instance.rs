//! The version-independent instance: state machine, variable access with validation,
//! stepping, and FMU-state save/restore. `fmi2.rs` and `fmi3.rs` are thin C wrappers.

use std::ffi::CString;
use std::fmt;
use std::path::PathBuf;

use crate::models::{
    Causality, Config, Log, Model, ModelType, Severity, StepError, VarType, Variability,
};

use super::Status;
use super::logger::Logger;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Version {
    Fmi2,
    Fmi3,
}

/// Phases of the co-simulation state machine (FMI 2 "slaveInitialized" = `Step`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Phase {
    Instantiated = 0,
    Initialization = 1,
    Step = 2,
    Terminated = 3,
    Error = 4,
    Fatal = 5,
}

impl Phase {
    fn from_u8(b: u8) -> Option<Phase> {
        Some(match b {
            0 => Phase::Instantiated,
            1 => Phase::Initialization,
            2 => Phase::Step,
            3 => Phase::Terminated,
            _ => return None,
        })
    }

    pub fn name(self, version: Version) -> &'static str {
        match (self, version) {
            (Phase::Instantiated, _) => "Instantiated",
            (Phase::Initialization, _) => "Initialization Mode",
            (Phase::Step, Version::Fmi2) => "Slave Initialized (step complete)",
            (Phase::Step, Version::Fmi3) => "Step Mode",
            (Phase::Terminated, _) => "Terminated",
            (Phase::Error, _) => "Error",
            (Phase::Fatal, _) => "Fatal",
        }
    }
}

/// Phases in which variables may be read.
pub const READABLE: &[Phase] = &[
    Phase::Initialization,
    Phase::Step,
    Phase::Terminated,
    Phase::Error,
];
/// Phases in which the FMU state may be got/set/serialized.
pub const STATE_ACCESS: &[Phase] = &[
    Phase::Instantiated,
    Phase::Initialization,
    Phase::Step,
    Phase::Terminated,
    Phase::Error,
];

/// How a getter/setter addresses variables (FMI 2 reads enumerations as Integer, FMI 3
/// as Int64).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Access {
    Real,
    Integer,
    /// FMI 2 Integer functions: Integer or Enumeration variables.
    IntegerOrEnum,
    Enumeration,
    Boolean,
    String,
    /// A type no variable of these models has (FMI 3 Float32, Int8, ..., Binary, Clock).
    Unused,
}

impl Access {
    fn accepts(self, ty: &VarType) -> bool {
        matches!(
            (self, ty),
            (Access::Real, VarType::Real)
                | (Access::Integer, VarType::Integer)
                | (Access::IntegerOrEnum, VarType::Integer)
                | (Access::IntegerOrEnum, VarType::Enumeration(_))
                | (Access::Enumeration, VarType::Enumeration(_))
                | (Access::Boolean, VarType::Boolean)
                | (Access::String, VarType::String)
        )
    }
}

const MAGIC: u64 = 0x4550_535f_494e_5354; // "EPS_INST"

pub struct Instance {
    magic: u64,
    pub version: Version,
    pub model_type: &'static ModelType,
    pub logger: Logger,
    pub phase: Phase,
    pub values: Vec<f64>,
    pub strings: Vec<String>,
    /// C copies of strings handed out by GetString (valid until the next call).
    pub string_out: Vec<CString>,
    model: Option<Box<dyn Model>>,
    /// Outputs must be recomputed before the next read.
    dirty: bool,
    pub time: f64,
    pub start_time: f64,
    pub stop_time: Option<f64>,
    pub resources: Option<PathBuf>,
    /// FMU states handed out and not yet freed (validated before use).
    pub fmu_states: Vec<*mut Vec<u8>>,
    scratch: Vec<f64>,
}

/// Collects the worst severity a model reports, forwarding messages to the importer.
struct StepLog<'a> {
    logger: &'a Logger,
    worst: Status,
}

impl Log for StepLog<'_> {
    fn log(&mut self, severity: Severity, message: fmt::Arguments<'_>) {
        let status = match severity {
            Severity::Info => Status::Ok,
            Severity::Warning => Status::Warning,
            Severity::Error => Status::Error,
        };
        self.worst = self.worst.max(status);
        self.logger.log(status, message);
    }
}

/// Tolerance on the master's communication point against the instance's own time.
fn time_tolerance(t: f64) -> f64 {
    1e-9 * (1.0 + t.abs())
}

impl Instance {
    pub fn new(
        version: Version,
        model_type: &'static ModelType,
        logger: Logger,
        resources: Option<PathBuf>,
    ) -> Instance {
        let n = model_type.variables.len();
        Instance {
            magic: MAGIC,
            version,
            model_type,
            logger,
            phase: Phase::Instantiated,
            values: model_type.start_values(),
            strings: model_type.start_strings(),
            string_out: Vec::new(),
            model: None,
            dirty: true,
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            resources,
            fmu_states: Vec::new(),
            scratch: Vec::with_capacity(n + 16),
        }
    }

    pub fn is_valid(&self) -> bool {
        self.magic == MAGIC
    }

    pub fn invalidate(&mut self) {
        self.magic = 0;
    }

    pub fn error(&self, args: fmt::Arguments<'_>) -> Status {
        self.logger.log(Status::Error, args);
        Status::Error
    }

    /// Checks that `func` may be called in the current phase.
    pub fn require(&self, func: &str, allowed: &[Phase]) -> Result<(), Status> {
        if self.phase == Phase::Fatal {
            self.logger.log(
                Status::Fatal,
                format_args!(
                    "{func}: the instance is in the Fatal state; only FreeInstance is allowed"
                ),
            );
            return Err(Status::Fatal);
        }
        if allowed.contains(&self.phase) {
            return Ok(());
        }
        let names: Vec<&str> = allowed.iter().map(|p| p.name(self.version)).collect();
        Err(self.error(format_args!(
            "{func} called in state {}; it is allowed only in: {}",
            self.phase.name(self.version),
            names.join(", ")
        )))
    }

    fn config(&self) -> Config<'_> {
        Config {
            values: &self.values,
            strings: &self.strings,
            resources: self.resources.as_deref(),
        }
    }

    /// Builds the model from the current parameters.
    fn build_model(&mut self) -> Result<(), Status> {
        // models may read the start time from the independent variable
        self.values[0] = self.time;
        // release what the old model holds (a socket, say) before the new one opens it
        self.model = None;
        match (self.model_type.create)(&self.config()) {
            Ok(m) => {
                self.model = Some(m);
                Ok(())
            }
            Err(msg) => Err(self.error(format_args!("invalid parameters: {msg}"))),
        }
    }

    fn variable_label(&self, vr: u32) -> String {
        match self.model_type.variables.get(vr as usize) {
            Some(v) => format!("'{}' (value reference {vr})", v.name),
            None => format!("value reference {vr}"),
        }
    }

    /// Resolves a value reference for the given access, with a clear error.
    fn resolve(&self, func: &str, vr: u32, access: Access) -> Result<usize, Status> {
        let vars = self.model_type.variables;
        let Some(var) = vars.get(vr as usize) else {
            return Err(self.error(format_args!(
                "{func}: unknown value reference {vr}; {} has value references 0 to {}",
                self.model_type.name,
                vars.len() - 1
            )));
        };
        if !access.accepts(&var.ty) {
            return Err(self.error(format_args!(
                "{func}: variable '{}' (value reference {vr}) is of type {}, not accessible with this function",
                var.name,
                var.ty.name()
            )));
        }
        Ok(vr as usize)
    }

    /// Makes outputs current (after inputs or parameters were set).
    fn refresh(&mut self) -> Result<(), Status> {
        if !self.dirty {
            return Ok(());
        }
        if self.phase == Phase::Initialization || self.model.is_none() {
            // In Initialization Mode parameters may still change: build from them.
            self.build_model()?;
        }
        self.values[0] = self.time;
        if let Some(m) = &self.model {
            m.update_outputs(&mut self.values);
        }
        self.dirty = false;
        Ok(())
    }

    /// Reads numeric variables (reals, integers, enumerations, booleans as 0/1).
    pub fn get_numeric(
        &mut self,
        func: &str,
        vrs: &[u32],
        access: Access,
        mut out: impl FnMut(usize, f64),
    ) -> Status {
        if let Err(s) = self.require(func, READABLE) {
            return s;
        }
        for &vr in vrs {
            if let Err(s) = self.resolve(func, vr, access) {
                return s;
            }
        }
        if self.phase != Phase::Error
            && let Err(s) = self.refresh()
        {
            return s;
        }
        for (i, &vr) in vrs.iter().enumerate() {
            out(i, self.values[vr as usize]);
        }
        Status::Ok
    }

    /// Checks that a variable may be set now and that the value is allowed.
    fn check_set(&self, func: &str, idx: usize, value: f64) -> Result<(), Status> {
        let var = &self.model_type.variables[idx];
        let settable = match (var.causality, var.variability) {
            (Causality::Input, _) => matches!(
                self.phase,
                Phase::Instantiated | Phase::Initialization | Phase::Step
            ),
            (Causality::Parameter, Variability::Tunable) => matches!(
                self.phase,
                Phase::Instantiated | Phase::Initialization | Phase::Step
            ),
            (Causality::Parameter, Variability::Fixed) => {
                matches!(self.phase, Phase::Instantiated | Phase::Initialization)
            }
            _ => {
                return Err(self.error(format_args!(
                    "{func}: variable '{}' has causality {} and variability {}; only parameters and inputs can be set",
                    var.name,
                    var.causality.as_str(),
                    var.variability.as_str()
                )));
            }
        };
        if !settable {
            return Err(self.error(format_args!(
                "{func}: {} '{}' cannot be set in state {}",
                if var.causality == Causality::Input {
                    "input"
                } else {
                    "fixed parameter"
                },
                var.name,
                self.phase.name(self.version)
            )));
        }
        if !value.is_finite() {
            return Err(self.error(format_args!(
                "{func}: {value} is not allowed for '{}': values must be finite",
                var.name
            )));
        }
        let (lo, hi) = var.bounds();
        if value < lo || value > hi {
            let unit = var.unit.map(|u| u.name).unwrap_or("");
            return Err(self.error(format_args!(
                "{func}: {value} {unit} is out of range for '{}': allowed [{lo}, {hi}] {unit}",
                var.name
            )));
        }
        match var.ty {
            VarType::Enumeration(e) if e.item(value as i64).is_none() => {
                return Err(self.error(format_args!(
                    "{func}: {value} is not an item of enumeration {} for '{}'; allowed: {}",
                    e.name,
                    var.name,
                    e.allowed()
                )));
            }
            VarType::Integer | VarType::Enumeration(_) if value.fract() != 0.0 => {
                return Err(self.error(format_args!(
                    "{func}: {value} is not an integer ('{}')",
                    var.name
                )));
            }
            _ => {}
        }
        Ok(())
    }

    /// Sets numeric variables; all values are validated before any is applied.
    pub fn set_numeric(
        &mut self,
        func: &str,
        vrs: &[u32],
        access: Access,
        value: impl Fn(usize) -> f64,
    ) -> Status {
        if let Err(s) = self.require(
            func,
            &[Phase::Instantiated, Phase::Initialization, Phase::Step],
        ) {
            return s;
        }
        for (i, &vr) in vrs.iter().enumerate() {
            let idx = match self.resolve(func, vr, access) {
                Ok(idx) => idx,
                Err(s) => return s,
            };
            if let Err(s) = self.check_set(func, idx, value(i)) {
                return s;
            }
        }
        for (i, &vr) in vrs.iter().enumerate() {
            self.values[vr as usize] = value(i);
        }
        if !vrs.is_empty() {
            self.dirty = true;
        }
        Status::Ok
    }

    pub fn get_strings(&mut self, func: &str, vrs: &[u32]) -> Result<&[CString], Status> {
        self.require(func, READABLE)?;
        self.string_out.clear();
        for &vr in vrs {
            let idx = self.resolve(func, vr, Access::String)?;
            let s = CString::new(self.strings[idx].as_str()).unwrap_or_default();
            self.string_out.push(s);
        }
        Ok(&self.string_out)
    }

    pub fn set_strings(&mut self, func: &str, vrs: &[u32], values: &[Option<&str>]) -> Status {
        if let Err(s) = self.require(
            func,
            &[Phase::Instantiated, Phase::Initialization, Phase::Step],
        ) {
            return s;
        }
        for (&vr, v) in vrs.iter().zip(values) {
            let idx = match self.resolve(func, vr, Access::String) {
                Ok(i) => i,
                Err(s) => return s,
            };
            if v.is_none() {
                return self.error(format_args!(
                    "{func}: NULL or non-UTF-8 string for {}",
                    self.variable_label(vr)
                ));
            }
            if let Err(s) = self.check_set(func, idx, 0.0) {
                return s;
            }
        }
        for (&vr, v) in vrs.iter().zip(values) {
            self.strings[vr as usize] = v.unwrap_or_default().to_string();
        }
        self.dirty = true;
        Status::Ok
    }

    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Status {
        if !start.is_finite() || stop.is_some_and(|s| !s.is_finite() || s < start) {
            return self.error(format_args!(
                "invalid experiment: startTime = {start}, stopTime = {stop:?}; both must be finite with stopTime >= startTime"
            ));
        }
        self.start_time = start;
        self.time = start;
        self.stop_time = stop;
        Status::Ok
    }

    pub fn enter_initialization(&mut self, func: &str) -> Status {
        if let Err(s) = self.require(func, &[Phase::Instantiated]) {
            return s;
        }
        self.phase = Phase::Initialization;
        self.dirty = true;
        Status::Ok
    }

    pub fn exit_initialization(&mut self, func: &str) -> Status {
        if let Err(s) = self.require(func, &[Phase::Initialization]) {
            return s;
        }
        if let Err(s) = self.build_model() {
            return s;
        }
        self.phase = Phase::Step;
        self.dirty = true;
        match self.refresh() {
            Ok(()) => Status::Ok,
            Err(s) => s,
        }
    }

    pub fn do_step(&mut self, func: &str, t: f64, h: f64) -> Status {
        if let Err(s) = self.require(func, &[Phase::Step]) {
            return s;
        }
        if !(h > 0.0 && h.is_finite()) {
            return self.error(format_args!(
                "{func}: communicationStepSize = {h} s; it must be finite and > 0"
            ));
        }
        if !t.is_finite() || (t - self.time).abs() > time_tolerance(self.time) {
            return self.error(format_args!(
                "{func}: currentCommunicationPoint = {t} s does not match the instance time {} s",
                self.time
            ));
        }
        if let Some(stop) = self.stop_time
            && t + h > stop + time_tolerance(stop)
        {
            return self.error(format_args!(
                "{func}: step to {} s goes beyond stopTime = {stop} s",
                t + h
            ));
        }
        let Some(model) = self.model.as_mut() else {
            return self.error(format_args!("{func}: no model (internal error)"));
        };
        let mut log = StepLog {
            logger: &self.logger,
            worst: Status::Ok,
        };
        let result = model.step(&mut self.values, t, h, &mut log);
        let worst = log.worst;
        match result {
            Ok(()) => {
                self.time = t + h;
                self.values[0] = self.time;
                self.dirty = false;
                worst.min(Status::Warning)
            }
            Err(StepError::Discard) => Status::Discard,
            Err(StepError::Error) => {
                self.phase = Phase::Error;
                Status::Error
            }
        }
    }

    pub fn terminate(&mut self, func: &str) -> Status {
        if let Err(s) = self.require(func, &[Phase::Step, Phase::Initialization]) {
            return s;
        }
        let mut log = StepLog {
            logger: &self.logger,
            worst: Status::Ok,
        };
        if let Some(m) = self.model.as_mut() {
            m.terminate(&mut log);
        }
        self.phase = Phase::Terminated;
        log.worst.min(Status::Warning)
    }

    pub fn reset(&mut self, func: &str) -> Status {
        if self.phase == Phase::Fatal {
            return self.require(func, &[]).unwrap_err();
        }
        self.phase = Phase::Instantiated;
        self.values = self.model_type.start_values();
        self.strings = self.model_type.start_strings();
        self.model = None;
        self.dirty = true;
        self.time = 0.0;
        self.start_time = 0.0;
        self.stop_time = None;
        Status::Ok
    }

    // ---- FMU state ----------------------------------------------------------------

    /// Serializes everything that determines future behaviour.
    pub fn save(&mut self) -> Vec<u8> {
        let mut w = Vec::with_capacity(64 + 8 * self.values.len());
        w.extend_from_slice(STATE_MAGIC);
        w.extend_from_slice(&STATE_FORMAT.to_le_bytes());
        w.extend_from_slice(&model_hash(self.model_type).to_le_bytes());
        w.push(self.phase as u8);
        for x in [
            self.time,
            self.start_time,
            self.stop_time.unwrap_or(f64::NAN),
        ] {
            w.extend_from_slice(&x.to_le_bytes());
        }
        w.extend_from_slice(&(self.values.len() as u32).to_le_bytes());
        for x in &self.values {
            w.extend_from_slice(&x.to_le_bytes());
        }
        w.extend_from_slice(&(self.strings.len() as u32).to_le_bytes());
        for s in &self.strings {
            w.extend_from_slice(&(s.len() as u32).to_le_bytes());
            w.extend_from_slice(s.as_bytes());
        }
        self.scratch.clear();
        if let Some(m) = &self.model {
            m.save_state(&mut self.scratch);
        }
        w.push(self.model.is_some() as u8);
        w.extend_from_slice(&(self.scratch.len() as u32).to_le_bytes());
        for x in &self.scratch {
            w.extend_from_slice(&x.to_le_bytes());
        }
        let sum = fnv1a(&w);
        w.extend_from_slice(&sum.to_le_bytes());
        w
    }

    /// Restores a state written by [`Instance::save`]; nothing changes on error.
    pub fn restore(&mut self, func: &str, bytes: &[u8]) -> Status {
        match self.decode(bytes) {
            Ok(st) => {
                let model = if st.has_model {
                    let cfg = Config {
                        values: &st.values,
                        strings: &st.strings,
                        resources: self.resources.as_deref(),
                    };
                    let mut m = match (self.model_type.create)(&cfg) {
                        Ok(m) => m,
                        Err(e) => {
                            return self.error(format_args!(
                                "{func}: the saved parameters are invalid: {e}"
                            ));
                        }
                    };
                    if m.state_len() != st.model_state.len() {
                        return self.error(format_args!(
                            "{func}: saved model state has {} values, the model expects {}",
                            st.model_state.len(),
                            m.state_len()
                        ));
                    }
                    if let Err(e) = m.restore_state(&st.model_state) {
                        return self.error(format_args!("{func}: {e}"));
                    }
                    Some(m)
                } else {
                    None
                };
                self.phase = st.phase;
                self.time = st.time;
                self.start_time = st.start_time;
                self.stop_time = st.stop_time;
                self.values = st.values;
                self.strings = st.strings;
                self.model = model;
                self.dirty = true;
                Status::Ok
            }
            Err(why) => self.error(format_args!("{func}: rejected FMU state: {why}")),
        }
    }

    fn decode(&self, b: &[u8]) -> Result<SavedState, String> {
        if b.len() < STATE_MAGIC.len() + 4 + 8 + 8 {
            return Err(format!("{} bytes is too short", b.len()));
        }
        let (body, sum) = b.split_at(b.len() - 8);
        if !body.starts_with(STATE_MAGIC) {
            return Err("not an FMU state of this library (bad magic)".into());
        }
        let mut r = Reader {
            b: body,
            pos: STATE_MAGIC.len(),
        };
        let format = r.u32()?;
        if format != STATE_FORMAT {
            return Err(format!(
                "format version {format}, this binary reads {STATE_FORMAT}"
            ));
        }
        if u64::from_le_bytes(sum.try_into().expect("8 bytes")) != fnv1a(body) {
            return Err("checksum mismatch (corrupted or truncated)".into());
        }
        if r.u64()? != model_hash(self.model_type) {
            return Err(format!(
                "the state belongs to another model or version, not {}",
                self.model_type.name
            ));
        }
        let phase = Phase::from_u8(r.u8()?).ok_or("invalid phase")?;
        let time = r.f64()?;
        let start_time = r.f64()?;
        let stop = r.f64()?;
        let n = r.u32()? as usize;
        if n != self.values.len() {
            return Err(format!("{n} values, expected {}", self.values.len()));
        }
        let values = (0..n).map(|_| r.f64()).collect::<Result<Vec<_>, _>>()?;
        let ns = r.u32()? as usize;
        if ns != self.strings.len() {
            return Err(format!("{ns} strings, expected {}", self.strings.len()));
        }
        let mut strings = Vec::with_capacity(ns);
        for _ in 0..ns {
            let len = r.u32()? as usize;
            let s = std::str::from_utf8(r.take(len)?).map_err(|_| "string is not UTF-8")?;
            strings.push(s.to_string());
        }
        let has_model = r.u8()? != 0;
        let nm = r.u32()? as usize;
        let model_state = (0..nm).map(|_| r.f64()).collect::<Result<Vec<_>, _>>()?;
        if r.pos != body.len() {
            return Err(format!("{} trailing bytes", body.len() - r.pos));
        }
        Ok(SavedState {
            phase,
            time,
            start_time,
            stop_time: if stop.is_nan() { None } else { Some(stop) },
            values,
            strings,
            has_model,
            model_state,
        })
    }
}

struct SavedState {
    phase: Phase,
    time: f64,
    start_time: f64,
    stop_time: Option<f64>,
    values: Vec<f64>,
    strings: Vec<String>,
    has_model: bool,
    model_state: Vec<f64>,
}

const STATE_MAGIC: &[u8; 8] = b"EPSFMUST";
const STATE_FORMAT: u32 = 1;

struct Reader<'a> {
    b: &'a [u8],
    pos: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize) -> Result<&'a [u8], String> {
        let end = self.pos.checked_add(n).filter(|&e| e <= self.b.len());
        let Some(end) = end else {
            return Err(format!("truncated at byte {}", self.pos));
        };
        let s = &self.b[self.pos..end];
        self.pos = end;
        Ok(s)
    }
    fn u8(&mut self) -> Result<u8, String> {
        Ok(self.take(1)?[0])
    }
    fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.take(4)?.try_into().expect("4")))
    }
    fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.take(8)?.try_into().expect("8")))
    }
    fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_bits(self.u64()?))
    }
}

fn fnv1a(b: &[u8]) -> u64 {
    b.iter().fold(0xcbf2_9ce4_8422_2325, |h, &x| {
        (h ^ u64::from(x)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

/// Identifies the model declaration a state belongs to.
fn model_hash(m: &ModelType) -> u64 {
    let mut s = String::from(m.name);
    for v in m.variables {
        s.push(';');
        s.push_str(v.name);
    }
    fnv1a(s.as_bytes())
}

impl Instance {
    /// Validates a serialized state without applying it.
    pub fn check_state(&self, bytes: &[u8]) -> Result<(), String> {
        self.decode(bytes).map(|_| ())
    }
}
