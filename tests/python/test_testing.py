"""kinestat.testing: the strategies give what they promise, and the assertions fail where they must."""

from __future__ import annotations

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import given, settings  # noqa: E402

import kinestat as ks  # noqa: E402
from kinestat import testing as kt  # noqa: E402

SETTINGS = settings(max_examples=40, deadline=None)


@SETTINGS
@given(kt.poses())
def test_poses_are_rigid(T):
    R = T[:3, :3]
    assert np.allclose(R.T @ R, np.eye(3), atol=1e-12) and np.isclose(np.linalg.det(R), 1.0)
    assert np.array_equal(T[3], [0.0, 0.0, 0.0, 1.0])


@SETTINGS
@given(kt.spd_matrices6())
def test_spd_matrices_are_spd(K):
    assert np.allclose(K, K.T) and np.linalg.eigvalsh(K).min() > 0.0


@SETTINGS
@given(kt.dh_chains(5))
def test_dh_chains_have_the_joints_asked(arm):
    assert arm.dof == 5


@SETTINGS
@given(kt.chains_away_from_singularity(6, max_cond=200.0))
def test_chains_are_away_from_singularity(pair):
    arm, q = pair
    s = np.linalg.svd(arm.jacobian(q), compute_uv=False)
    assert s[0] / s[-1] < 200.0


@SETTINGS
@given(kt.chains_away_from_singularity(6, max_cond=100.0))
def test_synthesized_compliance_is_locally_isotropic(pair):
    arm, q = pair
    res = ks.synthesize(arm, q, np.full(6, 500.0), 2e-3, 1.7e-3)
    kt.assert_isotropic(res.C, "local", angle_tol_deg=1e-6)
    # The same arm without control is not: the assertion must be able to fail.
    with pytest.raises(AssertionError, match="local isotropy fails"):
        kt.assert_isotropic(res.Cp, "local", angle_tol_deg=1e-6)


@SETTINGS
@given(kt.twists(), kt.wrenches(), kt.points(), kt.points(), kt.poses())
def test_work_is_invariant(t, w, p, q, T):
    kt.assert_power_invariant(t, w, q, point=p, a_from_b=T)


def test_power_invariance_detects_a_wrong_pairing():
    # A twist moved as if it were a wrench (the classic sign slip) changes the work: the helper's maps are
    # the library's, so check the arithmetic it relies on fails for the wrong map.
    t, w, p = np.array([0.0, 0, 0, 0, 0, 1.0]), np.array([1.0, 0, 0, 0, 0, 0]), np.array([0.0, 1.0, 0])
    wrong = ks.wrench_at(t, np.zeros(3), p)
    assert not np.isclose(ks.wrench_at(w, np.zeros(3), p) @ wrong, w @ t)
    kt.assert_power_invariant(t, w, p)


def test_screw_kinds_need_the_task_wrench():
    C = np.diag([2e-3] * 3 + [1.7e-3] * 3)
    with pytest.raises(ValueError, match="task wrench"):
        kt.assert_isotropic(C, "screw-b")
    kt.assert_isotropic(C, "screw-b", wrench=[0, 0, 1.0, 0, 0, 0.3])
    with pytest.raises(ValueError, match="unknown kind"):
        kt.assert_isotropic(C, "isotropic")
    with pytest.raises(ValueError, match="6x6"):
        kt.assert_isotropic(np.eye(3), "local")


def test_assert_parallel():
    kt.assert_parallel([0, 0, 2.0], [0, 0, -1.0])
    with pytest.raises(AssertionError, match="same|not parallel"):
        kt.assert_parallel([0, 0, 2.0], [0, 0, -1.0], same_sense=True)
    with pytest.raises(AssertionError, match="zero vector"):
        kt.assert_parallel([0.0, 0, 0], [1.0, 0, 0])
    with pytest.raises(AssertionError, match="non-finite"):
        kt.assert_parallel([np.nan, 0, 0], [1.0, 0, 0])
    with pytest.raises(AssertionError, match="not parallel"):
        kt.assert_parallel([1.0, 0, 0], [1.0, 1e-3, 0])


def test_chains_need_six_joints():
    with pytest.raises(ValueError, match="n >= 6"):
        kt.chains_away_from_singularity(5)
