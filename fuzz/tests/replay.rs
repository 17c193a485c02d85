//! Every input of the fuzzing corpora and of the regression sets, through the harness
//! functions libFuzzer calls (stable toolchain, no sanitizer): a bug a fuzzer found stays
//! fixed, and the seeds stay inputs the harnesses read.

use std::fs;
use std::path::Path;

#[test]
fn every_corpus_and_regression_input_passes_its_harness() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    for (name, harness) in eps_fuzz::TARGETS {
        let mut n = 0;
        for folder in ["corpus", "regressions"] {
            let dir = root.join(folder).join(name);
            let Ok(entries) = fs::read_dir(&dir) else {
                continue;
            };
            let mut files: Vec<_> = entries.map(|e| e.expect("a folder entry").path()).collect();
            files.sort();
            for f in files
                .iter()
                .filter(|f| f.is_file() && f.file_name().is_some_and(|n| n != "README.md"))
            {
                let bytes = fs::read(f).expect("readable");
                // a panic names the input
                let r = std::panic::catch_unwind(|| harness(&bytes));
                assert!(r.is_ok(), "{name}: {} fails its harness", f.display());
                n += 1;
            }
        }
        assert!(n > 0, "{name}: no corpus");
        println!("{name}: {n} inputs");
    }
}
