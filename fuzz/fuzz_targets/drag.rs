#![no_main]
//! cargo-fuzz target `drag`: see tests/fuzz/targets.rs.

#[path = "../../tests/fuzz/targets.rs"]
#[allow(dead_code)]
mod targets;

libfuzzer_sys::fuzz_target!(|data: &[u8]| targets::drag(data));
