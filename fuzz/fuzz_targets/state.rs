#![no_main]
//! libFuzzer's entry for the `state` harness (eps_fuzz::state).

libfuzzer_sys::fuzz_target!(|data: &[u8]| eps_fuzz::state(data));
