//! The whole rig through the C ABI: paper Case 1 (parking) as `systems/parking.toml`
//! describes it (EpsPlant, HardwareAdapter with its simulated rig, Observer,
//! LoadController, FrontAssembly, Driver), loaded from the packaged `.so` files like a
//! native master (libcosim, Simulink, a real-time target) loads them, stepped at the
//! description's rates (plant, adapter, controller 1 ms; observer 5 ms; driver and front
//! assembly 10 ms) with the Gauss-Seidel schedule of `python/eps/system.py` (so of
//! `parking.run`), built from the description and the models' declared feedthrough, and
//! timed. `--adapter none` runs `parking.run`'s ideal sensors instead (five FMUs, the
//! measured signals straight from the plant), in that master's hand-ordered loop.
//!
//! ```text
//! cargo bench --bench rig [-- --fmi 2|3] [--adapter simulated|none] [--stop S] [--csv FILE]
//!                          [--repeats N] [--set NAME]
//! ```
//!
//! It prints the simulated-to-wall-time ratio (the best of `--repeats` runs, default 5).
//! `--csv` writes every recorded signal of the (last) run with full precision; the Python
//! test `test_native_rig.py` compares it with the fmpy run, value for value. `--set` is
//! the description's parameter set (default `nominal`).

#[path = "../tests/common/mod.rs"]
mod common;
// the packaging's reader of systems/*.toml: the bench checks and runs the same description
#[allow(dead_code)]
#[path = "../tools/package/src/system.rs"]
mod system;

use std::io::Write;
use std::ptr::{null, null_mut};
use std::time::Instant;

use common::{Unpacked, cstr, file_uri, fmi2, fmi3};
use eps_testbed::models::{Causality, model_type};
use fmi_sys::fmi2::{Fmi2Binding, fmi2Component, fmi2Type_fmi2CoSimulation};
use fmi_sys::fmi3::{Fmi3Binding, fmi3Instance};
use system::{System, Value};

// the ideal-sensor loop's rates (parking.run's, from the same description)
const H: f64 = 1e-3;
const OBSERVER_EVERY: usize = 5;
const SLOW_EVERY: usize = 10;

/// One FMU instance, either version, addressed by value references.
trait Fmu {
    fn set(&mut self, vrs: &[u32], values: &[f64]);
    fn get(&mut self, vrs: &[u32], values: &mut [f64]);
    /// doStep from the instance's own time, which advances by `h` (as `Slave.step`).
    fn step(&mut self, h: f64);
}

fn check(what: &str, status: u32) {
    assert!(status <= 1, "{what} returned status {status}");
}

struct Fmu2 {
    b: Fmi2Binding,
    c: fmi2Component,
    time: f64,
}

impl Fmu2 {
    fn new(model: &str, name: &str, params: &[(u32, f64)]) -> Fmu2 {
        let (b, u): (Fmi2Binding, Unpacked) = fmi2(model);
        let n = cstr(name);
        let g = cstr(&u.token);
        let r = cstr(&file_uri(&u.dir.join("resources")));
        // SAFETY: valid NUL-terminated strings and a static callback struct.
        let c = unsafe {
            b.fmi2Instantiate(
                n.as_ptr(),
                fmi2Type_fmi2CoSimulation,
                g.as_ptr(),
                r.as_ptr(),
                common::callbacks2(),
                0,
                0,
            )
        };
        assert!(!c.is_null(), "{model}: instantiate failed");
        // SAFETY: live instance; arrays of matching length.
        unsafe {
            check(
                "setupExperiment",
                b.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0),
            );
            check("enterInitializationMode", b.fmi2EnterInitializationMode(c));
            for (vr, x) in params {
                check("setReal", b.fmi2SetReal(c, vr, 1, x));
            }
            check("exitInitializationMode", b.fmi2ExitInitializationMode(c));
        }
        Fmu2 { b, c, time: 0.0 }
    }
}

impl Fmu for Fmu2 {
    fn set(&mut self, vrs: &[u32], values: &[f64]) {
        // SAFETY: live instance; `values` has one value per reference.
        check("fmi2SetReal", unsafe {
            self.b
                .fmi2SetReal(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr())
        });
    }
    fn get(&mut self, vrs: &[u32], values: &mut [f64]) {
        // SAFETY: as above, `values` writable.
        check("fmi2GetReal", unsafe {
            self.b
                .fmi2GetReal(self.c, vrs.as_ptr(), vrs.len(), values.as_mut_ptr())
        });
    }
    fn step(&mut self, h: f64) {
        // SAFETY: live instance.
        check("fmi2DoStep", unsafe {
            self.b.fmi2DoStep(self.c, self.time, h, 1)
        });
        self.time += h;
    }
}

impl Drop for Fmu2 {
    fn drop(&mut self) {
        // SAFETY: live instance, freed once.
        unsafe {
            self.b.fmi2Terminate(self.c);
            self.b.fmi2FreeInstance(self.c);
        }
    }
}

struct Fmu3 {
    b: Fmi3Binding,
    c: fmi3Instance,
    time: f64,
}

impl Fmu3 {
    fn new(model: &str, name: &str, params: &[(u32, f64)]) -> Fmu3 {
        let (b, u): (Fmi3Binding, Unpacked) = fmi3(model);
        let n = cstr(name);
        let t = cstr(&u.token);
        let r = cstr(&u.dir.join("resources").display().to_string());
        // SAFETY: valid strings; no logger (NULL environment and callback).
        let c = unsafe {
            b.fmi3InstantiateCoSimulation(
                n.as_ptr(),
                t.as_ptr(),
                r.as_ptr(),
                false,
                false,
                false,
                false,
                null(),
                0,
                null_mut(),
                None,
                None,
            )
        };
        assert!(!c.is_null(), "{model}: instantiate failed");
        // SAFETY: live instance; arrays of matching length.
        unsafe {
            check(
                "enterInitializationMode",
                b.fmi3EnterInitializationMode(c, false, 0.0, 0.0, false, 0.0),
            );
            for (vr, x) in params {
                check("setFloat64", b.fmi3SetFloat64(c, vr, 1, x, 1));
            }
            check("exitInitializationMode", b.fmi3ExitInitializationMode(c));
        }
        Fmu3 { b, c, time: 0.0 }
    }
}

impl Fmu for Fmu3 {
    fn set(&mut self, vrs: &[u32], values: &[f64]) {
        // SAFETY: live instance; `values` has one value per reference.
        check("fmi3SetFloat64", unsafe {
            self.b.fmi3SetFloat64(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
                values.len(),
            )
        });
    }
    fn get(&mut self, vrs: &[u32], values: &mut [f64]) {
        // SAFETY: as above, `values` writable.
        check("fmi3GetFloat64", unsafe {
            self.b.fmi3GetFloat64(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_mut_ptr(),
                values.len(),
            )
        });
    }
    fn step(&mut self, h: f64) {
        let (mut ev, mut term, mut early, mut last) = (false, false, false, 0.0);
        // SAFETY: live instance, writable flags.
        check("fmi3DoStep", unsafe {
            self.b.fmi3DoStep(
                self.c, self.time, h, true, &mut ev, &mut term, &mut early, &mut last,
            )
        });
        self.time += h;
    }
}

impl Drop for Fmu3 {
    fn drop(&mut self) {
        // SAFETY: live instance, freed once.
        unsafe {
            self.b.fmi3Terminate(self.c);
            self.b.fmi3FreeInstance(self.c);
        }
    }
}

fn vrs(model: &str, names: &[&str]) -> Vec<u32> {
    let m = model_type(model).unwrap();
    names
        .iter()
        .map(|n| m.var_index(n).unwrap_or_else(|| panic!("{model}: no {n}")) as u32)
        .collect()
}

const PLANT_OUT: [&str; 7] = [
    "steeringWheelAngle",
    "steeringWheelSpeed",
    "rackPosition",
    "rackSpeed",
    "torsionBarTorque",
    "rackForce",
    "loadMotorAngle",
];
const OBS_OUT: [&str; 6] = [
    "steeringWheelSpeedEstimated",
    "steeringWheelAngleEstimated",
    "rackSpeedEstimated",
    "rackPositionEstimated",
    "driverTorqueEstimated",
    "rackForceEstimated",
];

/// The recorded columns, as `parking.run` names them.
fn names() -> Vec<&'static str> {
    let mut n = vec![
        "time",
        "steeringWheelAngleReference",
        "driverTorque",
        "rackForceReference",
        "loadCurrentReference",
    ];
    n.extend_from_slice(&PLANT_OUT[..6]);
    n.extend_from_slice(&OBS_OUT);
    n.extend_from_slice(&common::ADAPTER_OUT);
    n
}

type Make = fn(&str, &str, &[(u32, f64)]) -> Box<dyn Fmu>;

/// The columns the simulated-adapter run records, by component, in `parking.run`'s order
/// (`names()`).
const RECORD: [(&str, &[&str]); 6] = [
    ("driver", &["steeringWheelAngleReference", "driverTorque"]),
    ("frontAssembly", &["rackForceReference"]),
    ("loadController", &["loadCurrentReference"]),
    ("plant", PLANT_OUT_6),
    ("observer", &OBS_OUT),
    ("hardwareAdapter", &common::ADAPTER_OUT),
];
// the plant's recorded outputs: all but the load-motor angle
const PLANT_OUT_6: &[&str] = PLANT_OUT.split_at(6).0;

/// One visit of the Gauss-Seidel schedule: set these inputs of a component (from these
/// sources), then read these of its outputs.
struct Visit {
    comp: usize,
    inputs: Vec<u32>,
    from: Vec<usize>,
    outputs: Vec<u32>,
    into: Vec<usize>,
}

/// A description in the Gauss-Seidel master of `python/eps/system.py`, built the
/// same way: at each base step every output is read after the inputs it depends on (the
/// models' declared feedthrough) are set from their sources, in that dependency order, one
/// visit per run of consecutive outputs of a component; then each component that is due
/// has its other inputs set and steps. A component's inputs are set and its outputs read
/// only at its own communication points. Returns the recorded rows and the loop's wall time.
fn described(make: Make, sys: &System, set: &str, stop: f64, record: bool) -> (Vec<Vec<f64>>, f64) {
    let n = sys.components.len();
    let set = sys
        .parameter_sets
        .iter()
        .find(|p| p.name == set)
        .unwrap_or_else(|| panic!("no parameter set '{set}' in {}", sys.name));
    let mut fmus: Vec<Box<dyn Fmu>> = Vec::with_capacity(n);
    for (i, c) in sys.components.iter().enumerate() {
        let params: Vec<(u32, f64)> = set
            .values
            .iter()
            .filter(|(k, _, _)| *k == i)
            .map(|(_, v, x)| {
                let vr = c.model.var_index(v.name).unwrap() as u32;
                match x {
                    Value::Real(r) => (vr, *r),
                    Value::Integer(_) => panic!(
                        "{}.{}: this master sets Real start values only",
                        c.name, v.name
                    ),
                }
            })
            .collect();
        fmus.push(make(c.model.name, &c.name, &params));
    }
    let every: Vec<usize> = sys
        .components
        .iter()
        .map(|c| (c.step / sys.base_step).round() as usize)
        .collect();
    // a value slot per (component, output) read
    let mut slots: Vec<(usize, &'static str)> = Vec::new();
    let slot = |slots: &mut Vec<(usize, &'static str)>, c: usize, x: &'static str| {
        slots.iter().position(|s| *s == (c, x)).unwrap_or_else(|| {
            slots.push((c, x));
            slots.len() - 1
        })
    };
    let source = |c: usize, input: &str| {
        sys.connections
            .iter()
            .find(|k| k.target == c && k.input.name == input)
            .map(|k| (k.source, k.output.name))
    };
    let mut needed: Vec<Vec<&'static str>> = vec![Vec::new(); n];
    for k in &sys.connections {
        if !needed[k.source].contains(&k.output.name) {
            needed[k.source].push(k.output.name);
        }
    }
    for (comp, names) in RECORD {
        let c = sys.components.iter().position(|x| x.name == comp).unwrap();
        for x in names {
            if !needed[c].contains(x) {
                needed[c].push(x);
            }
        }
    }
    let deps = |c: usize, x: &str| -> Vec<&'static str> {
        let m = sys.components[c].model;
        let v = &m.variables[m.var_index(x).unwrap()];
        assert_eq!(v.causality, Causality::Output);
        v.depends_on
            .iter()
            .copied()
            .filter(|i| source(c, i).is_some())
            .collect()
    };
    // the visits, as system.py builds them: each reads the outputs of one component that
    // can be read (the inputs they depend on have sources read already), after setting
    // every input whose source has been read; a component is visited when all its
    // outputs can be read, if one can, else the first with a readable output
    let mut done: Vec<(usize, &'static str)> = Vec::new();
    let mut pending = needed.clone();
    let mut set_early: Vec<Vec<&'static str>> = vec![Vec::new(); n];
    let mut plan: Vec<(usize, Vec<&'static str>, Vec<&'static str>)> = Vec::new();
    while pending.iter().any(|p| !p.is_empty()) {
        let readable = |done: &Vec<(usize, &'static str)>, c: usize, x: &str| {
            deps(c, x)
                .iter()
                .all(|i| done.contains(&source(c, i).unwrap()))
        };
        let full = (0..n)
            .find(|&c| !pending[c].is_empty() && pending[c].iter().all(|x| readable(&done, c, x)));
        let some = (0..n).find(|&c| pending[c].iter().any(|x| readable(&done, c, x)));
        let c = full
            .or(some)
            .unwrap_or_else(|| panic!("{}: an algebraic loop", sys.name));
        let outs: Vec<&'static str> = pending[c]
            .iter()
            .copied()
            .filter(|x| readable(&done, c, x))
            .collect();
        let new: Vec<&'static str> = sys
            .connections
            .iter()
            .filter(|k| {
                k.target == c
                    && !set_early[c].contains(&k.input.name)
                    && done.contains(&(k.source, k.output.name))
            })
            .map(|k| k.input.name)
            .collect();
        set_early[c].extend(new.iter().copied());
        done.extend(outs.iter().map(|x| (c, *x)));
        pending[c].retain(|x| !outs.contains(x));
        plan.push((c, new, outs));
    }
    let vr = |c: usize, x: &str| sys.components[c].model.var_index(x).unwrap() as u32;
    // the value slots of the sources of some inputs of a component
    let sources_of = |slots: &mut Vec<(usize, &'static str)>, c: usize, inputs: &[&'static str]| {
        inputs
            .iter()
            .map(|i| {
                let (sc, sx) = source(c, i).unwrap();
                slot(slots, sc, sx)
            })
            .collect::<Vec<usize>>()
    };
    let mut visits = Vec::new();
    for (c, ins, outs) in plan {
        let from = sources_of(&mut slots, c, &ins);
        let into = outs.iter().map(|x| slot(&mut slots, c, x)).collect();
        visits.push(Visit {
            comp: c,
            inputs: ins.iter().map(|i| vr(c, i)).collect(),
            from,
            outputs: outs.iter().map(|x| vr(c, x)).collect(),
            into,
        });
    }
    // the inputs no output depends on: set just before the component steps
    let late: Vec<(Vec<u32>, Vec<usize>)> = (0..n)
        .map(|c| {
            let inputs: Vec<&'static str> = sys
                .connections
                .iter()
                .filter(|k| k.target == c && !set_early[c].contains(&k.input.name))
                .map(|k| k.input.name)
                .collect();
            let from = sources_of(&mut slots, c, &inputs);
            (inputs.iter().map(|i| vr(c, i)).collect(), from)
        })
        .collect();
    let columns: Vec<usize> = RECORD
        .iter()
        .flat_map(|(comp, names)| {
            let c = sys.components.iter().position(|x| x.name == *comp).unwrap();
            names.iter().map(move |x| (c, *x))
        })
        .map(|(c, x)| slots.iter().position(|s| *s == (c, x)).unwrap())
        .collect();
    let mut value = vec![0.0; slots.len()];
    let mut buf = vec![0.0; 64];
    let steps = (stop / sys.base_step).round() as usize;
    let mut rows = Vec::with_capacity(if record { steps + 1 } else { 0 });
    let wall = Instant::now();
    for k in 0..=steps {
        for v in &visits {
            if k % every[v.comp] != 0 {
                continue;
            }
            if !v.inputs.is_empty() {
                for (j, s) in v.from.iter().enumerate() {
                    buf[j] = value[*s];
                }
                fmus[v.comp].set(&v.inputs, &buf[..v.inputs.len()]);
            }
            fmus[v.comp].get(&v.outputs, &mut buf[..v.outputs.len()]);
            for (j, s) in v.into.iter().enumerate() {
                value[*s] = buf[j];
            }
        }
        if record {
            let mut row = Vec::with_capacity(columns.len() + 1);
            row.push(k as f64 * sys.base_step);
            row.extend(columns.iter().map(|s| value[*s]));
            rows.push(row);
        }
        if k == steps {
            break;
        }
        for c in 0..n {
            if k % every[c] != 0 {
                continue;
            }
            let (inputs, from) = &late[c];
            if !inputs.is_empty() {
                for (j, s) in from.iter().enumerate() {
                    buf[j] = value[*s];
                }
                fmus[c].set(inputs, &buf[..inputs.len()]);
            }
            fmus[c].step(every[c] as f64 * sys.base_step);
        }
    }
    (rows, wall.elapsed().as_secs_f64())
}

/// `parking.py`'s ideal rack sensor on the load motor (screwLead / beltRatio / 2π), the
/// same expression so that the same double results.
const RACK_PER_RADIAN: f64 = 0.005 / 3.0 / (2.0 * std::f64::consts::PI);

/// Case 1 with ideal sensors (`parking.run(adapter="none")`): the schedule of that
/// hand-ordered loop call for call, the rack force read after the currents are set.
fn ideal_sensors(make: Make, stop: f64, record: bool) -> (Vec<Vec<f64>>, f64) {
    let mut plant = make("EpsPlant", "plant", &[]);
    let mut gain = [0.0];
    plant.get(&vrs("EpsPlant", &["loadForceGain"]), &mut gain);
    let mut fa = make("FrontAssembly", "frontAssembly", &[]);
    let mut obs = make("Observer", "observer", &[]);
    let mut ctl = make(
        "LoadController",
        "loadController",
        &[(vrs("LoadController", &["loadForceGain"])[0], gain[0])],
    );
    let mut drv = make("Driver", "driver", &[]);

    let plant_out = vrs("EpsPlant", &PLANT_OUT);
    let plant_in = vrs(
        "EpsPlant",
        &["driverTorque", "assistCurrent", "loadCurrent"],
    );
    let rack_force = vrs("EpsPlant", &["rackForce"]);
    let drv_in = vrs("Driver", &["steeringWheelAngle", "steeringWheelSpeed"]);
    let drv_out = vrs("Driver", &["driverTorque", "steeringWheelAngleReference"]);
    let fa_in = vrs("FrontAssembly", &["rackPosition", "rackSpeed"]);
    let fa_out = vrs("FrontAssembly", &["rackForceReference"]);
    let obs_in = vrs(
        "Observer",
        &[
            "steeringWheelAngleMeasured",
            "rackPositionMeasured",
            "assistCurrent",
        ],
    );
    let obs_out = vrs("Observer", &OBS_OUT);
    let ctl_in = vrs(
        "LoadController",
        &["rackForceReference", "rackForceEstimated"],
    );
    let ctl_out = vrs("LoadController", &["loadCurrentReference"]);

    let n = (stop / H).round() as usize;
    let mut rows = Vec::with_capacity(if record { n + 1 } else { 0 });
    let mut y = [0.0; 7];
    let m = [0.0; 9];
    let (mut d, mut fr_ref, mut est, mut il) = ([0.0; 2], [0.0], [0.0; 6], [0.0]);
    obs.get(&obs_out, &mut est);
    let wall = Instant::now();
    for k in 0..=n {
        plant.get(&plant_out, &mut y);
        let (theta_m, rack_m) = (y[0], y[6] * RACK_PER_RADIAN);
        if k % SLOW_EVERY == 0 {
            drv.set(&drv_in, &[y[0], y[1]]);
            drv.get(&drv_out, &mut d);
            fa.set(&fa_in, &[y[2], y[3]]);
            fa.get(&fa_out, &mut fr_ref);
        }
        if k % OBSERVER_EVERY == 0 {
            obs.get(&obs_out, &mut est);
        }
        ctl.get(&ctl_out, &mut il);
        plant.set(&plant_in, &[d[0], 0.0, il[0]]);
        plant.get(&rack_force, &mut y[5..6]);
        if record {
            let mut row = vec![k as f64 * H, d[1], d[0], fr_ref[0], il[0]];
            row.extend_from_slice(&y[..6]);
            row.extend_from_slice(&est);
            row.extend_from_slice(&m);
            rows.push(row);
        }
        if k == n {
            break;
        }
        if k % SLOW_EVERY == 0 {
            drv.step(SLOW_EVERY as f64 * H);
            fa.step(SLOW_EVERY as f64 * H);
        }
        if k % OBSERVER_EVERY == 0 {
            obs.set(&obs_in, &[theta_m, rack_m, 0.0]);
            obs.step(OBSERVER_EVERY as f64 * H);
        }
        ctl.set(&ctl_in, &[fr_ref[0], est[5]]);
        ctl.step(H);
        plant.step(H);
    }
    (rows, wall.elapsed().as_secs_f64())
}

fn main() {
    let mut version = 2;
    let mut stop = 24.0;
    let mut csv: Option<String> = None;
    let mut repeats = 5;
    let mut adapter = true;
    let mut set = "nominal".to_string();
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--fmi" => version = args.next().and_then(|v| v.parse().ok()).expect("--fmi 2|3"),
            "--stop" => stop = args.next().and_then(|v| v.parse().ok()).expect("--stop S"),
            "--csv" => csv = args.next(),
            "--repeats" => {
                repeats = args
                    .next()
                    .and_then(|v| v.parse().ok())
                    .expect("--repeats N")
            }
            "--adapter" => {
                adapter = match args.next().as_deref() {
                    Some("simulated") => true,
                    Some("none") => false,
                    other => panic!("--adapter {other:?}: allowed simulated, none"),
                }
            }
            "--set" => set = args.next().expect("--set NAME"),
            "--bench" => {} // cargo bench passes it
            other => panic!("unknown argument {other}"),
        }
    }
    let make: Make = if version == 2 {
        |m, n, p| Box::new(Fmu2::new(m, n, p))
    } else {
        |m, n, p| Box::new(Fmu3::new(m, n, p))
    };
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/systems/parking.toml");
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let sys = System::parse(&text).unwrap_or_else(|e| panic!("{path}: {e}"));
    let mut best = f64::INFINITY;
    let mut rows = Vec::new();
    for i in 0..repeats.max(1) {
        let last = i + 1 == repeats.max(1);
        let (r, wall) = if adapter {
            described(make, &sys, &set, stop, last && csv.is_some())
        } else {
            ideal_sensors(make, stop, last && csv.is_some())
        };
        best = best.min(wall);
        if last {
            rows = r;
        }
    }
    println!(
        "Case 1 (parking, {}), FMI {version}, native C-ABI master: \
         {stop} s simulated in {:.2} ms (best of {repeats}): {:.0} times faster than real time",
        if adapter {
            "six FMUs, simulated adapter"
        } else {
            "five FMUs, ideal sensors"
        },
        best * 1e3,
        stop / best
    );
    if let Some(path) = csv {
        let mut f = std::io::BufWriter::new(std::fs::File::create(&path).expect("csv file"));
        writeln!(f, "{}", names().join(",")).unwrap();
        for row in &rows {
            let cells: Vec<String> = row.iter().map(|x| format!("{x:?}")).collect();
            writeln!(f, "{}", cells.join(",")).unwrap();
        }
        println!("wrote {path}");
    }
}
