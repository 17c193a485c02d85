//! Model descriptions (FMI 2.0 and 3.0 XML) derived from a model's variable declaration,
//! and the instantiation token that ties a binary to its XML.

use std::collections::BTreeMap;
use std::sync::OnceLock;

use serde::Serialize;
use sha2::{Digest, Sha256};

use super::logger::CATEGORIES;
use super::phase::Version;
use crate::models::{Exported, MODEL_TYPES, ModelType};
use crate::variables::units::BASE_UNIT_NAMES;
use crate::variables::{Causality, EnumType, Unit, Var, VarType};

pub const GENERATION_TOOL: &str = concat!("eps_testbed ", env!("CARGO_PKG_VERSION"));

/// A number as the descriptions write it (the packaging's documentation page too).
pub fn num(x: f64) -> String {
    // Shortest representation that round-trips (Rust's Display for f64).
    let s = format!("{x}");
    if s.len() > 18 { format!("{x:e}") } else { s }
}

// ---- pieces common to both versions --------------------------------------------------

#[derive(Serialize)]
struct BaseUnitXml {
    #[serde(rename = "@kg", skip_serializing_if = "Option::is_none")]
    kg: Option<i32>,
    #[serde(rename = "@m", skip_serializing_if = "Option::is_none")]
    m: Option<i32>,
    #[serde(rename = "@s", skip_serializing_if = "Option::is_none")]
    s: Option<i32>,
    #[serde(rename = "@A", skip_serializing_if = "Option::is_none")]
    a: Option<i32>,
    #[serde(rename = "@K", skip_serializing_if = "Option::is_none")]
    k: Option<i32>,
    #[serde(rename = "@mol", skip_serializing_if = "Option::is_none")]
    mol: Option<i32>,
    #[serde(rename = "@cd", skip_serializing_if = "Option::is_none")]
    cd: Option<i32>,
    #[serde(rename = "@rad", skip_serializing_if = "Option::is_none")]
    rad: Option<i32>,
    #[serde(rename = "@factor", skip_serializing_if = "Option::is_none")]
    factor: Option<String>,
}

#[derive(Serialize)]
struct DisplayUnitXml {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@factor")]
    factor: String,
    #[serde(rename = "@offset")]
    offset: String,
}

#[derive(Serialize)]
struct UnitXml {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "BaseUnit")]
    base: BaseUnitXml,
    #[serde(rename = "DisplayUnit")]
    display: Vec<DisplayUnitXml>,
}

#[derive(Serialize)]
struct UnitDefinitions {
    #[serde(rename = "Unit")]
    units: Vec<UnitXml>,
}

fn unit_definitions(m: &ModelType) -> Option<UnitDefinitions> {
    let mut used: BTreeMap<&str, &Unit> = BTreeMap::new();
    for v in m.variables {
        if let Some(u) = v.unit {
            used.insert(u.name, u);
        }
    }
    if used.is_empty() {
        return None;
    }
    let units = used
        .values()
        .map(|u| {
            let e = |i: usize| (u.exponents[i] != 0).then_some(u.exponents[i]);
            debug_assert_eq!(BASE_UNIT_NAMES.len(), 8);
            UnitXml {
                name: u.name,
                base: BaseUnitXml {
                    kg: e(0),
                    m: e(1),
                    s: e(2),
                    a: e(3),
                    k: e(4),
                    mol: e(5),
                    cd: e(6),
                    rad: e(7),
                    factor: (u.factor != 1.0).then(|| num(u.factor)),
                },
                display: u
                    .display
                    .iter()
                    .map(|d| DisplayUnitXml {
                        name: d.name,
                        factor: num(d.factor),
                        offset: num(d.offset),
                    })
                    .collect(),
            }
        })
        .collect();
    Some(UnitDefinitions { units })
}

#[derive(Serialize)]
struct ItemXml {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@value")]
    value: i32,
    #[serde(rename = "@description")]
    description: &'static str,
}

fn items(e: &EnumType) -> Vec<ItemXml> {
    e.items
        .iter()
        .map(|i| ItemXml {
            name: i.name,
            value: i.value,
            description: i.description,
        })
        .collect()
}

fn enum_types(m: &ModelType) -> Vec<&'static EnumType> {
    let mut out: Vec<&'static EnumType> = Vec::new();
    for v in m.variables {
        if let VarType::Enumeration(e) = v.ty
            && !out.iter().any(|x| x.name == e.name)
        {
            out.push(e);
        }
    }
    out
}

#[derive(Serialize)]
struct CategoryXml {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@description")]
    description: &'static str,
}

#[derive(Serialize)]
struct LogCategories {
    #[serde(rename = "Category")]
    categories: Vec<CategoryXml>,
}

fn log_categories() -> LogCategories {
    LogCategories {
        categories: CATEGORIES
            .iter()
            .map(|&(name, description)| CategoryXml { name, description })
            .collect(),
    }
}

#[derive(Serialize)]
struct DefaultExperiment {
    #[serde(rename = "@startTime")]
    start: String,
    #[serde(rename = "@stopTime")]
    stop: String,
    #[serde(rename = "@stepSize")]
    step: String,
}

fn default_experiment(m: &ModelType) -> DefaultExperiment {
    let (a, b, c) = m.default_experiment;
    DefaultExperiment {
        start: num(a),
        stop: num(b),
        step: num(c),
    }
}

/// A variable's start attribute as the descriptions write it, if it has one.
pub fn start_attr(v: &Var) -> Option<String> {
    if !v.has_start() {
        return None;
    }
    Some(match v.ty {
        VarType::Real => num(v.start),
        VarType::Integer | VarType::Enumeration(_) => format!("{}", v.start as i64),
        VarType::Boolean => (v.start != 0.0).to_string(),
        VarType::String => v.start_string.to_string(),
    })
}

/// Indices of the initial unknowns: outputs and calculated parameters, in order.
fn initial_unknowns(m: &ModelType) -> Vec<usize> {
    m.variables
        .iter()
        .enumerate()
        .filter(|(_, v)| {
            matches!(
                v.causality,
                Causality::Output | Causality::CalculatedParameter
            )
        })
        .map(|(i, _)| i)
        .collect()
}

/// Outputs with their direct-feedthrough inputs (as variable indices).
fn outputs(m: &ModelType) -> Vec<(usize, Vec<usize>)> {
    m.variables
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, v)| {
            let deps = v
                .depends_on
                .iter()
                .map(|d| m.var_index(d).expect("declared dependency"))
                .collect();
            (i, deps)
        })
        .collect()
}

fn join(ids: &[usize], offset: usize) -> String {
    let v: Vec<String> = ids.iter().map(|i| (i + offset).to_string()).collect();
    v.join(" ")
}

fn kinds(ids: &[usize]) -> String {
    vec!["dependent"; ids.len()].join(" ")
}

// ---- FMI 2.0 -----------------------------------------------------------------------

#[derive(Serialize)]
#[serde(rename = "fmiModelDescription")]
struct Fmi2Md {
    #[serde(rename = "@fmiVersion")]
    fmi_version: &'static str,
    #[serde(rename = "@modelName")]
    model_name: &'static str,
    #[serde(rename = "@guid")]
    guid: String,
    #[serde(rename = "@description")]
    description: &'static str,
    #[serde(rename = "@generationTool")]
    generation_tool: &'static str,
    #[serde(rename = "@variableNamingConvention")]
    naming: &'static str,
    #[serde(rename = "@numberOfEventIndicators")]
    event_indicators: u32,
    #[serde(rename = "CoSimulation")]
    co_simulation: Fmi2Cs,
    #[serde(rename = "UnitDefinitions", skip_serializing_if = "Option::is_none")]
    units: Option<UnitDefinitions>,
    #[serde(rename = "TypeDefinitions", skip_serializing_if = "Option::is_none")]
    types: Option<Fmi2Types>,
    #[serde(rename = "LogCategories")]
    log_categories: LogCategories,
    #[serde(rename = "DefaultExperiment")]
    default_experiment: DefaultExperiment,
    #[serde(rename = "ModelVariables")]
    variables: Fmi2Vars,
    #[serde(rename = "ModelStructure")]
    structure: Fmi2Structure,
}

#[derive(Serialize)]
struct Fmi2Cs {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: &'static str,
    #[serde(rename = "@needsExecutionTool")]
    needs_execution_tool: bool,
    #[serde(rename = "@canHandleVariableCommunicationStepSize")]
    variable_step: bool,
    #[serde(rename = "@canInterpolateInputs")]
    interpolate: bool,
    #[serde(rename = "@maxOutputDerivativeOrder")]
    max_output_derivative_order: u32,
    #[serde(rename = "@canRunAsynchronuously")]
    asynchronous: bool,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess")]
    once_per_process: bool,
    #[serde(rename = "@canNotUseMemoryManagementFunctions")]
    no_memory_functions: bool,
    #[serde(rename = "@canGetAndSetFMUstate")]
    get_set_state: bool,
    #[serde(rename = "@canSerializeFMUstate")]
    serialize_state: bool,
    #[serde(rename = "@providesDirectionalDerivative")]
    directional_derivative: bool,
}

#[derive(Serialize)]
struct Fmi2Types {
    #[serde(rename = "SimpleType")]
    types: Vec<Fmi2SimpleType>,
}

/// FMI 2 enumerations are declared as Integer types whose description lists the items:
/// OSP libcosim ignores FMI 2 Enumeration variables (libcosim issue 246), so a mode held
/// in one could not be chosen there. FMI 3 keeps its Enumeration types.
#[derive(Serialize)]
struct Fmi2SimpleType {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@description")]
    description: String,
    #[serde(rename = "Integer")]
    integer: Fmi2IntegerRange,
}

#[derive(Serialize)]
struct Fmi2IntegerRange {
    #[serde(rename = "@min")]
    min: i32,
    #[serde(rename = "@max")]
    max: i32,
}

/// "1 = angleTracking: Track ...; 2 = pathFollowing: Follow ..."
fn items_text(e: &EnumType) -> String {
    let list: Vec<String> = e
        .items
        .iter()
        .map(|i| format!("{} = {}: {}", i.value, i.name, i.description))
        .collect();
    list.join("; ")
}

#[derive(Serialize)]
struct Fmi2Vars {
    #[serde(rename = "ScalarVariable")]
    vars: Vec<Fmi2Var>,
}

#[derive(Serialize)]
struct Fmi2Var {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@valueReference")]
    vr: usize,
    #[serde(rename = "@description")]
    description: &'static str,
    #[serde(rename = "@causality")]
    causality: &'static str,
    #[serde(rename = "@variability")]
    variability: &'static str,
    #[serde(rename = "$value")]
    ty: Fmi2Type,
}

#[derive(Serialize, Default)]
struct TypeAttrs {
    #[serde(rename = "@declaredType", skip_serializing_if = "Option::is_none")]
    declared_type: Option<&'static str>,
    #[serde(rename = "@unit", skip_serializing_if = "Option::is_none")]
    unit: Option<&'static str>,
    #[serde(rename = "@displayUnit", skip_serializing_if = "Option::is_none")]
    display_unit: Option<&'static str>,
    #[serde(rename = "@start", skip_serializing_if = "Option::is_none")]
    start: Option<String>,
    #[serde(rename = "@min", skip_serializing_if = "Option::is_none")]
    min: Option<String>,
    #[serde(rename = "@max", skip_serializing_if = "Option::is_none")]
    max: Option<String>,
}

#[derive(Serialize)]
enum Fmi2Type {
    Real(TypeAttrs),
    Integer(TypeAttrs),
    Boolean(TypeAttrs),
    String(TypeAttrs),
}

#[derive(Serialize)]
struct Fmi2Structure {
    #[serde(rename = "Outputs")]
    outputs: Fmi2Unknowns,
    #[serde(rename = "InitialUnknowns")]
    initial: Fmi2Unknowns,
}

#[derive(Serialize)]
struct Fmi2Unknowns {
    #[serde(rename = "Unknown")]
    unknowns: Vec<Fmi2Unknown>,
}

#[derive(Serialize)]
struct Fmi2Unknown {
    #[serde(rename = "@index")]
    index: usize,
    #[serde(rename = "@dependencies", skip_serializing_if = "Option::is_none")]
    dependencies: Option<String>,
    #[serde(rename = "@dependenciesKind", skip_serializing_if = "Option::is_none")]
    kinds: Option<String>,
}

fn type_attrs(v: &Var) -> TypeAttrs {
    let numeric = matches!(v.ty, VarType::Real | VarType::Integer);
    TypeAttrs {
        declared_type: match v.ty {
            VarType::Enumeration(e) => Some(e.name),
            _ => None,
        },
        unit: v.unit.map(|u| u.name),
        display_unit: v.display_unit,
        start: start_attr(v),
        min: v.min.filter(|_| numeric).map(num),
        max: v.max.filter(|_| numeric).map(num),
    }
}

fn fmi2_xml(m: &ModelType, guid: &str) -> String {
    let vars = m
        .variables
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let a = type_attrs(v);
            Fmi2Var {
                name: v.name,
                vr: i,
                description: v.description,
                causality: v.causality.as_str(),
                variability: v.variability.as_str(),
                ty: match v.ty {
                    VarType::Real => Fmi2Type::Real(a),
                    VarType::Integer => Fmi2Type::Integer(a),
                    VarType::Boolean => Fmi2Type::Boolean(a),
                    VarType::Enumeration(_) => Fmi2Type::Integer(a),
                    VarType::String => Fmi2Type::String(a),
                },
            }
        })
        .collect();
    let outs = outputs(m);
    let types = enum_types(m);
    let md = Fmi2Md {
        fmi_version: "2.0",
        model_name: m.name,
        guid: guid.to_string(),
        description: m.description,
        generation_tool: GENERATION_TOOL,
        naming: "flat",
        event_indicators: 0,
        co_simulation: Fmi2Cs {
            model_identifier: m.name,
            needs_execution_tool: false,
            variable_step: true,
            interpolate: false,
            max_output_derivative_order: 0,
            asynchronous: false,
            once_per_process: false,
            no_memory_functions: true,
            get_set_state: true,
            serialize_state: true,
            directional_derivative: false,
        },
        units: unit_definitions(m),
        types: (!types.is_empty()).then(|| Fmi2Types {
            types: types
                .iter()
                .map(|e| Fmi2SimpleType {
                    name: e.name,
                    description: items_text(e),
                    integer: Fmi2IntegerRange {
                        min: e.items.iter().map(|i| i.value).min().unwrap_or(0),
                        max: e.items.iter().map(|i| i.value).max().unwrap_or(0),
                    },
                })
                .collect(),
        }),
        log_categories: log_categories(),
        default_experiment: default_experiment(m),
        variables: Fmi2Vars { vars },
        structure: Fmi2Structure {
            outputs: Fmi2Unknowns {
                unknowns: outs
                    .iter()
                    .map(|(i, deps)| Fmi2Unknown {
                        index: i + 1,
                        dependencies: Some(join(deps, 1)),
                        kinds: Some(kinds(deps)),
                    })
                    .collect(),
            },
            // Initial values depend on parameters too: no dependency list (= all knowns).
            initial: Fmi2Unknowns {
                unknowns: initial_unknowns(m)
                    .iter()
                    .map(|i| Fmi2Unknown {
                        index: i + 1,
                        dependencies: None,
                        kinds: None,
                    })
                    .collect(),
            },
        },
    };
    to_xml(&md)
}

// ---- FMI 3.0 -----------------------------------------------------------------------

#[derive(Serialize)]
#[serde(rename = "fmiModelDescription")]
struct Fmi3Md {
    #[serde(rename = "@fmiVersion")]
    fmi_version: &'static str,
    #[serde(rename = "@modelName")]
    model_name: &'static str,
    #[serde(rename = "@instantiationToken")]
    token: String,
    #[serde(rename = "@description")]
    description: &'static str,
    #[serde(rename = "@generationTool")]
    generation_tool: &'static str,
    #[serde(rename = "@variableNamingConvention")]
    naming: &'static str,
    #[serde(rename = "CoSimulation")]
    co_simulation: Fmi3Cs,
    #[serde(rename = "UnitDefinitions", skip_serializing_if = "Option::is_none")]
    units: Option<UnitDefinitions>,
    #[serde(rename = "TypeDefinitions", skip_serializing_if = "Option::is_none")]
    types: Option<Fmi3Types>,
    #[serde(rename = "LogCategories")]
    log_categories: LogCategories,
    #[serde(rename = "DefaultExperiment")]
    default_experiment: DefaultExperiment,
    #[serde(rename = "ModelVariables")]
    variables: Fmi3Vars,
    #[serde(rename = "ModelStructure")]
    structure: Fmi3Structure,
}

#[derive(Serialize)]
struct Fmi3Cs {
    #[serde(rename = "@modelIdentifier")]
    model_identifier: &'static str,
    #[serde(rename = "@canHandleVariableCommunicationStepSize")]
    variable_step: bool,
    #[serde(rename = "@canGetAndSetFMUState")]
    get_set_state: bool,
    #[serde(rename = "@canSerializeFMUState")]
    serialize_state: bool,
    #[serde(rename = "@providesDirectionalDerivatives")]
    directional: bool,
    #[serde(rename = "@providesAdjointDerivatives")]
    adjoint: bool,
    #[serde(rename = "@canBeInstantiatedOnlyOncePerProcess")]
    once_per_process: bool,
    #[serde(rename = "@hasEventMode")]
    has_event_mode: bool,
    #[serde(rename = "@providesIntermediateUpdate")]
    intermediate_update: bool,
    #[serde(rename = "@canReturnEarlyAfterIntermediateUpdate")]
    early_return: bool,
    #[serde(rename = "@maxOutputDerivativeOrder")]
    max_output_derivative_order: u32,
}

#[derive(Serialize)]
struct Fmi3Types {
    #[serde(rename = "EnumerationType")]
    types: Vec<Fmi3EnumType>,
}

#[derive(Serialize)]
struct Fmi3EnumType {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "Item")]
    items: Vec<ItemXml>,
}

#[derive(Serialize)]
struct Fmi3Vars {
    #[serde(rename = "$value")]
    vars: Vec<Fmi3Var>,
}

#[derive(Serialize)]
struct Fmi3VarAttrs {
    #[serde(rename = "@name")]
    name: &'static str,
    #[serde(rename = "@valueReference")]
    vr: usize,
    #[serde(rename = "@description")]
    description: &'static str,
    #[serde(rename = "@causality")]
    causality: &'static str,
    #[serde(rename = "@variability")]
    variability: &'static str,
    #[serde(flatten)]
    ty: TypeAttrs,
}

#[derive(Serialize)]
struct Fmi3StringVar {
    #[serde(flatten)]
    attrs: Fmi3VarAttrs,
    #[serde(rename = "Start", skip_serializing_if = "Option::is_none")]
    start: Option<Fmi3StringStart>,
}

#[derive(Serialize)]
struct Fmi3StringStart {
    #[serde(rename = "@value")]
    value: String,
}

#[derive(Serialize)]
enum Fmi3Var {
    Float64(Fmi3VarAttrs),
    Int32(Fmi3VarAttrs),
    Boolean(Fmi3VarAttrs),
    Enumeration(Fmi3VarAttrs),
    String(Fmi3StringVar),
}

#[derive(Serialize)]
struct Fmi3Structure {
    #[serde(rename = "Output")]
    outputs: Vec<Fmi3Unknown>,
    #[serde(rename = "InitialUnknown")]
    initial: Vec<Fmi3Unknown>,
}

#[derive(Serialize)]
struct Fmi3Unknown {
    #[serde(rename = "@valueReference")]
    vr: usize,
    #[serde(rename = "@dependencies", skip_serializing_if = "Option::is_none")]
    dependencies: Option<String>,
    #[serde(rename = "@dependenciesKind", skip_serializing_if = "Option::is_none")]
    kinds: Option<String>,
}

fn fmi3_xml(m: &ModelType, token: &str) -> String {
    let vars = m
        .variables
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let mut ty = type_attrs(v);
            let string_start = matches!(v.ty, VarType::String)
                .then(|| ty.start.take())
                .flatten();
            let attrs = Fmi3VarAttrs {
                name: v.name,
                vr: i,
                description: v.description,
                causality: v.causality.as_str(),
                variability: v.variability.as_str(),
                ty,
            };
            match v.ty {
                VarType::Real => Fmi3Var::Float64(attrs),
                VarType::Integer => Fmi3Var::Int32(attrs),
                VarType::Boolean => Fmi3Var::Boolean(attrs),
                VarType::Enumeration(_) => Fmi3Var::Enumeration(attrs),
                VarType::String => Fmi3Var::String(Fmi3StringVar {
                    attrs,
                    start: string_start.map(|value| Fmi3StringStart { value }),
                }),
            }
        })
        .collect();
    let outs = outputs(m);
    let types = enum_types(m);
    let md = Fmi3Md {
        fmi_version: "3.0",
        model_name: m.name,
        token: token.to_string(),
        description: m.description,
        generation_tool: GENERATION_TOOL,
        naming: "flat",
        co_simulation: Fmi3Cs {
            model_identifier: m.name,
            variable_step: true,
            get_set_state: true,
            serialize_state: true,
            directional: false,
            adjoint: false,
            once_per_process: false,
            has_event_mode: false,
            intermediate_update: false,
            early_return: false,
            max_output_derivative_order: 0,
        },
        units: unit_definitions(m),
        types: (!types.is_empty()).then(|| Fmi3Types {
            types: types
                .iter()
                .map(|e| Fmi3EnumType {
                    name: e.name,
                    items: items(e),
                })
                .collect(),
        }),
        log_categories: log_categories(),
        default_experiment: default_experiment(m),
        variables: Fmi3Vars { vars },
        structure: Fmi3Structure {
            outputs: outs
                .iter()
                .map(|(i, deps)| Fmi3Unknown {
                    vr: *i,
                    dependencies: Some(join(deps, 0)),
                    kinds: Some(kinds(deps)),
                })
                .collect(),
            initial: initial_unknowns(m)
                .iter()
                .map(|i| Fmi3Unknown {
                    vr: *i,
                    dependencies: None,
                    kinds: None,
                })
                .collect(),
        },
    };
    to_xml(&md)
}

fn to_xml<T: Serialize>(value: &T) -> String {
    let mut out = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    let mut ser = quick_xml::se::Serializer::new(&mut out);
    ser.indent(' ', 2);
    value.serialize(ser).expect("model description serializes");
    out.push('\n');
    out
}

/// Token = hash of the description written with an empty token.
fn compute_token(m: &ModelType, version: Version) -> String {
    let xml = match version {
        Version::Fmi2 => fmi2_xml(m, ""),
        Version::Fmi3 => fmi3_xml(m, ""),
    };
    let h = Sha256::digest(xml.as_bytes());
    let hex: String = h.iter().take(16).map(|b| format!("{b:02x}")).collect();
    format!(
        "{{{}-{}-{}-{}-{}}}",
        &hex[0..8],
        &hex[8..12],
        &hex[12..16],
        &hex[16..20],
        &hex[20..32]
    )
}

/// The model whose instantiation token (or FMI 2 GUID) is `token`.
pub fn model_for_token(version: Version, wanted: &str) -> Option<&'static Exported> {
    MODEL_TYPES
        .iter()
        .copied()
        .find(|m| token(m, version) == wanted)
}

/// The instantiation token (FMI 3) or GUID (FMI 2) of a model.
pub fn token(m: &ModelType, version: Version) -> &'static str {
    static TOKENS: OnceLock<Vec<[String; 2]>> = OnceLock::new();
    let all = TOKENS.get_or_init(|| {
        MODEL_TYPES
            .iter()
            .map(|m| {
                [
                    compute_token(m, Version::Fmi2),
                    compute_token(m, Version::Fmi3),
                ]
            })
            .collect()
    });
    let i = MODEL_TYPES
        .iter()
        .position(|x| x.name == m.name)
        .expect("registered model");
    &all[i][version as usize]
}

/// The model description XML for an FMU.
pub fn model_description(m: &ModelType, version: Version) -> String {
    let t = token(m, version);
    match version {
        Version::Fmi2 => fmi2_xml(m, t),
        Version::Fmi3 => fmi3_xml(m, t),
    }
}
