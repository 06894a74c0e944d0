"""Inputs as users write them: joint limits (URDF, DH, pickling, sampling inside them), strict URDF numbers,
mimic joints refused."""

from __future__ import annotations

import pathlib
import pickle

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

import kinestat as ks

DATA = pathlib.Path(__file__).resolve().parents[1] / "data"
PANDA = DATA / "panda_limits.urdf"
PANDA_LIMITS = np.array(
    [
        [-2.8973, 2.8973],
        [-1.7628, 1.7628],
        [-2.8973, 2.8973],
        [-3.0718, -0.0698],
        [-2.8973, 2.8973],
        [-0.0175, 3.7525],
        [-2.8973, 2.8973],
    ]
)


def one_joint(kind: str, extra: str, version: str = "") -> str:
    v = f' version="{version}"' if version else ""
    return (
        f'<robot name="r"{v}><link name="a"/><link name="b"/><joint name="j" type="{kind}">'
        f'<parent link="a"/><child link="b"/>{extra}</joint></robot>'
    )


def test_dh_chains_are_unbounded_by_default_and_take_limits():
    arm = ks.SerialChain.from_dh([0.0] * 3, [1.0] * 3, [0.0] * 3)
    lim = arm.limits
    assert lim.shape == (3, 2) and lim.dtype == np.float64
    assert np.all(lim[:, 0] == -np.inf) and np.all(lim[:, 1] == np.inf)
    given_limits = np.array([[-1.0, 1.0], [0.0, np.inf], [-0.5, 0.25]])
    limited = ks.SerialChain.from_dh([0.0] * 3, [1.0] * 3, [0.0] * 3, limits=given_limits)
    np.testing.assert_array_equal(limited.limits, given_limits)
    assert limited != arm
    np.testing.assert_array_equal(arm.with_limits(given_limits).limits, given_limits)
    # Limits survive a tool change.
    np.testing.assert_array_equal(limited.with_tool(np.eye(4)).limits, given_limits)


@pytest.mark.parametrize(
    "limits, cls, kind",
    [
        ([[-1.0, 1.0]], ks.DimensionError, None),
        ([[-1.0, 1.0, 2.0], [0.0, 1.0, 2.0]], ks.DimensionError, None),
        ([[1.0, -1.0], [0.0, 1.0]], ks.InvalidInputError, "InvalidLimits"),
        ([[np.nan, 1.0], [0.0, 1.0]], ks.InvalidInputError, "InvalidLimits"),
        ([[np.inf, np.inf], [0.0, 1.0]], ks.InvalidInputError, "InvalidLimits"),
        (np.zeros((2, 2), dtype=np.int64), ks.InvalidInputError, None),
    ],
)
def test_bad_limits_are_typed_errors(limits, cls, kind):
    with pytest.raises(cls) as e:
        ks.SerialChain.from_dh([0.0] * 2, [1.0] * 2, [0.0] * 2, limits=limits)
    if kind is not None:
        assert e.value.kind == kind and e.value.joint == "joint1"


def test_urdf_limits_and_the_panda():
    arm = ks.SerialChain.from_urdf(PANDA, "panda_link0", "panda_hand_tcp")
    assert arm.dof == 7
    np.testing.assert_array_equal(arm.limits, PANDA_LIMITS)
    lim = ' <limit lower="-1.5" upper="2" effort="1" velocity="1"/>'
    get = lambda kind, extra=lim, version="": ks.SerialChain.from_urdf_string(  # noqa: E731
        one_joint(kind, extra, version), "a", "b"
    ).limits.tolist()
    assert get("revolute") == [[-1.5, 2.0]]
    assert get("prismatic") == [[-1.5, 2.0]]
    assert get("continuous") == [[-np.inf, np.inf]]
    assert get("revolute", "") == [[-np.inf, np.inf]]
    assert get("revolute", '<limit lower="-1" effort="1" velocity="1"/>', "1.2") == [[-1.0, np.inf]]
    with pytest.raises(ks.InvalidInputError, match="invalid limits"):
        get("revolute", '<limit lower="1" upper="-1" effort="1" velocity="1"/>')


def test_the_installed_panda_urdf_has_the_same_limits():
    # example-robot-data (optional: skipped without it) installs its robots under the cmeel prefix.
    import site
    import sys

    rel = "cmeel.prefix/share/example-robot-data/robots/panda_description/urdf/panda.urdf"
    found = [pathlib.Path(d) / rel for d in site.getsitepackages() + sys.path if (pathlib.Path(d) / rel).exists()]
    if not found:
        pytest.skip("example-robot-data is not installed")
    path = found[0]
    arm = ks.SerialChain.from_urdf(path, "panda_link0", "panda_hand_tcp")
    np.testing.assert_array_equal(arm.limits, PANDA_LIMITS)
    with pytest.raises(ks.UrdfError) as e:
        ks.SerialChain.from_urdf(path, "panda_link0", "panda_rightfinger")
    assert (e.value.kind, e.value.joint, e.value.mimics) == ("MimicJoint", "panda_finger_joint2", "panda_finger_joint1")


def test_mimic_joint_on_the_chain_is_refused_and_off_the_chain_ignored():
    with pytest.raises(ks.UrdfError, match="mimic") as e:
        ks.SerialChain.from_urdf(PANDA, "panda_link0", "panda_rightfinger")
    assert e.value.kind == "MimicJoint"
    left = ks.SerialChain.from_urdf(PANDA, "panda_link0", "panda_leftfinger")
    assert left.dof == 8 and left.limits[7].tolist() == [0.0, 0.04]


def test_pickle_carries_the_limits_and_reads_old_states():
    arm = ks.SerialChain.from_urdf(PANDA, "panda_link0", "panda_hand_tcp")
    back = pickle.loads(pickle.dumps(arm))
    assert back == arm
    np.testing.assert_array_equal(back.limits, PANDA_LIMITS)
    version, joints, tip = arm.__reduce__()[1][0]
    assert version == 2
    # A state written before limits were pickled loads with unbounded joints.
    old = (1, [j[:6] for j in joints], tip)
    legacy = ks._native._chain_from_state(old)
    assert np.all(np.isinf(legacy.limits))
    np.testing.assert_allclose(legacy.fk(np.zeros(7)), arm.fk(np.zeros(7)), atol=0)
    with pytest.raises(ks.InvalidInputError, match="version 99"):
        ks._native._chain_from_state((99, joints, tip))


def test_sampling_inside_the_limits():
    arm = ks.SerialChain.from_urdf(PANDA, "panda_link0", "panda_hand_tcp")
    q = arm.sample_within_limits(2000, seed=11)
    assert q.shape == (2000, 7) and q.dtype == np.float64
    assert np.all(q >= PANDA_LIMITS[:, 0]) and np.all(q <= PANDA_LIMITS[:, 1])
    # Spread over each range: every joint's samples cover most of it.
    span = (q.max(axis=0) - q.min(axis=0)) / (PANDA_LIMITS[:, 1] - PANDA_LIMITS[:, 0])
    assert np.all(span > 0.95), span
    np.testing.assert_array_equal(q, arm.sample_within_limits(2000, seed=11))
    assert not np.array_equal(q, arm.sample_within_limits(2000, seed=12))
    unbounded = ks.SerialChain.from_dh([0.0] * 2, [1.0] * 2, [0.0] * 2)
    with pytest.raises(ks.InvalidInputError, match="unbounded") as e:
        unbounded.sample_within_limits(5)
    assert (e.value.kind, e.value.joint) == ("UnboundedJoint", "joint1")
    assert arm.sample_within_limits(0).shape == (0, 7)


@settings(max_examples=50, deadline=None)
@given(
    lo=st.floats(-1e6, 1e6),
    width=st.floats(1e-9, 1e6),
    n=st.integers(0, 50),
    seed=st.integers(0, 2**64 - 1),
)
def test_samples_always_lie_inside_the_limits(lo, width, n, seed):
    hi = lo + width
    arm = ks.SerialChain.from_dh([0.0] * 2, [1.0] * 2, [0.0] * 2, limits=[[lo, hi], [-1.0, 1.0]])
    q = arm.sample_within_limits(n, seed=seed)
    assert q.shape == (n, 2)
    assert np.all((q[:, 0] >= lo) & (q[:, 0] <= hi)) and np.all(np.abs(q[:, 1]) <= 1.0)


@pytest.mark.parametrize(
    "extra, attribute, problem, cls",
    [
        ('<origin xyz="1 x 2 3"/>', "origin xyz", "not_a_number", ks.UrdfNumberError),
        ('<origin xyz="1 2"/>', "origin xyz", "count", ks.UrdfNumberError),
        ('<origin rpy="0 0 0 0"/>', "origin rpy", "count", ks.UrdfNumberError),
        ('<origin rpy="0 inf 0"/>', "origin rpy", "non_finite", ks.UrdfNonFiniteError),
        ('<axis xyz="0 nan 1"/>', "axis xyz", "non_finite", ks.UrdfNonFiniteError),
        ('<axis xyz="0;0;1"/>', "axis xyz", "not_a_number", ks.UrdfNumberError),
        ('<limit lower="-1" upper="1e400" effort="1" velocity="1"/>', "limit upper", "non_finite", ks.UrdfNonFiniteError),
        ('<limit lower="-one" upper="1" effort="1" velocity="1"/>', "limit lower", "not_a_number", ks.UrdfNumberError),
        ('<mimic joint="k" multiplier="1 2"/>', "mimic multiplier", "count", ks.UrdfNumberError),
    ],
)
def test_malformed_urdf_numbers_name_the_joint_and_attribute(extra, attribute, problem, cls):
    with pytest.raises(cls) as e:
        ks.SerialChain.from_urdf_string(one_joint("revolute", extra), "a", "b")
    err = e.value
    assert isinstance(err, ks.UrdfError) and isinstance(err, ks.InvalidInputError) and isinstance(err, ValueError)
    assert (err.kind, err.joint, err.attribute, err.problem) == ("UrdfNumber", "j", attribute, problem)
    assert isinstance(err, ks.NonFiniteError) == (problem == "non_finite")
    assert "`j`" in str(err) and attribute in str(err)
