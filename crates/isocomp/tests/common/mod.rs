//! Shared helpers of this crate's integration tests.
#![allow(dead_code)]

pub mod general;

use proptest::test_runner::{Config, RngSeed};

/// Cases of the guard properties (each case runs several syntheses).
pub const GUARD_CASES: u32 = 48;

/// The seed of CI runs.
const CI_SEED: u64 = 0x6b69_6e65_7374_6174;

/// `cases` cases. Seeded in CI, so that a red run is reproducible: `KINESTAT_PROPTEST_SEED=<u64>`, else
/// `PROPTEST_RNG_SEED` (which `scripts/test.sh` sets), else a fixed seed when `CI` is set; elsewhere a fresh
/// random seed, so that local runs explore new inputs. `PROPTEST_CASES=<n>` overrides the count (e.g. a long
/// soak run). Failures are printed, not persisted (integration tests have no `lib.rs` next to them for
/// proptest's regression files).
pub fn config(cases: u32) -> Config {
    let env = |name: &str| std::env::var(name).ok().and_then(|s| s.parse::<u64>().ok());
    let seed = env("KINESTAT_PROPTEST_SEED")
        .or_else(|| env("PROPTEST_RNG_SEED"))
        .or_else(|| std::env::var_os("CI").map(|_| CI_SEED));
    Config {
        cases: env("PROPTEST_CASES").map_or(cases, |n| n as u32),
        rng_seed: seed.map_or(RngSeed::Random, RngSeed::Fixed),
        failure_persistence: None,
        ..Config::default()
    }
}
