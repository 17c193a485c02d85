//! The simulator blocks as plain Rust models, and the single variable declaration from
//! which the FMI layer derives model descriptions and get/set dispatch.
//!
//! A model module declares its variables once with [`declare_variables!`], implements
//! [`Model`] and exposes a [`ModelType`]; adding it to [`MODEL_TYPES`] and to the list of
//! [`AnyModel`] (`any.rs`) is all the FMI layer and the packaging command need.
#![forbid(unsafe_code)]

use std::path::Path;

pub use any::AnyModel;

mod any;
pub mod assist_controller;
pub mod driver;
pub mod eps_plant;
pub mod front_assembly;
pub mod front_geometry;
pub mod hardware_adapter;
pub mod load_controller;
pub mod observer;
pub mod tire;
pub mod units;
pub mod vehicle;

pub use units::Unit;

/// Every model that is exported as an FMU.
pub static MODEL_TYPES: &[&ModelType] = &[
    &eps_plant::MODEL_TYPE,
    &front_assembly::MODEL_TYPE,
    &observer::MODEL_TYPE,
    &load_controller::MODEL_TYPE,
    &driver::MODEL_TYPE,
    &hardware_adapter::MODEL_TYPE,
    &vehicle::MODEL_TYPE,
    &assist_controller::MODEL_TYPE,
];

/// Looks a model up by its FMI model identifier.
pub fn model_type(name: &str) -> Option<&'static ModelType> {
    MODEL_TYPES.iter().copied().find(|m| m.name == name)
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Independent,
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

impl Causality {
    /// The name used in model descriptions.
    pub fn as_str(self) -> &'static str {
        match self {
            Causality::Independent => "independent",
            Causality::Parameter => "parameter",
            Causality::CalculatedParameter => "calculatedParameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
        }
    }
}

impl Variability {
    /// The name used in model descriptions.
    pub fn as_str(self) -> &'static str {
        match self {
            Variability::Constant => "constant",
            Variability::Fixed => "fixed",
            Variability::Tunable => "tunable",
            Variability::Discrete => "discrete",
            Variability::Continuous => "continuous",
        }
    }
}

/// One item of an enumeration type.
#[derive(Debug)]
pub struct EnumItem {
    pub name: &'static str,
    pub value: i32,
    pub description: &'static str,
}

#[derive(Debug)]
pub struct EnumType {
    pub name: &'static str,
    pub items: &'static [EnumItem],
}

impl EnumType {
    pub fn item(&self, value: i64) -> Option<&EnumItem> {
        self.items.iter().find(|i| i64::from(i.value) == value)
    }

    /// "1 (loadMotor), 2 (external)" for error messages.
    pub fn allowed(&self) -> String {
        let list: Vec<String> = self
            .items
            .iter()
            .map(|i| format!("{} ({})", i.value, i.name))
            .collect();
        list.join(", ")
    }
}

#[derive(Clone, Copy, Debug)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
    Enumeration(&'static EnumType),
    String,
}

impl VarType {
    pub fn name(&self) -> &'static str {
        match self {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
            VarType::Boolean => "Boolean",
            VarType::Enumeration(_) => "Enumeration",
            VarType::String => "String",
        }
    }
}

/// The declaration of one model variable. Its value reference is its index in the
/// model's variable list (the first variable is `time`, value reference 0).
#[derive(Debug)]
pub struct Var {
    pub name: &'static str,
    pub causality: Causality,
    pub variability: Variability,
    pub ty: VarType,
    pub unit: Option<&'static Unit>,
    pub display_unit: Option<&'static str>,
    /// Start value for numeric variables (enumerations and booleans as numbers).
    pub start: f64,
    pub start_string: &'static str,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub description: &'static str,
    /// For outputs: the inputs this output depends on directly (feedthrough), by name.
    pub depends_on: &'static [&'static str],
}

impl Var {
    const fn base(
        name: &'static str,
        causality: Causality,
        variability: Variability,
        ty: VarType,
        description: &'static str,
    ) -> Var {
        Var {
            name,
            causality,
            variability,
            ty,
            unit: None,
            display_unit: None,
            start: 0.0,
            start_string: "",
            min: None,
            max: None,
            description,
            depends_on: &[],
        }
    }

    pub const fn time() -> Var {
        Var::base(
            "time",
            Causality::Independent,
            Variability::Continuous,
            VarType::Real,
            "Simulation time",
        )
        .unit(&units::S)
    }

    /// A real parameter, fixed after initialisation.
    pub const fn parameter(name: &'static str, start: f64, description: &'static str) -> Var {
        Var::base(
            name,
            Causality::Parameter,
            Variability::Fixed,
            VarType::Real,
            description,
        )
        .start(start)
    }

    /// A text parameter, fixed after initialisation (file names and the like).
    pub const fn string_parameter(
        name: &'static str,
        start: &'static str,
        description: &'static str,
    ) -> Var {
        let mut v = Var::base(
            name,
            Causality::Parameter,
            Variability::Fixed,
            VarType::String,
            description,
        );
        v.start_string = start;
        v
    }

    pub const fn enum_parameter(
        name: &'static str,
        ty: &'static EnumType,
        start: i32,
        description: &'static str,
    ) -> Var {
        Var::base(
            name,
            Causality::Parameter,
            Variability::Fixed,
            VarType::Enumeration(ty),
            description,
        )
        .start(start as f64)
    }

    /// An integer parameter, fixed after initialisation.
    pub const fn int_parameter(name: &'static str, start: i32, description: &'static str) -> Var {
        Var::base(
            name,
            Causality::Parameter,
            Variability::Fixed,
            VarType::Integer,
            description,
        )
        .start(start as f64)
    }

    /// A boolean parameter, fixed after initialisation.
    pub const fn bool_parameter(name: &'static str, start: bool, description: &'static str) -> Var {
        Var::base(
            name,
            Causality::Parameter,
            Variability::Fixed,
            VarType::Boolean,
            description,
        )
        .start(if start { 1.0 } else { 0.0 })
    }

    pub const fn int_output(name: &'static str, description: &'static str) -> Var {
        Var::base(
            name,
            Causality::Output,
            Variability::Discrete,
            VarType::Integer,
            description,
        )
    }

    /// A boolean input (a switch), discrete.
    pub const fn bool_input(name: &'static str, start: bool, description: &'static str) -> Var {
        Var::base(
            name,
            Causality::Input,
            Variability::Discrete,
            VarType::Boolean,
            description,
        )
        .start(if start { 1.0 } else { 0.0 })
    }

    pub const fn input(name: &'static str, start: f64, description: &'static str) -> Var {
        Var::base(
            name,
            Causality::Input,
            Variability::Continuous,
            VarType::Real,
            description,
        )
        .start(start)
    }

    /// A value computed from the parameters at initialisation (read-only).
    pub const fn calculated_parameter(name: &'static str, description: &'static str) -> Var {
        Var::base(
            name,
            Causality::CalculatedParameter,
            Variability::Fixed,
            VarType::Real,
            description,
        )
    }

    pub const fn output(name: &'static str, description: &'static str) -> Var {
        Var::base(
            name,
            Causality::Output,
            Variability::Continuous,
            VarType::Real,
            description,
        )
    }

    pub const fn bool_output(name: &'static str, description: &'static str) -> Var {
        Var::base(
            name,
            Causality::Output,
            Variability::Discrete,
            VarType::Boolean,
            description,
        )
    }

    pub const fn unit(mut self, unit: &'static Unit) -> Var {
        self.unit = Some(unit);
        self
    }

    pub const fn display(mut self, display_unit: &'static str) -> Var {
        self.display_unit = Some(display_unit);
        self
    }

    pub const fn start(mut self, start: f64) -> Var {
        self.start = start;
        self
    }

    pub const fn range(mut self, min: f64, max: f64) -> Var {
        self.min = Some(min);
        self.max = Some(max);
        self
    }

    pub const fn min(mut self, min: f64) -> Var {
        self.min = Some(min);
        self
    }

    pub const fn depends_on(mut self, inputs: &'static [&'static str]) -> Var {
        self.depends_on = inputs;
        self
    }

    /// Whether the variable carries a start value in the model description.
    pub fn has_start(&self) -> bool {
        matches!(self.causality, Causality::Parameter | Causality::Input)
    }

    /// Allowed range, including the implicit range of the type.
    pub fn bounds(&self) -> (f64, f64) {
        let (tmin, tmax) = match self.ty {
            VarType::Integer => (f64::from(i32::MIN), f64::from(i32::MAX)),
            _ => (f64::NEG_INFINITY, f64::INFINITY),
        };
        (self.min.unwrap_or(tmin), self.max.unwrap_or(tmax))
    }
}

/// Generates `enum Vr` (variable indices = value references) and `VARIABLES` from one list.
#[macro_export]
macro_rules! declare_variables {
    ($($id:ident = $decl:expr),* $(,)?) => {
        /// Value references of this model's variables (index into `VARIABLES`).
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        #[repr(usize)]
        pub enum Vr { $($id),* }
        /// The model's variables, in value-reference order.
        pub static VARIABLES: &[$crate::models::Var] = &[$($decl),*];
        /// How many variables the model has (the length of its value vector).
        #[allow(dead_code)]
        pub const N_VARS: usize = [$(stringify!($id)),*].len();
    };
}

/// A communication step `total` split into whole internal steps of `step` and the
/// remainder after them, when it is more than a rounding error (a relative tolerance of
/// 1e-9 against the rounding of total/step).
pub fn internal_steps(total: f64, step: f64) -> (u64, Option<f64>) {
    let ratio = total / step;
    let mut n = ratio.floor();
    if ratio - n > 1.0 - 1e-9 {
        n += 1.0;
    }
    let rem = total - n * step;
    (n as u64, (rem > 1e-9 * step).then_some(rem))
}

/// A sampled block's own time grid start + k·T, start being the time of its first step
/// (k is counted, so the grid does not drift with the master's accumulated time).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grid {
    pub period: f64,
    pub start: Option<f64>,
    /// Samples taken so far; the caller counts them (`k += 1` after each).
    pub k: u64,
}

impl Grid {
    pub fn new(period: f64) -> Grid {
        Grid {
            period,
            start: None,
            k: 0,
        }
    }

    /// Whether sample k falls within a step from `t` to `t + h`. A master's accumulated
    /// time drifts from k·T by more than 1e-12 s within 8000 steps of 1 ms: the tolerance,
    /// 1e-6·T, is far above that and far below T.
    pub fn due(&mut self, t: f64, h: f64) -> bool {
        let start = *self.start.get_or_insert(t);
        start + self.k as f64 * self.period < t + h - 1e-6 * self.period
    }

    /// (start, k) for FMU-state save/restore; NaN for a start not yet known.
    pub fn save(&self) -> [f64; 2] {
        [self.start.unwrap_or(f64::NAN), self.k as f64]
    }

    pub fn restore(&mut self, s: &[f64]) {
        self.start = (!s[0].is_nan()).then_some(s[0]);
        self.k = s[1] as u64;
    }
}

/// 3s² − 2s³ of s = x clamped to [0, 1]: a blend weight with zero slope at both ends.
pub fn smoothstep(x: f64) -> f64 {
    let s = x.clamp(0.0, 1.0);
    s * s * (3.0 - 2.0 * s)
}

// the models' messages: defined in a leaf module the rig's session uses too
pub use crate::log::{Log, Severity};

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

    /// Restores what `save_state` wrote; the length has been checked by the caller.
    fn restore_state(&mut self, data: &[f64]) -> Result<(), String>;

    /// Number of values `save_state` writes.
    fn state_len(&self) -> usize;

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
    /// Builds an instance from validated parameters; errors name the parameter and value.
    pub create: fn(&Config<'_>) -> Result<AnyModel, String>,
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn declarations_are_consistent() {
        for m in MODEL_TYPES {
            assert_eq!(m.variables[0].name, "time", "{}", m.name);
            let mut names = std::collections::HashSet::new();
            for v in m.variables {
                assert!(names.insert(v.name), "{}: duplicate {}", m.name, v.name);
                assert!(
                    !v.description.is_empty(),
                    "{}: {} undocumented",
                    m.name,
                    v.name
                );
                for d in v.depends_on {
                    let i = m
                        .var_index(d)
                        .unwrap_or_else(|| panic!("{}: unknown {d}", v.name));
                    assert_eq!(m.variables[i].causality, Causality::Input);
                }
                if v.has_start() {
                    let (lo, hi) = v.bounds();
                    assert!(
                        v.start >= lo && v.start <= hi,
                        "{}: start out of range",
                        v.name
                    );
                }
                if let Some(d) = v.display_unit {
                    let u = v.unit.expect("display unit without unit");
                    assert!(u.display.iter().any(|x| x.name == d), "{}: {d}", v.name);
                }
            }
        }
    }
}
