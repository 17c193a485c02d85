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
                // the variables layer's macros are exported at the crate root
                let name = match name.as_str() {
                    "declare_variables" | "declare_enum" => "variables".to_string(),
                    _ => name,
                };
                if name != layer && !name.is_empty() {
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

    /// A module by its path from the crate root (`[]` is the root), for each file of `src/`
    /// but the binaries': `a.rs` and `a/mod.rs` are `[a]`.
    fn module_files(src: &Path) -> BTreeMap<Vec<String>, String> {
        let mut all = Vec::new();
        files(src, &mut all);
        let mut out = BTreeMap::new();
        for path in all {
            let rel = path.strip_prefix(src).unwrap();
            let mut parts: Vec<String> = rel.iter().map(|p| p.to_str().unwrap().into()).collect();
            if parts[0] == "bin" {
                continue;
            }
            let last = parts.pop().unwrap();
            if !matches!(last.as_str(), "mod.rs" | "lib.rs") {
                parts.push(last.trim_end_matches(".rs").into());
            }
            out.insert(parts, std::fs::read_to_string(&path).unwrap());
        }
        out
    }

    /// The code without comments, string literals and `#[cfg(test)]` modules written inline
    /// (a test module's `super` is its file, and its imports are not the library's).
    fn code(text: &str) -> String {
        let mut out = String::new();
        let mut chars = text.chars().peekable();
        while let Some(c) = chars.next() {
            match c {
                '/' if chars.peek() == Some(&'/') => {
                    for c in chars.by_ref() {
                        if c == '\n' {
                            out.push('\n');
                            break;
                        }
                    }
                }
                '"' => {
                    let mut escaped = false;
                    for c in chars.by_ref() {
                        if !escaped && c == '"' {
                            break;
                        }
                        escaped = !escaped && c == '\\';
                    }
                    out.push_str("\"\"");
                }
                _ => out.push(c),
            }
        }
        // `#[cfg(test)] mod NAME {` up to its closing brace
        while let Some(at) = out.find("#[cfg(test)]\nmod ") {
            let open = at + out[at..].find(['{', ';']).unwrap();
            if out.as_bytes()[open] == b';' {
                out.replace_range(at..open + 1, "");
                continue;
            }
            let mut depth = 0;
            let close = out[open..]
                .char_indices()
                .find_map(|(i, c)| {
                    depth += (c == '{') as i32 - (c == '}') as i32;
                    (depth == 0).then_some(open + i)
                })
                .unwrap();
            out.replace_range(at..close + 1, "");
        }
        out
    }

    /// `a::{b, c::{d, e}}` as `a::b`, `a::c::d`, `a::c::e` (without `as` renames).
    fn expand_use(tree: &str) -> Vec<String> {
        let tree = tree.trim();
        let Some(open) = tree.find('{') else {
            return vec![tree.split(" as ").next().unwrap().trim().to_string()];
        };
        let prefix = &tree[..open];
        let inner = &tree[open + 1..tree.rfind('}').unwrap()];
        let (mut parts, mut depth, mut start) = (Vec::new(), 0, 0);
        for (i, c) in inner.char_indices() {
            match c {
                '{' => depth += 1,
                '}' => depth -= 1,
                ',' if depth == 0 => {
                    parts.push(&inner[start..i]);
                    start = i + 1;
                }
                _ => {}
            }
        }
        parts.push(&inner[start..]);
        let mut out = Vec::new();
        for part in parts.into_iter().filter(|p| !p.trim().is_empty()) {
            for p in expand_use(part) {
                out.push(if p == "self" {
                    prefix.trim_end_matches("::").to_string()
                } else {
                    format!("{prefix}{p}")
                });
            }
        }
        out
    }

    /// The modules each module names: its `use` trees, and every path that starts at
    /// `crate`, `$crate`, `super` or `self` or at one of its own child modules (as the
    /// `models!` list names each model's module), resolved to the deepest module it goes
    /// through.
    fn module_imports(src: &Path) -> BTreeMap<Vec<String>, BTreeSet<Vec<String>>> {
        let modules = module_files(src);
        let mut out = BTreeMap::new();
        for (module, text) in &modules {
            let code = code(text);
            let mut paths: Vec<String> = Vec::new();
            let mut rest = code.as_str();
            while let Some(at) = rest.find("use ") {
                let before = rest[..at].chars().last();
                rest = &rest[at + 4..];
                if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
                    continue;
                }
                let end = rest.find(';').unwrap_or(rest.len());
                paths.extend(expand_use(&rest[..end]));
            }
            let word = |c: char| c.is_alphanumeric() || c == '_' || c == '$';
            let bytes = code.as_bytes();
            let mut i = 0;
            while i < code.len() {
                if word(bytes[i] as char) && (i == 0 || !word(bytes[i - 1] as char)) {
                    let len = code[i..]
                        .find(|c: char| !(word(c) || c == ':'))
                        .unwrap_or(code.len() - i);
                    paths.push(code[i..i + len].trim_end_matches(':').to_string());
                    i += len.max(1);
                } else {
                    i += 1;
                }
            }
            let mut named = BTreeSet::new();
            for path in paths {
                let segments: Vec<&str> = path.split("::").map(str::trim).collect();
                if segments.len() < 2 {
                    continue;
                }
                let mut at: Vec<String> = module.clone();
                let mut rest = &segments[..];
                match segments[0] {
                    "crate" | "$crate" => {
                        at.clear();
                        rest = &rest[1..];
                    }
                    "self" => rest = &rest[1..],
                    "super" => {
                        while rest.first() == Some(&"super") {
                            at.pop();
                            rest = &rest[1..];
                        }
                    }
                    child => {
                        let mut c = at.clone();
                        c.push(child.to_string());
                        if !modules.contains_key(&c) {
                            continue;
                        }
                    }
                }
                for s in rest {
                    let mut next = at.clone();
                    next.push(s.to_string());
                    if !modules.contains_key(&next) {
                        break;
                    }
                    at = next;
                }
                if at != *module {
                    named.insert(at);
                }
            }
            out.insert(module.clone(), named);
        }
        out
    }

    #[test]
    fn no_module_imports_one_that_imports_it_back() {
        let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
        let graph = module_imports(&src);
        let name = |m: &Vec<String>| format!("crate::{}", m.join("::"));
        // every circle, found as a path back to where a depth-first walk started
        let mut circles = Vec::new();
        for start in graph.keys() {
            let mut stack = vec![(start.clone(), vec![start.clone()])];
            let mut seen = BTreeSet::new();
            while let Some((at, path)) = stack.pop() {
                for next in &graph[&at] {
                    if next == start {
                        circles.push(path.iter().chain([start]).map(name).collect::<Vec<_>>());
                    } else if next > start && seen.insert(next.clone()) {
                        let mut p = path.clone();
                        p.push(next.clone());
                        stack.push((next.clone(), p));
                    }
                }
            }
        }
        assert!(
            circles.is_empty(),
            "modules that import each other: {circles:#?}"
        );
        // the reader sees the imports that matter here
        let models = |m: &str| vec!["models".to_string(), m.to_string()];
        assert!(graph[&vec!["models".to_string()]].contains(&models("eps_plant")));
        assert!(graph[&models("observer")].contains(&models("eps_plant")));
        let fmi = |m: &str| vec!["fmi".to_string(), m.to_string()];
        assert!(graph[&fmi("description")].contains(&vec!["models".to_string()]));
        assert!(graph[&fmi("description")].contains(&fmi("phase")));
    }

    #[test]
    fn the_module_reader_sees_a_circle() {
        let dir = std::env::temp_dir().join(format!("eps_modules_{}", std::process::id()));
        std::fs::create_dir_all(dir.join("a")).unwrap();
        let files = [
            ("lib.rs", "pub mod a;\n"),
            (
                "a/mod.rs",
                "mod b;\nmod c;\npub use b::X; // c::Y in a comment\n",
            ),
            ("a/b.rs", "use super::{c::{self, Z}, W};\npub struct X;\n"),
            (
                "a/c.rs",
                "pub struct Z;\nfn f() -> &'static str { \"super::W\" }\n#[cfg(test)]\nmod tests {\n    use super::super::W;\n}\n",
            ),
        ];
        for (path, text) in files {
            std::fs::write(dir.join(path), text).unwrap();
        }
        let got = module_imports(&dir);
        std::fs::remove_dir_all(&dir).unwrap();
        let m = |p: &[&str]| p.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        assert_eq!(got[&m(&["a"])], [m(&["a", "b"])].into());
        assert_eq!(got[&m(&["a", "b"])], [m(&["a"]), m(&["a", "c"])].into());
        assert!(got[&m(&["a", "c"])].is_empty());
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
