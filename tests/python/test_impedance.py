"""kinestat.impedance (Fasse & Broenink 1997) from Python: the claims as property tests (hypothesis),
finite-difference checks of the wrench and of the control law, the centre of compliance, errors, pickling, the
CLI and the module's doctests."""

from __future__ import annotations

import doctest
import pickle

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import kinestat as ks
from kinestat import impedance as imp

SETTINGS = settings(max_examples=60, deadline=None)


def rotation(rv):
    return imp.se3_exp(np.concatenate([np.zeros(3), rv]))[:3, :3]


vec3 = st.lists(st.floats(-2.0, 2.0), min_size=3, max_size=3).map(np.array)
rotvec = st.lists(st.floats(-1.8, 1.8), min_size=3, max_size=3).map(np.array)
poses = st.tuples(rotvec, vec3).map(lambda t: imp.pose(rotation(t[0]), t[1]))
positive3 = st.lists(st.floats(1.0, 100.0), min_size=3, max_size=3)
distinct_lambdas = st.lists(st.floats(0.0, 10.0), min_size=3, max_size=3).filter(
    lambda l: min(abs(l[0] - l[1]), abs(l[1] - l[2]), abs(l[0] - l[2])) > 0.2
)
compliances = st.tuples(rotvec, positive3, distinct_lambdas).map(
    lambda t: imp.SpatialCompliance(rotation(t[0]), t[1], t[2])
)
dampings = st.tuples(rotvec, positive3, st.lists(st.floats(0.1, 5.0), min_size=3, max_size=3)).map(
    lambda t: imp.SpatialDamping(rotation(t[0]), t[1], t[2])
)
twists = st.lists(st.floats(-1.0, 1.0), min_size=6, max_size=6).map(np.array)


def fd_gradient(c, H_r, H_v, h=1e-6):
    g = np.zeros(6)
    for i in range(6):
        e = np.zeros(6)
        e[i] = h
        g[i] = (c.potential(H_r @ imp.se3_exp(e), H_v) - c.potential(H_r @ imp.se3_exp(-e), H_v)) / (2 * h)
    return g


def fd_hessian(c, H_r, H_v, h=1e-4):
    H = np.zeros((6, 6))
    u = lambda x: c.potential(H_r @ imp.se3_exp(x), H_v)  # noqa: E731
    for i in range(6):
        for j in range(6):
            ei, ej = np.eye(6)[i] * h, np.eye(6)[j] * h
            H[i, j] = (u(ei + ej) - u(ei - ej) - u(ej - ei) + u(-ei - ej)) / (4 * h * h)
    return H


def fd_hessian_error(c, H_r, H_v, h=1e-4):
    """The error of ``fd_hessian`` as measured: truncation ``≈ |H(2h) − H(h)|`` (it is ``c h²``), plus rounding
    ``4 ε |U|_max / (4 h²)`` per entry with ``|U|_max`` the size of the terms of ``U``."""
    truncation = np.abs(fd_hessian(c, H_r, H_v, 2 * h) - fd_hessian(c, H_r, H_v, h)).max()
    dp = H_r[:3, 3] - H_v[:3, 3]
    scale = 0.5 * dp @ dp * np.abs(c.K_t).max() * 3 + float(np.sum(c.lambda_o)) + 1.0
    return truncation + 4.0 * np.finfo(float).eps * scale / (h * h)


@SETTINGS
@given(compliances, poses, poses, poses)
def test_claim1_spatial_affinity(c, H_r, H_v, sigma):
    w = c.body_wrench(H_r, H_v)
    w_sigma = c.moved_by(sigma).body_wrench(sigma @ H_r, sigma @ H_v)
    np.testing.assert_allclose(w_sigma, w, atol=1e-9 * (1 + np.linalg.norm(w)))


@SETTINGS
@given(compliances, poses, poses)
def test_body_wrench_is_gradient_of_potential(c, H_r, H_v):
    w = c.body_wrench(H_r, H_v)
    np.testing.assert_allclose(fd_gradient(c, H_r, H_v), w, atol=1e-5 * (1 + np.linalg.norm(w)))
    # The world wrench is the body wrench rotated by R_r (both about p_r).
    R = H_r[:3, :3]
    np.testing.assert_allclose(c.wrench(H_r, H_v), np.concatenate([R @ w[:3], R @ w[3:]]), atol=1e-9 * (1 + np.linalg.norm(w)))


@settings(max_examples=25, deadline=None)
@given(compliances, poses)
def test_claim2_critical_points(c, H_v):
    indices = []
    for H in c.critical_points(H_v):
        assert np.linalg.norm(c.body_wrench(H, H_v)) < 1e-9
        hess = fd_hessian(c, H, H_v)
        np.testing.assert_allclose(hess, c.body_stiffness(H, H_v), rtol=0, atol=fd_hessian_error(c, H, H_v))
        indices.append(int(np.sum(np.linalg.eigvalsh(hess) > 0)))
    assert indices[0] == 6 and sorted(indices) == [3, 4, 5, 6]
    R_v = H_v[:3, :3]
    expected = np.zeros((6, 6))
    expected[:3, :3] = c.K_t
    expected[3:, 3:] = R_v @ np.diag(c.effective_rotational_stiffnesses) @ R_v.T
    np.testing.assert_allclose(c.stiffness(H_v, H_v), expected, atol=1e-9 * np.abs(expected).max())


@SETTINGS
@given(dampings, poses, poses, poses, twists, twists)
def test_claim3_damping_affinity_and_power(d, H_r, H_v, sigma, v_r, v_v):
    w = d.body_wrench(H_r, v_r, H_v, v_v)
    w_sigma = d.moved_by(sigma).body_wrench(sigma @ H_r, v_r, sigma @ H_v, v_v)
    np.testing.assert_allclose(w_sigma, w, atol=1e-9 * (1 + np.linalg.norm(w)))
    assert d.power(H_r, v_r, H_v, v_v) == pytest.approx(float(w @ v_r), abs=1e-9 * (1 + abs(float(w @ v_r))))


@SETTINGS
@given(dampings, poses, poses, twists)
def test_claim4_dissipative(d, H_r, H_v, v_r):
    if np.linalg.norm(v_r) < 1e-3:
        return
    assert d.power(H_r, v_r, H_v) > 0.0
    np.testing.assert_allclose(d.body_wrench(H_r, v_r, H_v), d.body_wrench_inertial(H_r, v_r), atol=1e-9)


def arm_with_prismatic():
    return ks.SerialChain.from_dh(
        [0.1, 0.2, 0.0, 0.3, 0.05],
        [0.3, 0.0, 0.25, 0.1, 0.1],
        [0.5, -1.2, 0.7, 0.0, 1.0],
        joint_types=["revolute", "prismatic", "revolute", "prismatic", "revolute"],
    )


def test_compliance_torque_is_gradient_of_u_fk():
    arm = arm_with_prismatic()
    c = imp.SpatialCompliance(rotation(np.array([0.3, -0.2, 0.9])), [300.0, 100.0, 50.0], [4.0, 2.5, 1.0])
    ctl = imp.ImpedanceController(arm, c)
    q = np.array([0.4, 0.15, -0.8, 0.05, 0.3])
    H_v = imp.pose(rotation(np.array([0.5, 0.2, -0.3])), [0.2, 0.1, 0.4])
    tau = ctl.compliance_torque(q, H_v)
    h = 1e-6
    fd = np.array(
        [(c.potential(arm.fk(q + h * e), H_v) - c.potential(arm.fk(q - h * e), H_v)) / (2 * h) for e in np.eye(5)]
    )
    np.testing.assert_allclose(tau, fd, atol=1e-6 * (1 + np.abs(fd).max()))


def test_assembled_law_is_sum_of_terms():
    arm = arm_with_prismatic()
    c = imp.SpatialCompliance(np.eye(3), [300.0, 100.0, 50.0], [4.0, 2.5, 1.0])
    d = imp.SpatialDamping(np.eye(3), [20.0, 20.0, 10.0], [0.5, 0.4, 0.3])
    ctl = imp.ImpedanceController(arm, c, damping=d, force_feedback_scale=1.5)
    q, qdot = np.array([0.4, 0.15, -0.8, 0.05, 0.3]), np.array([0.1, -0.2, 0.3, 0.05, -0.1])
    H_v, v_v = imp.pose(np.eye(3), [0.3, 0.1, 0.2]), np.array([0.01, 0, 0, 0, 0.1, 0])
    w_s = np.array([1.0, -2.0, 3.0, 0.1, 0.2, -0.3])
    grav, fric = np.arange(5.0), np.full(5, 0.25)
    tau = ctl.torque(q, qdot, H_v, v_v=v_v, sensed_wrench=w_s, gravity=grav, friction=fric)
    expected = (
        grav
        + fric
        - ctl.compliance_torque(q, H_v)
        - ctl.damping_torque(q, qdot, H_v, v_v)
        + ctl.force_feedback_torque(q, w_s)
    )
    np.testing.assert_allclose(tau, expected, atol=1e-12)
    # Damping power (eq. 34) equals the family's power on the FD end-effector velocity.
    J_b = arm.body_jacobian(q)
    P = float(ctl.damping_torque(q, qdot, H_v, v_v) @ qdot)
    assert P == pytest.approx(d.power(arm.fk(q), J_b @ qdot, H_v, v_v), rel=1e-9, abs=1e-12)
    # Joint damping: τ_damp = B_j θ̇.
    B = np.diag([1.0, 2.0, 3.0, 4.0, 5.0])
    ctl_j = imp.ImpedanceController(arm, c, joint_damping=B)
    np.testing.assert_allclose(ctl_j.damping_torque(q, qdot), B @ qdot)


def test_centre_of_compliance_known_centre():
    rng = np.random.default_rng(5)
    A = rng.normal(size=(3, 3))
    A = A @ A.T + 3 * np.eye(3)
    C = np.diag([1.0, 2.0, 3.0])
    B = rng.normal(size=(3, 3))
    B = 0.1 * (B + B.T)
    K_c = np.block([[A, B], [B.T, C]])
    centre = np.array([0.3, -0.2, 0.5])
    K = ks.stiffness_at(K_c, centre, [1.0, 1.0, 1.0])
    cc = imp.centre_of_compliance(K, [1.0, 1.0, 1.0])
    np.testing.assert_allclose(cc.point, centre, atol=1e-10)
    np.testing.assert_allclose(cc.coupling, cc.coupling.T, atol=1e-12)
    np.testing.assert_allclose(cc.coupling, B, atol=1e-9)


def test_errors_are_typed():
    with pytest.raises(ks.InvalidInputError) as e:
        imp.SpatialCompliance(np.eye(3), [1.0, -1.0, 1.0], [3.0, 2.0, 1.0])
    assert e.value.kind == "NonPositive" and e.value.index == 1 and e.value.value == -1.0
    with pytest.raises(ks.InvalidInputError) as e:
        imp.SpatialCompliance(np.eye(3), [1.0, 1.0, 1.0], [1.0, 0.0, 0.0])
    assert e.value.kind == "TooFewPositive"
    with pytest.raises(ks.InvalidInputError) as e:
        imp.SpatialCompliance(np.eye(3), [1.0, 1.0, 1.0], [2.0, 2.0, 1.0]).check_morse()
    assert e.value.kind == "RepeatedCoStiffness"
    with pytest.raises(ks.NonFiniteError):
        imp.SpatialCompliance(np.eye(3), [1.0, np.nan, 1.0], [3.0, 2.0, 1.0])
    with pytest.raises(ks.InvalidInputError):
        imp.SpatialCompliance(2 * np.eye(3), [1.0, 1.0, 1.0], [3.0, 2.0, 1.0])
    c = imp.SpatialCompliance(np.eye(3), [1.0, 1.0, 1.0], [3.0, 2.0, 1.0])
    with pytest.raises(ks.DimensionError):
        c.body_wrench(np.eye(3), np.eye(4))
    bad = np.eye(4)
    bad[0, 3] = np.inf
    with pytest.raises(ks.NonFiniteError):
        c.potential(bad, np.eye(4))
    with pytest.raises(ks.DegenerateGeometryError) as e:
        imp.centre_of_compliance(np.diag([1.0, 0.0, 0.0, 1.0, 1.0, 1.0]))
    assert e.value.kind == "NoUniqueCentre"
    with pytest.raises(ks.SingularMatrixError):
        imp.centre_of_compliance(np.diag([1.0, 2.0, 3.0, 0.0, 0.0, 0.0]))
    arm = arm_with_prismatic()
    with pytest.raises(ks.InvalidInputError) as e:
        imp.ImpedanceController(arm, c, force_feedback_scale=0.0)
    assert e.value.kind == "NonPositive"
    with pytest.raises(ks.InvalidInputError) as e:
        imp.ImpedanceController(arm, c, joint_damping=-np.eye(5))
    assert e.value.kind == "NotPositiveDefinite"
    with pytest.raises(ks.DimensionError):
        imp.ImpedanceController(arm, c).compliance_torque(np.zeros(4), np.eye(4))
    d = imp.SpatialDamping(np.eye(3), [1.0, 1.0, 1.0], [1.0, 1.0, 1.0])
    with pytest.raises(ks.InvalidInputError):
        imp.ImpedanceController(arm, c, damping=d, joint_damping=np.eye(5))


def test_co_stiffnesses_for_inverts_eq53():
    lam = imp.SpatialCompliance.co_stiffnesses_for([3.0, 4.0, 5.0])
    np.testing.assert_allclose(lam, [3.0, 2.0, 1.0])
    c = imp.SpatialCompliance(np.eye(3), [1.0, 1.0, 1.0], lam)
    np.testing.assert_allclose(c.effective_rotational_stiffnesses, [3.0, 4.0, 5.0])
    with pytest.raises(ks.InvalidInputError) as e:
        imp.SpatialCompliance.co_stiffnesses_for([1.0, 1.0, 5.0])
    assert e.value.kind == "Negative"


def test_helpers_reject_bad_input():
    with pytest.raises(ks.NonFiniteError):
        imp.se3_exp([0.0, 0.0, 0.0, 0.0, 0.0, np.nan])
    with pytest.raises(ks.DimensionError):
        imp.se3_exp([0.0, 0.0, 1.0])
    with pytest.raises(ks.NonFiniteError):
        imp.pose(np.eye(3), [0.0, np.inf, 0.0])
    with pytest.raises(ks.NonFiniteError):
        imp.se3_exp([0.0, 0.0, 0.0, 1e308, 1e308, 0.0])  # |ω| overflows
    assert np.all(np.isfinite(imp.se3_exp([1.0, 2.0, 3.0, 0.0, 0.0, 1e154])))  # huge but finite angle
    # The exponential of a pure rotation by π about z and its composition law exp(a ξ) exp(b ξ) = exp((a+b) ξ).
    xi = np.array([0.3, -0.1, 0.2, 0.4, -0.5, 0.6])
    np.testing.assert_allclose(imp.se3_exp(0.3 * xi) @ imp.se3_exp(0.7 * xi), imp.se3_exp(xi), atol=1e-12)


def test_pickle_round_trip():
    c = imp.SpatialCompliance(rotation(np.array([0.1, 0.2, 0.3])), [1.0, 2.0, 3.0], [3.0, 2.0, 1.0])
    c2 = pickle.loads(pickle.dumps(c))
    np.testing.assert_array_equal(c2.R_t, c.R_t)
    np.testing.assert_array_equal(c2.lambda_o, c.lambda_o)
    d = imp.SpatialDamping(np.eye(3), [1.0, 2.0, 3.0], [1.0, 1.0, 0.0])
    np.testing.assert_array_equal(pickle.loads(pickle.dumps(d)).gamma_t, d.gamma_t)


def test_cli(capsys):
    assert imp.main(["--gamma", "1", "2", "3", "--lambda", "3", "2", "1", "--json"]) == 0
    import json

    report = json.loads(capsys.readouterr().out)
    assert report["morse_indices"] == [6, 5, 4, 3]
    assert imp.main(["--gamma", "1", "0", "3", "--lambda", "3", "2", "1"]) == 2


def test_module_doctests():
    finder = doctest.DocTestFinder(exclude_empty=True)
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    tests = finder.find(imp, "kinestat.impedance")
    assert sum(len(t.examples) for t in tests) > 0
    for t in tests:
        runner.run(t)
    assert runner.failures == 0
