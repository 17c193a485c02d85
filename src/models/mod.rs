//! The simulator blocks as plain Rust models, and the list of those exported as FMUs.
//!
//! A model is a folder here: its module (`mod.rs` and its parts) declares its variables
//! once with [`declare_variables!`], implements the [`contract`] ([`Model`], a `MODEL_TYPE:
//! ModelType` and a `create` function), and holds its page (`README.md`) and its checked-in
//! descriptions (`modelDescription-fmi2.xml`, `-fmi3.xml`, written by the packaging). One
//! line in the `models!` list below is all the FMI layer, the packaging and the tests need
//! (docs/architecture.md; `tests/python/test_add_a_model.py` does it).
#![forbid(unsafe_code)]

#[macro_use]
mod any;
pub mod contract;
pub mod front_geometry;
pub mod load_drive;
mod sampling;
mod state;
pub mod tire;

pub use contract::*;

/// Declares the models exported as FMUs, once: each one's module (a folder here) and its
/// type. It makes the modules, [`MODEL_TYPES`] and [`AnyModel`]; the packaging writes
/// `fmus/` and each model's descriptions into its folder from MODEL_TYPES, and the Python
/// tests find the models by those descriptions.
macro_rules! models {
    ($($module:ident :: $model:ident),* $(,)?) => {
        $(pub mod $module;)*

        /// Every model that is exported as an FMU.
        pub static MODEL_TYPES: &[&Exported] = &[$(&Exported {
            model: &$module::MODEL_TYPE,
            folder: concat!("src/models/", stringify!($module)),
            create: |cfg| $module::create(cfg).map(AnyModel::from),
        }),*];

        any_model!($($module::$model),*);
    };
}

models! {
    eps_plant::EpsPlant,
    front_assembly::FrontAssembly,
    observer::Observer,
    load_controller::LoadController,
    driver::Driver,
    hardware_adapter::HardwareAdapter,
    vehicle::Vehicle,
    assist_controller::AssistController,
}

/// A model exported as an FMU: its declaration and its constructor, the one piece of the
/// list that knows [`AnyModel`].
pub struct Exported {
    pub model: &'static ModelType,
    /// The model's folder, from the repository's root: its code, its page (`README.md`) and
    /// its checked-in descriptions (`modelDescription-fmi2.xml`, `-fmi3.xml`).
    pub folder: &'static str,
    /// Builds an instance from validated parameters; errors name the parameter and value.
    pub create: fn(&Config<'_>) -> Result<AnyModel, String>,
}

impl std::ops::Deref for Exported {
    type Target = ModelType;
    fn deref(&self) -> &ModelType {
        self.model
    }
}

/// Looks a model up by its FMI model identifier.
pub fn model_type(name: &str) -> Option<&'static Exported> {
    MODEL_TYPES.iter().copied().find(|m| m.name == name)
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
