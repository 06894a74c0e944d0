"""7-DoF arms end to end: the example arms' Jacobians against the URDFs of the ``example-robot-data``
package (an independent numpy forward kinematics of the URDF text, and Pinocchio where installed) to 1e-12;
the self-motion stiffness of ``ks.synthesize(..., nullspace_stiffness=)`` and of the 7-joint engine of the Rust front door (``_native._Synthesizer7``)
(request met to 1e-9, tool compliance the target to 1e-12, both arrangements); the 7-joint fast path against
the general path; the batch against single calls; typed errors for bad requests."""

from __future__ import annotations

import importlib.metadata
import pathlib
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import kinestat as ks
from kinestat._native import _Synthesizer7
from kinestat.redundant import null_basis, self_motion_drift

# example, URDF under example-robot-data's robots/, base link, tip link
ARMS = [
    ("panda", "panda_description/urdf/panda.urdf", "panda_link0", "panda_link8"),
    ("xarm7", "xarm_description/urdf/xarm7.urdf", "link_base", "link_eef"),
]


def robots_dir() -> pathlib.Path:
    try:
        dist = importlib.metadata.distribution("example-robot-data")
    except importlib.metadata.PackageNotFoundError:
        pytest.skip("example-robot-data is not installed")
    path = pathlib.Path(str(dist.locate_file("cmeel.prefix/share/example-robot-data/robots")))
    if not path.is_dir():
        pytest.skip(f"example-robot-data has no robots/ at {path}")
    return path


def _rpy(r: float, p: float, y: float) -> np.ndarray:
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return rz @ ry @ rx


def _axis_angle(a: np.ndarray, q: float) -> np.ndarray:
    a = a / np.linalg.norm(a)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(q) * k + (1 - np.cos(q)) * k @ k


def urdf_jacobian(path: pathlib.Path, base: str, tip: str, q: np.ndarray) -> np.ndarray:
    """Geometric Jacobian [v; ω] at the tip origin, base axes, straight from the URDF's joint elements."""
    root = ET.parse(path).getroot()
    by_child = {j.find("child").get("link"): j for j in root.findall("joint")}  # type: ignore[union-attr]
    chain, link = [], tip
    while link != base:
        j = by_child[link]
        chain.append(j)
        link = j.find("parent").get("link")  # type: ignore[union-attr]
    t = np.eye(4)
    axes, origins, i = [], [], 0
    for j in reversed(chain):
        o = j.find("origin")
        xyz = [float(x) for x in (o.get("xyz", "0 0 0") if o is not None else "0 0 0").split()]
        rpy = [float(x) for x in (o.get("rpy", "0 0 0") if o is not None else "0 0 0").split()]
        a = np.eye(4)
        a[:3, :3], a[:3, 3] = _rpy(*rpy), xyz
        t = t @ a
        if j.get("type") in ("revolute", "continuous"):
            ax = np.array([float(x) for x in j.find("axis").get("xyz").split()])  # type: ignore[union-attr]
            axes.append(t[:3, :3] @ (ax / np.linalg.norm(ax)))
            origins.append(t[:3, 3].copy())
            m = np.eye(4)
            m[:3, :3] = _axis_angle(ax, q[i])
            t = t @ m
            i += 1
    assert i == len(q)
    p = t[:3, 3]
    jac = np.zeros((6, len(axes)))
    for c, (z, o) in enumerate(zip(axes, origins)):
        jac[:3, c] = np.cross(z, p - o)
        jac[3:, c] = z
    return jac


def postures(ex: ks.examples.RobotExample, count: int = 20) -> list[np.ndarray]:
    rng = np.random.default_rng(7)
    return [ex.q] + [rng.uniform(-np.pi, np.pi, 7) for _ in range(count)]


@pytest.mark.parametrize("name,urdf,base,tip", ARMS)
def test_example_jacobians_match_the_urdf(name: str, urdf: str, base: str, tip: str) -> None:
    path = robots_dir() / urdf
    ex = ks.examples.by_name(name)
    from_urdf = ks.SerialChain.from_urdf(path, base, tip)
    worst = 0.0
    for q in postures(ex):
        want = urdf_jacobian(path, base, tip, q)
        worst = max(worst, np.abs(ex.arm.jacobian(q) - want).max(), np.abs(from_urdf.jacobian(q) - want).max())
    assert worst <= 1e-12, worst


@pytest.mark.parametrize("name,urdf,base,tip", ARMS)
def test_example_jacobians_match_pinocchio(name: str, urdf: str, base: str, tip: str) -> None:
    pin = pytest.importorskip("pinocchio")
    path = robots_dir() / urdf
    ex = ks.examples.by_name(name)
    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    fid = model.getFrameId(tip)
    worst = 0.0
    for q in postures(ex, 10):
        qp = pin.neutral(model)
        qp[:7] = q  # the arm's joints come first; the Panda's finger joints stay at 0
        want = pin.computeFrameJacobian(model, data, qp, fid, pin.LOCAL_WORLD_ALIGNED)[:, :7]
        worst = max(worst, np.abs(ex.arm.jacobian(q) - want).max())
    assert worst <= 1e-12, worst


@pytest.mark.parametrize("name", ["panda", "xarm7"])
@pytest.mark.parametrize("arrangement", ["parallel", "serial"])
def test_nullspace_stiffness_is_met_and_the_compliance_kept(name: str, arrangement: str) -> None:
    ex = ks.examples.by_name(name)
    base = ks.synthesize(ex.arm, ex.q, ex.kp, ex.cd, ex.cr, arrangement=arrangement)
    s0 = float(base.report["self_motion_stiffness"][0, 0])
    if arrangement == "parallel":
        N = null_basis(base.J)
        assert s0 == pytest.approx(float(N[:, 0] @ np.diag(ex.kp) @ N[:, 0]), rel=1e-12)
    for kn in [0.1 * s0, s0, 10 * s0]:
        r = ks.synthesize(ex.arm, ex.q, ex.kp, ex.cd, ex.cr, arrangement=arrangement, nullspace_stiffness=kn)
        got = r.report["self_motion_stiffness"]
        assert got.shape == (1, 1)
        assert abs(got[0, 0] - kn) <= 1e-9 * kn
        assert np.linalg.norm(r.C - r.C_target) / np.linalg.norm(r.C_target) <= 1e-12
        assert r.report["stable"] and r.report["all_checks_hold"]
        # The same from the 7-joint fast path.
        fast = _Synthesizer7(ex.arm, ex.kp, ex.cd, ex.cr, arrangement=arrangement, nullspace_stiffness=kn)
        f = fast.synthesize(ex.q)
        assert abs(f["self_motion_stiffness"] - kn) <= 1e-9 * kn
        assert np.abs(f["kc"] - r.kc).max() <= 1e-9 * np.abs(r.kc).max()


def test_parallel_drift_is_inversely_proportional_to_the_self_motion_stiffness() -> None:
    ex = ks.examples.panda()
    w = np.array([0.0, 10.0, 0.0, 0.0, 0.0, 0.0])  # a 10 N sideways push at the flange
    k_times_drift = []
    for kn in [300.0, 1e3, 3e3, 1e4]:
        r = ks.synthesize(ex.arm, ex.q, ex.kp, ex.cd, ex.cr, nullspace_stiffness=kn)
        d = self_motion_drift(r.J, null_basis(r.J), r.total, w)
        k_times_drift.append(kn * d[0])
    assert np.ptp(k_times_drift) <= 1e-8 * np.abs(k_times_drift).max()
    assert abs(k_times_drift[0]) > 0  # the passive coupling makes the elbow move at all


@settings(max_examples=25, deadline=None)
@given(
    dq=st.lists(st.floats(-0.3, 0.3), min_size=7, max_size=7),
    kn=st.floats(1e2, 1e5),
    arrangement=st.sampled_from(["parallel", "serial"]),
)
def test_fast7_agrees_with_the_general_path(dq: list[float], kn: float, arrangement: str) -> None:
    ex = ks.examples.panda()
    q = ex.q + np.array(dq)
    r = ks.synthesize(ex.arm, q, ex.kp, ex.cd, ex.cr, arrangement=arrangement, nullspace_stiffness=kn)
    f = _Synthesizer7(ex.arm, ex.kp, ex.cd, ex.cr, arrangement=arrangement, nullspace_stiffness=kn).synthesize(q)
    for key in ("J", "Cp", "Kp", "Kc", "kc"):
        a, b = f[key], getattr(r, key)
        assert np.abs(a - b).max() <= 1e-8 * np.abs(b).max(), key
    assert abs(f["self_motion_stiffness"] - kn) <= 1e-9 * kn


def test_batch_is_the_single_call_and_masks_refusals() -> None:
    ex = ks.examples.panda()
    fast = _Synthesizer7(ex.arm, ex.kp, ex.cd, ex.cr, nullspace_stiffness=400.0)
    Q = ex.q + 0.05 * np.sin(np.arange(7 * 50).reshape(50, 7))
    Q[3] = 0.0  # stretched upright: singular
    out = fast.synthesize_batch(Q)
    assert out["ok"].sum() == 49 and not out["ok"][3]
    assert "singular" in out["errors"][3]
    assert np.isnan(out["kc"][3]).all()
    for i in (0, 17, 49):
        s = fast.synthesize(Q[i])
        np.testing.assert_array_equal(out["kc"][i], s["kc"])
        np.testing.assert_array_equal(out["J"][i], s["J"])
        assert out["cond"][i] == s["cond"]


def test_bad_requests_get_typed_errors() -> None:
    ex = ks.examples.panda()
    puma = ks.examples.puma_verotti2016()
    with pytest.raises(ks.DimensionError):
        ks.synthesize(puma.arm, puma.q, puma.kp, puma.cd, puma.cr, nullspace_stiffness=10.0)
    with pytest.raises(ks.InvalidInputError):
        ks.synthesize(ex.arm, ex.q, ex.kp, ex.cd, ex.cr, nullspace_stiffness=-1.0)
    with pytest.raises(ks.NonFiniteError):
        ks.synthesize(ex.arm, ex.q, ex.kp, ex.cd, ex.cr, nullspace_stiffness=float("nan"))
    with pytest.raises(ks.DimensionError):
        ks.synthesize(ex.arm, ex.q, ex.kp, ex.cd, ex.cr, nullspace_stiffness=np.eye(2))
    with pytest.raises(ks.InvalidInputError):
        ks.synthesize(ex.arm, ex.q, ex.kp, ex.cd, ex.cr, nullspace_stiffness=-np.eye(1))
    with pytest.raises(ks.DimensionError):
        _Synthesizer7(puma.arm, puma.kp, puma.cd, puma.cr)
    with pytest.raises(ks.InvalidInputError):
        _Synthesizer7(ex.arm, ex.kp, ex.cd, ex.cr, kind="screw-a", wrench=[0, 0, 1, 0, 0, 0.05])
    fast = _Synthesizer7(ex.arm, ex.kp, ex.cd, ex.cr)
    with pytest.raises(ks.SingularPostureError):
        fast.synthesize(np.zeros(7))
    with pytest.raises(ks.DimensionError):
        fast.synthesize(np.zeros(6))
    with pytest.raises(ks.DimensionError):
        fast.synthesize_batch(np.zeros((3, 6)))


def test_cli_synth_robot_panda_with_nullspace_stiffness(capsys: pytest.CaptureFixture[str]) -> None:
    import json

    from kinestat.cli import main

    assert main(["synth", "--robot", "panda", "--nullspace-stiffness", "2000", "--json"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert abs(doc["report"]["self_motion_stiffness"][0][0] - 2000.0) <= 1e-9 * 2000.0
    assert doc["report"]["target_residual"] <= 1e-12 and len(doc["kc"]) == 7
    assert main(["synth", "--robot", "xarm7"]) == 0
    out = capsys.readouterr().out
    assert "xArm7" in out and "self-motion stiffness" in out
    assert main(["synth", "--robot", "puma", "--nullspace-stiffness", "10"]) == 1
    assert "no self-motion" in capsys.readouterr().err


def test_cli_synth_urdf_panda(capsys: pytest.CaptureFixture[str]) -> None:
    path = robots_dir() / "panda_description/urdf/panda.urdf"
    ex = ks.examples.panda()
    from kinestat.cli import main

    args = ["synth", "--urdf", str(path), "--base", "panda_link0", "--tip", "panda_link8", "--q",
            *map(str, np.degrees(ex.q)), "--kp", *map(str, ex.kp), "--cd", "1e-3", "--cr", "2e-2", "--json"]
    assert main(args) == 0
    import json

    doc = json.loads(capsys.readouterr().out)
    ref = ks.synthesize(ex.arm, ex.q, ex.kp, ex.cd, ex.cr)
    assert np.abs(np.array(doc["kc"]) - ref.kc).max() <= 1e-9 * np.abs(ref.kc).max()
