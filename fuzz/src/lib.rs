//! Fuzzing harnesses for every input surface of the FMUs (docs/fuzzing.md). Each takes the
//! fuzzer's bytes, builds what a master, a network or a user could hand the library, and
//! checks that the answer is a status and not a panic or undefined behaviour. libFuzzer
//! (fuzz_targets/, with AddressSanitizer) and the replay test (tests/replay.rs, stable)
//! call the same functions.

#![deny(unsafe_code)]
#![deny(clippy::undocumented_unsafe_blocks)]

mod files;
// the C ABI's calls, as a master makes them: the one module with unsafe code
#[allow(unsafe_code)]
mod fmi;
mod rig;
mod seal;
mod state;

pub use files::files;
pub use fmi::fmi;
pub use rig::rig;
pub use state::{PRESETS, state, stepped};

/// A harness: the fuzzer's bytes in, a panic for a finding.
pub type Harness = fn(&[u8]);

/// The harnesses by target name, as fuzz_targets/ and the corpus folders name them.
pub const TARGETS: &[(&str, Harness)] = &[
    ("rig", rig),
    ("state", state),
    ("files", files),
    ("fmi", fmi),
];
