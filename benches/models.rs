//! The FMI 2 step cost of every model, for one or more sets of packaged FMUs measured in
//! one run, interleaved (so that two builds can be compared on a shared machine): per
//! model, set all real inputs + doStep (the model's rate in Case 1) + get all real outputs,
//! through the C ABI. Each figure is the minimum over the rounds of the median of 7 runs;
//! the builds take turns at going first, round by round (the first of a pair ran up to 5 %
//! slower or faster on this machine).
//!
//! ```text
//! cargo bench --bench models [-- FMU_DIR...]     (default: fmus/; MODELS_ROUNDS, default 6)
//! ```

#[path = "../tests/common/mod.rs"]
mod common;

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::ptr::null_mut;
use std::time::Instant;

use eps_testbed::models::{Causality, MODEL_TYPES, VarType};
use fmi_sys::fmi2::{Fmi2Binding, fmi2CallbackFunctions, fmi2Type_fmi2CoSimulation};

const STEPS: usize = 20_000;
const RUNS: usize = 7;
const ROUNDS: usize = 6;

/// The communication step of each model in Case 1.
fn step_of(model: &str) -> f64 {
    match model {
        "FrontAssembly" | "Driver" => 1e-2,
        "Observer" => 5e-3,
        _ => 1e-3,
    }
}

struct Loaded {
    b: Fmi2Binding,
    token: String,
    resources: String,
}

fn load(fmus: &Path, model: &str) -> Loaded {
    let fmu = fmus.join(format!("fmi2/{model}.fmu"));
    // two builds of the same content share one copy (and so one loaded library)
    let u = common::unpack_file(&fmu, model, 2);
    // SAFETY: loading an FMU binary of this project.
    let b = unsafe { Fmi2Binding::new(&u.so) }.expect("load FMI 2 binary");
    Loaded {
        b,
        token: u.token,
        resources: format!("file://{}", u.dir.join("resources").display()),
    }
}

/// Callbacks without a logger: only function pointers and a NULL environment.
fn callbacks() -> fmi2CallbackFunctions {
    fmi2CallbackFunctions {
        logger: None,
        allocateMemory: None,
        freeMemory: None,
        stepFinished: None,
        componentEnvironment: null_mut(),
    }
}

/// ns per set + doStep + get cycle (median of `RUNS` runs of `STEPS`).
fn measure(l: &Loaded, model: &str) -> f64 {
    let m = eps_testbed::models::model_type(model).unwrap();
    let real = |c| -> Vec<u32> {
        m.variables
            .iter()
            .enumerate()
            .filter(|(_, v)| v.causality == c && matches!(v.ty, VarType::Real))
            .map(|(i, _)| i as u32)
            .collect()
    };
    let (ins, outs) = (real(Causality::Input), real(Causality::Output));
    let starts: Vec<f64> = ins.iter().map(|&i| m.variables[i as usize].start).collect();
    let mut u = vec![0.0; ins.len()];
    let mut y = vec![0.0; outs.len()];
    let h = step_of(model);
    let name = c"bench";
    let g = std::ffi::CString::new(l.token.clone()).unwrap();
    let r = std::ffi::CString::new(l.resources.clone()).unwrap();
    let b = &l.b;
    let cb = callbacks();
    // SAFETY: valid strings, static callbacks; arrays of matching lengths.
    unsafe {
        let c = b.fmi2Instantiate(
            name.as_ptr(),
            fmi2Type_fmi2CoSimulation,
            g.as_ptr(),
            r.as_ptr(),
            &cb,
            0,
            0,
        );
        assert!(!c.is_null(), "{model}");
        b.fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0);
        b.fmi2EnterInitializationMode(c);
        assert_eq!(b.fmi2ExitInitializationMode(c), 0, "{model}");
        let mut t = 0.0;
        let mut k = 0usize;
        let mut runs: Vec<f64> = (0..RUNS)
            .map(|_| {
                let t0 = Instant::now();
                for _ in 0..STEPS {
                    for (j, x) in u.iter_mut().enumerate() {
                        *x = starts[j] + 1e-3 * ((k + 7 * j) as f64 * 0.01).sin();
                    }
                    b.fmi2SetReal(c, ins.as_ptr(), ins.len(), u.as_ptr());
                    let s = b.fmi2DoStep(c, t, h, 1);
                    debug_assert!(s <= 1);
                    t += h;
                    k += 1;
                    b.fmi2GetReal(c, outs.as_ptr(), outs.len(), y.as_mut_ptr());
                    black_box(&y);
                }
                t0.elapsed().as_nanos() as f64 / STEPS as f64
            })
            .collect();
        b.fmi2FreeInstance(c);
        runs.sort_by(|a, b| a.partial_cmp(b).unwrap());
        runs[RUNS / 2]
    }
}

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut dirs: Vec<PathBuf> = std::env::args()
        .skip(1)
        .filter(|a| a != "--bench")
        .map(PathBuf::from)
        .collect();
    if dirs.is_empty() {
        dirs.push(root.join("fmus"));
    }
    let models: Vec<&str> = MODEL_TYPES
        .iter()
        .map(|m| m.name)
        .filter(|n| {
            dirs.iter()
                .all(|d| d.join(format!("fmi2/{n}.fmu")).exists())
        })
        .collect();
    let loaded: Vec<Vec<Loaded>> = dirs
        .iter()
        .map(|d| models.iter().map(|m| load(d, m)).collect())
        .collect();
    let rounds = match std::env::var("MODELS_ROUNDS") {
        Ok(s) => s
            .parse::<usize>()
            .ok()
            .filter(|&n| n > 0)
            .unwrap_or_else(|| panic!("MODELS_ROUNDS = '{s}': a number of rounds, at least 1")),
        Err(_) => ROUNDS,
    };
    let mut best = vec![vec![f64::INFINITY; models.len()]; dirs.len()];
    for round in 0..rounds {
        for (mi, m) in models.iter().enumerate() {
            let mut order: Vec<usize> = (0..loaded.len()).collect();
            if round % 2 == 1 {
                order.reverse();
            }
            for di in order {
                best[di][mi] = best[di][mi].min(measure(&loaded[di][mi], m));
            }
        }
    }
    println!(
        "FMI 2 C ABI, set all real inputs + doStep + get all real outputs, ns per step \
         (min over {rounds} interleaved rounds, each build first in turn, of the median of \
         {RUNS} x {STEPS}):"
    );
    let head: Vec<String> = dirs.iter().map(|d| d.display().to_string()).collect();
    println!("| model, step | {} |", head.join(" | "));
    println!("|---|{}", "---|".repeat(dirs.len()));
    for (mi, m) in models.iter().enumerate() {
        let cells: Vec<String> = (0..dirs.len())
            .map(|di| format!("{:.1}", best[di][mi]))
            .collect();
        println!("| {m}, {} ms | {} |", step_of(m) * 1e3, cells.join(" | "));
    }
}
