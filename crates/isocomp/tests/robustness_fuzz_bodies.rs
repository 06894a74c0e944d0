//! The bodies of the cargo-fuzz targets (`fuzz/bodies/isocomp.rs`) run by `cargo test` on proptest inputs:
//! arbitrary bytes and arbitrary `f64` bit patterns. Same invariants as the fuzzer (no panic, every `Ok`
//! finite), without nightly flags. The long run is `scripts/fuzz.sh`.

#[allow(dead_code)]
#[path = "../../../fuzz/bodies/isocomp.rs"]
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
    fn synthesis_arbitrary_bytes(data in prop::collection::vec(any::<u8>(), 0..400)) {
        body::synthesis(&data);
    }

    #[test]
    fn synthesis_arbitrary_bit_patterns(bits in prop::collection::vec(any::<u64>(), 40)) {
        body::synthesis(&bytes::encode_bits(&bits));
    }

    #[test]
    fn synthesis_from_jacobian_arbitrary_bytes(data in prop::collection::vec(any::<u8>(), 0..600)) {
        body::synthesis_from_jacobian(&data);
    }

    #[test]
    fn classify_and_map_arbitrary_bytes(data in prop::collection::vec(any::<u8>(), 0..700)) {
        body::classify_and_map(&data);
    }

    #[test]
    fn fast_synthesis_arbitrary_bytes(data in prop::collection::vec(any::<u8>(), 0..500)) {
        body::fast_synthesis(&data);
    }

    #[test]
    fn impedance_arbitrary_bytes(data in prop::collection::vec(any::<u8>(), 0..500)) {
        body::impedance(&data);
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
    let n = run_seeds("classify_and_map", body::classify_and_map)
        + run_seeds("synthesis", body::synthesis)
        + run_seeds("synthesis_from_jacobian", body::synthesis_from_jacobian)
        + run_seeds("impedance", body::impedance)
        + run_seeds("fast_synthesis", body::fast_synthesis);
    assert!(n >= 3, "expected the committed crash inputs, found {n}");
}

/// The bit-pattern suites feed what they claim: whatever the order of byte and float reads, each float read is
/// exactly one of the encoded bit patterns.
#[test]
fn bit_patterns_are_read_as_floats() {
    let values = [f64::NAN, -0.0, 5e-324, f64::MAX, 1.5];
    let mut words = vec![3u64];
    words.extend(values.iter().map(|v| v.to_bits()));
    let data = bytes::encode_bits(&words);
    let mut b = bytes::Bytes::new(&data);
    assert_eq!(b.byte(), 3);
    for v in values {
        assert_eq!(b.f64().to_bits(), v.to_bits());
    }
    assert!(b.is_empty());
    assert_eq!(b.f64(), 0.0);
}
