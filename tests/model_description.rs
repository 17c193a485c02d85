//! The checked-in model descriptions (each in its model's folder) are what the code
//! generates (regenerate them with `scripts/package.sh` or `cargo run --release --bin
//! package`).

use eps_testbed::fmi::Version;
use eps_testbed::fmi::description::{model_description, token};
use eps_testbed::models::MODEL_TYPES;

const VERSIONS: [(Version, &str); 2] = [(Version::Fmi2, "fmi2"), (Version::Fmi3, "fmi3")];

#[test]
fn checked_in_model_descriptions_are_current() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    for m in MODEL_TYPES {
        for (v, dir) in VERSIONS {
            let path = root
                .join(m.folder)
                .join(format!("modelDescription-{dir}.xml"));
            let on_disk = std::fs::read_to_string(&path)
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            assert!(
                on_disk == model_description(m, v),
                "{} is stale: run `scripts/package.sh` and commit it",
                path.display()
            );
        }
    }
}

#[test]
fn the_checked_in_descriptions_are_those_of_the_models_and_no_other() {
    // the Python tests find the models by these files (python/eps/__init__.py, models())
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut want: Vec<String> = MODEL_TYPES
        .iter()
        .flat_map(|m| VERSIONS.map(|(_, dir)| format!("{}/modelDescription-{dir}.xml", m.folder)))
        .collect();
    want.sort();
    let mut got = Vec::new();
    for dir in std::fs::read_dir(root.join("src/models")).unwrap() {
        let dir = dir.unwrap().path();
        for f in std::fs::read_dir(&dir).into_iter().flatten() {
            let name = f.unwrap().file_name().to_string_lossy().into_owned();
            if name.starts_with("modelDescription") {
                let folder = dir.file_name().unwrap().to_string_lossy();
                got.push(format!("src/models/{folder}/{name}"));
            }
        }
    }
    got.sort();
    assert_eq!(
        got, want,
        "src/models holds descriptions of no model of the list, or a model lacks its own"
    );
}

#[test]
fn tokens_differ_per_model_and_version_and_follow_the_description() {
    let mut seen = std::collections::HashSet::new();
    for m in MODEL_TYPES {
        for v in [Version::Fmi2, Version::Fmi3] {
            let t = token(m, v);
            assert!(seen.insert(t.to_string()), "duplicate token {t}");
            assert!(model_description(m, v).contains(t));
            assert_eq!(t.len(), 38);
        }
    }
}
