#![no_main]
//! libFuzzer's entry for the `rig` harness (eps_fuzz::rig).

libfuzzer_sys::fuzz_target!(|data: &[u8]| eps_fuzz::rig(data));
