//! cargo-fuzz target `urdf_text`: the body `urdf_text` of `fuzz/bodies/screw_core.rs`, which `cargo test` also runs
//! (`crates/*/tests/robustness_fuzz_bodies.rs`). No panic; every `Ok` finite.
#![no_main]

#[allow(dead_code)]
#[path = "../bodies/screw_core.rs"]
mod body;
#[allow(dead_code)]
#[path = "../bodies/bytes.rs"]
mod bytes;

libfuzzer_sys::fuzz_target!(|data: &[u8]| body::urdf_text(data));
