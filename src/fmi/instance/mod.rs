//! The version-independent instance: its lifecycle through the state machine (this file),
//! variable access with validation (`access.rs`), and FMU-state save/restore
//! (`state.rs`). `fmi2.rs` and `fmi3.rs` are thin C wrappers.

use std::ffi::CString;
use std::fmt;
use std::path::PathBuf;

use crate::models::{AnyModel, Config, Exported, Log, Model, Severity, StepError};

use super::logger::Logger;
use super::phase::{Phase, Version};
use super::status::Status;

mod access;
mod rules;
mod state;

pub use rules::Access;

const MAGIC: u64 = 0x4550_535f_494e_5354; // "EPS_INST"

pub struct Instance {
    magic: u64,
    pub version: Version,
    pub model_type: &'static Exported,
    pub logger: Logger,
    pub phase: Phase,
    pub values: Vec<f64>,
    pub strings: Vec<String>,
    /// C copies of strings handed out by GetString (valid until the next call).
    pub string_out: Vec<CString>,
    model: Option<AnyModel>,
    /// Outputs must be recomputed before the next read.
    dirty: bool,
    pub time: f64,
    pub start_time: f64,
    stop_time: Option<f64>,
    /// The latest end of a step: stopTime plus the tolerance, or +inf (for doStep).
    step_limit: f64,
    pub resources: Option<PathBuf>,
    /// FMU states handed out and not yet freed (validated before use).
    pub fmu_states: Vec<*mut Vec<u8>>,
    scratch: Vec<f64>,
    /// Why the instance is in the Error state (the first error's message).
    pub error_reason: String,
    /// The variables' access rules as bit masks, for the hot path.
    fast: Vec<rules::Fast>,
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
        model_type: &'static Exported,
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
            step_limit: f64::INFINITY,
            resources,
            fmu_states: Vec::new(),
            scratch: Vec::with_capacity(n + 16),
            error_reason: String::new(),
            fast: rules::fast_table(model_type),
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

    /// A call returned Error: the instance is in the Error state from now on, until reset
    /// or until an FMU state saved before is restored.
    pub fn enter_error_state(&mut self, func: &str) {
        if matches!(self.phase, Phase::Error | Phase::Fatal) {
            return;
        }
        self.phase = Phase::Error;
        let last = self.logger.last_error.borrow();
        self.error_reason = if last.is_empty() {
            format!("{func} returned Error")
        } else {
            last.clone()
        };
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
        if self.phase == Phase::Error {
            return Err(self.error(format_args!(
                "{func} refused: the instance is in the Error state since an earlier error: {}; only getters, the FMU-state functions, Reset and FreeInstance are allowed",
                self.error_reason
            )));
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

    /// Makes outputs current (after inputs or parameters were set).
    #[inline(always)]
    fn refresh(&mut self) -> Result<(), Status> {
        if !self.dirty {
            return Ok(());
        }
        match &self.model {
            Some(m) if self.phase != Phase::Initialization => {
                self.values[0] = self.time;
                m.update_outputs(&mut self.values);
                self.dirty = false;
                Ok(())
            }
            _ => self.rebuild_and_refresh(),
        }
    }

    /// In Initialization Mode parameters may still change: build from them, then refresh.
    #[cold]
    #[inline(never)]
    fn rebuild_and_refresh(&mut self) -> Result<(), Status> {
        self.build_model()?;
        self.values[0] = self.time;
        if let Some(m) = &self.model {
            m.update_outputs(&mut self.values);
        }
        self.dirty = false;
        Ok(())
    }

    pub fn stop_time(&self) -> Option<f64> {
        self.stop_time
    }

    pub fn set_stop_time(&mut self, stop: Option<f64>) {
        self.stop_time = stop;
        self.step_limit = stop.map_or(f64::INFINITY, |s| s + time_tolerance(s));
    }

    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Status {
        if !start.is_finite() || stop.is_some_and(|s| !s.is_finite() || s < start) {
            return self.error(format_args!(
                "invalid experiment: startTime = {start}, stopTime = {stop:?}; both must be finite with stopTime >= startTime"
            ));
        }
        self.start_time = start;
        self.time = start;
        self.set_stop_time(stop);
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

    /// Inlined into the doStep functions: the checks of the common case are a few
    /// compares; a refused step is explained by `step_refused`.
    #[inline(always)]
    pub fn do_step(&mut self, func: &str, t: f64, h: f64) -> Status {
        let allowed = self.phase == Phase::Step
            && h > 0.0
            && h <= f64::MAX
            // false for a NaN or infinite t as well
            && (t - self.time).abs() <= time_tolerance(self.time)
            && t + h <= self.step_limit;
        if !allowed {
            return self.step_refused(func, t, h);
        }
        let Some(model) = self.model.as_mut() else {
            return self.no_model(func);
        };
        let mut log = StepLog {
            logger: &self.logger,
            worst: Status::Ok,
        };
        let result = model.step_state(&mut self.values, t, h, &mut log);
        let worst = log.worst;
        match result {
            Ok(written) => {
                self.time = t + h;
                self.values[0] = self.time;
                // a model may leave its outputs to be computed when they are read
                self.dirty = !written;
                worst.min(Status::Warning)
            }
            Err(StepError::Discard) => Status::Discard,
            // the Error state itself is entered by the caller, as for every Error
            Err(StepError::Error) => Status::Error,
        }
    }

    #[cold]
    #[inline(never)]
    fn no_model(&self, func: &str) -> Status {
        self.error(format_args!("{func}: no model (internal error)"))
    }

    /// Why doStep cannot go ahead, in the order the checks are documented.
    #[cold]
    #[inline(never)]
    fn step_refused(&self, func: &str, t: f64, h: f64) -> Status {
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
        match self.stop_time {
            Some(stop) => self.error(format_args!(
                "{func}: step to {} s goes beyond stopTime = {stop} s",
                t + h
            )),
            None => self.error(format_args!("{func}: refused (internal error)")),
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
        self.set_stop_time(None);
        self.error_reason.clear();
        Status::Ok
    }
}
