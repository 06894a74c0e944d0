"""The Franka Panda verified by simulation (kinestat.panda_study): the load sequence of Verotti et al. 2016
§11.2 at the nominal posture with the synthesized control, and the elbow drift under a 10 N push against the
self-motion stiffness, MuJoCo against the quasi-static solution and the first-order prediction."""

from __future__ import annotations

import os

import numpy as np
import pytest

from kinestat import panda_study

if os.environ.get("CI"):
    import mujoco  # noqa: F401
else:
    pytest.importorskip("mujoco")


@pytest.fixture(scope="module")
def load() -> dict:
    return panda_study.load_sequence_study()


@pytest.fixture(scope="module")
def drift() -> list:
    return panda_study.elbow_drift_study(stiffnesses=(1000.0, 4000.0))


def test_load_sequence_meets_the_figures(load: dict) -> None:
    assert load["ratio_error"] <= 0.01, load["ratio_error"]           # |dp|/|F| within 1 % of c_d
    assert load["force_angle_deg"] <= 0.5, load["force_angle_deg"]    # angle(dp, F) at 0.2 N
    assert load["rotation_under_force"] <= 1e-5, load["rotation_under_force"]
    assert load["moment_ratio_error"] <= 0.01 and load["moment_angle_deg"] <= 0.5
    # MuJoCo agrees with the nonlinear static equilibrium.
    for row in load["rows"]:
        assert row["with_control"]["mujoco_vs_quasi_static"] <= 0.01, row["load"]


def test_elbow_drift_follows_its_prediction(drift: list) -> None:
    assert [r["default"] for r in drift] == [True, False, False]
    for r in drift:
        # MuJoCo settles on the nonlinear equilibrium; the first-order prediction is within the
        # nonlinearity of a 1 cm tool displacement.
        assert abs(r["mujoco"] - r["quasi_static"]) <= 0.01 * abs(r["quasi_static"]), r
        assert abs(r["quasi_static"] - r["predicted"]) <= 0.05 * abs(r["predicted"]), r
    soft, stiff = drift[1], drift[2]
    assert soft["nullspace_stiffness"] == pytest.approx(1000.0, rel=1e-9)
    # 4x the self-motion stiffness, a quarter of the drift (the prediction is exactly 1/k_n).
    assert soft["predicted"] * 1000.0 == pytest.approx(stiff["predicted"] * 4000.0, rel=1e-8)
    assert abs(soft["mujoco"] / stiff["mujoco"] - 4.0) <= 0.1
    # The tool displacement does not depend on the self-motion stiffness.
    d = np.array([r["tool_displacement"] for r in drift])
    assert np.abs(d - d[0]).max() <= 0.01 * np.linalg.norm(d[0])


def test_plot_and_cli(load: dict, drift: list, tmp_path, capsys) -> None:
    pytest.importorskip("matplotlib")
    path = panda_study.plot_study(load, drift, str(tmp_path / "panda.png"))
    assert os.path.getsize(path) > 10_000
    assert panda_study.main(["--help"]) == 0
