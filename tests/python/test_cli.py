"""The `kinestat` command line: `kinestat synth` (tables, --json, --plot), dispatch of the other commands."""

from __future__ import annotations

import json
import os
import pathlib
import shutil
import subprocess
import sys

import numpy as np
import pytest

import kinestat as ks
from kinestat import cli
from conftest import assert_rounds_to


def run(*args: str, module: bool = True) -> subprocess.CompletedProcess:
    """Run the CLI in a subprocess: `python -m kinestat ...` or the `kinestat` console script."""
    if module:
        cmd = [sys.executable, "-m", "kinestat", *args]
    else:
        script = pathlib.Path(sys.executable).parent / ("kinestat.exe" if os.name == "nt" else "kinestat")
        exe = str(script) if script.exists() else shutil.which("kinestat")
        if exe is None:
            pytest.skip("the kinestat console script is not installed next to this interpreter")
        cmd = [exe, *args]
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120)


@pytest.mark.parametrize("module", [True, False])
def test_synth_json_has_the_golden_values(golden, module):
    p = run("synth", "--json", module=module)
    assert p.returncode == 0, p.stderr
    doc = json.loads(p.stdout)
    for key in ("J", "Cp", "Kp", "Kc", "kc", "C", "report"):
        assert key in doc
    assert_rounds_to(doc["J"], golden["eq86_J"]["matrix"], 4)
    assert_rounds_to(doc["Kp"], golden["eq87_Kp"]["matrix"], 2)
    assert_rounds_to(doc["Kc"], golden["eq88_Kc"]["matrix"], 2)
    assert_rounds_to(doc["kc"], golden["eq89_kc"]["matrix"], 2)
    assert_rounds_to(doc["report"]["min_joint_eigenvalue"], 8.31, 2)
    assert doc["report"]["kind"] == "local" and doc["report"]["stable"] is True
    np.testing.assert_allclose(doc["C"], np.diag([2e-3] * 3 + [1.7e-3] * 3), atol=1e-12)


def test_synth_tables(capsys):
    assert cli.main(["synth"]) == 0
    out = capsys.readouterr().out
    for text in ("22809.98", "-22309.98", "-163.36", "524.00", "78.24", "stable: yes", "all checks hold: yes"):
        assert text in out
    assert "-0.00" not in out  # negative zeros are printed as 0.00


def test_synth_urdf_serial_and_screw(puma_urdf, capsys):
    q = ["0", "15", "-40", "30", "44", "66"]
    kp = ["550", "470", "630", "770", "660", "530"]
    args = ["synth", "--urdf", str(puma_urdf), "--base", "base_link", "--tip", "tool0", "--q", *q, "--kp", *kp]
    assert cli.main([*args, "--arrangement", "serial", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    np.testing.assert_allclose(doc["C"], np.diag([2e-3] * 3 + [1.7e-3] * 3), atol=1e-12)
    assert doc["report"]["arrangement"] == "serial"
    w = ["0.3", "-0.5", "0.8", "0.1", "0.02", "0.05"]
    assert cli.main([*args, "--kind", "screw-a", "--wrench", *w]) == 0
    out = capsys.readouterr().out
    assert "kind screw-a" in out and "non-conservative control: yes" in out


def test_synth_plot(tmp_path):
    pytest.importorskip("matplotlib")
    png = tmp_path / "ellipsoids.png"
    p = run("synth", "--plot", str(png))
    assert p.returncode == 0, p.stderr
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and png.stat().st_size > 10_000
    assert f"written to {png}" in p.stdout


def test_plot_module_draws_both_ellipsoids(puma):
    pytest.importorskip("matplotlib")
    import matplotlib

    matplotlib.use("Agg")
    from kinestat.plot import compliance_ellipsoids, ellipsoid_points

    res = ks.synthesize(puma.arm, puma.q, puma.kp, puma.cd, puma.cr)
    fig = compliance_ellipsoids(res.Cp, res.C)
    assert len(fig.axes) == 2
    # After local-isotropic control the translational ellipsoid is a sphere of radius c_d.
    x, y, z = ellipsoid_points(res.C[:3, :3])
    np.testing.assert_allclose(np.sqrt(x**2 + y**2 + z**2), 2e-3, rtol=1e-9)
    with pytest.raises(ValueError):
        compliance_ellipsoids(np.eye(5), res.C)


@pytest.mark.parametrize(
    "args, code, text",
    [
        (["synth", "--q", "0", "0", "0", "0", "0", "0"], 1, "singularity"),
        (["synth", "--kind", "screw"], 1, "needs a task wrench"),
        (["synth", "--cd", "-1"], 1, "c_d must be positive"),
        (["synth", "--urdf", "/nonexistent.urdf", "--base", "a", "--tip", "b", "--q", "0", "--kp", "1"], 1, "URDF"),
        (["synth", "--q", "1", "2"], 2, "expected 6 values"),
        (["synth", "--urdf", "x.urdf"], 2, "--base and --tip"),
        (["synth", "--kind", "wobbly"], 2, "invalid choice"),
        (["frobnicate"], 2, "unknown command"),
    ],
)
def test_cli_errors(args, code, text):
    p = run(*args)
    assert p.returncode == code, (p.stdout, p.stderr)
    assert text in p.stderr
    assert "Traceback" not in p.stderr


def test_help_and_version(capsys):
    assert cli.main(["--help"]) == 0
    assert "synth" in capsys.readouterr().out
    assert cli.main([]) == 2
    capsys.readouterr()
    assert cli.main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"kinestat {ks.__version__}"


@pytest.mark.parametrize("command, module", [("simulate", "sim"), ("hybrid", "hybrid"), ("impedance", "impedance")])
def test_dispatch_to_subcommand_modules(monkeypatch, command, module):
    import importlib

    mod = importlib.import_module(f"kinestat.{module}")
    seen = []
    monkeypatch.setattr(mod, "main", lambda argv: seen.append(argv) or 7)
    assert cli.main([command, "--x", "1"]) == 7
    assert seen == [["--x", "1"]]
