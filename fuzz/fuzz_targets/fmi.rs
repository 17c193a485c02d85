#![no_main]
//! libFuzzer's entry for the `fmi` harness (eps_fuzz::fmi).

libfuzzer_sys::fuzz_target!(|data: &[u8]| eps_fuzz::fmi(data));
