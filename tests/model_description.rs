//! The checked-in model descriptions are what the code generates (regenerate them with
//! `cargo run --release --bin package`).

use eps_testbed::fmi::Version;
use eps_testbed::fmi::description::{model_description, token};
use eps_testbed::models::MODEL_TYPES;

#[test]
fn checked_in_model_descriptions_are_current() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    for m in MODEL_TYPES {
        for (v, dir) in [(Version::Fmi2, "fmi2"), (Version::Fmi3, "fmi3")] {
            let path = root.join(format!("modelDescription/{dir}/{}.xml", m.name));
            let on_disk = std::fs::read_to_string(&path)
                .unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            assert!(
                on_disk == model_description(m, v),
                "{} is stale: run `cargo run --release --bin package` and commit it",
                path.display()
            );
        }
    }
}

#[test]
fn the_checked_in_descriptions_are_those_of_the_models_and_no_other() {
    // the Python tests take their list of models from this folder (python/eps/__init__.py)
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut want: Vec<String> = MODEL_TYPES
        .iter()
        .map(|m| format!("{}.xml", m.name))
        .collect();
    want.sort();
    for dir in ["fmi2", "fmi3"] {
        let mut got: Vec<String> = std::fs::read_dir(root.join("modelDescription").join(dir))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        got.sort();
        assert_eq!(
            got, want,
            "modelDescription/{dir} holds other files than the models' descriptions"
        );
    }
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
