//! The whole rig through the C ABI: paper Case 1 (parking) with the six FMUs of
//! `tests/scenarios/parking.py` (EpsPlant, HardwareAdapter with its simulated rig,
//! Observer, LoadController, FrontAssembly, Driver), loaded from the packaged `.so` files
//! like a native master (libcosim, Simulink, a real-time target) loads them, stepped at
//! the paper's rates (plant, adapter, controller 1 ms; observer 5 ms; driver and front
//! assembly 10 ms) with the Gauss-Seidel schedule of `parking.run`, and timed.
//!
//! ```text
//! cargo bench --bench rig [-- --fmi 2|3] [--adapter simulated|none] [--stop S] [--csv FILE]
//!                          [--repeats N]
//! ```
//!
//! It prints the simulated-to-wall-time ratio (the best of `--repeats` runs, default 5).
//! `--csv` writes every recorded signal of the (last) run with full precision; the Python
//! test `test_native_rig.py` compares it with the fmpy run, value for value.

#[path = "../tests/common/mod.rs"]
mod common;

use std::io::Write;
use std::ptr::{null, null_mut};
use std::time::Instant;

use common::{Unpacked, cstr, file_uri, fmi2, fmi3};
use eps_testbed::models::model_type;
use fmi_sys::fmi2::{Fmi2Binding, fmi2Component, fmi2Type_fmi2CoSimulation};
use fmi_sys::fmi3::{Fmi3Binding, fmi3Instance};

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

/// Case 1, nominal, simulated adapter: the schedule of `parking.run` call for call.
/// Returns the rows (when `record`) and the wall time of the loop.
/// `parking.py`'s ideal rack sensor on the load motor (screwLead / beltRatio / 2π), the
/// same expression so that the same double results.
const RACK_PER_RADIAN: f64 = 0.005 / 3.0 / (2.0 * std::f64::consts::PI);

fn case1(make: Make, stop: f64, record: bool, adapter: bool) -> (Vec<Vec<f64>>, f64) {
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
    // `--adapter none`: the measured signals straight from the plant, as `parking.run`
    let mut hw = adapter.then(|| make("HardwareAdapter", "hardwareAdapter", &[]));

    let plant_out = vrs("EpsPlant", &PLANT_OUT);
    let plant_in = vrs(
        "EpsPlant",
        &["driverTorque", "assistCurrent", "loadCurrent"],
    );
    let hw_sensors = vrs(
        "HardwareAdapter",
        &["steeringWheelAngle", "loadMotorAngle", "torsionBarTorque"],
    );
    let hw_refs = vrs(
        "HardwareAdapter",
        &["loadCurrentReference", "assistCurrentReference"],
    );
    let hw_out = vrs("HardwareAdapter", &common::ADAPTER_OUT);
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
    let (mut y, mut m) = ([0.0; 7], [0.0; 9]);
    let (mut d, mut fr_ref, mut est, mut il_ref) = ([0.0; 2], [0.0], [0.0; 6], [0.0]);
    obs.get(&obs_out, &mut est);
    let wall = Instant::now();
    for k in 0..=n {
        plant.get(&plant_out, &mut y);
        let (theta_m, rack_m) = match hw.as_mut() {
            Some(hw) => {
                hw.set(&hw_sensors, &[y[0], y[6], y[4]]);
                hw.get(&hw_out, &mut m);
                (m[2], m[4])
            }
            None => (y[0], y[6] * RACK_PER_RADIAN),
        };
        if k % SLOW_EVERY == 0 {
            drv.set(&drv_in, &[y[0], y[1]]);
            drv.get(&drv_out, &mut d);
            fa.set(&fa_in, &[y[2], y[3]]);
            fa.get(&fa_out, &mut fr_ref);
        }
        if k % OBSERVER_EVERY == 0 {
            obs.get(&obs_out, &mut est);
        }
        ctl.get(&ctl_out, &mut il_ref);
        let (il, ia) = match hw.as_mut() {
            Some(hw) => {
                hw.set(&hw_refs, &[il_ref[0], 0.0]);
                hw.get(&hw_out, &mut m);
                (m[0], m[1])
            }
            None => (il_ref[0], 0.0),
        };
        if record {
            let mut row = vec![k as f64 * H, d[1], d[0], fr_ref[0], il_ref[0]];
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
            obs.set(&obs_in, &[theta_m, rack_m, ia]);
            obs.step(OBSERVER_EVERY as f64 * H);
        }
        ctl.set(&ctl_in, &[fr_ref[0], est[5]]);
        ctl.step(H);
        if let Some(hw) = hw.as_mut() {
            hw.step(H);
        }
        plant.set(&plant_in, &[d[0], ia, il]);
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
            "--bench" => {} // cargo bench passes it
            other => panic!("unknown argument {other}"),
        }
    }
    let make: Make = if version == 2 {
        |m, n, p| Box::new(Fmu2::new(m, n, p))
    } else {
        |m, n, p| Box::new(Fmu3::new(m, n, p))
    };
    let mut best = f64::INFINITY;
    let mut rows = Vec::new();
    for i in 0..repeats.max(1) {
        let last = i + 1 == repeats.max(1);
        let (r, wall) = case1(make, stop, last && csv.is_some(), adapter);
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
