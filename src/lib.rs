//! EPS test-bed simulator blocks (Nehaoua, Djemaï, Pudlo 2013) as FMI 2.0 / 3.0
//! co-simulation FMUs.
//!
//! * [`models`]: the blocks as plain safe Rust.
//! * [`fmi`]: the FMI export layer, written once for all models (the only `unsafe` code).
//! * [`rig`]: the physical rig's frames and transports, used by the `HardwareAdapter`.
//! * [`log`]: the messages both report while stepping (a leaf: `rig` does not use `models`).
//! * [`variables`]: how a model declares its variables and their units (a leaf).
//!
//! The layers import one way only: `fmi` → `models` → `rig` → `log`, and each of them
//! `variables` (the test below reads the `use` lines).
#![deny(clippy::undocumented_unsafe_blocks)]

pub mod fmi;
pub mod log;
pub mod models;
pub mod rig;
pub mod variables;

#[cfg(test)]
mod tests {
    use std::collections::{BTreeMap, BTreeSet};
    use std::path::Path;

    /// What each layer may import of the crate, by the `crate::NAME` (and `$crate::NAME`)
    /// paths its files name. The layers' files reach each other that way; a `super::`
    /// path climbing out of a layer would not be seen (there is none).
    const MAY_IMPORT: &[(&str, &[&str])] = &[
        ("log", &[]),
        ("variables", &[]),
        ("rig", &["log"]),
        ("models", &["log", "variables", "rig"]),
        ("fmi", &["log", "variables", "models"]),
    ];

    fn files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
        for entry in std::fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                files(&path, out);
            } else if path.extension().is_some_and(|x| x == "rs") {
                out.push(path);
            }
        }
    }

    /// The layers each file of a layer names: `crate::NAME` and `$crate::NAME`.
    fn imports(src: &Path) -> BTreeMap<String, BTreeSet<String>> {
        let mut all = Vec::new();
        files(src, &mut all);
        let mut out: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
        let prefix = concat!("crate", "::");
        for path in all {
            let rel = path.strip_prefix(src).unwrap();
            let first = rel.iter().next().unwrap().to_str().unwrap();
            let layer = first.trim_end_matches(".rs");
            if layer == "lib" || layer == "bin" {
                continue;
            }
            let text = std::fs::read_to_string(&path).unwrap();
            let named = out.entry(layer.to_string()).or_default();
            for (at, _) in text.match_indices(prefix) {
                let name: String = text[at + prefix.len()..]
                    .chars()
                    .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                    .collect();
                if name != layer && !name.is_empty() && name != "declare_variables" {
                    named.insert(name);
                }
            }
        }
        out
    }

    #[test]
    fn the_layers_import_one_way() {
        let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
        let got = imports(&src);
        let allowed: BTreeMap<&str, &[&str]> = MAY_IMPORT.iter().copied().collect();
        assert_eq!(
            got.keys().map(String::as_str).collect::<BTreeSet<_>>(),
            allowed.keys().copied().collect::<BTreeSet<_>>(),
            "the layers of src/ and MAY_IMPORT differ"
        );
        for (layer, named) in &got {
            for name in named {
                assert!(
                    allowed[layer.as_str()].contains(&name.as_str()),
                    "src/{layer} imports crate::{name}: {layer} may import only {:?}",
                    allowed[layer.as_str()]
                );
            }
        }
        // and the table itself has no circle: each layer imports only layers listed before it
        for (i, (layer, may)) in MAY_IMPORT.iter().enumerate() {
            for m in *may {
                let j = MAY_IMPORT.iter().position(|(l, _)| l == m).unwrap();
                assert!(j < i, "{layer} may import {m}, listed after it");
            }
        }
    }

    #[test]
    fn the_layer_reader_sees_an_upward_import() {
        // the check above fails on the import it exists for: rig naming models
        let dir = std::env::temp_dir().join(format!("eps_layers_{}", std::process::id()));
        std::fs::create_dir_all(dir.join("rig")).unwrap();
        std::fs::write(
            dir.join("rig/session.rs"),
            concat!(
                "use crate",
                "::models::Log;\nuse crate",
                "::log::Severity;\n"
            ),
        )
        .unwrap();
        std::fs::write(dir.join("log.rs"), "pub struct Log;\n").unwrap();
        let got = imports(&dir);
        std::fs::remove_dir_all(&dir).unwrap();
        assert_eq!(got["rig"], ["log", "models"].map(String::from).into());
        assert!(got["log"].is_empty());
    }
}
