//! The rigs in the compiled master (tools/run, the `eps-run` command's library), timed:
//! `systems/parking.toml` (paper Case 1: six FMUs, the simulated adapter) or
//! `systems/cornering.toml` (Case 2: seven FMUs on the track), from the packaged FMUs,
//! through their C API, on the Gauss-Seidel plan the fmpy master builds (the same numbers,
//! tests/python/test_native_master.py).
//!
//! ```text
//! cargo bench --bench rig [-- --system parking|cornering] [--fmi 2|3] [--stop S]
//!                          [--repeats N] [--set NAME] [--csv FILE]
//! ```
//!
//! It prints the simulated-to-wall-time ratio of the steps (the best of `--repeats` runs,
//! default 5) and the instantiation and initialisation time. `--csv` writes the last run's
//! recorded signals (every connected output).

use std::path::{Path, PathBuf};

use eps_run::master::{self, End};
use eps_run::request::{Request, prepare};
use eps_run::rig::FmuCache;
use eps_system::Description;

fn main() {
    let mut system = "parking".to_string();
    let mut fmi = 2;
    let mut stop: Option<f64> = None;
    let mut repeats = 5usize;
    let mut set: Option<String> = None;
    let mut csv: Option<PathBuf> = None;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        let mut value = |what: &str| args.next().unwrap_or_else(|| panic!("{a} needs {what}"));
        match a.as_str() {
            "--system" => system = value("parking or cornering"),
            "--fmi" => fmi = value("2 or 3").parse().expect("--fmi 2|3"),
            "--stop" => stop = Some(value("S").parse().expect("--stop S")),
            "--repeats" => repeats = value("N").parse().expect("--repeats N"),
            "--set" => set = Some(value("NAME")),
            "--csv" => csv = Some(PathBuf::from(value("FILE"))),
            "--bench" => {} // cargo bench passes it
            other => panic!("unknown argument {other}"),
        }
    }
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let path = root.join("systems").join(format!("{system}.toml"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut cache = FmuCache::default();
    let (mut best, mut setup) = (f64::INFINITY, f64::INFINITY);
    let mut last = None;
    for _ in 0..repeats.max(1) {
        let description =
            Description::parse(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let mut r = Request::new(description, root.join("fmus"));
        r.fmi = fmi;
        r.set = set.clone();
        r.stop = stop;
        if system == "cornering" {
            // the track's end, as cornering.py stops there
            r.until = Some(("driver.trackDistance".into(), true, 2049.0));
        }
        let (rig, setup_of_run) = prepare(r, &mut cache).unwrap_or_else(|e| panic!("{e}"));
        let mut messages = |c: usize, m: &eps_run::fmu::Message| {
            eprintln!("{}: {}", rig.name(c), m.text);
        };
        let o = master::run(&rig, &setup_of_run, &mut messages).unwrap_or_else(|e| panic!("{e}"));
        match o.end {
            End::Completed { .. } | End::Until { .. } => {}
            ref end => panic!("{system}: the run ended {end:?}"),
        }
        best = best.min(o.loop_wall.as_secs_f64());
        setup = setup.min(o.setup_wall.as_secs_f64());
        last = Some(o);
    }
    let o = last.expect("a run");
    let simulated = o.rows[o.rows.len() - o.columns.len()];
    println!(
        "{system} ({} signals recorded), FMI {fmi}, compiled master: {simulated} s simulated in {:.2} ms of steps \
         (best of {repeats}): {:.0} times faster than real time; instantiation and initialisation {:.2} ms",
        o.columns.len() - 1,
        best * 1e3,
        simulated / best,
        setup * 1e3
    );
    if let Some(path) = csv {
        eps_run::output::write(&path, &o.columns, &o.rows).expect("csv file");
        println!("wrote {}", path.display());
    }
}
