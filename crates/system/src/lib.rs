//! A rig described in `systems/<name>.toml`: its components (an instance name, a model and a
//! step each), the connections (`"source.output -> target.input"`) and the parameter sets
//! (values by `"component.parameter"`, a set possibly starting from another, `base`, and
//! scaling some of the defaults, `scale` and `scaled`; a set may step components at other
//! rates, `steps`, where its values need it: the Observer at 1 ms for the virtual torque
//! sensor).
//!
//! [`Description::parse`] reads the file and checks what needs no model: the steps, the
//! names, the connections' form, one source per input. [`Description::resolve`] then checks
//! the connections and the sets against the variables of the components' models, which an
//! [`Interface`] gives: the packaging's from the models' declarations, the compiled master's
//! from the FMUs' model descriptions. So both read the same file the same way, and neither
//! this crate nor the master knows a model. Errors name the entry and what is allowed.
//!
//! The same structure arrives as JSON from the Python layer (`eps.system.System`, with its
//! variants applied), through [`Description::from_file`].

#![forbid(unsafe_code)]

use std::collections::BTreeMap;
use std::fmt;

use serde::Deserialize;

/// The file as written.
#[derive(Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
pub struct File {
    pub name: String,
    pub description: String,
    pub base_step: f64,
    pub stop_time: f64,
    pub connections: Vec<String>,
    pub components: Vec<ComponentFile>,
    #[serde(default)]
    pub parameter_sets: BTreeMap<String, SetFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ComponentFile {
    pub name: String,
    pub model: String,
    pub step: f64,
}

#[derive(Deserialize, Clone)]
#[serde(deny_unknown_fields)]
pub struct SetFile {
    #[serde(default)]
    pub description: String,
    pub base: Option<String>,
    #[serde(default)]
    pub values: BTreeMap<String, Literal>,
    pub scale: Option<f64>,
    #[serde(default)]
    pub scaled: Vec<String>,
    /// components stepped at other rates in this set, {name: step}; a set keeps its base's
    #[serde(default)]
    pub steps: BTreeMap<String, f64>,
}

/// A value as the file writes it.
#[derive(Deserialize, Clone, Debug, PartialEq)]
#[serde(untagged)]
pub enum Literal {
    Integer(i64),
    Float(f64),
    Bool(bool),
    String(String),
}

impl fmt::Display for Literal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Literal::Integer(n) => write!(f, "{n}"),
            Literal::Float(x) => write!(f, "{x:?}"),
            Literal::Bool(b) => write!(f, "{b}"),
            Literal::String(s) => write!(f, "{s:?}"),
        }
    }
}

pub struct Component {
    pub name: String,
    pub model: String,
    pub step: f64,
}

pub struct Connection {
    pub source: usize,
    pub output: String,
    pub target: usize,
    pub input: String,
}

/// A parameter's value, of its variable's type.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i64),
    Boolean(bool),
    String(String),
}

pub struct ParameterSet {
    pub name: String,
    pub description: String,
    /// (component index, parameter name, value), in component then declaration order.
    pub values: Vec<(usize, String, Value)>,
    /// (component index, step) where the set steps a component at another rate than the
    /// description's, in component order.
    pub steps: Vec<(usize, f64)>,
}

/// The sets that do not fit the variables: (name, why), in the order they were tried.
pub type Refused = Vec<(String, String)>;

/// What a connection or a set needs to know of a variable.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    Input,
    Output,
    /// any other (local, calculatedParameter, independent, structuralParameter, ...)
    Other(String),
}

#[derive(Clone, Debug, PartialEq)]
pub enum Type {
    Real,
    Integer,
    Boolean,
    String,
    /// the items (name, value)
    Enumeration(Vec<(String, i64)>),
    /// any other type, by its name
    Other(String),
}

impl Type {
    pub fn name(&self) -> &str {
        match self {
            Type::Real => "Real",
            Type::Integer => "Integer",
            Type::Boolean => "Boolean",
            Type::String => "String",
            Type::Enumeration(_) => "Enumeration",
            Type::Other(n) => n,
        }
    }
}

#[derive(Clone, Debug)]
pub struct Variable {
    pub causality: Causality,
    pub ty: Type,
    /// the declared start value of a Real (what `scaled` multiplies)
    pub start: Option<f64>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// its place in the model's declarations (the order of a set's values)
    pub index: usize,
}

/// The variables of each component's model.
pub trait Interface {
    /// The variable `name` of component `component` (an index into the components), if
    /// its model has one.
    fn variable(&self, component: usize, name: &str) -> Option<Variable>;
}

pub struct Description {
    pub name: String,
    pub description: String,
    pub base_step: f64,
    pub stop_time: f64,
    pub components: Vec<Component>,
    pub connections: Vec<Connection>,
    sets: BTreeMap<String, SetFile>,
}

impl Description {
    /// Reads a description's text (TOML) and checks what needs no model.
    pub fn parse(text: &str) -> Result<Description, String> {
        let f: File = toml::from_str(text).map_err(|e| e.to_string())?;
        Description::from_file(f)
    }

    pub fn from_file(f: File) -> Result<Description, String> {
        if !(f.base_step.is_finite() && f.base_step > 0.0) {
            return Err(format!("baseStep = {}: expected a step > 0 s", f.base_step));
        }
        if !(f.stop_time.is_finite() && f.stop_time > 0.0) {
            return Err(format!("stopTime = {}: expected a time > 0 s", f.stop_time));
        }
        let mut components: Vec<Component> = Vec::new();
        for c in f.components {
            if components.iter().any(|x| x.name == c.name) {
                return Err(format!("component '{}' is declared twice", c.name));
            }
            check_step(&format!("component '{}'", c.name), c.step, f.base_step)?;
            components.push(Component {
                name: c.name,
                model: c.model,
                step: c.step,
            });
        }
        let mut connections: Vec<Connection> = Vec::new();
        for text in &f.connections {
            let what = format!("connection '{text}'");
            let (src, dst) = text
                .split_once("->")
                .ok_or_else(|| format!("{what}: expected 'source.output -> target.input'"))?;
            let endpoint = |s: &str| -> Result<(usize, String), String> {
                let (c, v) = s
                    .trim()
                    .split_once('.')
                    .ok_or_else(|| format!("{what}: '{}' is not 'component.variable'", s.trim()))?;
                Ok((find(&components, c, &what)?, v.to_string()))
            };
            let (source, output) = endpoint(src)?;
            let (target, input) = endpoint(dst)?;
            if connections
                .iter()
                .any(|c| c.target == target && c.input == input)
            {
                return Err(format!("{what}: the input already has a source"));
            }
            connections.push(Connection {
                source,
                output,
                target,
                input,
            });
        }
        for (name, set) in &f.parameter_sets {
            for (c, step) in &set.steps {
                let what = format!("parameter set '{name}': steps.{c}");
                find(&components, c, &what)?;
                check_step(&what, *step, f.base_step)?;
            }
        }
        Ok(Description {
            name: f.name,
            description: f.description,
            base_step: f.base_step,
            stop_time: f.stop_time,
            components,
            connections,
            sets: f.parameter_sets,
        })
    }

    /// The steps of a set, its base's first, {component index: step}; None: no such set.
    /// (A cycle of bases, which `resolve` refuses, ends the walk.)
    pub fn set_steps(&self, name: &str) -> Option<Vec<(usize, f64)>> {
        let mut chain = Vec::new();
        let mut at = self.sets.get(name)?;
        chain.push(at);
        while let Some(b) = at.base.as_ref().and_then(|b| self.sets.get(b)) {
            if chain.len() > self.sets.len() {
                break;
            }
            chain.push(b);
            at = b;
        }
        let mut steps: BTreeMap<usize, f64> = BTreeMap::new();
        for s in chain.iter().rev() {
            for (c, step) in &s.steps {
                let i = self.component(c).expect("checked by from_file");
                steps.insert(i, *step);
            }
        }
        Some(steps.into_iter().collect())
    }

    /// The components stepped as the set `name` says (its `steps`, after its base's): what
    /// a master runs with that set. An unknown set changes nothing.
    pub fn step_as(&mut self, name: &str) {
        for (i, step) in self.set_steps(name).unwrap_or_default() {
            self.components[i].step = step;
        }
    }

    /// A component's index by name.
    pub fn component(&self, name: &str) -> Option<usize> {
        self.components.iter().position(|c| c.name == name)
    }

    /// A component's step in base steps.
    pub fn every(&self, component: usize) -> usize {
        (self.components[component].step / self.base_step).round() as usize
    }

    /// The names of the parameter sets, in the file's (alphabetical) order.
    pub fn set_names(&self) -> Vec<&str> {
        self.sets.keys().map(String::as_str).collect()
    }

    /// Checks the connections against the variables (an output to an input, Real to Real)
    /// and resolves every parameter set, each after the set it starts from.
    pub fn resolve(&self, vars: &dyn Interface) -> Result<Vec<ParameterSet>, String> {
        let (sets, refused) = self.resolve_each(vars)?;
        match refused.into_iter().next() {
            Some((_, message)) => Err(message),
            None => Ok(sets),
        }
    }

    /// As [`Description::resolve`], but a set that does not fit the variables (one's own
    /// FMU in a place, without a parameter the set gives the place's model) is refused on
    /// its own: (the sets that fit, (name, why) of those that do not). A set based on a
    /// refused one is refused too. The connections must fit.
    pub fn resolve_each(
        &self,
        vars: &dyn Interface,
    ) -> Result<(Vec<ParameterSet>, Refused), String> {
        for k in &self.connections {
            let what = format!(
                "connection '{}.{} -> {}.{}'",
                self.components[k.source].name, k.output, self.components[k.target].name, k.input
            );
            let output = self.variable(vars, k.source, &k.output, &what)?;
            let input = self.variable(vars, k.target, &k.input, &what)?;
            if output.causality != Causality::Output {
                return Err(format!("{what}: {} is not an output", k.output));
            }
            if input.causality != Causality::Input {
                return Err(format!("{what}: {} is not an input", k.input));
            }
            if output.ty != Type::Real || input.ty != Type::Real {
                return Err(format!("{what}: connections carry Real variables"));
            }
        }
        let mut sets: Vec<ParameterSet> = Vec::new();
        let mut refused: Refused = Vec::new();
        let mut pending: Vec<(&String, &SetFile)> = self.sets.iter().collect();
        while !pending.is_empty() {
            let before = pending.len();
            let mut i = 0;
            while i < pending.len() {
                let (name, s) = pending[i];
                let base = match &s.base {
                    None => Ok(None),
                    Some(b) => match sets.iter().find(|x| &x.name == b) {
                        Some(x) => Ok(Some(x)),
                        None => match refused.iter().find(|(n, _)| n == b) {
                            Some((_, why)) => Err(format!(
                                "parameter set '{name}': its base '{b}' does not fit: {why}"
                            )),
                            None if self.sets.contains_key(b) => {
                                i += 1;
                                continue;
                            }
                            None => {
                                return Err(format!("parameter set '{name}': no base set '{b}'"));
                            }
                        },
                    },
                };
                match base.and_then(|base| self.parameter_set(name, s, base, vars)) {
                    Ok(set) => sets.push(set),
                    Err(why) => refused.push((name.clone(), why)),
                }
                pending.remove(i);
            }
            if pending.len() == before {
                return Err("parameter sets: their bases form a cycle".into());
            }
        }
        Ok((sets, refused))
    }

    fn variable(
        &self,
        vars: &dyn Interface,
        component: usize,
        name: &str,
        what: &str,
    ) -> Result<Variable, String> {
        vars.variable(component, name).ok_or_else(|| {
            let c = &self.components[component];
            format!("{what}: {} ({}) has no variable '{name}'", c.name, c.model)
        })
    }

    fn parameter_set(
        &self,
        name: &str,
        s: &SetFile,
        base: Option<&ParameterSet>,
        vars: &dyn Interface,
    ) -> Result<ParameterSet, String> {
        let what = format!("parameter set '{name}'");
        let mut values: Vec<(usize, String, Value, usize)> = base
            .map(|b| {
                b.values
                    .iter()
                    .map(|(c, n, v)| {
                        let index = vars.variable(*c, n).map_or(usize::MAX, |x| x.index);
                        (*c, n.clone(), v.clone(), index)
                    })
                    .collect()
            })
            .unwrap_or_default();
        let mut put = |c: usize, n: &str, value: Value, index: usize| match values
            .iter_mut()
            .find(|(k, x, _, _)| *k == c && x == n)
        {
            Some(e) => e.2 = value,
            None => values.push((c, n.to_string(), value, index)),
        };
        let lookup = |key: &str| -> Result<(usize, String, Variable), String> {
            let (c, v) = key
                .split_once('.')
                .ok_or_else(|| format!("{what}: '{key}' is not 'component.parameter'"))?;
            let i = find(&self.components, c, &what)?;
            let var = self.variable(vars, i, v, &what)?;
            if var.causality != Causality::Parameter {
                return Err(format!("{what}: {key} is not a parameter"));
            }
            Ok((i, v.to_string(), var))
        };
        for (key, raw) in &s.values {
            let (i, n, var) = lookup(key)?;
            let value = value(&var, raw).map_err(|e| format!("{what}: {key} = {raw}: {e}"))?;
            put(i, &n, value, var.index);
        }
        if !s.scaled.is_empty() {
            let k = s
                .scale
                .filter(|k| k.is_finite() && *k > 0.0)
                .ok_or_else(|| format!("{what}: `scaled` needs a `scale` > 0"))?;
            for key in &s.scaled {
                let (i, n, var) = lookup(key)?;
                let start = match (&var.ty, var.start) {
                    (Type::Real, Some(start)) => start,
                    (Type::Real, None) => {
                        return Err(format!("{what}: {key} is scaled but has no start value"));
                    }
                    _ => {
                        return Err(format!(
                            "{what}: {key} is scaled but is not a Real parameter"
                        ));
                    }
                };
                let raw = Literal::Float(k * start);
                let value =
                    value(&var, &raw).map_err(|e| format!("{what}: {key} scaled by {k}: {e}"))?;
                put(i, &n, value, var.index);
            }
        }
        values.sort_by_key(|(c, _, _, index)| (*c, *index));
        Ok(ParameterSet {
            name: name.to_string(),
            description: s.description.clone(),
            values: values.into_iter().map(|(c, n, v, _)| (c, n, v)).collect(),
            steps: self.set_steps(name).expect("a set of this description"),
        })
    }
}

fn check_step(what: &str, step: f64, base_step: f64) -> Result<(), String> {
    let ratio = step / base_step;
    if !(ratio >= 1.0 && (ratio - ratio.round()).abs() <= 1e-9 * ratio) {
        return Err(format!(
            "{what}: step {step} s is not a whole multiple of baseStep {base_step} s"
        ));
    }
    Ok(())
}

fn find(components: &[Component], name: &str, what: &str) -> Result<usize, String> {
    components
        .iter()
        .position(|c| c.name == name)
        .ok_or_else(|| format!("{what}: no component '{name}'"))
}

/// A literal as a value of the variable's type, within its declared range (an
/// enumeration's items).
pub fn value(var: &Variable, raw: &Literal) -> Result<Value, String> {
    match &var.ty {
        Type::Real => {
            let x = match raw {
                Literal::Float(x) => *x,
                Literal::Integer(n) => *n as f64,
                _ => return Err("expected a number".into()),
            };
            let low = var.min.unwrap_or(f64::NEG_INFINITY);
            let high = var.max.unwrap_or(f64::INFINITY);
            if !(x.is_finite() && x >= low && x <= high) {
                return Err(format!("expected a finite value in [{low}, {high}]"));
            }
            Ok(Value::Real(x))
        }
        Type::Integer | Type::Enumeration(_) => {
            let Literal::Integer(n) = raw else {
                return Err("expected an integer".into());
            };
            if let Type::Enumeration(items) = &var.ty {
                if !items.iter().any(|(_, v)| v == n) {
                    return Err(format!("expected one of {}", items_allowed(items)));
                }
            } else {
                let low = var.min.unwrap_or(f64::NEG_INFINITY);
                let high = var.max.unwrap_or(f64::INFINITY);
                if !((*n as f64) >= low && (*n as f64) <= high) {
                    return Err(format!("expected an integer in [{low}, {high}]"));
                }
            }
            Ok(Value::Integer(*n))
        }
        Type::Boolean => match raw {
            Literal::Bool(b) => Ok(Value::Boolean(*b)),
            _ => Err("expected true or false".into()),
        },
        Type::String => match raw {
            Literal::String(s) => Ok(Value::String(s.clone())),
            _ => Err("expected a string".into()),
        },
        Type::Other(name) => Err(format!(
            "{name} parameters are not supported in parameter sets"
        )),
    }
}

/// An enumeration's items as "1 (angleTracking), 2 (pathFollowing)".
pub fn items_allowed(items: &[(String, i64)]) -> String {
    let list: Vec<String> = items.iter().map(|(n, v)| format!("{v} ({n})")).collect();
    list.join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    const TEXT: &str = r#"
name = "Two"
description = "two components"
baseStep = 0.001
stopTime = 1.0
connections = ["a.y -> b.u", "b.y -> a.u"]

[[components]]
name = "a"
model = "Lag"
step = 0.001

[[components]]
name = "b"
model = "Lag"
step = 0.005

[parameterSets.nominal]
description = "the defaults but one"
[parameterSets.nominal.values]
"a.gain" = 2
"b.mode" = 1

[parameterSets.heavy]
base = "nominal"
scale = 1.5
scaled = ["b.gain"]
steps = { b = 0.002 }
[parameterSets.heavy.values]
"a.label" = "heavy"
"a.on" = true

[parameterSets.heavier]
base = "heavy"
steps = { a = 0.002 }
"#;

    /// Every component's model: a first-order lag with a gain, a mode, a label and a switch.
    struct Lag;

    impl Interface for Lag {
        fn variable(&self, _component: usize, name: &str) -> Option<Variable> {
            let (causality, ty, index) = match name {
                "u" => (Causality::Input, Type::Real, 0),
                "y" => (Causality::Output, Type::Real, 1),
                "gain" => (Causality::Parameter, Type::Real, 2),
                "mode" => (
                    Causality::Parameter,
                    Type::Enumeration(vec![("fast".into(), 1), ("slow".into(), 2)]),
                    3,
                ),
                "label" => (Causality::Parameter, Type::String, 4),
                "on" => (Causality::Parameter, Type::Boolean, 5),
                "state" => (Causality::Other("local".into()), Type::Real, 6),
                _ => return None,
            };
            Some(Variable {
                causality,
                ty,
                start: Some(0.8),
                min: Some(0.0),
                max: Some(10.0),
                index,
            })
        }
    }

    #[test]
    fn a_description_resolves_its_sets_each_after_its_base() {
        let d = Description::parse(TEXT).unwrap();
        assert_eq!(d.every(1), 5);
        let sets = d.resolve(&Lag).unwrap();
        let names: Vec<&str> = sets.iter().map(|s| s.name.as_str()).collect();
        // heavy waits for its base, heavier for heavy
        assert_eq!(names, ["nominal", "heavy", "heavier"]);
        assert_eq!(
            sets[1].values,
            vec![
                (0, "gain".to_string(), Value::Real(2.0)),
                (0, "label".to_string(), Value::String("heavy".into())),
                (0, "on".to_string(), Value::Boolean(true)),
                (1, "gain".to_string(), Value::Real(1.5 * 0.8)),
                (1, "mode".to_string(), Value::Integer(1)),
            ]
        );
    }

    /// Component a's own FMU, without the label and the switch the heavy set gives it.
    struct Plain;

    impl Interface for Plain {
        fn variable(&self, component: usize, name: &str) -> Option<Variable> {
            match (component, name) {
                (0, "label" | "on") => None,
                _ => Lag.variable(component, name),
            }
        }
    }

    /// A set that does not fit the variables is refused alone, with the sets based on it;
    /// `resolve` refuses the description for it.
    #[test]
    fn a_set_that_does_not_fit_is_refused_on_its_own() {
        let d = Description::parse(TEXT).unwrap();
        let (sets, refused) = d.resolve_each(&Plain).unwrap();
        let names: Vec<&str> = sets.iter().map(|s| s.name.as_str()).collect();
        assert_eq!(names, ["nominal"]);
        let refused: Vec<&str> = refused.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(refused, ["heavy", "heavier"]);
        let err = d.resolve(&Plain).err().expect("heavy does not fit");
        assert_eq!(
            err,
            "parameter set 'heavy': a (Lag) has no variable 'label'"
        );
        let (_, refused) = d.resolve_each(&Plain).unwrap();
        assert!(
            refused[1]
                .1
                .starts_with("parameter set 'heavier': its base 'heavy' does not fit: ")
        );
    }

    /// A set's steps add to its base's; a master steps the components as the set says.
    #[test]
    fn a_set_steps_components_at_its_rates_after_its_bases() {
        let mut d = Description::parse(TEXT).unwrap();
        let sets = d.resolve(&Lag).unwrap();
        let steps: Vec<_> = sets.iter().map(|s| s.steps.clone()).collect();
        assert_eq!(
            steps,
            [vec![], vec![(1, 0.002)], vec![(0, 0.002), (1, 0.002)]]
        );
        assert_eq!(d.set_steps("nope"), None);
        d.step_as("nominal");
        assert_eq!((d.every(0), d.every(1)), (1, 5));
        d.step_as("heavy");
        assert_eq!((d.every(0), d.every(1)), (1, 2));
        for (to, expected) in [
            (
                "steps = { c = 0.002 }",
                "parameter set 'heavy': steps.c: no component 'c'",
            ),
            (
                "steps = { b = 0.0015 }",
                "parameter set 'heavy': steps.b: step 0.0015 s is not a whole multiple of baseStep 0.001 s",
            ),
            (
                "steps = { b = -1.0 }",
                "steps.b: step -1 s is not a whole multiple",
            ),
        ] {
            let err = Description::parse(&TEXT.replacen("steps = { b = 0.002 }", to, 1))
                .err()
                .unwrap_or_else(|| panic!("{to} was accepted"));
            assert!(err.contains(expected), "{to}: {err}");
        }
    }

    /// The same structure as JSON (the Python layer's requests) reads the same, floats
    /// exactly.
    #[test]
    fn json_gives_the_same_description() {
        let json = r#"{"name": "Two", "description": "", "baseStep": 0.001, "stopTime": 1.0,
            "connections": ["a.y -> b.u"], "components": [{"name": "a", "model": "Lag", "step": 0.001},
            {"name": "b", "model": "Lag", "step": 0.002}],
            "parameterSets": {"nominal": {"values": {"a.gain": 0.30000000000000004, "b.mode": 2}}}}"#;
        let f: File = serde_json::from_str(json).unwrap();
        let d = Description::from_file(f).unwrap();
        let sets = d.resolve(&Lag).unwrap();
        assert_eq!(
            sets[0].values[0].2,
            Value::Real(f64::from_bits(0.30000000000000004f64.to_bits()))
        );
        assert_eq!(sets[0].values[1].2, Value::Integer(2));
    }

    #[test]
    fn mistakes_are_refused_with_what_is_allowed() {
        let cases = [
            (
                "\"a.y -> b.u\"",
                "\"a.y -> b.v\"",
                "b (Lag) has no variable 'v'",
            ),
            ("\"a.y -> b.u\"", "\"a.u -> b.u\"", "u is not an output"),
            ("\"a.y -> b.u\"", "\"a.y -> b.y\"", "y is not an input"),
            ("\"a.y -> b.u\"", "\"a.y -> c.u\"", "no component 'c'"),
            (
                "\"a.y -> b.u\"",
                "\"a.y b.u\"",
                "expected 'source.output -> target.input'",
            ),
            (
                "\"a.y -> b.u\"",
                "\"a.y -> b.u\", \"b.y -> b.u\"",
                "already has a source",
            ),
            (
                "step = 0.005",
                "step = 0.0055",
                "not a whole multiple of baseStep",
            ),
            (
                "\"b.mode\" = 1",
                "\"b.mode\" = 3",
                "expected one of 1 (fast), 2 (slow)",
            ),
            ("\"b.mode\" = 1", "\"b.mode\" = 1.0", "expected an integer"),
            (
                "\"a.gain\" = 2",
                "\"a.gain\" = 20",
                "expected a finite value in [0, 10]",
            ),
            ("\"a.gain\" = 2", "\"a.gain\" = true", "expected a number"),
            ("\"a.on\" = true", "\"a.on\" = 1", "expected true or false"),
            (
                "\"a.gain\" = 2",
                "\"a.state\" = 2",
                "a.state is not a parameter",
            ),
            (
                "\"a.gain\" = 2",
                "\"gain\" = 2",
                "'gain' is not 'component.parameter'",
            ),
            (
                "base = \"nominal\"",
                "base = \"nominall\"",
                "no base set 'nominall'",
            ),
            (
                "scale = 1.5",
                "scale = -1.5",
                "`scaled` needs a `scale` > 0",
            ),
            (
                "scaled = [\"b.gain\"]",
                "scaled = [\"b.mode\"]",
                "is scaled but is not a Real",
            ),
        ];
        for (from, to, expected) in cases {
            assert!(TEXT.contains(from), "{from}");
            let text = TEXT.replacen(from, to, 1);
            let err = Description::parse(&text)
                .and_then(|d| d.resolve(&Lag).map(|_| ()))
                .err()
                .unwrap_or_else(|| panic!("{to} was accepted"));
            assert!(err.contains(expected), "{to}: {err}");
        }
        let cycle = TEXT.replace(
            "[parameterSets.nominal]",
            "[parameterSets.nominal]\nbase = \"heavy\"",
        );
        let err = Description::parse(&cycle)
            .unwrap()
            .resolve(&Lag)
            .err()
            .unwrap();
        assert!(err.contains("their bases form a cycle"), "{err}");
    }
}
