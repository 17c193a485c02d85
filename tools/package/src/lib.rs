//! The packaging's readers and writers that other crates use too: the rigs of
//! `systems/*.toml` as SSP and OSP files ([`system`]; the fuzzing harnesses write them
//! from any description). The command itself is `src/main.rs`.

pub mod system;
