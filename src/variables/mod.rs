//! The vocabulary every layer shares: a model variable's declaration (name, causality,
//! variability, type, unit, start, bounds, feedthrough) and the units. A leaf: it imports
//! nothing of the crate. The models declare their variables with [`declare_variables!`];
//! the FMI layer derives the model descriptions and the get/set dispatch from them.

pub mod units;

pub use units::Unit;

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
/// Declares an enumeration parameter's type once, from one list of items (the Rust name,
/// the value, the FMI name, the description): a Rust enum of those values, and `STATIC`,
/// the `EnumType` of the model descriptions. `Enum::from_value(parameter, x)` gives the
/// item of a value, or an error naming the parameter, the value and the items allowed.
#[macro_export]
macro_rules! declare_enum {
    ($(#[$meta:meta])* pub enum $rust:ident as $static:ident = $fmi:literal {
        $($variant:ident = $value:literal, $name:literal, $description:literal;)+
    }) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub enum $rust {
            $($variant = $value),+
        }

        pub static $static: $crate::variables::EnumType = $crate::variables::EnumType {
            name: $fmi,
            items: &[$($crate::variables::EnumItem {
                name: $name,
                value: $value,
                description: $description,
            }),+],
        };

        impl $rust {
            /// The item whose value `x` is (the parameter `parameter`'s value).
            pub fn from_value(parameter: &str, x: f64) -> Result<$rust, String> {
                let v = x as i64;
                $(if v == $value {
                    return Ok($rust::$variant);
                })+
                Err(format!(
                    "{parameter} = {v} is not allowed; allowed: {}",
                    $static.allowed()
                ))
            }

            /// The item's value, as a value vector holds it.
            pub const fn value(self) -> f64 {
                self as i32 as f64
            }

            /// The item's name in the model descriptions.
            pub const fn name(self) -> &'static str {
                match self {
                    $($rust::$variant => $name),+
                }
            }
        }
    };
}

#[macro_export]
macro_rules! declare_variables {
    ($($id:ident = $decl:expr),* $(,)?) => {
        /// Value references of this model's variables (index into `VARIABLES`).
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        #[repr(usize)]
        pub enum Vr { $($id),* }
        /// The model's variables, in value-reference order.
        pub static VARIABLES: &[$crate::variables::Var] = &[$($decl),*];
        /// How many variables the model has (the length of its value vector).
        #[allow(dead_code)]
        pub const N_VARS: usize = [$(stringify!($id)),*].len();

        impl Vr {
            /// The variable's name, as the model description has it.
            #[allow(dead_code)]
            pub fn name(self) -> &'static str {
                VARIABLES[self as usize].name
            }
        }
    };
}

#[cfg(test)]
mod tests {
    crate::declare_enum! {
        /// A test enumeration.
        pub enum Load as LOAD = "Load" {
            Motor = 1, "motor", "The motor";
            External = 3, "external", "An outside force";
        }
    }

    #[test]
    fn an_enumeration_is_declared_once_for_rust_and_the_descriptions() {
        let items: Vec<_> = LOAD.items.iter().map(|i| (i.name, i.value)).collect();
        assert_eq!(items, [("motor", 1), ("external", 3)]);
        assert_eq!(LOAD.name, "Load");
        assert_eq!(Load::from_value("load", 3.0), Ok(Load::External));
        assert_eq!(Load::External.value(), 3.0);
        assert_eq!(Load::External.name(), "external");
        assert_eq!(
            Load::from_value("load", 2.0),
            Err("load = 2 is not allowed; allowed: 1 (motor), 3 (external)".into())
        );
    }
}
