//! A rig description bound to its FMUs: each component's FMU file (the packaged
//! `fmus/fmi<v>/<model>.fmu`, or one given for it) opened, the connections and parameter
//! sets checked against those FMUs' own model descriptions, and the values a run sets
//! (a set, parameters on top, parameters taken from another component) resolved to
//! typed values. Everything here happens before any step; every error names the
//! component, its FMU file and the variable, and says what is allowed.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::SystemTime;

use eps_system::{Causality, Description, Interface, Literal, ParameterSet, Type, Value};

use crate::fmu::{FmiType, Fmu, Variable};

/// FMUs opened once per file content and version: a server runs many rigs of the same
/// FMUs, and unzipping, reading and loading each again would cost more than a run.
#[derive(Default)]
pub struct FmuCache {
    /// by (file, version): the size and time of the file that was opened, and the FMU
    open: HashMap<(PathBuf, u32), Opened>,
}

type Opened = (u64, Option<SystemTime>, Arc<Fmu>);

impl FmuCache {
    pub fn get(&mut self, path: &Path, version: u32) -> Result<Arc<Fmu>, String> {
        let key = (
            std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf()),
            version,
        );
        let meta = std::fs::metadata(path).ok();
        let (size, modified) = (
            meta.as_ref().map_or(0, |m| m.len()),
            meta.as_ref().and_then(|m| m.modified().ok()),
        );
        if let Some((s, m, fmu)) = self.open.get(&key)
            && *s == size
            && *m == modified
            && meta.is_some()
        {
            return Ok(fmu.clone());
        }
        let fmu = Arc::new(Fmu::open(path, version)?);
        self.open.insert(key, (size, modified, fmu.clone()));
        Ok(fmu)
    }
}

pub struct Rig {
    pub description: Description,
    /// the FMU of each component, in the description's order
    pub fmus: Vec<Arc<Fmu>>,
    pub sets: Vec<ParameterSet>,
    /// (name, why) of the sets that do not fit one's own FMUs (with the project's every
    /// set must fit)
    pub refused: Vec<(String, String)>,
    pub version: u32,
}

/// A variable of a component: where it is and what it is.
#[derive(Clone, Debug)]
pub struct Port {
    pub component: usize,
    /// index into the FMU's variables
    pub index: usize,
    pub vr: u32,
}

impl Rig {
    /// Opens each component's FMU (`given` overrides, by component name, the packaged
    /// `fmus/fmi<version>/<model>.fmu` under `fmus`) and checks the description against
    /// them.
    pub fn new(
        description: Description,
        version: u32,
        fmus: &Path,
        given: &[(String, PathBuf)],
        cache: &mut FmuCache,
    ) -> Result<Rig, String> {
        for (name, path) in given {
            if description.component(name).is_none() {
                return Err(format!(
                    "--fmu {name}={}: {} has no component '{name}'{} (its components: {})",
                    path.display(),
                    description.name,
                    suggestion(name, description.components.iter().map(|c| c.name.as_str())),
                    component_names(&description)
                ));
            }
        }
        let mut opened = Vec::new();
        for c in &description.components {
            let path = match given.iter().rev().find(|(n, _)| *n == c.name) {
                Some((_, p)) => p.clone(),
                None => {
                    let p = fmus
                        .join(format!("fmi{version}"))
                        .join(format!("{}.fmu", c.model));
                    if !p.is_file() {
                        return Err(format!(
                            "component '{}': no FMU for its model '{}': {} does not exist (build the FMUs with scripts/package.sh, or give one with --fmu {}=PATH)",
                            c.name,
                            c.model,
                            p.display(),
                            c.name
                        ));
                    }
                    p
                }
            };
            let fmu = cache
                .get(&path, version)
                .map_err(|e| format!("component '{}': {e}", c.name))?;
            opened.push(fmu);
        }
        let view = View(&opened);
        // one's own FMU in a place may lack a parameter that a set gives the place's model
        // (the assisted rigs' torque-source sets): only those sets are refused, when chosen
        let (sets, refused) = if given.is_empty() {
            (description.resolve(&view), Vec::new())
        } else {
            match description.resolve_each(&view) {
                Ok((sets, refused)) => (Ok(sets), refused),
                Err(e) => (Err(e), Vec::new()),
            }
        };
        let sets = sets.map_err(|e| with_files(&e, &description, &opened))?;
        let refused = refused
            .into_iter()
            .map(|(n, why)| (n, with_files(&why, &description, &opened)))
            .collect();
        Ok(Rig {
            description,
            fmus: opened,
            sets,
            refused,
            version,
        })
    }

    pub fn components(&self) -> usize {
        self.description.components.len()
    }

    pub fn name(&self, component: usize) -> &str {
        &self.description.components[component].name
    }

    /// "plant (EpsPlant.fmu)"
    pub fn label(&self, component: usize) -> String {
        format!(
            "{} ({})",
            self.name(component),
            self.fmus[component].file_name()
        )
    }

    pub fn variable(&self, port: &Port) -> &Variable {
        &self.fmus[port.component].md.variables[port.index]
    }

    /// `component.variable` as a port; errors name what exists.
    pub fn port(&self, text: &str, what: &str) -> Result<Port, String> {
        let (c, v) = text
            .split_once('.')
            .ok_or_else(|| format!("{what} '{text}': expected COMPONENT.VARIABLE"))?;
        let component = self.description.component(c).ok_or_else(|| {
            format!(
                "{what} '{text}': {} has no component '{c}'{} (its components: {})",
                self.description.name,
                suggestion(
                    c,
                    self.description.components.iter().map(|x| x.name.as_str())
                ),
                component_names(&self.description)
            )
        })?;
        let md = &self.fmus[component].md;
        let index = md.index(v).ok_or_else(|| {
            format!(
                "{what} '{text}': {} has no variable '{v}'{}",
                self.label(component),
                suggestion(v, md.variables.iter().map(|x| x.name.as_str()))
            )
        })?;
        Ok(Port {
            component,
            index,
            vr: md.variables[index].vr,
        })
    }

    /// A port that must be a Real (Float64) variable, to be read every step.
    pub fn real_port(&self, text: &str, what: &str) -> Result<Port, String> {
        let p = self.port(text, what)?;
        let v = self.variable(&p);
        if v.ty != FmiType::Real {
            return Err(format!(
                "{what} '{text}': {} is {}, and this master reads Real variables only",
                v.name,
                v.ty.name(self.version)
            ));
        }
        Ok(p)
    }

    /// The values a run sets in each component before its initialisation ends: the set's
    /// (None: no set) and `params`, which go on top, each by component in the
    /// description's order. A parameter given twice takes its last value.
    pub fn values(
        &self,
        set: Option<&str>,
        params: &[(String, Literal)],
        lenient: bool,
    ) -> Result<Values, String> {
        let mut out = Values {
            set: vec![Vec::new(); self.components()],
            given: vec![Vec::new(); self.components()],
        };
        if let Some(name) = set {
            if let Some((_, why)) = self.refused.iter().find(|(n, _)| n == name) {
                return Err(format!(
                    "--set {name}: the set does not fit the FMUs given: {why} (choose another set, or --set none)"
                ));
            }
            let s = self.sets.iter().find(|s| s.name == name).ok_or_else(|| {
                let names: Vec<&str> = self.sets.iter().map(|s| s.name.as_str()).collect();
                format!(
                    "--set {name}: {} has no parameter set '{name}'{} (its sets: {})",
                    self.description.name,
                    suggestion(name, names.iter().copied()),
                    if names.is_empty() {
                        "none".to_string()
                    } else {
                        names.join(", ")
                    }
                )
            })?;
            for (c, n, v) in &s.values {
                let index = self.fmus[*c]
                    .md
                    .index(n)
                    .expect("resolved against this FMU");
                put(&mut out.set[*c], index, v.clone());
            }
        }
        for (key, literal) in params {
            let p = self.port(key, "--param")?;
            let var = self.variable(&p);
            // an input set before the run keeps its value where nothing feeds it
            if var.causality != "parameter" && var.causality != "input" {
                return Err(format!(
                    "--param {key}: {} is {} in {}, not a parameter (nor an input)",
                    var.name,
                    article(&var.causality),
                    self.label(p.component)
                ));
            }
            let value = typed(var, literal, lenient, self.version).map_err(|e| {
                let text = match literal {
                    Literal::String(s) => s.clone(),
                    other => other.to_string(),
                };
                format!("--param {key}={text}: {e} ({})", self.label(p.component))
            })?;
            put(&mut out.given[p.component], p.index, value);
        }
        Ok(out)
    }
}

/// The values a run sets, per component: (variable index, value) in the order they are set.
pub struct Values {
    /// from the parameter set
    pub set: Vec<Vec<(usize, Value)>>,
    /// given on top (--param, a request's values)
    pub given: Vec<Vec<(usize, Value)>>,
}

/// Puts a value in an ordered list of (variable, value): in place if the variable is
/// there, at the end if not.
pub fn put(list: &mut Vec<(usize, Value)>, index: usize, value: Value) {
    match list.iter_mut().find(|(i, _)| *i == index) {
        Some(e) => e.1 = value,
        None => list.push((index, value)),
    }
}

/// The components' FMU descriptions as the description reader sees them.
struct View<'a>(&'a [Arc<Fmu>]);

impl Interface for View<'_> {
    fn variable(&self, component: usize, name: &str) -> Option<eps_system::Variable> {
        let md = &self.0[component].md;
        let index = md.index(name)?;
        let v = &md.variables[index];
        Some(eps_system::Variable {
            causality: match v.causality.as_str() {
                "parameter" => Causality::Parameter,
                "input" => Causality::Input,
                "output" => Causality::Output,
                other => Causality::Other(other.to_string()),
            },
            ty: match v.ty {
                FmiType::Real => Type::Real,
                FmiType::Int { .. } => Type::Integer,
                FmiType::Boolean => Type::Boolean,
                FmiType::String => Type::String,
                FmiType::Enumeration => Type::Enumeration(v.items.clone()),
                other => Type::Other(other.name(md.version)),
            },
            start: v.start.as_deref().and_then(|s| s.trim().parse().ok()),
            min: v.min,
            max: v.max,
            index,
        })
    }
}

/// The description reader's message with each component's FMU file named.
fn with_files(message: &str, d: &Description, fmus: &[Arc<Fmu>]) -> String {
    let mut m = message.to_string();
    for (c, fmu) in d.components.iter().zip(fmus) {
        m = m.replace(
            &format!("{} ({}) has", c.name, c.model),
            &format!("{} ({}) has", c.name, fmu.file_name()),
        );
    }
    m
}

fn component_names(d: &Description) -> String {
    let names: Vec<&str> = d.components.iter().map(|c| c.name.as_str()).collect();
    names.join(", ")
}

fn article(causality: &str) -> String {
    let vowel = causality.starts_with(['a', 'e', 'i', 'o', 'u']);
    format!("{} {causality}", if vowel { "an" } else { "a" })
}

/// A value for `var` from a literal. `lenient` converts as the Python layer's fmpy master
/// does (a number to an Integer by truncation, to a Boolean by != 0): the same value
/// reaches the FMU whichever master runs.
pub fn typed(
    var: &Variable,
    literal: &Literal,
    lenient: bool,
    version: u32,
) -> Result<Value, String> {
    let ty = var.ty.name(version);
    match var.ty {
        FmiType::Real | FmiType::Float32 => match literal {
            Literal::Float(x) => Ok(Value::Real(*x)),
            Literal::Integer(n) => Ok(Value::Real(*n as f64)),
            Literal::Bool(b) if lenient => Ok(Value::Real(if *b { 1.0 } else { 0.0 })),
            Literal::String(s) if !lenient => s
                .trim()
                .parse::<f64>()
                .map(Value::Real)
                .map_err(|_| format!("{} is {ty}: '{s}' is not a number", var.name)),
            _ => Err(format!("{} is {ty}: {literal} is not a number", var.name)),
        },
        FmiType::Int { .. } | FmiType::Enumeration => {
            let n = match literal {
                Literal::Integer(n) => *n,
                Literal::Float(x) if lenient && x.is_finite() => x.trunc() as i64,
                Literal::Bool(b) if lenient => i64::from(*b),
                Literal::String(s) if !lenient => match s.trim().parse::<i64>() {
                    Ok(n) => n,
                    Err(_) => match var.items.iter().find(|(name, _)| name == s.trim()) {
                        Some((_, v)) => *v,
                        None if var.items.is_empty() => {
                            return Err(format!("{} is {ty}: '{s}' is not an integer", var.name));
                        }
                        None => {
                            return Err(format!(
                                "{} is an enumeration: '{s}' is not one of its items ({})",
                                var.name,
                                eps_system::items_allowed(&var.items)
                            ));
                        }
                    },
                },
                _ => return Err(format!("{} is {ty}: {literal} is not an integer", var.name)),
            };
            let (low, high) = match var.ty {
                FmiType::Int {
                    bits: 64,
                    signed: true,
                }
                | FmiType::Enumeration
                    if version == 3 =>
                {
                    (i64::MIN as i128, i64::MAX as i128)
                }
                FmiType::Int { bits, signed: true } if version == 3 => {
                    (-(1i128 << (bits - 1)), (1i128 << (bits - 1)) - 1)
                }
                FmiType::Int {
                    bits,
                    signed: false,
                } if version == 3 => (0, (1i128 << bits) - 1),
                // FMI 2 Integer and Enumeration: 32 bits
                _ => (i32::MIN as i128, i32::MAX as i128),
            };
            if !(low..=high).contains(&(n as i128)) {
                return Err(format!(
                    "{} is {ty}: {n} is outside [{low}, {high}]",
                    var.name
                ));
            }
            Ok(Value::Integer(n))
        }
        FmiType::Boolean => match literal {
            Literal::Bool(b) => Ok(Value::Boolean(*b)),
            Literal::Integer(n) if lenient => Ok(Value::Boolean(*n != 0)),
            Literal::Float(x) if lenient => Ok(Value::Boolean(*x != 0.0)),
            Literal::String(s) if !lenient => match s.trim() {
                "true" | "1" => Ok(Value::Boolean(true)),
                "false" | "0" => Ok(Value::Boolean(false)),
                other => Err(format!(
                    "{} is Boolean: '{other}' is not true, false, 1 or 0",
                    var.name
                )),
            },
            _ => Err(format!(
                "{} is Boolean: {literal} is not true or false",
                var.name
            )),
        },
        FmiType::String => match literal {
            Literal::String(s) => Ok(Value::String(s.clone())),
            other => Err(format!("{} is String: {other} is not a string", var.name)),
        },
        FmiType::Other => Err(format!(
            "{} is of a type this master does not set (Binary, Clock or an array)",
            var.name
        )),
    }
}

/// " (did you mean 'x'?)" for the closest candidate: the same name but for case, or one
/// at most two edits away; "" when none is close.
pub fn suggestion<'a>(name: &str, candidates: impl Iterator<Item = &'a str>) -> String {
    let lower = name.to_lowercase();
    let mut best: Option<(usize, &str)> = None;
    for c in candidates {
        let d = if c.to_lowercase() == lower {
            0
        } else {
            edits(&lower, &c.to_lowercase())
        };
        if d <= 2.min(name.len() / 3 + 1) && best.is_none_or(|(b, _)| d < b) {
            best = Some((d, c));
        }
    }
    best.map(|(_, c)| format!(" (did you mean '{c}'?)"))
        .unwrap_or_default()
}

/// Levenshtein distance.
fn edits(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut prev = row[0];
        row[0] = i + 1;
        for (j, cb) in b.iter().enumerate() {
            let next = (prev + usize::from(ca != *cb))
                .min(row[j] + 1)
                .min(row[j + 1] + 1);
            prev = row[j + 1];
            row[j + 1] = next;
        }
    }
    row[b.len()]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn suggestions_name_the_close_spelling_only() {
        let names = ["assistController", "plant", "observer"];
        assert_eq!(
            suggestion("assistcontroller", names.iter().copied()),
            " (did you mean 'assistController'?)"
        );
        assert_eq!(
            suggestion("plnat", names.iter().copied()),
            " (did you mean 'plant'?)"
        );
        assert_eq!(suggestion("vehicle", names.iter().copied()), "");
    }

    fn var(ty: FmiType) -> Variable {
        Variable {
            name: "x".into(),
            vr: 1,
            causality: "parameter".into(),
            ty,
            start: None,
            min: None,
            max: None,
            items: vec![("slow".into(), 1), ("fast".into(), 2)],
            depends: None,
        }
    }

    #[test]
    fn command_line_values_are_read_by_the_variables_type() {
        let s = |t: &str| Literal::String(t.into());
        assert_eq!(
            typed(&var(FmiType::Real), &s("2.5"), false, 2),
            Ok(Value::Real(2.5))
        );
        assert!(
            typed(&var(FmiType::Real), &s("abc"), false, 2)
                .unwrap_err()
                .contains("not a number")
        );
        assert_eq!(
            typed(&var(FmiType::Enumeration), &s("fast"), false, 3),
            Ok(Value::Integer(2))
        );
        assert!(
            typed(&var(FmiType::Enumeration), &s("medium"), false, 3)
                .unwrap_err()
                .contains("1 (slow), 2 (fast)")
        );
        let u8 = FmiType::Int {
            bits: 8,
            signed: false,
        };
        assert!(
            typed(&var(u8), &s("256"), false, 3)
                .unwrap_err()
                .contains("outside [0, 255]")
        );
        assert_eq!(
            typed(&var(FmiType::Boolean), &s("1"), false, 2),
            Ok(Value::Boolean(true))
        );
        // the Python layer's conversions
        assert_eq!(
            typed(
                &var(FmiType::Int {
                    bits: 32,
                    signed: true
                }),
                &Literal::Float(2.7),
                true,
                2
            ),
            Ok(Value::Integer(2))
        );
        assert_eq!(
            typed(&var(FmiType::Boolean), &Literal::Integer(0), true, 2),
            Ok(Value::Boolean(false))
        );
    }
}
