//! cargo-fuzz target `impedance`: the body `impedance` of `fuzz/bodies/isocomp.rs`, which `cargo test` also runs
//! (`crates/*/tests/robustness_fuzz_bodies.rs`). No panic; every `Ok` finite.
#![no_main]

#[allow(dead_code)]
#[path = "../bodies/isocomp.rs"]
mod body;
#[allow(dead_code)]
#[path = "../bodies/bytes.rs"]
mod bytes;

libfuzzer_sys::fuzz_target!(|data: &[u8]| body::impedance(data));
