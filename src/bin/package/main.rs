//! Builds the shared library and writes `fmus/fmi2/<Name>.fmu` and `fmus/fmi3/<Name>.fmu`
//! for every model, plus the generated model descriptions under `modelDescription/`, and
//! the rigs of `systems/*.toml` as SSP packages and OSP system structures beside them.
//!
//! Usage: `cargo run --release --bin package [-- --out DIR] [--debug]`

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

use eps_testbed::fmi::Version;
use eps_testbed::fmi::description::{documentation_html, model_description};
use eps_testbed::models::MODEL_TYPES;
use system::System;
use zip::write::SimpleFileOptions;

mod system;

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("package: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run() -> Result<(), String> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut out = root.join("fmus");
    let mut release = true;
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--out" => out = PathBuf::from(args.next().ok_or("--out needs a directory")?),
            "--debug" => release = false,
            "-h" | "--help" => {
                println!("usage: package [--out DIR] [--debug]");
                return Ok(());
            }
            other => return Err(format!("unknown argument '{other}'")),
        }
    }

    // Build the cdylib with the same toolchain that runs us.
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut cmd = Command::new(cargo);
    cmd.current_dir(&root).args(["build", "--lib"]);
    if release {
        cmd.arg("--release");
    }
    let status = cmd.status().map_err(|e| format!("cannot run cargo: {e}"))?;
    if !status.success() {
        return Err("cargo build failed".into());
    }
    let target = std::env::var("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|_| root.join("target"));
    let lib = target
        .join(if release { "release" } else { "debug" })
        .join("libeps_testbed.so");
    let binary = fs::read(&lib).map_err(|e| format!("cannot read {}: {e}", lib.display()))?;

    for m in MODEL_TYPES {
        for (version, dir, platform) in [
            (Version::Fmi2, "fmi2", "linux64"),
            (Version::Fmi3, "fmi3", "x86_64-linux"),
        ] {
            let xml = model_description(m, version);
            let md_dir = root.join("modelDescription").join(dir);
            fs::create_dir_all(&md_dir).map_err(|e| e.to_string())?;
            fs::write(md_dir.join(format!("{}.xml", m.name)), &xml).map_err(|e| e.to_string())?;

            let fmu_dir = out.join(dir);
            fs::create_dir_all(&fmu_dir).map_err(|e| e.to_string())?;
            let path = fmu_dir.join(format!("{}.fmu", m.name));
            let so = format!("binaries/{platform}/{}.so", m.name);
            let doc = documentation_html(m);
            let resources: Vec<(String, &[u8])> = m
                .resources
                .iter()
                .map(|(p, data)| (format!("resources/{p}"), *data))
                .collect();
            let mut files: Vec<(&str, &[u8])> = vec![
                ("modelDescription.xml", xml.as_bytes()),
                (&so, binary.as_slice()),
                ("documentation/index.html", doc.as_bytes()),
            ];
            files.extend(resources.iter().map(|(p, d)| (p.as_str(), *d)));
            write_fmu(&path, &files)?;
            println!("wrote {}", path.display());
        }
    }
    write_systems(&root.join("systems"), &out)
}

/// Every `systems/<name>.toml` as `<Name>.ssp` (SSP 1.0, with the FMI 2 FMUs just written)
/// and as `osp/<name>/OspSystemStructure.xml` (the first parameter set) with
/// `OspSystemStructure.<set>.xml` for the others.
fn write_systems(systems: &Path, out: &Path) -> Result<(), String> {
    let mut files: Vec<PathBuf> = fs::read_dir(systems)
        .map_err(|e| format!("{}: {e}", systems.display()))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    for file in files {
        let text = fs::read_to_string(&file).map_err(|e| format!("{}: {e}", file.display()))?;
        let system = System::parse(&text).map_err(|e| format!("{}: {e}", file.display()))?;
        let stem = file
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("system");

        let ssd = system.ssd();
        let mut entries: Vec<(String, Vec<u8>)> =
            vec![("SystemStructure.ssd".into(), ssd.into_bytes())];
        for m in system.components.iter().map(|c| c.model.name) {
            if entries
                .iter()
                .any(|(n, _)| n == &format!("resources/{m}.fmu"))
            {
                continue;
            }
            let fmu = out.join("fmi2").join(format!("{m}.fmu"));
            let data = fs::read(&fmu).map_err(|e| format!("{}: {e}", fmu.display()))?;
            entries.push((format!("resources/{m}.fmu"), data));
        }
        for set in &system.parameter_sets {
            entries.push((
                format!("resources/{}.ssv", set.name),
                system.ssv(set).into_bytes(),
            ));
        }
        let ssp = out.join(format!("{}.ssp", system.name));
        let refs: Vec<(&str, &[u8])> = entries
            .iter()
            .map(|(n, d)| (n.as_str(), d.as_slice()))
            .collect();
        write_fmu(&ssp, &refs)?;
        println!("wrote {}", ssp.display());

        let dir = out.join("osp").join(stem);
        fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        for (k, set) in system.parameter_sets.iter().enumerate() {
            let name = if k == 0 {
                "OspSystemStructure.xml".to_string()
            } else {
                format!("OspSystemStructure.{}.xml", set.name)
            };
            let path = dir.join(name);
            fs::write(&path, system.osp(set, "../../fmi2"))
                .map_err(|e| format!("{}: {e}", path.display()))?;
            println!("wrote {}", path.display());
        }
    }
    Ok(())
}

fn write_fmu(path: &Path, files: &[(&str, &[u8])]) -> Result<(), String> {
    let f = fs::File::create(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut zip = zip::ZipWriter::new(f);
    for (name, data) in files {
        let opts = SimpleFileOptions::default()
            .compression_method(zip::CompressionMethod::Deflated)
            .last_modified_time(zip::DateTime::default())
            .unix_permissions(if name.ends_with(".so") { 0o755 } else { 0o644 });
        zip.start_file(*name, opts).map_err(|e| e.to_string())?;
        zip.write_all(data).map_err(|e| e.to_string())?;
    }
    zip.finish().map_err(|e| e.to_string())?;
    Ok(())
}
