//! The bodies of the cargo-fuzz targets (`fuzz/bodies/screw_core.rs`) run by `cargo test` on proptest inputs:
//! arbitrary bytes and arbitrary `f64` bit patterns. The same invariants as the fuzzer (no panic, every `Ok`
//! finite, round-trips), without nightly flags. The long run is `scripts/fuzz.sh`.

#[path = "../../../fuzz/bodies/screw_core.rs"]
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
        cases: 256,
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
    fn urdf_text_arbitrary_bytes(data in prop::collection::vec(any::<u8>(), 0..400)) {
        body::urdf_text(&data);
    }

    #[test]
    fn urdf_structured_arbitrary_bytes(data in prop::collection::vec(any::<u8>(), 0..400)) {
        body::urdf_structured(&data);
    }

    #[test]
    fn screws_arbitrary_bytes(data in prop::collection::vec(any::<u8>(), 0..120)) {
        body::screws(&data);
    }

    #[test]
    fn screws_arbitrary_bit_patterns(bits in prop::collection::vec(any::<u64>(), 12)) {
        body::screws(&bytes::encode_bits(&bits));
    }

    #[test]
    fn dh_chain_arbitrary_bytes(data in prop::collection::vec(any::<u8>(), 0..400)) {
        body::dh_chain(&data);
    }
}

/// The URDF fixture of the project parses through the text body (seeds the fuzzer's corpus too).
#[test]
fn urdf_text_on_the_puma_fixture() {
    let xml = std::fs::read(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tests/data/puma.urdf"
    ))
    .unwrap();
    body::urdf_text(&xml);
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
    let n = run_seeds("urdf_text", body::urdf_text)
        + run_seeds("urdf_structured", body::urdf_structured)
        + run_seeds("screws", body::screws)
        + run_seeds("dh_chain", body::dh_chain);
    assert!(n >= 1, "expected the committed seeds, found {n}");
}
