//! ns per co-simulation step of EpsPlant: through the FMI 2 and FMI 3 C ABI of the shipped
//! binary (set 3 inputs + doStep + get 6 outputs, and doStep alone), beside the same model
//! stepped directly in Rust. Run with `cargo bench --bench step` (after packaging).

#[path = "../tests/common/mod.rs"]
mod common;

use std::hint::black_box;
use std::time::Instant;

use common::*;
use eps_testbed::models::eps_plant::{EpsPlant, MODEL_TYPE, Vr};
use eps_testbed::models::{Log, Model, Severity};

const N: usize = 200_000;
const RUNS: usize = 7;

/// Median over RUNS of the ns per iteration of `f` (called N times per run).
fn median_ns(mut f: impl FnMut(usize)) -> f64 {
    let mut runs: Vec<f64> = (0..RUNS)
        .map(|_| {
            let t0 = Instant::now();
            for k in 0..N {
                f(k);
            }
            t0.elapsed().as_nanos() as f64 / N as f64
        })
        .collect();
    runs.sort_by(|a, b| a.partial_cmp(b).unwrap());
    runs[RUNS / 2]
}

struct NoLog;
impl Log for NoLog {
    fn log(&mut self, _: Severity, _: std::fmt::Arguments<'_>) {}
}

fn main() {
    let ins = [vr("driverTorque"), vr("assistCurrent"), vr("loadCurrent")];
    let outs = [
        vr("steeringWheelAngle"),
        vr("steeringWheelSpeed"),
        vr("rackPosition"),
        vr("rackSpeed"),
        vr("torsionBarTorque"),
        vr("rackForce"),
    ];
    let h = 1e-3;
    // Small inputs keep the free-rolling rack within its travel for the whole run.
    let u = |k: usize| [0.01 * ((k % 1000) as f64 * 1e-3 - 0.5), 0.0, 0.0];

    let (b2, u2) = fmi2(MODEL);
    let c = inst2(&b2, &u2, "bench2");
    init2(&b2, c);
    let mut y = [0.0; 6];
    let mut t = 0.0;
    // SAFETY: live instance; arrays of matching length.
    let (fmi2_cycle, fmi2_step) = unsafe {
        let cycle = median_ns(|k| {
            let v = u(k);
            b2.fmi2SetReal(c, ins.as_ptr(), 3, v.as_ptr());
            b2.fmi2DoStep(c, t, h, 1);
            t += h;
            b2.fmi2GetReal(c, outs.as_ptr(), 6, y.as_mut_ptr());
            black_box(&y);
        });
        let step = median_ns(|_| {
            b2.fmi2DoStep(c, t, h, 1);
            t += h;
        });
        b2.fmi2FreeInstance(c);
        (cycle, step)
    };

    let (b3, u3) = fmi3(MODEL);
    let log = Log3::default();
    let c3 = inst3(&b3, &u3, "bench3", &log);
    let (mut ev, mut term, mut early, mut last) = (false, false, false, 0.0);
    let mut t = 0.0;
    // SAFETY: live instance; arrays of matching length.
    let fmi3_cycle = unsafe {
        b3.fmi3EnterInitializationMode(c3, false, 0.0, 0.0, false, 0.0);
        b3.fmi3ExitInitializationMode(c3);
        let cycle = median_ns(|k| {
            let v = u(k);
            b3.fmi3SetFloat64(c3, ins.as_ptr(), 3, v.as_ptr(), 3);
            b3.fmi3DoStep(c3, t, h, true, &mut ev, &mut term, &mut early, &mut last);
            t += h;
            b3.fmi3GetFloat64(c3, outs.as_ptr(), 6, y.as_mut_ptr(), 6);
            black_box(&y);
        });
        b3.fmi3FreeInstance(c3);
        cycle
    };

    let mut values = MODEL_TYPE.start_values();
    let mut plant = EpsPlant::new(&values).unwrap();
    let mut t = 0.0;
    let direct = median_ns(|k| {
        let v = u(k);
        values[Vr::DriverTorque as usize] = v[0];
        plant.step(&mut values, t, h, &mut NoLog).unwrap();
        t += h;
        black_box(values[Vr::RackForce as usize]);
    });

    // FrontAssembly: set rack position and speed + doStep + get the rack force
    let (bf, uf) = fmi2("FrontAssembly");
    let cf = inst2(&bf, &uf, "bench_fa");
    init2(&bf, cf);
    let fa = eps_testbed::models::model_type("FrontAssembly").unwrap();
    let fvr = |n: &str| fa.var_index(n).unwrap() as u32;
    let fins = [fvr("rackPosition"), fvr("rackSpeed")];
    let fout = fvr("rackForceReference");
    let mut t = 0.0;
    let rack = |k: usize| {
        let t = k as f64 * 1e-2;
        [0.06 * (0.6 * t).sin(), 0.036 * (0.6 * t).cos()]
    };
    // SAFETY: live instance; arrays of matching length.
    let fa_cycle = unsafe {
        let cycle = median_ns(|k| {
            let v = rack(k);
            bf.fmi2SetReal(cf, fins.as_ptr(), 2, v.as_ptr());
            bf.fmi2DoStep(cf, t, 1e-2, 1);
            t += 1e-2;
            bf.fmi2GetReal(cf, &fout, 1, y.as_mut_ptr());
            black_box(&y);
        });
        bf.fmi2FreeInstance(cf);
        cycle
    };
    let mut fvalues = fa.start_values();
    let fstrings = fa.start_strings();
    let res = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("resources");
    let cfg = eps_testbed::models::Config {
        values: &fvalues.clone(),
        strings: &fstrings,
        resources: Some(&res),
    };
    let mut fmodel = (fa.create)(&cfg).unwrap();
    let ir = fa.var_index("rackPosition").unwrap();
    let is = fa.var_index("rackSpeed").unwrap();
    let io = fa.var_index("rackForceReference").unwrap();
    let mut t = 0.0;
    let fa_direct = median_ns(|k| {
        let v = rack(k);
        fvalues[ir] = v[0];
        fvalues[is] = v[1];
        fmodel.step(&mut fvalues, t, 1e-2, &mut NoLog).unwrap();
        t += 1e-2;
        black_box(fvalues[io]);
    });

    // HardwareAdapter, simulated backend: set the 2 references and 3 plant signals, one
    // period (command packed and checked, drives, sensors, answer frames packed and
    // decoded), get the 9 measured/applied signals
    let (ba, ua) = fmi2("HardwareAdapter");
    let ca = inst2(&ba, &ua, "bench_hw");
    init2(&ba, ca);
    let hw = eps_testbed::models::model_type("HardwareAdapter").unwrap();
    let avr = |n: &str| hw.var_index(n).unwrap() as u32;
    let ains = [
        avr("loadCurrentReference"),
        avr("assistCurrentReference"),
        avr("steeringWheelAngle"),
        avr("loadMotorAngle"),
        avr("torsionBarTorque"),
    ];
    let aouts: Vec<u32> = ADAPTER_OUT.iter().map(|n| avr(n)).collect();
    let sensors = |k: usize| {
        let x = (k % 1000) as f64 * 1e-3;
        [0.5 * x, 0.1, 3.0 * x, 150.0 * x, 2.0 * x]
    };
    let mut ya = [0.0; 9];
    let mut t = 0.0;
    let hw_cycle = unsafe {
        let cycle = median_ns(|k| {
            let v = sensors(k);
            ba.fmi2SetReal(ca, ains.as_ptr(), 5, v.as_ptr());
            ba.fmi2DoStep(ca, t, h, 1);
            t += h;
            ba.fmi2GetReal(ca, aouts.as_ptr(), 9, ya.as_mut_ptr());
            black_box(&ya);
        });
        ba.fmi2FreeInstance(ca);
        cycle
    };
    let mut avalues = hw.start_values();
    let astrings = hw.start_strings();
    let acfg = eps_testbed::models::Config {
        values: &avalues.clone(),
        strings: &astrings,
        resources: Some(&res),
    };
    let mut amodel = (hw.create)(&acfg).unwrap();
    let mut t = 0.0;
    let hw_direct = median_ns(|k| {
        let v = sensors(k);
        for (i, x) in ains.iter().zip(v) {
            avalues[*i as usize] = x;
        }
        amodel.step(&mut avalues, t, h, &mut NoLog).unwrap();
        t += h;
        black_box(avalues[aouts[2] as usize]);
    });

    println!("EpsPlant, 1 ms communication step, median of {RUNS} runs of {N} steps:");
    println!("  FMI 2 C ABI: set 3 + doStep + get 6  {fmi2_cycle:8.1} ns");
    println!("  FMI 2 C ABI: doStep alone             {fmi2_step:8.1} ns");
    println!("  FMI 3 C ABI: set 3 + doStep + get 6  {fmi3_cycle:8.1} ns");
    println!("  Rust, EpsPlant::step (set 1 input)   {direct:8.1} ns");
    println!("FrontAssembly, 10 ms communication step, parking sweep:");
    println!("  FMI 2 C ABI: set 2 + doStep + get 1  {fa_cycle:8.1} ns");
    println!("  Rust, FrontAssembly step (set 2)      {fa_direct:8.1} ns");
    println!("HardwareAdapter (simulated backend), 1 ms period:");
    println!("  FMI 2 C ABI: set 5 + doStep + get 9  {hw_cycle:8.1} ns");
    println!("  Rust, HardwareAdapter step (set 5)   {hw_direct:8.1} ns");
}
