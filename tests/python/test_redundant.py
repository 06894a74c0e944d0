"""7-DoF arms end to end: the example arms' Jacobians against the URDFs of the ``example-robot-data``
package (an independent numpy forward kinematics of the URDF text, and Pinocchio where installed) to 1e-12;
the self-motion stiffness of ``ks.synthesize`` / ``ks.Synthesizer`` / ``ks.synthesize_batch`` with
``nullspace_stiffness=`` (request met to 1e-9, tool compliance the target to 1e-12, both arrangements); the
parallel control against an independent numpy evaluation of its formula; the batch against single calls;
typed errors for bad requests; the CLI."""

from __future__ import annotations

import importlib.metadata
import pathlib
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import kinestat as ks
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
    s0 = float(base.self_motion_stiffness[0, 0])
    np.testing.assert_array_equal(base.self_motion_stiffness, base.report["self_motion_stiffness"])
    if arrangement == "parallel":
        N = null_basis(base.J)
        assert s0 == pytest.approx(float(N[:, 0] @ np.diag(ex.kp) @ N[:, 0]), rel=1e-12)
    for kn in [0.1 * s0, s0, 10 * s0]:
        r = ks.synthesize(ex.arm, ex.q, ex.kp, ex.cd, ex.cr, arrangement=arrangement, nullspace_stiffness=kn)
        got = r.self_motion_stiffness
        assert got.shape == (1, 1) and not got.flags.writeable
        assert abs(got[0, 0] - kn) <= 1e-9 * kn
        assert abs(r.report["self_motion_stiffness"][0, 0] - kn) <= 1e-9 * kn
        assert np.linalg.norm(r.C - r.C_target) / np.linalg.norm(r.C_target) <= 1e-12
        assert r.report["stable"] and r.report["all_checks_hold"]
        # The validated-once synthesizer runs the same engine: the same bits.
        f = ks.Synthesizer(ex.arm, ex.kp, ex.cd, ex.cr, arrangement=arrangement, nullspace_stiffness=kn)
        s = f.synthesize(ex.q)
        np.testing.assert_array_equal(s.kc, r.kc)
        np.testing.assert_array_equal(s.self_motion_stiffness, got)


def test_a_matrix_request_is_the_scalar_one() -> None:
    ex = ks.examples.panda()
    a = ks.synthesize(ex.arm, ex.q, ex.kp, ex.cd, ex.cr, nullspace_stiffness=1500.0)
    b = ks.synthesize(ex.arm, ex.q, ex.kp, ex.cd, ex.cr, nullspace_stiffness=np.array([[1500.0]]))
    np.testing.assert_array_equal(a.kc, b.kc)


def _numpy_parallel_kc(J: np.ndarray, kp: np.ndarray, cd: float, cr: float, kn: float) -> np.ndarray:
    """The parallel control with the self-motion stiffness kn, evaluated in numpy from its formula:
    k_c = Jᵀ (K_target − (J k_p⁻¹ Jᵀ)⁻¹) J + U (kn⁻¹ − S⁻¹) Uᵀ + N (kn − S) Nᵀ, S = Nᵀ k_p N, U = k_p N − N S,
    N from numpy's SVD (the sign of the null vector cancels)."""
    kpm = np.diag(kp)
    kt = np.diag([1 / cd] * 3 + [1 / cr] * 3)
    Kp = np.linalg.inv(J @ np.linalg.inv(kpm) @ J.T)
    N = np.linalg.svd(J)[2][6:].T
    S = N.T @ kpm @ N
    U = kpm @ N - N @ S
    return J.T @ (kt - Kp) @ J + U @ (np.linalg.inv([[kn]]) - np.linalg.inv(S)) @ U.T + N @ (kn - S) @ N.T


@settings(max_examples=25, deadline=None)
@given(
    dq=st.lists(st.floats(-0.3, 0.3), min_size=7, max_size=7),
    kn=st.floats(1e2, 1e5),
)
def test_parallel_control_is_its_formula(dq: list[float], kn: float) -> None:
    ex = ks.examples.panda()
    q = ex.q + np.array(dq)
    r = ks.synthesize(ex.arm, q, ex.kp, ex.cd, ex.cr, nullspace_stiffness=kn)
    want = _numpy_parallel_kc(ex.arm.jacobian(q), ex.kp, ex.cd, ex.cr, kn)
    assert np.abs(r.kc - want).max() <= 1e-8 * np.abs(want).max()
    assert abs(r.self_motion_stiffness[0, 0] - kn) <= 1e-9 * kn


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


@pytest.mark.parametrize("arrangement", ["parallel", "serial"])
def test_batch_is_the_single_call_and_masks_refusals(arrangement: str) -> None:
    ex = ks.examples.panda()
    f = ks.Synthesizer(ex.arm, ex.kp, ex.cd, ex.cr, arrangement=arrangement, nullspace_stiffness=400.0)
    Q = ex.q + 0.05 * np.sin(np.arange(7 * 50).reshape(50, 7))
    Q[3] = 0.0  # stretched upright: singular
    outputs = ("J", "Cp", "Kp", "Kc", "kc")
    for out in (
        f.synthesize_batch(Q, on_error="mask", outputs=outputs),
        ks.synthesize_batch(ex.arm, Q, ex.kp, ex.cd, ex.cr, arrangement=arrangement, nullspace_stiffness=400.0,
                            on_error="mask", outputs=outputs),
    ):
        assert out.dof == 7 and out.kc.shape == (50, 7, 7) and out.J.shape == (50, 6, 7)
        assert out.ok.sum() == 49 and not out.ok[3]
        assert [(i, type(e)) for i, e in out.refusals] == [(3, ks.SingularPostureError)]
        assert np.isnan(out.kc[3]).all()
        for i in (0, 17, 49):
            s = f.synthesize(Q[i])
            for key in outputs:
                np.testing.assert_array_equal(getattr(out, key)[i], getattr(s, key))
            assert out.cond[i] == s.cond
    with pytest.raises(ks.SingularPostureError):
        f.synthesize_batch(Q)


def test_the_result_pickles_with_its_request() -> None:
    import pickle

    ex = ks.examples.panda()
    for kn in (700.0, np.array([[700.0]])):
        r = ks.synthesize(ex.arm, ex.q, ex.kp, ex.cd, ex.cr, arrangement="serial", nullspace_stiffness=kn)
        back = pickle.loads(pickle.dumps(r))
        np.testing.assert_array_equal(back.kc, r.kc)
        np.testing.assert_array_equal(back.self_motion_stiffness, r.self_motion_stiffness)
    f = ks.Synthesizer(ex.arm, ex.kp, ex.cd, ex.cr, nullspace_stiffness=700.0)
    assert repr(f).endswith("nullspace_stiffness=700.0)")
    assert ks.synthesize(ex.arm, ex.q, ex.kp, ex.cd, ex.cr).self_motion_stiffness is not None
    puma = ks.examples.puma_verotti2016()
    res = ks.synthesize(puma.arm, puma.q, puma.kp, puma.cd, puma.cr)
    assert res.self_motion_stiffness is None and res.report["self_motion_stiffness"] is None


def test_a_repeated_call_with_another_nullspace_stiffness_is_another_request() -> None:
    """ks.synthesize reuses the synthesizer of a repeated request: a changed nullspace_stiffness is a new one."""
    ex = ks.examples.panda()
    args = (ex.arm, ex.q, ex.kp, ex.cd, ex.cr)
    a = ks.synthesize(*args, nullspace_stiffness=500.0)
    b = ks.synthesize(*args, nullspace_stiffness=500.0)
    np.testing.assert_array_equal(a.kc, b.kc)
    for kn in (2000.0, np.array([[900.0]]), None):
        r = ks.synthesize(*args, nullspace_stiffness=kn)
        want = float(np.ravel(kn)[0]) if kn is not None else float(
            null_basis(r.J)[:, 0] @ np.diag(ex.kp) @ null_basis(r.J)[:, 0])
        assert abs(r.self_motion_stiffness[0, 0] - want) <= 1e-9 * want, kn
        assert not np.array_equal(r.kc, a.kc)


def test_bad_requests_get_typed_errors() -> None:
    ex = ks.examples.panda()
    puma = ks.examples.puma_verotti2016()
    args = (ex.arm, ex.q, ex.kp, ex.cd, ex.cr)
    with pytest.raises(ks.DimensionError, match="no self-motion"):
        ks.synthesize(puma.arm, puma.q, puma.kp, puma.cd, puma.cr, nullspace_stiffness=10.0)
    with pytest.raises(ks.DimensionError, match="no self-motion"):
        ks.Synthesizer(puma.arm, puma.kp, puma.cd, puma.cr, nullspace_stiffness=10.0)
    with pytest.raises(ks.InvalidInputError):
        ks.synthesize(*args, nullspace_stiffness=-1.0)
    with pytest.raises(ks.InvalidInputError):
        ks.synthesize(*args, nullspace_stiffness=0.0)
    with pytest.raises(ks.NonFiniteError):
        ks.synthesize(*args, nullspace_stiffness=float("nan"))
    with pytest.raises(ks.NonFiniteError):
        ks.synthesize(*args, nullspace_stiffness=np.array([[np.inf]]))
    with pytest.raises(ks.DimensionError):
        ks.synthesize(*args, nullspace_stiffness=np.eye(2))
    with pytest.raises(ks.DimensionError):
        ks.synthesize(*args, nullspace_stiffness=np.ones(3))
    with pytest.raises(ks.InvalidInputError):
        ks.synthesize(*args, nullspace_stiffness=-np.eye(1))
    with pytest.raises(ks.InvalidInputError):
        ks.synthesize_batch(ex.arm, np.tile(ex.q, (2, 1)), ex.kp, ex.cd, ex.cr, nullspace_stiffness=-1.0)
    with pytest.raises(ks.InvalidInputError):
        ks.Synthesizer(ex.arm, ex.kp, ex.cd, ex.cr, kind="screw-a")  # no task wrench
    f = ks.Synthesizer(ex.arm, ex.kp, ex.cd, ex.cr)
    with pytest.raises(ks.SingularPostureError):
        f.synthesize(np.zeros(7))
    with pytest.raises(ks.DimensionError):
        f.synthesize(np.zeros(6))
    with pytest.raises(ks.DimensionError):
        f.synthesize_batch(np.zeros((3, 6)))
    with pytest.raises(ks.DimensionError):
        null_basis(np.zeros((6, 5)))
    with pytest.raises(ks.DimensionError):
        self_motion_drift(np.zeros((6, 7)), np.zeros((6, 1)), np.eye(7), np.zeros(6))
    with pytest.raises(ks.SingularMatrixError):
        self_motion_drift(np.zeros((6, 7)), np.zeros((7, 1)), np.zeros((7, 7)), np.zeros(6))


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
    import json

    path = robots_dir() / "panda_description/urdf/panda.urdf"
    ex = ks.examples.panda()
    from kinestat.cli import main

    args = ["synth", "--urdf", str(path), "--base", "panda_link0", "--tip", "panda_link8", "--q",
            *map(str, np.degrees(ex.q)), "--kp", *map(str, ex.kp), "--cd", "1e-3", "--cr", "2e-2", "--json"]
    assert main(args) == 0
    doc = json.loads(capsys.readouterr().out)
    ref = ks.synthesize(ex.arm, ex.q, ex.kp, ex.cd, ex.cr)
    assert np.abs(np.array(doc["kc"]) - ref.kc).max() <= 1e-9 * np.abs(ref.kc).max()
