//! What a run is asked to do, from the command line or from the Python layer, resolved
//! against the rig's FMUs into a [`Setup`]: every name checked, every value typed, before
//! any FMU is instantiated.

use std::path::PathBuf;

use eps_system::{Description, Literal};

use crate::master::{Limit, Scheme, Setup, Until};
use crate::rig::{FmuCache, Port, Rig};

pub struct Request {
    pub description: Description,
    pub fmi: u32,
    /// the packaged FMUs: `<fmu_dir>/fmi<v>/<model>.fmu`
    pub fmu_dir: PathBuf,
    /// FMU files of one's own, by component
    pub fmus: Vec<(String, PathBuf)>,
    /// the parameter set; None: `nominal` where the description has one
    pub set: Option<String>,
    pub params: Vec<(String, Literal)>,
    /// convert values as the Python layer's fmpy master does (its requests)
    pub lenient: bool,
    /// (target parameter, source variable), both "component.variable"
    pub param_from: Vec<(String, String)>,
    pub stop: Option<f64>,
    pub scheme: Scheme,
    /// None: every connected output
    pub record: Option<Vec<String>>,
    pub sample: usize,
    /// ("c.x" or "c.x-d.y", bound)
    pub limits: Vec<(String, f64)>,
    pub limits_from: f64,
    pub limits_every: usize,
    /// ("c.x", at least (>=) or at most (<=), value)
    pub until: Option<(String, bool, f64)>,
    pub realtime: bool,
    /// with `realtime`: sleep, then spin (true), or only sleep
    pub spin: bool,
    pub logging_on: bool,
    pub trace: Option<PathBuf>,
}

impl Request {
    pub fn new(description: Description, fmu_dir: PathBuf) -> Request {
        Request {
            description,
            fmi: 2,
            fmu_dir,
            fmus: Vec::new(),
            set: None,
            params: Vec::new(),
            lenient: false,
            param_from: Vec::new(),
            stop: None,
            scheme: Scheme::GaussSeidel,
            record: None,
            sample: 1,
            limits: Vec::new(),
            limits_from: 0.0,
            limits_every: 1,
            until: None,
            realtime: false,
            spin: true,
            logging_on: false,
            trace: None,
        }
    }
}

/// The rig with its FMUs and the run's setup; errors say what is wrong, naming it.
pub fn prepare(r: Request, cache: &mut FmuCache) -> Result<(Rig, Setup), String> {
    if r.fmi != 2 && r.fmi != 3 {
        return Err(format!("--fmi {}: allowed 2, 3", r.fmi));
    }
    let stop = r.stop.unwrap_or(r.description.stop_time);
    if !(stop.is_finite() && stop > 0.0) {
        return Err(format!("--stop {stop}: expected a time > 0 s"));
    }
    if r.sample < 1 {
        return Err("--sample 0: expected a whole number of base steps, at least 1".into());
    }
    if r.limits_every < 1 {
        return Err("--limits-every 0: expected a whole number of base steps, at least 1".into());
    }
    if !(r.limits_from.is_finite() && r.limits_from >= 0.0) {
        return Err(format!(
            "--limits-from {}: expected a time ≥ 0 s",
            r.limits_from
        ));
    }
    let set = match r.set {
        Some(s) if s == "none" => None,
        Some(s) => Some(s),
        None => r
            .description
            .set_names()
            .contains(&"nominal")
            .then(|| "nominal".to_string()),
    };
    // the set's own steps (the Observer at 1 ms for the virtual torque sensor)
    let mut description = r.description;
    if let Some(name) = &set {
        description.step_as(name);
    }
    let rig = Rig::new(description, r.fmi, &r.fmu_dir, &r.fmus, cache)?;
    let values = rig.values(set.as_deref(), &r.params, r.lenient)?;
    let mut param_from = Vec::new();
    for (target, source) in &r.param_from {
        let what = "--param-from";
        let t = rig.real_port(target, what)?;
        let tv = rig.variable(&t);
        if tv.causality != "parameter" {
            return Err(format!(
                "{what} {target}={source}: {} of {} is not a parameter",
                tv.name,
                rig.label(t.component)
            ));
        }
        let s = rig.real_port(source, what)?;
        if s.component == t.component {
            return Err(format!(
                "{what} {target}={source}: a parameter is taken from another component"
            ));
        }
        param_from.push((t, s));
    }
    let mut order_check: Vec<(usize, usize)> = param_from
        .iter()
        .map(|(t, s)| (t.component, s.component))
        .collect();
    // a circle of components each taking a parameter from the next cannot be initialised
    while !order_check.is_empty() {
        let before = order_check.len();
        let targets: Vec<usize> = order_check.iter().map(|(t, _)| *t).collect();
        order_check.retain(|(_, s)| targets.contains(s));
        if order_check.len() == before {
            let names: Vec<&str> = order_check.iter().map(|(t, _)| rig.name(*t)).collect();
            return Err(format!(
                "--param-from: {} take parameters from each other in a circle",
                names.join(", ")
            ));
        }
    }
    let record: Vec<Port> = match &r.record {
        Some(list) => list
            .iter()
            .map(|x| rig.real_port(x, "--record"))
            .collect::<Result<_, _>>()?,
        None => {
            let mut out: Vec<Port> = Vec::new();
            for k in &rig.description.connections {
                let text = format!("{}.{}", rig.name(k.source), k.output);
                let p = rig.real_port(&text, "a connection")?;
                if !out
                    .iter()
                    .any(|q| q.component == p.component && q.index == p.index)
                {
                    out.push(p);
                }
            }
            out
        }
    };
    let mut limits = Vec::new();
    for (expr, bound) in &r.limits {
        if bound.is_nan() || *bound < 0.0 {
            return Err(format!("--limit {expr}={bound}: expected a bound ≥ 0"));
        }
        let (signal, minus) = match rig.real_port(expr, "--limit") {
            Ok(p) => (p, None),
            Err(whole) => {
                // "a.x-b.y": the difference of two signals
                let split = expr.match_indices('-').find_map(|(i, _)| {
                    let (a, b) = (&expr[..i], &expr[i + 1..]);
                    Some((
                        rig.real_port(a, "--limit").ok()?,
                        rig.real_port(b, "--limit").ok()?,
                    ))
                });
                match split {
                    Some((a, b)) => (a, Some(b)),
                    None => return Err(whole),
                }
            }
        };
        limits.push(Limit {
            signal,
            minus,
            bound: *bound,
        });
    }
    let until = match &r.until {
        None => None,
        Some((signal, at_least, value)) => {
            if value.is_nan() {
                return Err(format!("--until {signal}: the value is not a number"));
            }
            Some(Until {
                signal: rig.real_port(signal, "--until")?,
                at_least: *at_least,
                value: *value,
            })
        }
    };
    let setup = Setup {
        values,
        param_from,
        stop,
        scheme: r.scheme,
        record,
        sample: r.sample,
        limits,
        limits_from: r.limits_from,
        limits_every: r.limits_every,
        until,
        realtime: r.realtime,
        spin: r.spin,
        logging_on: r.logging_on,
        trace: r.trace,
    };
    Ok((rig, setup))
}
