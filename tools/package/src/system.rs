//! A rig described in `systems/<name>.toml` (FMUs, rates, connections, parameter sets),
//! read by crates/system (the compiled master's reader too), checked against the models'
//! variable declarations and written out for other masters:
//! an SSP 1.0 package (`SystemStructure.ssd`, the FMI 2 FMUs, one `.ssv` per parameter
//! set) and OSP libcosim system structures (one per parameter set, a step size per FMU).
//! The fmpy masters of `python/eps/system.py` read the same file.

use std::fmt::Write as _;

use eps_system::{Description, Interface};
use eps_testbed::models::{Causality, ModelType, Var, VarType, model_type};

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

#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i64),
    Boolean(bool),
    String(String),
}

impl Value {
    /// `<{prefix}Real value="…"/>` (or Integer, Boolean, String): the value element of an
    /// SSV parameter (prefix "ssv:") and of an OSP initial value (no prefix).
    fn element(&self, prefix: &str) -> String {
        match self {
            Value::Real(r) => format!("<{prefix}Real value=\"{}\"/>", num(*r)),
            Value::Integer(n) => format!("<{prefix}Integer value=\"{n}\"/>"),
            Value::Boolean(b) => format!("<{prefix}Boolean value=\"{b}\"/>"),
            Value::String(t) => format!("<{prefix}String value=\"{}\"/>", esc(t)),
        }
    }
}

pub struct ParameterSet {
    pub name: String,
    pub description: String,
    /// (component index, parameter, value), in component then declaration order.
    pub values: Vec<(usize, &'static Var, Value)>,
    /// (component index, step) where the set steps a component at another rate
    pub steps: Vec<(usize, f64)>,
}

impl ParameterSet {
    /// A component's step under this set: its own where it has one, else the description's.
    pub fn step(&self, i: usize, c: &Component) -> f64 {
        self.steps
            .iter()
            .find(|(k, _)| *k == i)
            .map_or(c.step, |(_, step)| *step)
    }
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
    /// Parses and checks a description (with the reader the compiled master uses too,
    /// crates/system), against the models' declarations; errors name the file's entry and
    /// what is allowed.
    pub fn parse(text: &str) -> Result<System, String> {
        let d = Description::parse(text)?;
        let mut models: Vec<&'static ModelType> = Vec::new();
        for c in &d.components {
            models.push(model_type(&c.model).map(|e| &**e).ok_or_else(|| {
                format!(
                    "component '{}': no model '{}' (there are {})",
                    c.name,
                    c.model,
                    model_names()
                )
            })?);
        }
        let sets = d.resolve(&Declarations(&models))?;
        let var = |c: usize, name: &str| -> &'static Var {
            let vars: &'static [Var] = models[c].variables;
            &vars[models[c].var_index(name).expect("resolved")]
        };
        let mut parameter_sets = Vec::new();
        for s in sets {
            let mut values = Vec::new();
            for (c, name, value) in s.values {
                let v = match value {
                    eps_system::Value::Real(x) => Value::Real(x),
                    eps_system::Value::Integer(n) => Value::Integer(n),
                    eps_system::Value::Boolean(b) => Value::Boolean(b),
                    eps_system::Value::String(t) => Value::String(t),
                };
                values.push((c, var(c, &name), v));
            }
            parameter_sets.push(ParameterSet {
                name: s.name,
                description: s.description,
                values,
                steps: s.steps,
            });
        }
        let connections = d
            .connections
            .iter()
            .map(|k| Connection {
                source: k.source,
                output: var(k.source, &k.output),
                target: k.target,
                input: var(k.target, &k.input),
            })
            .collect();
        let components = d
            .components
            .into_iter()
            .zip(models)
            .map(|(c, model)| Component {
                name: c.name,
                model,
                step: c.step,
            })
            .collect();
        Ok(System {
            name: d.name,
            description: d.description,
            base_step: d.base_step,
            stop_time: d.stop_time,
            components,
            connections,
            parameter_sets,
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
    /// to the file), a step size per FMU (the set's where it has its own), one parameter
    /// set as initial values.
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
                num(set.step(i, c))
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

/// The models' declarations as the description reader sees them. The SSP and OSP files
/// carry Real and Integer (enumeration) parameters, so a set holds no other type.
struct Declarations<'a>(&'a [&'static ModelType]);

impl Interface for Declarations<'_> {
    fn variable(&self, component: usize, name: &str) -> Option<eps_system::Variable> {
        let model = self.0[component];
        let index = model.var_index(name)?;
        let v = &model.variables[index];
        Some(eps_system::Variable {
            causality: match v.causality {
                Causality::Parameter => eps_system::Causality::Parameter,
                Causality::Input => eps_system::Causality::Input,
                Causality::Output => eps_system::Causality::Output,
                other => eps_system::Causality::Other(format!("{other:?}")),
            },
            ty: match v.ty {
                VarType::Real => eps_system::Type::Real,
                VarType::Integer => eps_system::Type::Integer,
                VarType::Boolean => eps_system::Type::Boolean,
                VarType::String => eps_system::Type::String,
                VarType::Enumeration(e) => eps_system::Type::Enumeration(
                    e.items
                        .iter()
                        .map(|i| (i.name.to_string(), i64::from(i.value)))
                        .collect(),
                ),
            },
            start: Some(v.start),
            min: v.min,
            max: v.max,
            index,
        })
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
    use super::*;

    fn cornering() -> String {
        // the repository's root, above this crate's folder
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
