#!/usr/bin/env bash
# The whole test suite: Rust format, lints and tests, then the Python package built from source into a fresh
# virtual environment and its pytest suite (including the clean-venv install test of the built wheel).
#
# Needs: a Rust toolchain (cargo, rustfmt, clippy) and CPython >= 3.9 with the venv module. Everything else
# (maturin, numpy, pytest, hypothesis, matplotlib, mujoco, mypy) comes from PyPI into .venv-test.
# Runs from any working directory. Environment: PYTHON (default python3).
# Options: --python-only skips the Rust steps (format, clippy, cargo test), --rust-only the Python ones.
set -euo pipefail

RUST=1
PY=1
for arg in "$@"; do
  case "$arg" in
    --python-only) RUST=0 ;;
    --rust-only) PY=0 ;;
    *) echo "usage: $0 [--python-only | --rust-only]" >&2; exit 2 ;;
  esac
done

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
PYTHON="${PYTHON:-python3}"

step() { printf '\n==> %s\n' "$*"; }

step "shipped text cites the papers, not internal labels"
bash scripts/check_text.sh

if [ "$RUST" = 1 ]; then
  step "cargo fmt --check"
  cargo fmt --all -- --check

  step "cargo clippy (workspace, all targets, all features, -D warnings)"
  cargo clippy --workspace --all-targets --all-features -- -D warnings

  step "cargo test (workspace, all features)"
  # A fixed proptest seed (set PROPTEST_RNG_SEED to another u64 to vary it): a red run is reproducible.
  # Developers exploring new inputs run `cargo test` directly, which draws random seeds.
  PROPTEST_RNG_SEED="${PROPTEST_RNG_SEED:-20261213}" cargo test --workspace --all-features

  step "cargo doc (workspace, no dependencies, warnings denied)"
  # The binding crate is left out: its doc comments are the Python docstrings (numpy shapes in brackets).
  RUSTDOCFLAGS="-D warnings" cargo doc --workspace --exclude kinestat-python --no-deps --all-features

  step "cargo package (the publishable crates, in dependency order, each built from its package)"
  # The verification builds each crate against its sibling packages through a local overlay registry, whose
  # sources cargo extracts once per version under $CARGO_HOME/registry/src/-<hash>/ (local registries have no
  # host name) and never refreshes: a copy left by an earlier run of the same version would be built instead of
  # today's package. Remove those copies of our own crates first (crates.io's are untouched).
  for stale in "${CARGO_HOME:-$HOME/.cargo}"/registry/src/-*/{screw-core,hybrid3rpr,isocomp}-[0-9]*; do
    if [ -d "$stale" ]; then rm -rf "$stale"; fi
  done
  cargo package --workspace --exclude kinestat-python --locked

  # Supply chain (licenses, bans, sources; offline). cargo-deny takes ~8 min to build, so it is not installed
  # here: it runs where a developer has it (`cargo install cargo-deny --locked`).
  if command -v cargo-deny >/dev/null 2>&1; then
    step "cargo deny --offline check licenses bans sources"
    cargo deny --offline check licenses bans sources
  fi
fi

if [ "$PY" = 0 ]; then
  step "Rust checks passed"
  exit 0
fi

step "build the kinestat wheel (pip + maturin from PyPI)"
VENV="$ROOT/.venv-test"
rm -rf "$VENV"
"$PYTHON" -m venv "$VENV"
"$VENV/bin/python" -m pip install --quiet --upgrade pip
WHEEL_DIR="$ROOT/target/python-wheels"
rm -rf "$WHEEL_DIR"
# The test suite's deliberate-panic hook is a cargo feature that release wheels do not enable.
MATURIN_PEP517_ARGS="--features test-hooks" \
  "$VENV/bin/python" -m pip wheel --no-deps --wheel-dir "$WHEEL_DIR" "$ROOT/python"
WHEEL="$(ls "$WHEEL_DIR"/kinestat-*.whl)"

step "install kinestat[test,docs] into $VENV"
"$VENV/bin/python" -m pip install --quiet "${WHEEL}[test,docs]"

step "twine check (the wheel's metadata renders and is complete)"
"$VENV/bin/python" -m twine check --strict "$WHEEL"

step "pytest tests/python"
# Run from a directory that does not contain the source package, so the installed wheel is what is tested.
cd "$ROOT/tests/python"
KINESTAT_WHEEL="$WHEEL" "$VENV/bin/python" -m pytest -q -p no:cacheprovider "$ROOT/tests/python"

step "documentation site (Sphinx, warnings as errors; its tutorials' examples ran above as doctests)"
"$VENV/bin/python" -m sphinx -W --keep-going -q -b html "$ROOT/docs/site" "$ROOT/target/docs-site"

step "all tests passed"
