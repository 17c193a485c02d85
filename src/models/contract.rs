//! The model contract: what a model implements ([`Model`]) and declares ([`ModelType`]),
//! what it is built from ([`Config`]), and the vocabulary it declares itself with (the
//! variables, units, logging and time-grid helpers, re-exported here). A model's module
//! imports this and the modules beside it, never the list of models that names it.

use std::path::Path;

pub use super::sampling::{Grid, internal_steps, smoothstep};
pub use super::state::StateReader;
pub use crate::log::{Log, Severity};
pub use crate::variables::units;
pub use crate::variables::{Causality, EnumItem, EnumType, Unit, Var, VarType, Variability};

/// A failed step: the model has logged why.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepError {
    /// The step could not be completed; the master may retry with other inputs/steps.
    Discard,
    /// The model state is no longer usable.
    Error,
}

/// Parameter values and resources a model is configured from.
pub struct Config<'a> {
    pub values: &'a [f64],
    pub strings: &'a [String],
    pub resources: Option<&'a Path>,
}

impl Config<'_> {
    /// A file named by a parameter: absolute, or relative to the FMU's resources folder.
    pub fn resource_path(
        &self,
        parameter: &str,
        value: &str,
    ) -> Result<std::path::PathBuf, String> {
        let p = Path::new(value);
        if p.is_absolute() {
            return Ok(p.to_path_buf());
        }
        match self.resources {
            Some(dir) => Ok(dir.join(p)),
            None => Err(format!(
                "{parameter} = '{value}' is relative, but the importer gave no resource location; give an absolute path"
            )),
        }
    }
}

/// A running model instance.
pub trait Model: Send {
    /// Advances the model from `t` by `h` using the inputs in `values`, then writes its
    /// outputs into `values`. Must not allocate.
    fn step(
        &mut self,
        values: &mut [f64],
        t: f64,
        h: f64,
        log: &mut dyn Log,
    ) -> Result<(), StepError>;

    /// Like [`Model::step`], but may leave the outputs for [`Model::update_outputs`] to
    /// compute when they are read; returns whether it wrote them. The FMI layer calls this.
    fn step_state(
        &mut self,
        values: &mut [f64],
        t: f64,
        h: f64,
        log: &mut dyn Log,
    ) -> Result<bool, StepError> {
        self.step(values, t, h, log).map(|()| true)
    }

    /// Writes the outputs computed from the current state and the inputs in `values`
    /// (needed after an input is set, for outputs with direct feedthrough).
    fn update_outputs(&self, values: &mut [f64]);

    /// The internal state (beyond the variable values) for FMU-state save/restore.
    fn save_state(&self, out: &mut Vec<f64>);

    /// Restores what `save_state` wrote, taking the values in the same order; the caller
    /// checks that every saved value was taken ([`StateReader::finish`]).
    fn restore_state(&mut self, saved: &mut StateReader<'_>) -> Result<(), String>;

    /// The simulation ends (fmi2Terminate / fmi3Terminate): put hardware in a safe state.
    fn terminate(&mut self, _log: &mut dyn Log) {}

    /// Why this instance cannot take a saved state at all (hardware in the loop cannot be
    /// rewound); asked before a state is decoded or a model built from it.
    fn restore_refusal(&self) -> Option<String> {
        None
    }
}

/// A model as the FMI layer and the packaging see it.
pub struct ModelType {
    /// FMI model identifier (also the FMU file name).
    pub name: &'static str,
    pub description: &'static str,
    pub variables: &'static [Var],
    /// start, stop, step size
    pub default_experiment: (f64, f64, f64),
    /// Extra documentation (HTML fragment) for the FMU's documentation page.
    pub documentation: &'static str,
    /// Files shipped in the FMU's `resources/` folder: (relative path, contents).
    pub resources: &'static [(&'static str, &'static [u8])],
    /// Whether the default parameters name files of the resources folder, so that an
    /// instance cannot work without it (FMI 3.0 §2.3.1: instantiation then returns NULL).
    pub defaults_need_resources: bool,
}

impl ModelType {
    pub fn var_index(&self, name: &str) -> Option<usize> {
        self.variables.iter().position(|v| v.name == name)
    }

    pub fn start_values(&self) -> Vec<f64> {
        self.variables.iter().map(|v| v.start).collect()
    }

    pub fn start_strings(&self) -> Vec<String> {
        self.variables
            .iter()
            .map(|v| v.start_string.to_string())
            .collect()
    }
}
