//! The bodies of the cargo-fuzz targets (`fuzz/bodies/hybrid3rpr.rs`) run by `cargo test` on proptest inputs:
//! arbitrary bytes and arbitrary `f64` bit patterns. Same invariants as the fuzzer (no panic, every `Ok`
//! finite, every assembly mode reproduces its leg lengths), without nightly flags. The long run is
//! `scripts/fuzz.sh`.

#[path = "../../../fuzz/bodies/hybrid3rpr.rs"]
mod body;
#[allow(dead_code)]
#[path = "../../../fuzz/bodies/bytes.rs"]
mod bytes;

use proptest::prelude::*;

/// Seeded in CI, so that a red run is reproducible: `KINESTAT_PROPTEST_SEED=<u64>`, else `PROPTEST_RNG_SEED`
/// (which `scripts/test.sh` sets), else a fixed seed when `CI` is set; elsewhere a fresh random seed, so that
/// local runs explore new inputs.
fn config() -> ProptestConfig {
    let env = |name: &str| std::env::var(name).ok().and_then(|s| s.parse::<u64>().ok());
    let seed = env("KINESTAT_PROPTEST_SEED")
        .or_else(|| env("PROPTEST_RNG_SEED"))
        .or_else(|| std::env::var_os("CI").map(|_| 0x6b69_6e65_7374_6174));
    ProptestConfig {
        cases: 128,
        rng_seed: seed.map_or(
            proptest::test_runner::RngSeed::Random,
            proptest::test_runner::RngSeed::Fixed,
        ),
        ..ProptestConfig::default()
    }
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn forward_kinematics_arbitrary_bytes(data in prop::collection::vec(any::<u8>(), 0..200)) {
        body::forward_kinematics(&data);
    }

    #[test]
    fn forward_kinematics_arbitrary_bit_patterns(bits in prop::collection::vec(any::<u64>(), 30)) {
        body::forward_kinematics(&bytes::encode_bits(&bits));
    }

    #[test]
    fn wrist_and_control_arbitrary_bytes(data in prop::collection::vec(any::<u8>(), 0..400)) {
        body::wrist_and_control(&data);
    }
}

/// Every input kept in `fuzz/seeds/<target>/` (the corpus seeds and the crashes the fuzzer found, each fixed)
/// runs through its body.
fn run_seeds(target: &str, body: fn(&[u8])) -> usize {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../fuzz/seeds/").to_owned() + target;
    let mut n = 0;
    for entry in std::fs::read_dir(&dir).into_iter().flatten().flatten() {
        let data = std::fs::read(entry.path()).unwrap();
        body(&data);
        n += 1;
    }
    n
}

#[test]
fn fuzz_seeds_and_past_crashes() {
    let n = run_seeds("forward_kinematics", body::forward_kinematics)
        + run_seeds("wrist_and_control", body::wrist_and_control);
    assert!(n >= 2, "expected the committed crash inputs, found {n}");
}
