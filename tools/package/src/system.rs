//! A rig described in `systems/<name>.toml` (FMUs, rates, connections, parameter sets),
//! checked against the models' variable declarations and written out for other masters:
//! an SSP 1.0 package (`SystemStructure.ssd`, the FMI 2 FMUs, one `.ssv` per parameter
//! set) and OSP libcosim system structures (one per parameter set, a step size per FMU).
//! The fmpy masters of `python/eps/system.py` read the same file.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use eps_testbed::models::{Causality, ModelType, Var, VarType, model_type};
use serde::Deserialize;

#[derive(Deserialize)]
#[serde(rename_all = "camelCase", deny_unknown_fields)]
struct SystemFile {
    name: String,
    description: String,
    base_step: f64,
    stop_time: f64,
    connections: Vec<String>,
    components: Vec<ComponentFile>,
    #[serde(default)]
    parameter_sets: BTreeMap<String, SetFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ComponentFile {
    name: String,
    model: String,
    step: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SetFile {
    #[serde(default)]
    description: String,
    base: Option<String>,
    #[serde(default)]
    values: BTreeMap<String, toml::Value>,
    scale: Option<f64>,
    #[serde(default)]
    scaled: Vec<String>,
}

pub struct Component {
    pub name: String,
    pub model: &'static ModelType,
    pub step: f64,
}

pub struct Connection {
    pub source: usize,
    pub output: &'static Var,
    pub target: usize,
    pub input: &'static Var,
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i64),
}

impl Value {
    /// `<{prefix}Real value="…"/>` or `<{prefix}Integer value="…"/>`: the value element of
    /// an SSV parameter (prefix "ssv:") and of an OSP initial value (no prefix).
    fn element(&self, prefix: &str) -> String {
        match self {
            Value::Real(r) => format!("<{prefix}Real value=\"{}\"/>", num(*r)),
            Value::Integer(n) => format!("<{prefix}Integer value=\"{n}\"/>"),
        }
    }
}

pub struct ParameterSet {
    pub name: String,
    pub description: String,
    /// (component index, parameter, value), in component then declaration order.
    pub values: Vec<(usize, &'static Var, Value)>,
}

/// The families of SSP importers, which disagree on what may stand inside a component:
/// OMSimulator refuses anything but connectors, geometry and parameter bindings there,
/// while ecos and libcosim read a component's step and parameter sets only from there.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Importers {
    /// OMSimulator, fmpy: `<Name>.ssp`
    Standard,
    /// ecos, libcosim (the OSP annotations): `osp/<Name>.ssp`
    Osp,
}

pub struct System {
    pub name: String,
    pub description: String,
    pub base_step: f64,
    pub stop_time: f64,
    pub components: Vec<Component>,
    pub connections: Vec<Connection>,
    pub parameter_sets: Vec<ParameterSet>,
}

impl System {
    /// Parses and checks a description; errors name the file's entry and what is allowed.
    pub fn parse(text: &str) -> Result<System, String> {
        let f: SystemFile = toml::from_str(text).map_err(|e| e.to_string())?;
        if !(f.base_step.is_finite() && f.base_step > 0.0) {
            return Err(format!("baseStep = {}: expected a step > 0 s", f.base_step));
        }
        if !(f.stop_time.is_finite() && f.stop_time > 0.0) {
            return Err(format!("stopTime = {}: expected a time > 0 s", f.stop_time));
        }
        let mut components: Vec<Component> = Vec::new();
        for c in &f.components {
            let model = model_type(&c.model).ok_or_else(|| {
                format!(
                    "component '{}': no model '{}' (there are {})",
                    c.name,
                    c.model,
                    model_names()
                )
            })?;
            if components.iter().any(|x| x.name == c.name) {
                return Err(format!("component '{}' is declared twice", c.name));
            }
            let ratio = c.step / f.base_step;
            if !(ratio >= 1.0 && (ratio - ratio.round()).abs() <= 1e-9 * ratio) {
                return Err(format!(
                    "component '{}': step {} s is not a whole multiple of baseStep {} s",
                    c.name, c.step, f.base_step
                ));
            }
            components.push(Component {
                name: c.name.clone(),
                model,
                step: c.step,
            });
        }
        let find = |name: &str, what: &str| -> Result<usize, String> {
            components
                .iter()
                .position(|c| c.name == name)
                .ok_or_else(|| format!("{what}: no component '{name}'"))
        };
        let mut connections: Vec<Connection> = Vec::new();
        for text in &f.connections {
            let what = format!("connection '{text}'");
            let (src, dst) = text
                .split_once("->")
                .ok_or_else(|| format!("{what}: expected 'source.output -> target.input'"))?;
            let endpoint = |s: &str| -> Result<(usize, &'static Var), String> {
                let (c, v) = s
                    .trim()
                    .split_once('.')
                    .ok_or_else(|| format!("{what}: '{}' is not 'component.variable'", s.trim()))?;
                let i = find(c, &what)?;
                Ok((i, variable(&components[i], v, &what)?))
            };
            let (source, output) = endpoint(src)?;
            let (target, input) = endpoint(dst)?;
            if output.causality != Causality::Output {
                return Err(format!("{what}: {} is not an output", output.name));
            }
            if input.causality != Causality::Input {
                return Err(format!("{what}: {} is not an input", input.name));
            }
            if !matches!(output.ty, VarType::Real) || !matches!(input.ty, VarType::Real) {
                return Err(format!("{what}: connections carry Real variables"));
            }
            if connections
                .iter()
                .any(|c| c.target == target && std::ptr::eq(c.input, input))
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
        let mut sets: Vec<ParameterSet> = Vec::new();
        let mut pending: Vec<(&String, &SetFile)> = f.parameter_sets.iter().collect();
        // a set may start from another one: resolve bases first
        while !pending.is_empty() {
            let before = pending.len();
            let mut i = 0;
            while i < pending.len() {
                let (name, s) = pending[i];
                let base = match &s.base {
                    None => None,
                    Some(b) => match sets.iter().find(|x| &x.name == b) {
                        Some(x) => Some(x),
                        None if f.parameter_sets.contains_key(b) => {
                            i += 1;
                            continue;
                        }
                        None => return Err(format!("parameter set '{name}': no base set '{b}'")),
                    },
                };
                let set = parameter_set(name, s, base, &components, &find)?;
                sets.push(set);
                pending.remove(i);
            }
            if pending.len() == before {
                return Err("parameter sets: their bases form a cycle".into());
            }
        }
        Ok(System {
            name: f.name,
            description: f.description,
            base_step: f.base_step,
            stop_time: f.stop_time,
            components,
            connections,
            parameter_sets: sets,
        })
    }

    /// `SystemStructure.ssd` for one family of importers. Both have the components (FMUs
    /// under `resources/`), their connected variables as connectors, the connections and
    /// the first parameter set bound at the system level (names "component.parameter").
    /// [`Importers::Standard`] adds nothing inside a component (OMSimulator refuses any
    /// other tag there) and gives the base step in OMSimulator's system annotation;
    /// [`Importers::Osp`] binds every set to each component (names relative to it, as ecos
    /// and libcosim read them, chosen by the set's name) and gives each component its
    /// step as an `osp:StepSizeHint`.
    pub fn ssd(&self, importers: Importers) -> String {
        let osp = importers == Importers::Osp;
        let mut x = String::new();
        x.push_str(r#"<?xml version="1.0" encoding="UTF-8"?>"#);
        let _ = write!(
            x,
            "\n<ssd:SystemStructureDescription xmlns:ssc=\"{SSC}\" xmlns:ssd=\"{SSD}\" {} version=\"1.0\" name=\"{}\">",
            if osp {
                format!("xmlns:osp=\"{OSP_SSP}\"")
            } else {
                format!("xmlns:oms=\"{OMS}\"")
            },
            esc(&self.name)
        );
        let _ = write!(
            x,
            "\n  <ssd:System name=\"{}\" description=\"{}\">",
            esc(&self.name),
            esc(&self.description)
        );
        if let Some(first) = self.parameter_sets.first() {
            let _ = write!(
                x,
                "\n    <ssd:ParameterBindings>\n      <ssd:ParameterBinding source=\"resources/{}.ssv\"/>\n    </ssd:ParameterBindings>",
                esc(&first.name)
            );
        }
        x.push_str("\n    <ssd:Elements>");
        for (i, c) in self.components.iter().enumerate() {
            let _ = write!(
                x,
                "\n      <ssd:Component name=\"{}\" type=\"application/x-fmu-sharedlibrary\" source=\"resources/{}.fmu\">\n        <ssd:Connectors>",
                esc(&c.name),
                c.model.name
            );
            for v in self.connectors(i) {
                let kind = if v.causality == Causality::Input {
                    "input"
                } else {
                    "output"
                };
                let _ = write!(
                    x,
                    "\n          <ssd:Connector name=\"{}\" kind=\"{kind}\"><ssc:Real/></ssd:Connector>",
                    v.name
                );
            }
            x.push_str("\n        </ssd:Connectors>");
            if osp && !self.parameter_sets.is_empty() {
                // every set, in the description's order, even where it has no value for
                // this component: libcosim, told no set's name, takes each component's
                // first, which must then be the same set for all
                x.push_str("\n        <ssd:ParameterBindings>");
                for set in &self.parameter_sets {
                    let _ = write!(
                        x,
                        "\n          <ssd:ParameterBinding source=\"{}\"/>",
                        esc(&Self::component_ssv_path(c, set))
                    );
                }
                x.push_str("\n        </ssd:ParameterBindings>");
                let _ = write!(
                    x,
                    "\n        <ssd:Annotations>\n          <ssc:Annotation type=\"{OSP_TYPE}\"><osp:StepSizeHint value=\"{}\"/></ssc:Annotation>\n        </ssd:Annotations>",
                    num(c.step)
                );
            }
            x.push_str("\n      </ssd:Component>");
        }
        x.push_str("\n    </ssd:Elements>\n    <ssd:Connections>");
        for c in &self.connections {
            let _ = write!(
                x,
                "\n      <ssd:Connection startElement=\"{}\" startConnector=\"{}\" endElement=\"{}\" endConnector=\"{}\"/>",
                esc(&self.components[c.source].name),
                c.output.name,
                esc(&self.components[c.target].name),
                c.input.name
            );
        }
        x.push_str("\n    </ssd:Connections>");
        if !osp {
            // OMSimulator takes the system's kind (weakly coupled: a fixed-step master) and
            // its step from here; it has no rate per component
            let _ = write!(
                x,
                "\n    <ssd:Annotations>\n      <ssc:Annotation type=\"{OMS_TYPE}\">\n        <oms:Annotations>\n          <oms:SimulationInformation>\n            <oms:FixedStepMaster description=\"oms-ma\" stepSize=\"{}\" relativeTolerance=\"0.0001\"/>\n          </oms:SimulationInformation>\n        </oms:Annotations>\n      </ssc:Annotation>\n    </ssd:Annotations>",
                num(self.base_step)
            );
        }
        x.push_str("\n  </ssd:System>");
        let _ = write!(
            x,
            "\n  <ssd:DefaultExperiment startTime=\"0\" stopTime=\"{}\"",
            num(self.stop_time)
        );
        if osp {
            // libcosim takes its base step from here
            let _ = write!(
                x,
                ">\n    <ssd:Annotations>\n      <ssc:Annotation type=\"{OSP_TYPE}\"><osp:Algorithm><osp:FixedStepAlgorithm baseStepSize=\"{}\"/></osp:Algorithm></ssc:Annotation>\n    </ssd:Annotations>\n  </ssd:DefaultExperiment>",
                num(self.base_step)
            );
        } else {
            // without an annotation here OMSimulator warns of "wrong/deprecated content";
            // its own names the result file a run writes when not told otherwise
            let _ = write!(
                x,
                ">\n    <ssd:Annotations>\n      <ssc:Annotation type=\"{OMS_TYPE}\">\n        <oms:Annotations>\n          <oms:SimulationInformation resultFile=\"{}_res.csv\" loggingInterval=\"0\" bufferSize=\"10\"/>\n        </oms:Annotations>\n      </ssc:Annotation>\n    </ssd:Annotations>\n  </ssd:DefaultExperiment>",
                esc(&self.name)
            );
        }
        x.push_str("\n</ssd:SystemStructureDescription>\n");
        x
    }

    /// Where a component's share of a parameter set goes in the OSP family's package.
    pub fn component_ssv_path(c: &Component, set: &ParameterSet) -> String {
        format!("resources/{}.{}.ssv", c.name, set.name)
    }

    /// A component's share of a parameter set, names relative to the component (the OSP
    /// family's binding); empty where the set has no value for it.
    pub fn component_ssv(&self, i: usize, set: &ParameterSet) -> String {
        let values: Vec<_> = set.values.iter().filter(|(k, _, _)| *k == i).collect();
        let mut x = String::new();
        let _ = write!(
            x,
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<ssv:ParameterSet xmlns:ssv=\"{SSV}\" version=\"1.0\" name=\"{}\" description=\"{}\">\n  <ssv:Parameters>",
            esc(&set.name),
            esc(&format!(
                "{} ({})",
                set.description, self.components[i].name
            ))
        );
        for (_, v, value) in values {
            let _ = write!(
                x,
                "\n    <ssv:Parameter name=\"{}\">{}</ssv:Parameter>",
                v.name,
                value.element("ssv:")
            );
        }
        x.push_str("\n  </ssv:Parameters>\n</ssv:ParameterSet>\n");
        x
    }

    /// The variables of a component that appear in connections, in declaration order.
    fn connectors(&self, i: usize) -> Vec<&'static Var> {
        self.components[i]
            .model
            .variables
            .iter()
            .filter(|v| {
                self.connections.iter().any(|c| {
                    (c.source == i && std::ptr::eq(c.output, *v))
                        || (c.target == i && std::ptr::eq(c.input, *v))
                })
            })
            .collect()
    }

    /// A parameter set as an SSP parameter value file; names are "component.parameter", as
    /// bound at the system level.
    pub fn ssv(&self, set: &ParameterSet) -> String {
        let mut x = String::new();
        let _ = write!(
            x,
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<ssv:ParameterSet xmlns:ssv=\"{SSV}\" version=\"1.0\" name=\"{}\" description=\"{}\">\n  <ssv:Parameters>",
            esc(&set.name),
            esc(&set.description)
        );
        for (c, v, value) in &set.values {
            let _ = write!(
                x,
                "\n    <ssv:Parameter name=\"{}.{}\">{}</ssv:Parameter>",
                esc(&self.components[*c].name),
                v.name,
                value.element("ssv:")
            );
        }
        x.push_str("\n  </ssv:Parameters>\n</ssv:ParameterSet>\n");
        x
    }

    /// An OspSystemStructure.xml: the FMI 2 FMUs at `fmu_dir` (a URI reference relative
    /// to the file), a step size per FMU, one parameter set as initial values.
    pub fn osp(&self, set: &ParameterSet, fmu_dir: &str) -> String {
        let mut x = String::new();
        let _ = write!(
            x,
            "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<!-- {}: {} (parameter set {}: {}). Written by the packaging command from systems/*.toml. -->\n<OspSystemStructure xmlns=\"{OSP}\" version=\"0.1\">\n  <StartTime>0.0</StartTime>\n  <BaseStepSize>{}</BaseStepSize>\n  <Algorithm>fixedStep</Algorithm>\n  <Simulators>",
            comment(&self.name),
            comment(&self.description),
            comment(&set.name),
            comment(&set.description),
            num(self.base_step)
        );
        for (i, c) in self.components.iter().enumerate() {
            let _ = write!(
                x,
                "\n    <Simulator name=\"{}\" source=\"{fmu_dir}/{}.fmu\" stepSize=\"{}\">",
                esc(&c.name),
                c.model.name,
                num(c.step)
            );
            let values: Vec<_> = set.values.iter().filter(|(k, _, _)| *k == i).collect();
            if !values.is_empty() {
                x.push_str("\n      <InitialValues>");
                for (_, v, value) in values {
                    let _ = write!(
                        x,
                        "\n        <InitialValue variable=\"{}\">{}</InitialValue>",
                        v.name,
                        value.element("")
                    );
                }
                x.push_str("\n      </InitialValues>\n    ");
            }
            x.push_str("</Simulator>");
        }
        x.push_str("\n  </Simulators>\n  <Connections>");
        for c in &self.connections {
            let _ = write!(
                x,
                "\n    <VariableConnection>\n      <Variable simulator=\"{}\" name=\"{}\"/>\n      <Variable simulator=\"{}\" name=\"{}\"/>\n    </VariableConnection>",
                esc(&self.components[c.source].name),
                c.output.name,
                esc(&self.components[c.target].name),
                c.input.name
            );
        }
        x.push_str("\n  </Connections>\n</OspSystemStructure>\n");
        x
    }
}

const SSC: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
const SSD: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
const SSV: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";
const OSP: &str = "http://opensimulationplatform.com/MSMI/OSPSystemStructure";
const OSP_SSP: &str = "http://opensimulationplatform.com/SSP/OSPAnnotations";
const OSP_TYPE: &str = "com.opensimulationplatform";
const OMS: &str =
    "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd";
const OMS_TYPE: &str = "org.openmodelica";

fn model_names() -> String {
    let names: Vec<&str> = eps_testbed::models::MODEL_TYPES
        .iter()
        .map(|m| m.name)
        .collect();
    names.join(", ")
}

fn variable(c: &Component, name: &str, what: &str) -> Result<&'static Var, String> {
    let vars: &'static [Var] = c.model.variables;
    c.model.var_index(name).map(|i| &vars[i]).ok_or_else(|| {
        format!(
            "{what}: {} ({}) has no variable '{name}'",
            c.name, c.model.name
        )
    })
}

fn parameter_set(
    name: &str,
    s: &SetFile,
    base: Option<&ParameterSet>,
    components: &[Component],
    find: &dyn Fn(&str, &str) -> Result<usize, String>,
) -> Result<ParameterSet, String> {
    let what = format!("parameter set '{name}'");
    let mut values: Vec<(usize, &'static Var, Value)> =
        base.map(|b| b.values.clone()).unwrap_or_default();
    let mut put = |c: usize, v: &'static Var, value: Value| match values
        .iter_mut()
        .find(|(k, x, _)| *k == c && std::ptr::eq(*x, v))
    {
        Some(e) => e.2 = value,
        None => values.push((c, v, value)),
    };
    let lookup = |key: &str| -> Result<(usize, &'static Var), String> {
        let (c, v) = key
            .split_once('.')
            .ok_or_else(|| format!("{what}: '{key}' is not 'component.parameter'"))?;
        let i = find(c, &what)?;
        let var = variable(&components[i], v, &what)?;
        if var.causality != Causality::Parameter {
            return Err(format!("{what}: {key} is not a parameter"));
        }
        Ok((i, var))
    };
    for (key, raw) in &s.values {
        let (i, var) = lookup(key)?;
        put(
            i,
            var,
            value(var, raw).map_err(|e| format!("{what}: {key} = {raw}: {e}"))?,
        );
    }
    if !s.scaled.is_empty() {
        let k = s
            .scale
            .filter(|k| k.is_finite() && *k > 0.0)
            .ok_or_else(|| format!("{what}: `scaled` needs a `scale` > 0"))?;
        for key in &s.scaled {
            let (i, var) = lookup(key)?;
            if !matches!(var.ty, VarType::Real) {
                return Err(format!(
                    "{what}: {key} is scaled but is not a Real parameter"
                ));
            }
            let raw = toml::Value::Float(k * var.start);
            put(
                i,
                var,
                value(var, &raw).map_err(|e| format!("{what}: {key} scaled by {k}: {e}"))?,
            );
        }
    }
    values.sort_by_key(|(c, v, _)| {
        let pos = components[*c]
            .model
            .variables
            .iter()
            .position(|x| std::ptr::eq(x, *v));
        (*c, pos)
    });
    Ok(ParameterSet {
        name: name.to_string(),
        description: s.description.clone(),
        values,
    })
}

/// A value of the parameter's type within its declared range (an enumeration's items).
fn value(var: &Var, raw: &toml::Value) -> Result<Value, String> {
    match var.ty {
        VarType::Real => {
            let x = match raw {
                toml::Value::Float(x) => *x,
                toml::Value::Integer(n) => *n as f64,
                _ => return Err("expected a number".into()),
            };
            let low = var.min.unwrap_or(f64::NEG_INFINITY);
            let high = var.max.unwrap_or(f64::INFINITY);
            if !(x.is_finite() && x >= low && x <= high) {
                return Err(format!("expected a finite value in [{low}, {high}]"));
            }
            Ok(Value::Real(x))
        }
        VarType::Integer | VarType::Enumeration(_) => {
            let toml::Value::Integer(n) = raw else {
                return Err("expected an integer".into());
            };
            if let VarType::Enumeration(e) = var.ty
                && e.item(*n).is_none()
            {
                return Err(format!("expected one of {}", e.allowed()));
            }
            Ok(Value::Integer(*n))
        }
        _ => Err(format!(
            "{} parameters are not supported in parameter sets",
            var.ty.name()
        )),
    }
}

/// Shortest text that reads back as the same f64.
fn num(x: f64) -> String {
    format!("{x:?}")
}

fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn comment(s: &str) -> String {
    s.replace("--", "- -")
}

#[cfg(test)]
mod tests {
    // unused where benches/rig.rs includes this file without a test harness
    #[allow(unused_imports)]
    use super::*;

    fn cornering() -> String {
        // the repository's root: this crate's, two folders up (benches/rig.rs compiles this
        // file in the root crate, whose folder it is)
        let here = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
        let root = here
            .ancestors()
            .find(|d| d.join("systems").is_dir())
            .unwrap();
        std::fs::read_to_string(root.join("systems/cornering.toml")).unwrap()
    }

    #[test]
    fn the_cornering_rig_parses_with_its_connections_and_sets() {
        let s = System::parse(&cornering()).unwrap();
        assert_eq!(s.components.len(), 7);
        assert!(s.connections.len() > 30);
        let names: Vec<&str> = s.parameter_sets.iter().map(|p| p.name.as_str()).collect();
        assert_eq!(names, ["nominal", "uncertain"]);
        // the uncertain set is the nominal one with seven plant parameters 1.2 times
        // their declared defaults
        let (nom, unc) = (&s.parameter_sets[0], &s.parameter_sets[1]);
        assert_eq!(unc.values.len(), nom.values.len() + 7);
        for (c, v, x) in &unc.values {
            match nom
                .values
                .iter()
                .find(|(k, w, _)| k == c && std::ptr::eq(*w, *v))
            {
                Some((_, _, y)) => assert_eq!(x, y),
                None => assert_eq!(*x, Value::Real(1.2 * v.start), "{}", v.name),
            }
        }
    }

    /// OMSimulator refuses any tag in a component but connectors, geometry and parameter
    /// bindings; ecos reads a component's step and sets only from there.
    #[test]
    fn each_importer_family_gets_what_it_reads() {
        let s = System::parse(&cornering()).unwrap();
        let standard = s.ssd(Importers::Standard);
        let osp = s.ssd(Importers::Osp);
        for c in &s.components {
            let open = format!("<ssd:Component name=\"{}\"", c.name);
            let body = |x: &str| {
                let from = x.find(&open).unwrap();
                let to = from + x[from..].find("</ssd:Component>").unwrap();
                x[from..to].to_string()
            };
            let part = body(&standard);
            assert!(
                !part.contains("Annotations") && !part.contains("ParameterBindings"),
                "{part}"
            );
            let part = body(&osp);
            assert!(
                part.contains(&format!("<osp:StepSizeHint value=\"{}\"/>", num(c.step))),
                "{part}"
            );
        }
        assert!(
            standard.contains("<oms:FixedStepMaster description=\"oms-ma\" stepSize=\"0.001\"")
        );
        assert!(osp.contains("<osp:FixedStepAlgorithm baseStepSize=\"0.001\"/>"));
        // the plant has values only in the uncertain set, and both are bound to it,
        // nominal (empty) first: the set an importer takes when told no name
        let plant = s.components.iter().position(|c| c.name == "plant").unwrap();
        assert!(
            !s.component_ssv(plant, &s.parameter_sets[0])
                .contains("<ssv:Parameter ")
        );
        let part = s.component_ssv(plant, &s.parameter_sets[1]);
        assert!(
            part.contains("name=\"uncertain\"")
                && part.contains("<ssv:Parameter name=\"rackMass\">")
        );
        let nominal = osp.find("source=\"resources/plant.nominal.ssv\"").unwrap();
        let uncertain = osp
            .find("source=\"resources/plant.uncertain.ssv\"")
            .unwrap();
        assert!(nominal < uncertain);
    }

    /// Each mistake is refused with a message naming the entry and what is allowed.
    #[test]
    fn mistakes_are_refused_with_what_is_allowed() {
        let base = cornering();
        let cases = [
            (
                "\"driver.driverTorque -> plant.driverTorque\"",
                "\"driver.driverTorque -> plant.driverTorqe\"",
                "has no variable 'driverTorqe'",
            ),
            (
                "\"driver.driverTorque -> plant.driverTorque\"",
                "\"plant.driverTorque -> driver.driverTorque\"",
                "is not an output",
            ),
            (
                "\"driver.driverTorque -> plant.driverTorque\"",
                "\"driver.driverTorque plant.driverTorque\"",
                "expected 'source.output -> target.input'",
            ),
            (
                "\"driver.driverTorque -> plant.driverTorque\"",
                "\"driver.driverTorque -> plant.driverTorque\", \"vehicle.yawRate -> plant.driverTorque\"",
                "already has a source",
            ),
            ("model = \"Vehicle\"", "model = \"Car\"", "no model 'Car'"),
            (
                "step = 0.005",
                "step = 0.0055",
                "not a whole multiple of baseStep",
            ),
            (
                "\"driver.driverMode\" = 2",
                "\"driver.driverMode\" = 4",
                "expected one of 1 (angleTracking), 2 (pathFollowing), 3 (pathFollowingNeuromuscular)",
            ),
            (
                "\"driver.driverMode\" = 2",
                "\"driver.driverMode\" = 2.0",
                "expected an integer",
            ),
            (
                "\"vehicle.longitudinalSpeedInitial\" = 25.0",
                "\"vehicle.longitudinalSpeedInitial\" = 150.0",
                "expected a finite value in [-20, 100]",
            ),
            (
                "\"vehicle.longitudinalSpeedInitial\" = 25.0",
                "\"vehicle.longitudinalSpeed\" = 25.0",
                "is not a parameter",
            ),
            (
                "base = \"nominal\"",
                "base = \"nominall\"",
                "no base set 'nominall'",
            ),
        ];
        for (from, to, expected) in cases {
            assert!(base.contains(from), "{from}");
            let text = base.replacen(from, to, 1);
            let err = System::parse(&text)
                .err()
                .unwrap_or_else(|| panic!("{to} was accepted"));
            assert!(err.contains(expected), "{to}: {err}");
        }
    }
}
