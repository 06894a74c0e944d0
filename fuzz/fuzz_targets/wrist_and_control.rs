//! cargo-fuzz target `wrist_and_control`: the body `wrist_and_control` of `fuzz/bodies/hybrid3rpr.rs`, which `cargo test` also runs
//! (`crates/*/tests/robustness_fuzz_bodies.rs`). No panic; every `Ok` finite.
#![no_main]

#[allow(dead_code)]
#[path = "../bodies/hybrid3rpr.rs"]
mod body;
#[allow(dead_code)]
#[path = "../bodies/bytes.rs"]
mod bytes;

libfuzzer_sys::fuzz_target!(|data: &[u8]| body::wrist_and_control(data));
