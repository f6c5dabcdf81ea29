#![no_main]
//! cargo-fuzz target `urdf`: see tests/fuzz/targets.rs.

#[path = "../../tests/fuzz/targets.rs"]
#[allow(dead_code)]
mod targets;

libfuzzer_sys::fuzz_target!(|data: &[u8]| targets::urdf(data));
