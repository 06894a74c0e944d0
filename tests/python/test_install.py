"""Clean-venv install: the wheel built once by scripts/test.sh installs into a fresh venv and the CLI runs.

Runs when KINESTAT_WHEEL points at the wheel (scripts/test.sh sets it); skipped otherwise.
"""

from __future__ import annotations

import json
import os
import pathlib
import subprocess
import sys

import pytest

WHEEL = os.environ.get("KINESTAT_WHEEL")


@pytest.mark.skipif(not WHEEL, reason="set KINESTAT_WHEEL to the built wheel (scripts/test.sh does)")
def test_wheel_installs_into_a_clean_venv_and_runs(tmp_path):
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    bindir = venv / ("Scripts" if os.name == "nt" else "bin")
    py = bindir / "python"
    # Only the wheel and its declared dependencies (numpy) from the index: nothing else.
    subprocess.run([str(py), "-m", "pip", "install", "--quiet", str(WHEEL)], check=True, cwd=tmp_path, timeout=600)
    check = "import kinestat, sys; print(kinestat.__version__); assert 'matplotlib' not in sys.modules"
    p = subprocess.run([str(py), "-c", check], capture_output=True, text=True, cwd=tmp_path, check=True)
    assert p.stdout.strip()
    p = subprocess.run([str(bindir / "kinestat"), "synth", "--json"], capture_output=True, text=True, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    doc = json.loads(p.stdout)
    assert abs(doc["Kc"][0][0] - (-22309.98)) <= 0.005
    p = subprocess.run([str(py), "-m", "kinestat", "synth"], capture_output=True, text=True, cwd=tmp_path)
    assert p.returncode == 0 and "22809.98" in p.stdout
    # Without the [plot] extra, --plot fails with a clear message rather than a traceback.
    p = subprocess.run(
        [str(bindir / "kinestat"), "synth", "--plot", str(tmp_path / "x.png")], capture_output=True, text=True
    )
    assert p.returncode == 1 and "kinestat[plot]" in p.stderr and "Traceback" not in p.stderr
    assert pathlib.Path(WHEEL).name.startswith("kinestat-")
