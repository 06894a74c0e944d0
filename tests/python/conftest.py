"""Shared fixtures of the Python test suite (runs against the installed `kinestat` package)."""

from __future__ import annotations

import json
import os
import pathlib
from typing import Any, Dict

import numpy as np
import pytest

import kinestat as ks

# Under CI, hypothesis draws the same examples on every run (a red CI is then reproducible and not a matter of
# luck); elsewhere it explores randomly. The Rust side does the same with PROPTEST_RNG_SEED in scripts/test.sh.
from hypothesis import settings as _hypothesis_settings

_hypothesis_settings.register_profile("ci", derandomize=True, database=None)
if os.environ.get("CI"):
    _hypothesis_settings.load_profile("ci")

ROOT = pathlib.Path(__file__).resolve().parents[2]
GOLDEN = ROOT / "tests" / "golden" / "puma_verotti2016.json"
PUMA_URDF = ROOT / "tests" / "data" / "puma.urdf"


@pytest.fixture(scope="session")
def golden() -> Dict[str, Any]:
    """Verotti et al. 2016 §11 printed values (eq. 86–89), written by the isocomp engineer from the paper."""
    with open(GOLDEN) as f:
        return json.load(f)


@pytest.fixture(scope="session")
def puma() -> ks.examples.PumaExample:
    return ks.examples.puma_verotti2016()


@pytest.fixture(scope="session")
def puma_urdf() -> pathlib.Path:
    return PUMA_URDF


def assert_rounds_to(computed: Any, printed: Any, decimals: int) -> None:
    """Each computed entry must round to the printed one: |computed − printed| ≤ ½·10^−decimals."""
    computed = np.asarray(computed, dtype=np.float64)
    printed = np.asarray(printed, dtype=np.float64)
    assert computed.shape == printed.shape
    err = np.abs(computed - printed)
    tol = 0.5 * 10.0 ** (-decimals) + 1e-12
    worst = np.unravel_index(np.argmax(err), err.shape)
    assert err.max() <= tol, f"entry {worst}: computed {computed[worst]!r}, printed {printed[worst]!r}"
