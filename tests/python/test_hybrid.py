"""kinestat.hybrid: the 3-RPR wrist (eq. 5.6, 5.8), contact models (Table 1), the hybrid step (eq. 5.13) and
its decomposition, and the closed loop, checked from Python with numpy (finite differences, round trips,
convergence), plus the error mapping and the plot helper."""

from __future__ import annotations

import doctest

import numpy as np
import pytest

import kinestat as ks
from kinestat import hybrid

REST = np.array([0.0, -0.12, 0.0])


def random_wrist(rng):
    """A random wrist and a regular preloaded pose (the construction of the Rust property tests)."""
    while True:
        polar = lambda r0, r1: [(r := rng.uniform(r0, r1)) * np.cos(a := rng.uniform(-np.pi, np.pi)), r * np.sin(a)]
        b = np.array([polar(0.05, 0.15) for _ in range(3)])
        c = np.array([polar(0.02, 0.08) for _ in range(3)])
        pose = np.array([rng.uniform(-0.05, 0.05), rng.uniform(-0.2, -0.08), rng.uniform(-0.6, 0.6)])
        probe = hybrid.Wrist3RPR(b, c, [1.0, 1.0, 1.0], [0.0, 0.0, 0.0])
        legs = probe.inverse_kinematics(pose)["lengths"]
        if legs.min() < 0.02:
            continue
        w = hybrid.Wrist3RPR(b, c, rng.uniform(500, 5000, 3), legs * rng.uniform(0.7, 1.3, 3))
        if w.singularity(pose) < 1e4:
            return w, pose


def pose_rate(pose, d):
    """First-order pose increment of the displacement δD = [δr_ox, δr_oy, δφ] (appendix A)."""
    return np.array([d[0] - d[2] * pose[1], d[1] + d[2] * pose[0], d[2]])


def test_rigidity_is_the_finite_difference_jacobian_of_the_wrench():
    rng = np.random.default_rng(6)
    for _ in range(40):
        w, pose = random_wrist(rng)
        K = w.rigidity(pose)
        h = 1e-6
        fd = np.column_stack([
            (w.wrench(pose + h * pose_rate(pose, e)) - w.wrench(pose - h * pose_rate(pose, e))) / (2 * h)
            for e in np.eye(3)
        ])
        assert np.linalg.norm(K - fd) <= 1e-6 * np.linalg.norm(K)


def test_rigidity_is_symmetric_only_when_unloaded():
    w = hybrid.Wrist3RPR.example()
    K0 = w.rigidity(REST)
    assert np.allclose(K0, K0.T, rtol=0, atol=1e-9 * np.abs(K0).max())
    K1 = w.rigidity([0.005, -0.10, 0.1])
    assert np.linalg.norm(K1 - K1.T) > 1e-3 * np.linalg.norm(K1)


def test_rigidity_in_a_new_frame_is_Et_K_E():
    """K'' = Eᵀ K E (§5.4) equals K recomputed from the pivots expressed in the new frame."""
    w = hybrid.Wrist3RPR.example()
    pose = np.array([0.004, -0.11, 0.05])
    a, b, phi = 0.3, -0.2, 0.7
    c, s = np.cos(phi), np.sin(phi)
    R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    E = np.array([[1, 0, b], [0, 1, -a], [0, 0, 1]]) @ R
    R2 = np.array([[c, -s], [s, c]])
    to_new = lambda p: R2.T @ (np.asarray(p) - [a, b])
    base_new = np.array([to_new(p) for p in w.base_points])
    origin_new = to_new(pose[:2])
    w_new = hybrid.Wrist3RPR(base_new, w.platform_points, w.k, w.l0)
    K_new = w_new.rigidity([origin_new[0], origin_new[1], pose[2] - phi])
    assert np.allclose(E.T @ w.rigidity(pose) @ E, K_new, rtol=1e-9, atol=1e-9 * np.abs(K_new).max())


def test_forward_kinematics_modes_reproduce_the_legs_and_contain_the_truth():
    rng = np.random.default_rng(7)
    for _ in range(40):
        w, pose = random_wrist(rng)
        l = w.inverse_kinematics(pose)["lengths"]
        modes = w.forward_kinematics(l)
        assert 1 <= len(modes) <= 6
        for m in modes:
            assert np.abs(w.inverse_kinematics(m)["lengths"] - l).max() <= 1e-9
        dist = [np.linalg.norm(m[:2] - pose[:2]) + abs(np.angle(np.exp(1j * (m[2] - pose[2])))) for m in modes]
        assert min(dist) < 1e-8


def test_sensor_reports_the_wrench_of_the_true_pose():
    w = hybrid.Wrist3RPR.example()
    truth = np.array([0.004, -0.11, 0.03])
    l = w.inverse_kinematics(truth)["lengths"]
    pose, wrench = w.measured_wrench(l, REST)
    assert np.allclose(pose, truth, atol=1e-10)
    assert np.allclose(wrench, w.wrench(truth), atol=1e-7)


@pytest.mark.parametrize("name", ["frictionless_point", "point_with_friction", "frictionless_planar"])
def test_contact_models_are_reciprocal_and_complete(name):
    for p, a in [([0.0, 0.0], 0.0), ([0.5, -0.3], 0.7), ([-2.0, 1.0], -2.5)]:
        c = getattr(hybrid.ContactModel, name)(p, a)
        assert c.dim_t + c.dim_w == 3
        assert c.T.shape == (3, c.dim_t) and c.W.shape == (3, c.dim_w)
        assert np.abs(c.W.T @ c.T).max() < 1e-12
        assert np.linalg.matrix_rank(np.hstack([c.T, c.W])) == 3


def test_custom_and_anchored_models():
    c = hybrid.ContactModel.from_twists([[1.0, 1.0, 0.0]])
    assert (c.dim_t, c.dim_w) == (1, 2) and c.reciprocity_residual() < 1e-15
    a = hybrid.ContactModel.anchored()
    assert (a.dim_t, a.dim_w) == (0, 3)
    with pytest.raises(ks.InvalidInputError) as e:
        hybrid.ContactModel.from_twists([[1.0, 0.0, 0.0], [2.0, 0.0, 0.0]])
    assert e.value.kind == "InvalidContact"


def test_hybrid_step_gives_the_requested_force_and_motion_and_decomposes_uniquely():
    w = hybrid.Wrist3RPR.example()
    K = w.rigidity([0.002, -0.118, 0.01])
    c = hybrid.ContactModel.frictionless_point([0.0, -0.2], 0.0)
    dw = 3.0 * c.W[:, 0]
    dD = c.T @ [1e-3, -2e-3]
    s = hybrid.hybrid_step(K, c, dw, dD)
    assert np.allclose(-K @ s["delta_D_F"], dw, atol=1e-9)
    assert np.allclose(s["delta_D_E"], dD)
    assert np.allclose(s["delta_D_G"], s["delta_D_F"] + s["delta_D_E"])
    d = hybrid.decompose(K, c, s["delta_D_G"])
    assert np.allclose(d["mu"], [3.0], atol=1e-8) and np.allclose(d["eps"], [1e-3, -2e-3], atol=1e-12)


def test_requests_outside_the_spaces_are_rejected_or_projected():
    c = hybrid.ContactModel.frictionless_point([0.0, 0.0])
    K = np.diag([3000.0, 4000.0, 60.0])
    with pytest.raises(ks.InvalidInputError) as e:
        hybrid.hybrid_step(K, c, [1.0, 2.0, 0.0], [0.0, 0.0, 0.0])
    assert e.value.kind == "OutsideSubspace" and e.value.residual > 0.1
    s = hybrid.hybrid_step(K, c, [1.0, 2.0, 0.0], [0.0, 0.0, 0.0], project=True)
    assert np.allclose(s["uncontrollable_force"], [1.0, 0.0, 0.0])
    assert np.allclose(s["delta_w_a"], [0.0, 2.0, 0.0])


def test_errors_are_typed():
    w = hybrid.Wrist3RPR.example()
    with pytest.raises(ks.NonFiniteError):
        w.rigidity([np.nan, 0.0, 0.0])
    with pytest.raises(ks.DimensionError):
        w.rigidity([0.0, 0.0])
    with pytest.raises(ks.SingularMatrixError):
        hybrid.hybrid_step(np.zeros((3, 3)), hybrid.ContactModel.anchored(), [1, 0, 0], [0, 0, 0])
    arm = hybrid.Arm3R([0.0, 0.0], [1.0, 1.0, 0.5])
    with pytest.raises(ks.SingularPostureError):
        arm.joint_increments([0.0, 0.0, 0.0], [1e-3, 0.0, 0.0])
    assert w.forward_kinematics([1e-3, 1e-3, 1e-3]) == []


@pytest.mark.parametrize("contact", hybrid.CONTACTS)
def test_closed_loop_converges_for_every_contact(contact):
    run = hybrid.press_and_slide(contact, cycles=15)
    assert run.force_error[0] > 10.0
    n = run.cycles_to_reduce(1e-6)
    assert n is not None and n <= 10, (contact, run.force_error, run.position_error)
    assert run.force.shape == (16, 3 - run.position.shape[1])
    assert np.allclose(run.force[-1], run.force_target, atol=1e-8)
    if run.position.shape[1]:
        assert np.allclose(run.position[-1], run.position_target, atol=1e-10)


def test_unknown_contact_is_rejected():
    with pytest.raises(ks.InvalidInputError):
        hybrid.press_and_slide("sticky")


def test_plot_run_writes_a_file(tmp_path):
    pytest.importorskip("matplotlib")
    run = hybrid.press_and_slide("frictionless-point", cycles=8)
    out = tmp_path / "run.png"
    hybrid.plot_run(run, str(out))
    assert out.stat().st_size > 1000


def test_cli(capsys):
    assert hybrid.main(["--contact", "anchored", "--cycles", "4"]) == 0
    out = capsys.readouterr().out
    assert "anchored" in out and "cycle" in out


def test_module_docstring_examples():
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    tests = doctest.DocTestFinder(exclude_empty=True).find(hybrid, "kinestat.hybrid")
    assert sum(len(t.examples) for t in tests) > 5
    for t in tests:
        runner.run(t)
    assert runner.summarize(verbose=False).failed == 0
