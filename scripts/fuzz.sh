#!/usr/bin/env bash
# The long fuzz run: every cargo-fuzz target of fuzz/ for a bounded time, seeded, with the executions counted.
#
#   scripts/fuzz.sh [SECONDS_PER_TARGET [SEEDS [TARGET...]]]     defaults: 60 s, seed 1, all targets
#
# SEEDS is one seed or a comma-separated list (`1,424242,7`): every target runs once per seed, SECONDS_PER_TARGET
# each, in one go, so a run explores from several starting points. Example: the 3-RPR direct kinematics for 5
# minutes on each of three seeds (15 minutes in all):
#
#   scripts/fuzz.sh 300 1,424242,7 forward_kinematics
#
# Needs cargo-fuzz (`cargo install cargo-fuzz --locked`) and a C++ compiler; the stable toolchain is enough:
# RUSTC_BOOTSTRAP=1 unlocks the -Z flags cargo-fuzz passes. Builds with optimisations and debug assertions,
# without a sanitizer (the library forbids unsafe code: the fuzzers look for panics and for non-finite Ok
# results, which the target bodies assert). Corpora grow in fuzz/corpus/<target> (git-ignored, seeded from
# fuzz/seeds/<target>); a crash leaves its input in fuzz/artifacts/<target>/ and makes this script fail. Turn
# each crash into a regression test (crates/*/tests/robustness_regressions.rs).
#
# The same target bodies run on a fixed seeded input set in the regular `cargo test`
# (crates/*/tests/robustness_fuzz_bodies.rs), so CI checks the invariants without this build.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT/fuzz"
SECONDS_PER_TARGET="${1:-60}"
SEEDS="${2:-1}"
IFS=',' read -r -a SEED_LIST <<<"$SEEDS"
shift $(( $# > 2 ? 2 : $# ))
TARGETS=("$@")
if [ ${#TARGETS[@]} -eq 0 ]; then
    mapfile -t TARGETS < <(RUSTC_BOOTSTRAP=1 cargo fuzz list)
fi
export RUSTC_BOOTSTRAP=1
FLAGS=(-O -a -s none)

echo "==> building ${#TARGETS[@]} fuzz targets"
for t in "${TARGETS[@]}"; do
    cargo fuzz build "${FLAGS[@]}" "$t"
done

total=0
failed=()
for t in "${TARGETS[@]}"; do
  for SEED in "${SEED_LIST[@]}"; do
    mkdir -p "corpus/$t" "seeds/$t"
    log="$(mktemp)"
    echo "==> $t: ${SECONDS_PER_TARGET}s, seed $SEED"
    set +e
    cargo fuzz run "${FLAGS[@]}" "$t" "corpus/$t" "seeds/$t" -- \
        -max_total_time="$SECONDS_PER_TARGET" -seed="$SEED" -max_len=4096 -rss_limit_mb=2048 \
        -timeout=10 -print_final_stats=1 >"$log" 2>&1
    rc=$?
    set -e
    execs="$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | grep -o '[0-9]*$' | tail -1)"
    execs="${execs:-0}"
    total=$((total + execs))
    if [ $rc -ne 0 ]; then
        failed+=("$t (seed $SEED)")
        echo "    FAILED (exit $rc) after $execs executions; last lines:"
        tail -30 "$log" | sed 's/^/    /'
    else
        echo "    $execs executions, no crash ($(grep -o 'cov: [0-9]*' "$log" | tail -1))"
    fi
    rm -f "$log"
  done
done

echo "==> total: $total executions across ${#TARGETS[@]} targets x ${#SEED_LIST[@]} seeds, ${#failed[@]} failing"
if [ ${#failed[@]} -ne 0 ]; then
    echo "failing targets: ${failed[*]} (inputs in fuzz/artifacts/)"
    exit 1
fi
