"""The type stubs of the compiled extension match it (mypy.stubtest)."""

from __future__ import annotations

import pathlib
import subprocess
import sys

import pytest


def test_native_stubs_match_the_extension(tmp_path):
    pytest.importorskip("mypy")
    allowlist = tmp_path / "allowlist.txt"
    # pyo3 adds `__all__` to the module at runtime; the stub lists the names themselves.
    allowlist.write_text("kinestat._native.__all__\n")
    p = subprocess.run(
        [sys.executable, "-m", "mypy.stubtest", "kinestat._native", "--allowlist", str(allowlist)],
        capture_output=True,
        text=True,
        cwd=tmp_path,
        timeout=600,
    )
    assert p.returncode == 0, p.stdout + p.stderr


def test_package_ships_stubs_and_marker():
    import kinestat

    pkg = pathlib.Path(kinestat.__file__).parent
    assert (pkg / "py.typed").exists()
    assert (pkg / "_native.pyi").exists()


def test_package_is_mypy_strict_clean(tmp_path):
    """The pure-Python layer type-checks against the stubs (mypy --strict)."""
    pytest.importorskip("mypy")
    modules = ["kinestat", "kinestat.errors", "kinestat.examples", "kinestat.synthesis", "kinestat.cli",
               "kinestat._synth_cli", "kinestat.plot", "kinestat.impedance", "kinestat.hybrid", "kinestat.sim",
               "kinestat.testing", "kinestat.loaded", "kinestat.preload", "kinestat.impedance_sim",
               "kinestat.sweep", "kinestat._sweep_cli", "kinestat.redundant", "kinestat.panda_study",
               "kinestat.identify"]
    args = [sys.executable, "-m", "mypy", "--strict", "--no-incremental", "--ignore-missing-imports"]
    for m in modules:
        args += ["-m", m]
    p = subprocess.run(args, capture_output=True, text=True, cwd=tmp_path, timeout=600)
    assert p.returncode == 0, p.stdout + p.stderr
