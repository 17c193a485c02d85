//! What the master reads of an FMU's `modelDescription.xml` (FMI 2.0 or 3.0): the
//! co-simulation interface's identifier, the token, every scalar variable with its value
//! reference, causality, type, start, range and enumeration items, and the outputs' direct
//! dependencies on the inputs.
//!
//! A missing `dependencies` attribute means that the output depends on every input, and an
//! empty one that it depends on none (FMI 2.0 §2.2.8, FMI 3.0 §2.4.8): a master that read
//! the first as the second would feed such an output's inputs one step late.

use std::collections::HashMap;

use quick_xml::XmlVersion;
use quick_xml::events::{BytesStart, Event};
use quick_xml::reader::Reader;

/// A variable's type as the FMU declares it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FmiType {
    /// FMI 2 Real, FMI 3 Float64
    Real,
    Float32,
    /// FMI 2 Integer (32 bits), FMI 3 Int8..Int64, UInt8..UInt64
    Int {
        bits: u8,
        signed: bool,
    },
    Boolean,
    String,
    Enumeration,
    /// Binary, Clock, an array, or anything else the master does not set or read
    Other,
}

impl FmiType {
    pub fn name(self, version: u32) -> String {
        match (self, version) {
            (FmiType::Real, 2) => "Real".into(),
            (FmiType::Real, _) => "Float64".into(),
            (FmiType::Float32, _) => "Float32".into(),
            (FmiType::Int { .. }, 2) => "Integer".into(),
            (FmiType::Int { bits, signed }, _) => {
                format!("{}Int{bits}", if signed { "" } else { "U" })
            }
            (FmiType::Boolean, _) => "Boolean".into(),
            (FmiType::String, _) => "String".into(),
            (FmiType::Enumeration, _) => "Enumeration".into(),
            (FmiType::Other, _) => "a type this master does not handle".into(),
        }
    }
}

#[derive(Clone, Debug)]
pub struct Variable {
    pub name: String,
    pub vr: u32,
    /// as written: parameter, input, output, local, calculatedParameter, ...
    pub causality: String,
    pub ty: FmiType,
    /// the start value as written (FMI 3 String: its first `<Start value>`)
    pub start: Option<String>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// an enumeration's items (name, value), from its declared type
    pub items: Vec<(String, i64)>,
    /// outputs: the inputs (indices into `variables`) it depends on directly; None: all
    pub depends: Option<Vec<usize>>,
}

pub struct ModelDescription {
    /// 2 or 3
    pub version: u32,
    pub fmi_version: String,
    pub model_name: String,
    /// FMI 2 guid, FMI 3 instantiationToken
    pub token: String,
    /// the CoSimulation element's modelIdentifier (None: no co-simulation interface)
    pub model_identifier: Option<String>,
    pub variables: Vec<Variable>,
    by_name: HashMap<String, usize>,
}

impl ModelDescription {
    pub fn variable(&self, name: &str) -> Option<&Variable> {
        self.by_name.get(name).map(|&i| &self.variables[i])
    }

    pub fn index(&self, name: &str) -> Option<usize> {
        self.by_name.get(name).copied()
    }

    /// The inputs an output depends on directly, as indices into `variables`.
    pub fn dependencies(&self, output: usize) -> Vec<usize> {
        match &self.variables[output].depends {
            Some(d) => d.clone(),
            None => (0..self.variables.len())
                .filter(|&i| self.variables[i].causality == "input")
                .collect(),
        }
    }

    /// Reads a model description; errors say what is missing or malformed.
    pub fn parse(xml: &str) -> Result<ModelDescription, String> {
        let mut reader = Reader::from_str(xml);
        reader.config_mut().trim_text(true);
        let mut md = ModelDescription {
            version: 0,
            fmi_version: String::new(),
            model_name: String::new(),
            token: String::new(),
            model_identifier: None,
            variables: Vec::new(),
            by_name: HashMap::new(),
        };
        let mut types: HashMap<String, Declared> = HashMap::new();
        let mut declared: Vec<Option<String>> = Vec::new();
        // (variable index or FMI 3 value reference, dependencies attribute)
        let mut outputs: Vec<(u64, Option<String>)> = Vec::new();
        let mut path: Vec<String> = Vec::new();
        // the type being declared (FMI 2 SimpleType, FMI 3 *Type) and the variable being read
        let mut current_type: Option<String> = None;
        loop {
            let event = reader.read_event().map_err(|e| {
                format!(
                    "not well-formed XML at byte {}: {e}",
                    reader.error_position()
                )
            })?;
            let (e, empty) = match &event {
                Event::Start(e) => (e, false),
                Event::Empty(e) => (e, true),
                Event::End(_) => {
                    path.pop();
                    continue;
                }
                Event::Eof => break,
                _ => continue,
            };
            let tag = e.local_name().as_ref().to_string();
            let attrs = attributes(e)?;
            let get = |k: &str| attrs.iter().find(|(a, _)| a == k).map(|(_, v)| v.clone());
            let parent = path.last().map(String::as_str).unwrap_or("");
            match (parent, tag.as_str()) {
                ("", "fmiModelDescription") => {
                    md.fmi_version = get("fmiVersion").ok_or("no fmiVersion attribute")?;
                    md.version = match md.fmi_version.split('.').next() {
                        Some("2") => 2,
                        Some("3") => 3,
                        _ => {
                            return Err(format!(
                                "fmiVersion \"{}\": this master runs FMI 2.0 and 3.0",
                                md.fmi_version
                            ));
                        }
                    };
                    md.model_name = get("modelName").unwrap_or_default();
                    md.token = get(if md.version == 2 {
                        "guid"
                    } else {
                        "instantiationToken"
                    })
                    .unwrap_or_default();
                }
                ("fmiModelDescription", "CoSimulation") => {
                    md.model_identifier = get("modelIdentifier");
                }
                ("TypeDefinitions", t) => {
                    current_type = get("name");
                    if md.version == 3
                        && let Some(n) = &current_type
                    {
                        let kind = fmi3_type(t.trim_end_matches("Type"));
                        types.insert(
                            n.clone(),
                            (kind, number(get("min")), number(get("max")), Vec::new()),
                        );
                    }
                }
                ("SimpleType", t) if md.version == 2 => {
                    if let Some(n) = &current_type {
                        types.insert(
                            n.clone(),
                            (
                                fmi2_type(t),
                                number(get("min")),
                                number(get("max")),
                                Vec::new(),
                            ),
                        );
                    }
                }
                ("Enumeration" | "EnumerationType", "Item") => {
                    if let Some(n) = &current_type
                        && let (Some(name), Some(v)) = (get("name"), get("value"))
                        && let Some(t) = types.get_mut(n)
                    {
                        let v: i64 = v
                            .trim()
                            .parse()
                            .map_err(|_| format!("type {n}: item {name} has value \"{v}\""))?;
                        t.3.push((name, v));
                    }
                }
                ("ModelVariables", t) => {
                    let name = get("name").ok_or("a variable without a name")?;
                    let vr = get("valueReference")
                        .ok_or_else(|| format!("variable {name}: no valueReference"))?;
                    let vr: u32 = vr
                        .trim()
                        .parse()
                        .map_err(|_| format!("variable {name}: valueReference \"{vr}\""))?;
                    let (ty, decl) = if md.version == 2 {
                        // the type is the ScalarVariable's child element
                        (FmiType::Other, None)
                    } else {
                        (fmi3_type(t), get("declaredType"))
                    };
                    md.variables.push(Variable {
                        name: name.clone(),
                        vr,
                        causality: get("causality").unwrap_or_else(|| "local".into()),
                        ty,
                        start: if md.version == 3 { get("start") } else { None },
                        min: number(get("min")),
                        max: number(get("max")),
                        items: Vec::new(),
                        depends: None,
                    });
                    declared.push(decl);
                    if md
                        .by_name
                        .insert(name.clone(), md.variables.len() - 1)
                        .is_some()
                    {
                        return Err(format!("variable {name} is declared twice"));
                    }
                }
                (
                    "ScalarVariable",
                    t @ ("Real" | "Integer" | "Boolean" | "String" | "Enumeration"),
                ) if md.version == 2 => {
                    if let Some(v) = md.variables.last_mut() {
                        v.ty = fmi2_type(t);
                        v.start = get("start");
                        v.min = number(get("min"));
                        v.max = number(get("max"));
                        *declared.last_mut().unwrap() = get("declaredType");
                    }
                }
                (p, "Dimension") if md.version == 3 && p != "TypeDefinitions" => {
                    // an array: not a scalar this master connects or sets
                    if let Some(v) = md.variables.last_mut() {
                        v.ty = FmiType::Other;
                    }
                }
                (p, "Start") if md.version == 3 && p != "ModelStructure" => {
                    if let Some(v) = md.variables.last_mut()
                        && v.start.is_none()
                    {
                        v.start = get("value");
                    }
                }
                ("Outputs", "Unknown") if md.version == 2 => {
                    let index = get("index").ok_or("an output Unknown without index")?;
                    let index: u64 = index
                        .trim()
                        .parse()
                        .map_err(|_| format!("an output Unknown with index \"{index}\""))?;
                    outputs.push((index, get("dependencies")));
                }
                ("ModelStructure", "Output") if md.version == 3 => {
                    let vr = get("valueReference").ok_or("an Output without valueReference")?;
                    let vr: u64 = vr
                        .trim()
                        .parse()
                        .map_err(|_| format!("an Output with valueReference \"{vr}\""))?;
                    outputs.push((vr, get("dependencies")));
                }
                _ => {}
            }
            if !empty {
                path.push(tag);
            }
        }
        if md.version == 0 {
            return Err("no fmiModelDescription element".into());
        }
        // declared types: the range where the variable gives none, an enumeration's items
        for (v, decl) in md.variables.iter_mut().zip(&declared) {
            let Some((kind, min, max, items)) = decl.as_ref().and_then(|d| types.get(d)) else {
                continue;
            };
            v.min = v.min.or(*min);
            v.max = v.max.or(*max);
            if v.ty == FmiType::Enumeration || *kind == FmiType::Enumeration {
                v.items = items.clone();
            }
        }
        // the outputs' dependencies, as variable indices
        let by_vr: HashMap<u32, usize> = md
            .variables
            .iter()
            .enumerate()
            .map(|(i, v)| (v.vr, i))
            .collect();
        let to_index = |n: u64, what: &str| -> Result<usize, String> {
            let i = if md.version == 2 {
                (n as usize)
                    .checked_sub(1)
                    .filter(|&i| i < md.variables.len())
            } else {
                u32::try_from(n).ok().and_then(|vr| by_vr.get(&vr).copied())
            };
            i.ok_or_else(|| {
                format!(
                    "ModelStructure: {what} {n} names no variable ({})",
                    if md.version == 2 {
                        "FMI 2 indices count the ScalarVariables from 1"
                    } else {
                        "no such valueReference"
                    }
                )
            })
        };
        let mut depends: Vec<(usize, Option<Vec<usize>>)> = Vec::new();
        for (n, deps) in &outputs {
            let what = if md.version == 2 {
                "an output's index"
            } else {
                "an output's valueReference"
            };
            let output = to_index(*n, what)?;
            let list = match deps {
                None => None,
                Some(text) => Some(
                    text.split_whitespace()
                        .map(|d| {
                            d.parse::<u64>()
                                .map_err(|_| format!("ModelStructure: dependencies \"{text}\""))
                                .and_then(|d| to_index(d, "a dependency"))
                        })
                        .collect::<Result<Vec<usize>, String>>()?,
                ),
            };
            depends.push((output, list));
        }
        for (output, list) in depends {
            md.variables[output].depends = list;
        }
        Ok(md)
    }
}

/// A declared type: its kind, range and an enumeration's items.
type Declared = (FmiType, Option<f64>, Option<f64>, Vec<(String, i64)>);

fn attributes(e: &BytesStart<'_>) -> Result<Vec<(String, String)>, String> {
    let mut out = Vec::new();
    for a in e.attributes() {
        let a = a.map_err(|err| format!("a malformed attribute: {err}"))?;
        let key = a.key.local_name().as_ref().to_string();
        let value = a
            .normalized_value(XmlVersion::Implicit1_0)
            .map_err(|err| format!("attribute {key}: {err}"))?;
        out.push((key, value.into_owned()));
    }
    Ok(out)
}

fn number(text: Option<String>) -> Option<f64> {
    text.and_then(|t| t.trim().parse().ok())
}

fn fmi2_type(tag: &str) -> FmiType {
    match tag {
        "Real" => FmiType::Real,
        "Integer" => FmiType::Int {
            bits: 32,
            signed: true,
        },
        "Boolean" => FmiType::Boolean,
        "String" => FmiType::String,
        "Enumeration" => FmiType::Enumeration,
        _ => FmiType::Other,
    }
}

fn fmi3_type(tag: &str) -> FmiType {
    let int = |bits, signed| FmiType::Int { bits, signed };
    match tag {
        "Float64" => FmiType::Real,
        "Float32" => FmiType::Float32,
        "Int8" => int(8, true),
        "Int16" => int(16, true),
        "Int32" => int(32, true),
        "Int64" => int(64, true),
        "UInt8" => int(8, false),
        "UInt16" => int(16, false),
        "UInt32" => int(32, false),
        "UInt64" => int(64, false),
        "Boolean" => FmiType::Boolean,
        "String" => FmiType::String,
        "Enumeration" => FmiType::Enumeration,
        _ => FmiType::Other,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const FMI2: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="Lag" guid="{abc}">
  <CoSimulation modelIdentifier="lag"/>
  <TypeDefinitions>
    <SimpleType name="Mode"><Integer min="1" max="3"/></SimpleType>
    <SimpleType name="Shape"><Enumeration><Item name="sine" value="1"/><Item name="step" value="2"/></Enumeration></SimpleType>
  </TypeDefinitions>
  <ModelVariables>
    <ScalarVariable name="u" valueReference="5" causality="input"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="w" valueReference="6" causality="input"><Real start="0"/></ScalarVariable>
    <ScalarVariable name="y" valueReference="7" causality="output"><Real/></ScalarVariable>
    <ScalarVariable name="z" valueReference="8" causality="output"><Real/></ScalarVariable>
    <ScalarVariable name="q" valueReference="9" causality="output"><Real/></ScalarVariable>
    <ScalarVariable name="mode" valueReference="1" causality="parameter" variability="fixed"><Integer declaredType="Mode" start="2"/></ScalarVariable>
    <ScalarVariable name="shape" valueReference="2" causality="parameter" variability="fixed"><Enumeration declaredType="Shape" start="1"/></ScalarVariable>
    <ScalarVariable name="file" valueReference="3" causality="parameter" variability="fixed"><String start="a&amp;b.csv"/></ScalarVariable>
    <ScalarVariable name="gain" valueReference="4" causality="parameter" variability="fixed"><Real start="1.5" min="0" max="10"/></ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs>
      <Unknown index="3" dependencies="1"/>
      <Unknown index="4" dependencies=""/>
      <Unknown index="5"/>
    </Outputs>
  </ModelStructure>
</fmiModelDescription>"#;

    #[test]
    fn fmi2_variables_types_and_dependencies() {
        let md = ModelDescription::parse(FMI2).unwrap();
        assert_eq!((md.version, md.token.as_str()), (2, "{abc}"));
        assert_eq!(md.model_identifier.as_deref(), Some("lag"));
        let mode = md.variable("mode").unwrap();
        assert_eq!(
            mode.ty,
            FmiType::Int {
                bits: 32,
                signed: true
            }
        );
        assert_eq!((mode.min, mode.max), (Some(1.0), Some(3.0)));
        let shape = md.variable("shape").unwrap();
        assert_eq!(
            shape.items,
            [("sine".to_string(), 1), ("step".to_string(), 2)]
        );
        assert_eq!(
            md.variable("file").unwrap().start.as_deref(),
            Some("a&b.csv")
        );
        assert_eq!(md.variable("gain").unwrap().max, Some(10.0));
        // y depends on u, z on nothing, q (no attribute) on every input
        assert_eq!(md.dependencies(md.index("y").unwrap()), [0]);
        assert!(md.dependencies(md.index("z").unwrap()).is_empty());
        assert_eq!(md.dependencies(md.index("q").unwrap()), [0, 1]);
    }

    #[test]
    fn fmi3_variables_types_and_dependencies() {
        let xml = r#"<fmiModelDescription fmiVersion="3.0" modelName="Lag" instantiationToken="{t}">
  <CoSimulation modelIdentifier="lag"/>
  <TypeDefinitions><EnumerationType name="Shape"><Item name="sine" value="1"/><Item name="step" value="2"/></EnumerationType></TypeDefinitions>
  <ModelVariables>
    <Float64 name="u" valueReference="5" causality="input" start="0"/>
    <Float64 name="y" valueReference="7" causality="output"/>
    <Float64 name="v" valueReference="8" causality="output"><Dimension start="3"/></Float64>
    <Enumeration name="shape" valueReference="2" causality="parameter" declaredType="Shape" start="2"/>
    <String name="file" valueReference="3" causality="parameter"><Start value="x.csv"/></String>
    <UInt16 name="count" valueReference="4" causality="parameter" start="7"/>
  </ModelVariables>
  <ModelStructure>
    <Output valueReference="7"/>
    <Output valueReference="8" dependencies="5"/>
  </ModelStructure>
</fmiModelDescription>"#;
        let md = ModelDescription::parse(xml).unwrap();
        assert_eq!((md.version, md.token.as_str()), (3, "{t}"));
        assert_eq!(md.variable("shape").unwrap().items.len(), 2);
        assert_eq!(md.variable("file").unwrap().start.as_deref(), Some("x.csv"));
        assert_eq!(md.variable("v").unwrap().ty, FmiType::Other);
        assert_eq!(
            md.variable("count").unwrap().ty,
            FmiType::Int {
                bits: 16,
                signed: false
            }
        );
        assert_eq!(md.dependencies(md.index("y").unwrap()), [0]);
        assert_eq!(md.dependencies(md.index("v").unwrap()), [0]);
    }

    #[test]
    fn malformed_descriptions_are_refused_with_the_reason() {
        for (xml, expected) in [
            (
                "<fmiModelDescription fmiVersion=\"1.0\"/>",
                "this master runs FMI 2.0 and 3.0",
            ),
            (
                "<fmiModelDescription fmiVersion=\"2.0\"><ModelVariables><ScalarVariable name=\"a\"/></ModelVariables></fmiModelDescription>",
                "variable a: no valueReference",
            ),
            (
                "<fmiModelDescription fmiVersion=\"2.0\"><ModelStructure><Outputs><Unknown index=\"4\"/></Outputs></ModelStructure></fmiModelDescription>",
                "names no variable",
            ),
            ("<other/>", "no fmiModelDescription element"),
            (
                "<fmiModelDescription fmiVersion=\"2.0\"><a></b></fmiModelDescription>",
                "not well-formed XML",
            ),
        ] {
            let err = ModelDescription::parse(xml)
                .err()
                .unwrap_or_else(|| panic!("{xml} accepted"));
            assert!(err.contains(expected), "{xml}: {err}");
        }
    }
}
