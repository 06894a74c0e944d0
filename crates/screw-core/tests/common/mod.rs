//! Shared proptest configuration of this crate's integration tests.
use proptest::test_runner::{Config, RngSeed};

/// `cases` cases from a fixed seed, so that CI runs are reproducible. `KINESTAT_PROPTEST_SEED=<u64>` explores
/// other inputs and `PROPTEST_CASES=<n>` overrides the count (e.g. a long soak run). Failures are printed, not
/// persisted (integration tests have no `lib.rs` next to them for proptest's regression files).
pub fn config(cases: u32) -> Config {
    let env = |name: &str| std::env::var(name).ok().and_then(|s| s.parse::<u64>().ok());
    Config {
        cases: env("PROPTEST_CASES").map_or(cases, |n| n as u32),
        rng_seed: RngSeed::Fixed(env("KINESTAT_PROPTEST_SEED").unwrap_or(0x7363_7265_7763_6f72)),
        failure_persistence: None,
        ..Config::default()
    }
}
