//! cargo-fuzz target `synthesis_from_jacobian`: the body `synthesis_from_jacobian` of `fuzz/bodies/isocomp.rs`, which `cargo test` also runs
//! (`crates/*/tests/robustness_fuzz_bodies.rs`). No panic; every `Ok` finite.
#![no_main]

#[allow(dead_code)]
#[path = "../bodies/isocomp.rs"]
mod body;
#[allow(dead_code)]
#[path = "../bodies/bytes.rs"]
mod bytes;

libfuzzer_sys::fuzz_target!(|data: &[u8]| body::synthesis_from_jacobian(data));
