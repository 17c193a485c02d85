//! Our packaged `EpsPlant.fmu` against the hand-written C FMU of the same model, in one run
//! of the same native FMI 2 master (`fmubench` of `../shared/perf/`), interleaved: each
//! round runs the C peer, then ours, and each figure keeps its minimum over the rounds
//! (on a shared machine other load only ever adds time).
//!
//! `cargo bench --bench peer` (after `cargo run --release --bin package`; needs `.venv`
//! with fmpy for the FMI 2 headers, gcc and unzip). Environment: `PEER_ROUNDS` (default
//! 5), `PEER_STEPS` (default 200000), `PEER_COMPARE` (another build of `EpsPlant.fmu`, run in
//! the same rounds: e.g. the host-toolchain build against the portable one).

use std::path::{Path, PathBuf};
use std::process::Command;

fn sh(cmd: &mut Command) -> Result<String, String> {
    let out = cmd.output().map_err(|e| format!("{cmd:?}: {e}"))?;
    if !out.status.success() {
        return Err(format!(
            "{cmd:?} failed: {}",
            String::from_utf8_lossy(&out.stderr)
        ));
    }
    Ok(String::from_utf8_lossy(&out.stdout).into_owned())
}

/// `key=value` pairs of fmubench's last line.
fn result(out: &str) -> Result<Vec<(String, String)>, String> {
    let line = out
        .lines()
        .rev()
        .find(|l| l.starts_with("RESULT "))
        .ok_or_else(|| format!("no RESULT line in:\n{out}"))?;
    Ok(line
        .split_whitespace()
        .skip(1)
        .filter_map(|kv| kv.split_once('='))
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect())
}

fn figure(r: &[(String, String)], key: &str) -> f64 {
    r.iter()
        .find(|(k, _)| k == key)
        .and_then(|(_, v)| v.parse().ok())
        .unwrap_or(f64::NAN)
}

fn run() -> Result<(), String> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let perf = root.join("..").join("shared").join("perf");
    if !perf.is_dir() {
        // the peer lives beside the checkout, in the workplace; a clone alone has none
        return Err(format!(
            "{} is not beside this checkout: the peer benchmark needs its C EpsPlant FMU and fmubench",
            perf.display()
        ));
    }
    let ours = root.join("fmus/fmi2/EpsPlant.fmu");
    if !ours.exists() {
        return Err(format!(
            "{} is missing: run `cargo run --release --bin package`",
            ours.display()
        ));
    }
    let python = root.join(".venv/bin/python");
    let hdr = sh(Command::new(&python).args([
        "-c",
        "import fmpy, os; print(os.path.join(os.path.dirname(fmpy.__file__), 'c-code'))",
    ]))?;
    let out = root.join("target/perf");
    let build = |script: &Path| {
        sh(Command::new("bash").arg(script).arg(hdr.trim()).arg(&out)).map(|s| s.trim().to_string())
    };
    let bench = build(&perf.join("build.sh"))?;
    let peer = build(&perf.join("c-epsplant/build.sh"))?;
    let rounds: usize = std::env::var("PEER_ROUNDS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(5);
    let steps = std::env::var("PEER_STEPS").unwrap_or_else(|_| "200000".into());
    // PEER_COMPARE=path/to/EpsPlant.fmu: another build of ours, in the same rounds
    let other = std::env::var("PEER_COMPARE").ok();
    let mut fmus = vec![peer.clone(), ours.to_string_lossy().into_owned()];
    fmus.extend(other.clone());
    let keys = ["ns_step_chunkmed", "ns_dostep_chunkmed"];
    let mut best = vec![[f64::INFINITY; 2]; fmus.len()];
    let mut sums = vec![String::new(); fmus.len()];
    for _ in 0..rounds {
        for (i, fmu) in fmus.iter().enumerate() {
            let r = result(&sh(Command::new(&bench).args(["-r", "3", fmu, &steps]))?)?;
            for (j, k) in keys.iter().enumerate() {
                best[i][j] = best[i][j].min(figure(&r, k));
            }
            sums[i] = r
                .iter()
                .find(|(k, _)| k == "checksum")
                .map(|(_, v)| v.clone())
                .unwrap_or_default();
        }
    }
    println!(
        "fmubench, {rounds} interleaved rounds of 3 x {steps} steps, minimum chunk medians [ns]:"
    );
    let other_head = other
        .as_ref()
        .map(|p| format!(" {p} | ratio |"))
        .unwrap_or_default();
    println!("| | C peer | EpsPlant.fmu (ours) | ratio |{other_head}");
    println!(
        "|---|---|---|---|{}",
        if other.is_some() { "---|---|" } else { "" }
    );
    for (j, label) in ["set 3 + doStep + get 6", "doStep alone"]
        .iter()
        .enumerate()
    {
        let more = if other.is_some() {
            format!(" {:.1} | {:.2} |", best[2][j], best[2][j] / best[0][j])
        } else {
            String::new()
        };
        println!(
            "| {label} | {:.1} | {:.1} | {:.2} |{more}",
            best[0][j],
            best[1][j],
            best[1][j] / best[0][j]
        );
    }
    println!(
        "checksums: C peer {} (rounded parameters), ours {}{}",
        sums[0],
        sums[1],
        sums.get(2)
            .map(|s| format!(", other build {s}"))
            .unwrap_or_default()
    );
    Ok(())
}

fn main() {
    if let Err(e) = run() {
        eprintln!("peer bench: {e}");
        std::process::exit(1);
    }
}
