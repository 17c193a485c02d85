//! Builds the shared library and writes `fmus/fmi2/<Name>.fmu` and `fmus/fmi3/<Name>.fmu`
//! for every model, plus the checked-in copy of its descriptions in its folder
//! (`src/models/<module>/modelDescription-fmi2.xml`, `-fmi3.xml`), and
//! the rigs of `systems/*.toml` as SSP packages and OSP system structures beside them.
//!
//! The library is linked against glibc 2.17 symbol versions with cargo-zigbuild (installed
//! by `scripts/setup.sh` into the build tools' venv that `.venv/build-tools` points at), so that the FMUs load on the Linux systems still in
//! use (RHEL 7 and later); without cargo-zigbuild, or with `--host-toolchain`, it is built
//! by the host toolchain and needs the host's glibc, and says so.
//!
//! The library is built in the profile `fmu` (Cargo.toml). `scripts/package.sh` compiles
//! this command in that build too, for the same target, so that the library is compiled
//! once; the build below then finds it done. This crate is outside the library so that
//! its link is not optimised as the FMU binary is (`[profile.fmu.package.eps_package]`).
//!
//! Usage: `cargo run --release --bin package [-- --out DIR] [--debug] [--host-toolchain]`

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

use documentation::{documentation_html, html_escape};
use eps_package::system::{Importers, System};
use eps_testbed::fmi::Version;
use eps_testbed::fmi::description::model_description;
use eps_testbed::models::MODEL_TYPES;
use zip::write::SimpleFileOptions;

mod documentation;
mod elf;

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
    // the repository's root, two folders above this crate
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .ancestors()
        .nth(2)
        .ok_or("no repository root above the package crate")?
        .to_path_buf();
    let mut out = root.join("fmus");
    let mut release = true;
    // EPS_TOOLCHAIN=host (or --host-toolchain): the host's linker and glibc, not zig's 2.17
    let mut host_toolchain = std::env::var("EPS_TOOLCHAIN").is_ok_and(|v| v == "host");
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--out" => out = PathBuf::from(args.next().ok_or("--out needs a directory")?),
            "--debug" => release = false,
            "--host-toolchain" => host_toolchain = true,
            "-h" | "--help" => {
                println!("usage: package [--out DIR] [--debug] [--host-toolchain]");
                return Ok(());
            }
            other => return Err(format!("unknown argument '{other}'")),
        }
    }

    let built = build_library(&root, release, host_toolchain)?;
    let binary =
        fs::read(&built.path).map_err(|e| format!("cannot read {}: {e}", built.path.display()))?;
    let glibc = elf::newest_glibc(&binary)?;
    let needs = match glibc {
        Some((a, b)) => format!("glibc {a}.{b} or later"),
        None => "no versioned glibc symbol".to_string(),
    };
    println!("package: {}; the binaries need {needs}", built.how);
    let portability = format!(
        "<h2>Binary</h2>\n<p><code>binaries/linux64</code> (FMI 2) and <code>binaries/x86_64-linux</code> \
         (FMI 3) hold one shared library, built {}. It needs {needs} (the newest symbol \
         version it references), and links only libc, libm, libpthread, libdl and the dynamic \
         loader. It exports the FMI 2 and FMI 3 functions and nothing else.</p>",
        html_escape(&built.how)
    );

    for m in MODEL_TYPES {
        for (version, dir, platform) in [
            (Version::Fmi2, "fmi2", "linux64"),
            (Version::Fmi3, "fmi3", "x86_64-linux"),
        ] {
            let xml = model_description(m, version);
            // the checked-in copy, in the model's folder
            let md = root
                .join(m.folder)
                .join(format!("modelDescription-{dir}.xml"));
            fs::write(&md, &xml).map_err(|e| format!("{}: {e}", md.display()))?;

            let fmu_dir = out.join(dir);
            fs::create_dir_all(&fmu_dir).map_err(|e| e.to_string())?;
            let path = fmu_dir.join(format!("{}.fmu", m.name));
            let so = format!("binaries/{platform}/{}.so", m.name);
            let doc = documentation_html(m).replace(
                "<h2>Variables</h2>",
                &format!("{portability}\n<h2>Variables</h2>"),
            );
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

/// Every `systems/<name>.toml` as `<Name>.ssp` (SSP 1.0, with the FMI 2 FMUs just written,
/// for OMSimulator and fmpy), as `osp/<Name>.ssp` (the same with the OSP annotations, for
/// ecos and libcosim) and as `osp/<name>/OspSystemStructure.xml` (the first parameter set) with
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

        let mut fmus: Vec<(String, Vec<u8>)> = Vec::new();
        for m in system.components.iter().map(|c| c.model.name) {
            let name = format!("resources/{m}.fmu");
            if fmus.iter().any(|(n, _)| n == &name) {
                continue;
            }
            let fmu = out.join("fmi2").join(format!("{m}.fmu"));
            let data = fs::read(&fmu).map_err(|e| format!("{}: {e}", fmu.display()))?;
            fmus.push((name, data));
        }
        for importers in [Importers::Standard, Importers::Osp] {
            let mut entries: Vec<(String, Vec<u8>)> = vec![(
                "SystemStructure.ssd".into(),
                system.ssd(importers).into_bytes(),
            )];
            entries.extend(fmus.iter().cloned());
            for set in &system.parameter_sets {
                entries.push((
                    format!("resources/{}.ssv", set.name),
                    system.ssv(set).into_bytes(),
                ));
                if importers == Importers::Osp {
                    for (i, c) in system.components.iter().enumerate() {
                        entries.push((
                            System::component_ssv_path(c, set),
                            system.component_ssv(i, set).into_bytes(),
                        ));
                    }
                }
            }
            let ssp = match importers {
                Importers::Standard => out.join(format!("{}.ssp", system.name)),
                Importers::Osp => out.join("osp").join(format!("{}.ssp", system.name)),
            };
            if let Some(dir) = ssp.parent() {
                fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
            }
            let refs: Vec<(&str, &[u8])> = entries
                .iter()
                .map(|(n, d)| (n.as_str(), d.as_slice()))
                .collect();
            write_fmu(&ssp, &refs)?;
            println!("wrote {}", ssp.display());
        }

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
        // an FMU inside an SSP is a zip already: deflating it again gains nothing
        let method = if name.ends_with(".fmu") {
            zip::CompressionMethod::Stored
        } else {
            zip::CompressionMethod::Deflated
        };
        let opts = SimpleFileOptions::default()
            .compression_method(method)
            .last_modified_time(zip::DateTime::default())
            .unix_permissions(if name.ends_with(".so") { 0o755 } else { 0o644 });
        zip.start_file(*name, opts).map_err(|e| e.to_string())?;
        zip.write_all(data).map_err(|e| e.to_string())?;
    }
    zip.finish().map_err(|e| e.to_string())?;
    Ok(())
}

/// The built library and how it was built (for the messages and the documentation).
struct Built {
    path: PathBuf,
    how: String,
}

/// The glibc the portable build targets.
const PORTABLE_TARGET: &str = "x86_64-unknown-linux-gnu.2.17";

fn build_library(root: &Path, release: bool, host_toolchain: bool) -> Result<Built, String> {
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let target = std::env::var("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|_| root.join("target"));
    // the FMU binary's own profile (Cargo.toml), not the tools' `release`
    let (profile, dir) = if release {
        ("fmu", "fmu")
    } else {
        ("dev", "debug")
    };
    // setup.sh's build tools, by their own path (see scripts/package.sh)
    let venv_bin = fs::canonicalize(root.join(".venv").join("build-tools"))
        .unwrap_or_else(|_| root.join(".venv").join("build-tools"))
        .join("bin");
    let zigbuild = venv_bin.join("cargo-zigbuild");
    let mut cmd = Command::new(&cargo);
    cmd.current_dir(root);
    let (path, how) = if host_toolchain || !zigbuild.exists() {
        let why = if host_toolchain {
            "as asked (--host-toolchain or EPS_TOOLCHAIN=host)".to_string()
        } else {
            format!(
                "because {} is missing (scripts/setup.sh installs it)",
                zigbuild.display()
            )
        };
        eprintln!(
            "package: building with the host toolchain {why}: the binaries need this machine's glibc"
        );
        cmd.args(["build", "--lib"]);
        (
            target.join(dir).join("libeps_testbed.so"),
            format!("with the host toolchain {why}"),
        )
    } else {
        let path_var = std::env::var("PATH").unwrap_or_default();
        cmd.env("PATH", format!("{}:{path_var}", venv_bin.display()))
            .args(["zigbuild", "--lib", "--target", PORTABLE_TARGET]);
        (
            target
                .join("x86_64-unknown-linux-gnu")
                .join(dir)
                .join("libeps_testbed.so"),
            format!("with cargo-zigbuild for {PORTABLE_TARGET}"),
        )
    };
    // no `-p`: the workspace's default members, as scripts/package.sh builds them, so that
    // the dependencies' features resolve the same and the library it built is found fresh
    cmd.args(["--profile", profile]);
    let status = cmd.status().map_err(|e| format!("cannot run cargo: {e}"))?;
    if !status.success() {
        return Err(format!("building the library {how} failed"));
    }
    Ok(Built { path, how })
}
