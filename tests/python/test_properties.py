"""Hypothesis property tests mirroring the Rust invariants (crates/*/tests/*_properties.rs)."""

from __future__ import annotations

import pickle

import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import kinestat as ks

finite = st.floats(-10.0, 10.0, allow_nan=False, allow_infinity=False)
vec3 = arrays(np.float64, 3, elements=finite)
vec6 = arrays(np.float64, 6, elements=finite)
angles = arrays(np.float64, 6, elements=st.floats(-np.pi, np.pi))
stiffness = arrays(np.float64, 6, elements=st.floats(50.0, 2000.0))
coefficient = st.floats(1e-4, 1e-2)
SETTINGS = settings(max_examples=64, deadline=None, suppress_health_check=[HealthCheck.too_slow])
PUMA = ks.examples.puma_verotti2016()


def synth_or_reject(q, kp, cd, cr, **kw):
    try:
        return ks.synthesize(PUMA.arm, q, kp, cd, cr, max_cond=1e2, **kw)
    except ks.SingularPostureError:
        assume(False)


@SETTINGS
@given(q=angles, kp=stiffness, cd=coefficient, cr=coefficient, w=vec6, arrangement=st.sampled_from(["parallel", "serial"]))
def test_local_synthesis_makes_every_wrench_local(q, kp, cd, cr, w, arrangement):
    """After local synthesis, δp ∥ f and δθ ∥ m for any wrench at P (Verotti et al. 2016 §6)."""
    try:
        res = synth_or_reject(q, kp, cd, cr, arrangement=arrangement)
    except ks.SingularMatrixError:
        assume(False)  # serial: C_target − C_p singular along some direction
    assume(np.linalg.norm(w[:3]) > 1e-3 and np.linalg.norm(w[3:]) > 1e-3)
    # As in crates/isocomp/tests/synthesis_properties.rs: postures with cond(J) < 100, relative residual of the
    # realised compliance < 1e-6 (rounding grows like ε·cond(J)²·‖K_p‖/‖K_target‖), default parallelism tolerance.
    target = np.diag([cd] * 3 + [cr] * 3)
    assert np.linalg.norm(res.C - target) < 1e-6 * np.linalg.norm(target)
    assert res.report["all_checks_hold"]
    assert res.report["stable"]  # sym(K_target) is positive definite for every kind (as in the Rust test)
    v = ks.classify(res.C, w, point=res.point)
    assert v.holds("local"), v
    t = res.C @ w
    np.testing.assert_allclose(t[:3], cd * w[:3], rtol=0, atol=1e-6 * np.linalg.norm(target) * np.abs(w).max())


@SETTINGS
@given(q=angles, kp=stiffness, cd=coefficient, cr=coefficient, f=vec3, lam=st.floats(0.01, 0.5), p=vec3)
def test_screw_a_synthesis_makes_the_axes_coincide(q, kp, cd, cr, f, lam, p):
    """After screw-A synthesis for a task wrench, its twist axis lies on the wrench axis (Verotti et al. 2016 §7.3.1)."""
    assume(np.linalg.norm(f) > 0.1)
    fh = f / np.linalg.norm(f)
    p = 0.05 * (p - fh * (fh @ p)) / 10.0  # axis point ⊥ f, within 5 cm of P
    w = np.concatenate([f, lam * f + np.cross(p, f)])
    res = synth_or_reject(q, kp, cd, cr, kind="screw-a", wrench=w)
    assert np.linalg.norm(res.C - res.C_target) < 1e-6 * np.linalg.norm(res.C_target)
    assert res.report["all_checks_hold"], res.report["checks"]
    assert res.report["stable"]
    # The screw-A target is symmetric only when the axis passes through P (then it is the local one).
    if np.linalg.norm(p) > 1e-3:
        assert res.report["non_conservative"]
    elif not p.any():
        assert not res.report["non_conservative"]
    v = ks.classify(res.C, w, point=res.point)
    assert v.holds("screw-a"), v
    assert v.twist_pitch == pytest.approx(cd / (cr * lam), rel=1e-6)


@settings(max_examples=256, deadline=None)
@given(w=vec6, point=vec3)
def test_wrench_screw_round_trip(w, point):
    s = ks.screw_of_wrench(w, point=point)
    np.testing.assert_allclose(s.to_wrench(point), w, rtol=1e-9, atol=1e-9 * (1 + np.abs(w).max() * (1 + np.abs(point).max())))
    if s.kind == "finite":
        assert s.magnitude == pytest.approx(np.linalg.norm(w[:3]))
        # The axis point is the one nearest the reference point: (axis point − P) ⊥ direction.
        # Relative to the size of the coordinates involved (the axis may lie far away for a tiny force).
        size = 1 + np.abs(point).max() + np.abs(s.point - point).max()
        assert abs((s.point - point) @ s.direction) <= 1e-9 * size
    back = pickle.loads(pickle.dumps(s))
    assert back == s


@settings(max_examples=256, deadline=None)
@given(t=vec6, point=vec3, other=vec3)
def test_twist_screw_round_trip_at_any_point(t, point, other):
    s = ks.screw_of_twist(t, point=point)
    expected = ks.twist_at(t, point, other)
    scale = 1 + np.abs(t).max() * (1 + np.abs(point).max() + np.abs(other).max())
    np.testing.assert_allclose(s.to_twist(other), expected, atol=1e-9 * scale)


@settings(max_examples=256, deadline=None)
@given(t=vec6, w=vec6, p=vec3, q=vec3)
def test_pairing_is_invariant_under_point_shifts(t, w, p, q):
    a = ks.reciprocal_product(t, w)
    b = ks.reciprocal_product(ks.twist_at(t, p, q), ks.wrench_at(w, p, q))
    assert b == pytest.approx(a, abs=1e-9 * (1 + np.abs(t).max() * np.abs(w).max() * (1 + np.abs(p - q).max())))


@settings(max_examples=64, deadline=None)
@given(
    n=st.integers(1, 7),
    data=st.data(),
)
def test_random_dh_chains_pickle_and_jacobian_columns(n, data):
    d = data.draw(arrays(np.float64, n, elements=st.floats(-1, 1)))
    a = data.draw(arrays(np.float64, n, elements=st.floats(-1, 1)))
    alpha = data.draw(arrays(np.float64, n, elements=st.floats(-np.pi, np.pi)))
    types = data.draw(st.lists(st.sampled_from(["revolute", "prismatic"]), min_size=n, max_size=n))
    q = data.draw(arrays(np.float64, n, elements=st.floats(-np.pi, np.pi)))
    arm = ks.SerialChain.from_dh(d, a, alpha, joint_types=types)
    back = pickle.loads(pickle.dumps(arm))
    np.testing.assert_array_equal(back.jacobian(q), arm.jacobian(q))
    J = arm.jacobian(q)
    for i, kind in enumerate(types):
        # Every angular part is a unit axis (revolute) or zero (prismatic); prismatic linear parts are unit.
        if kind == "revolute":
            assert np.linalg.norm(J[3:, i]) == pytest.approx(1.0)
        else:
            assert np.linalg.norm(J[3:, i]) == 0.0 and np.linalg.norm(J[:3, i]) == pytest.approx(1.0)
