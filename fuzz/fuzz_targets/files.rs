#![no_main]
//! libFuzzer's entry for the `files` harness (eps_fuzz::files).

libfuzzer_sys::fuzz_target!(|data: &[u8]| eps_fuzz::files(data));
