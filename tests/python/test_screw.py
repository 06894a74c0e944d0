"""screw-core bindings: SerialChain (DH, URDF), FK, Jacobians, screws, shifts, adjoints, errors, pickling."""

from __future__ import annotations

import pickle

import numpy as np
import pytest

import kinestat as ks
from conftest import assert_rounds_to

RNG = np.random.default_rng(20161201)


def rotvec_of(R: np.ndarray) -> np.ndarray:
    """Rotation vector of a small rotation matrix (first order is enough for a central difference)."""
    return 0.5 * np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])


# ---------------------------------------------------------------- kinematics


def test_puma_jacobian_matches_eq86(puma, golden):
    J = puma.arm.jacobian(puma.q)
    assert J.shape == (6, 6) and J.dtype == np.float64
    assert_rounds_to(J, golden["eq86_J"]["matrix"], golden["eq86_J"]["decimals"])


def test_jacobian_is_the_derivative_of_fk(puma):
    """Central differences of FK: column i is [∂p/∂q_i; ∂θ/∂q_i] at the point, base axes."""
    point = np.array([0.03, -0.02, 0.1])  # a tool point in tip coordinates
    h = 1e-6
    for _ in range(5):
        q = RNG.uniform(-np.pi, np.pi, 6)
        J = puma.arm.jacobian(q, point=point)
        T0 = puma.arm.fk(q)
        for i in range(6):
            dq = np.zeros(6)
            dq[i] = h
            Tp, Tm = puma.arm.fk(q + dq), puma.arm.fk(q - dq)
            dp = (Tp[:3, :3] @ point + Tp[:3, 3] - Tm[:3, :3] @ point - Tm[:3, 3]) / (2 * h)
            dth = (rotvec_of(Tp[:3, :3] @ T0[:3, :3].T) - rotvec_of(Tm[:3, :3] @ T0[:3, :3].T)) / (2 * h)
            np.testing.assert_allclose(J[:3, i], dp, atol=1e-8)
            np.testing.assert_allclose(J[3:, i], dth, atol=1e-8)


def test_body_jacobian_is_the_jacobian_in_tip_axes(puma):
    q = RNG.uniform(-np.pi, np.pi, 6)
    R = puma.arm.fk(q)[:3, :3]
    J = puma.arm.jacobian(q)
    Jb = puma.arm.body_jacobian(q)
    np.testing.assert_allclose(Jb[:3], R.T @ J[:3], atol=1e-14)
    np.testing.assert_allclose(Jb[3:], R.T @ J[3:], atol=1e-14)


def test_urdf_chain_equals_dh_chain(puma, puma_urdf):
    arm_file = ks.SerialChain.from_urdf(puma_urdf, "base_link", "tool0")
    arm_str = ks.SerialChain.from_urdf_string(puma_urdf.read_text(), "base_link", "tool0")
    assert arm_file.dof == arm_str.dof == 6
    assert arm_file.joint_types == ["revolute"] * 6
    for _ in range(10):
        q = RNG.uniform(-np.pi, np.pi, 6)
        for arm in (arm_file, arm_str):
            np.testing.assert_allclose(arm.fk(q), puma.arm.fk(q), atol=1e-12)
            np.testing.assert_allclose(arm.jacobian(q), puma.arm.jacobian(q), atol=1e-12)


def test_dh_options_prismatic_offset_and_modified():
    slider = ks.SerialChain.from_dh([0.0], [0.0], [0.0], joint_types=["prismatic"])
    assert slider.joint_types == ["prismatic"]
    np.testing.assert_allclose(slider.fk([0.25])[:3, 3], [0.0, 0.0, 0.25], atol=1e-15)
    np.testing.assert_allclose(slider.jacobian([0.1])[:, 0], [0, 0, 1, 0, 0, 0], atol=1e-15)
    # An offset of π/2 on a unit link turns the tip from +x to +y.
    arm = ks.SerialChain.from_dh([0.0], [1.0], [0.0], offset=[np.pi / 2])
    np.testing.assert_allclose(arm.fk([0.0])[:3, 3], [0.0, 1.0, 0.0], atol=1e-15)
    # Modified DH: row i holds (α_{i−1}, a_{i−1}); a planar 2R arm with a = [0, 1] reaches x = 1 (+ tip).
    m = ks.SerialChain.from_dh([0.0, 0.0], [0.0, 1.0], [0.0, 0.0], modified=True)
    np.testing.assert_allclose(m.fk([0.0, 0.0])[:3, 3], [1.0, 0.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(m.fk([np.pi / 2, 0.0])[:3, 3], [0.0, 1.0, 0.0], atol=1e-15)


def test_joint_frames_end_with_the_tip(puma):
    frames = puma.arm.joint_frames(puma.q)
    assert frames.shape == (7, 4, 4)
    np.testing.assert_allclose(frames[-1], puma.arm.fk(puma.q), atol=1e-15)


def test_with_tool_moves_the_jacobian_point(puma):
    T = np.eye(4)
    T[:3, 3] = [0.0, 0.0, 0.1]
    tool = puma.arm.with_tool(T)
    np.testing.assert_allclose(tool.jacobian(puma.q), puma.arm.jacobian(puma.q, point=[0, 0, 0.1]), atol=1e-14)


@pytest.mark.parametrize(
    "make",
    [
        lambda q: np.asfortranarray(np.stack([q, q], axis=1))[:, 0],  # strided view of a Fortran array
        lambda q: np.repeat(q, 2)[::2],  # strided
        lambda q: q.astype(">f8"),  # big-endian float64
        lambda q: q.tolist(),  # a list
        lambda q: tuple(q),  # a tuple
    ],
)
def test_any_float64_layout_is_accepted(puma, make):
    np.testing.assert_array_equal(puma.arm.jacobian(make(puma.q.copy())), puma.arm.jacobian(puma.q))


# ---------------------------------------------------------------- malformed input


@pytest.mark.parametrize(
    "q, exc",
    [
        (np.array([0.0, np.nan, 0, 0, 0, 0]), ks.NonFiniteError),
        (np.array([0.0, np.inf, 0, 0, 0, 0]), ks.NonFiniteError),
        (np.array([0.0, -np.inf, 0, 0, 0, 0]), ks.NonFiniteError),
        (np.zeros(5), ks.DimensionError),
        (np.zeros((6, 1)), ks.DimensionError),
        (np.zeros((1, 6)), ks.DimensionError),
        (np.float64(0.0), ks.DimensionError),
        (np.zeros(6, dtype=np.int64), ks.InvalidInputError),
        (np.zeros(6, dtype=np.float32), ks.InvalidInputError),
        (np.zeros(6, dtype=np.complex128), ks.InvalidInputError),
        (["a"] * 6, ks.InvalidInputError),
        (None, ks.InvalidInputError),
    ],
)
def test_bad_postures_raise_typed_errors(puma, q, exc):
    for call in (puma.arm.fk, puma.arm.jacobian, puma.arm.body_jacobian, puma.arm.joint_frames):
        with pytest.raises(exc) as info:
            call(q)
        assert isinstance(info.value, ks.KinestatError)
        assert isinstance(info.value, ValueError)  # input errors are also ValueErrors
        assert info.value.what == "q"


def test_dimension_error_fields(puma):
    with pytest.raises(ks.DimensionError) as info:
        puma.arm.fk(np.zeros(4))
    e = info.value
    assert (e.what, e.expected, e.found, e.kind) == ("q", (6,), (4,), "DimensionMismatch")
    assert e.details["found"] == (4,)
    assert "expected shape (6,), found (4,)" in str(e)


def test_bad_point_and_tool(puma):
    with pytest.raises(ks.NonFiniteError):
        puma.arm.jacobian(puma.q, point=[0.0, np.nan, 0.0])
    with pytest.raises(ks.DimensionError):
        puma.arm.jacobian(puma.q, point=[0.0, 0.0])
    not_rigid = np.eye(4)
    not_rigid[0, 0] = 2.0
    with pytest.raises(ks.InvalidInputError, match="not a rotation"):
        puma.arm.with_tool(not_rigid)
    bad_row = np.eye(4)
    bad_row[3, 0] = 1.0
    with pytest.raises(ks.InvalidInputError, match="bottom row"):
        puma.arm.with_tool(bad_row)
    reflection = np.diag([1.0, 1.0, -1.0, 1.0])
    with pytest.raises(ks.InvalidInputError):
        puma.arm.with_tool(reflection)


def test_bad_dh_tables():
    with pytest.raises(ks.DimensionError) as info:
        ks.SerialChain.from_dh([0.0, 0.0], [1.0], [0.0, 0.0])
    assert info.value.what == "a" and info.value.expected == 2 and info.value.found == 1
    with pytest.raises(ks.NonFiniteError):
        ks.SerialChain.from_dh([0.0], [np.nan], [0.0])
    with pytest.raises(ks.InvalidInputError):
        ks.SerialChain.from_dh([], [], [])  # a chain needs a joint
    with pytest.raises(ks.InvalidInputError, match="joint type"):
        ks.SerialChain.from_dh([0.0], [1.0], [0.0], joint_types=["spherical"])
    with pytest.raises(ks.DimensionError):
        ks.SerialChain.from_dh([0.0], [1.0], [0.0], offset=[0.0, 1.0])


URDF_2R = """<robot name="r">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="tool"/><link name="other"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="j2" type="{j2}"><parent link="l1"/><child link="l2"/><origin xyz="1 0 0"/>
    <axis xyz="{axis}"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="fix" type="fixed"><parent link="l2"/><child link="tool"/><origin xyz="1 0 0"/></joint>
  <joint name="side" type="fixed"><parent link="base"/><child link="other"/></joint>
</robot>"""


def test_urdf_string_chain():
    arm = ks.SerialChain.from_urdf_string(URDF_2R.format(j2="continuous", axis="0 0 1"), "base", "tool")
    assert arm.dof == 2 and arm.joint_names == ["j1", "j2"]
    np.testing.assert_allclose(arm.fk([0.0, np.pi / 2])[:3, 3], [1.0, 1.0, 0.0], atol=1e-15)


@pytest.mark.parametrize(
    "xml, base, tip, kind",
    [
        ("<robot", "base", "tool", "UrdfParse"),
        ("not xml at all", "base", "tool", "UrdfParse"),
        (URDF_2R.format(j2="revolute", axis="0 0 1"), "base", "nowhere", "LinkNotFound"),
        (URDF_2R.format(j2="revolute", axis="0 0 1"), "tool", "base", "NoPath"),
        (URDF_2R.format(j2="revolute", axis="0 0 1"), "other", "tool", "NoPath"),
        (URDF_2R.format(j2="floating", axis="0 0 1"), "base", "tool", "UnsupportedJoint"),
        (URDF_2R.format(j2="planar", axis="0 0 1"), "base", "tool", "UnsupportedJoint"),
    ],
)
def test_bad_urdf_raises_urdf_error(xml, base, tip, kind):
    with pytest.raises(ks.UrdfError) as info:
        ks.SerialChain.from_urdf_string(xml, base, tip)
    assert info.value.kind == kind
    assert isinstance(info.value, ks.KinestatError)


def test_urdf_zero_axis_is_degenerate_geometry():
    with pytest.raises(ks.DegenerateGeometryError):
        ks.SerialChain.from_urdf_string(URDF_2R.format(j2="revolute", axis="0 0 0"), "base", "tool")


def test_missing_urdf_file(tmp_path):
    with pytest.raises(ks.UrdfError) as info:
        ks.SerialChain.from_urdf(tmp_path / "missing.urdf", "base", "tool")
    assert "missing.urdf" in str(info.value)


# ---------------------------------------------------------------- pickling and repr


def test_chain_pickle_round_trip_is_exact(puma, puma_urdf):
    urdf = ks.SerialChain.from_urdf(puma_urdf, "base_link", "tool0")
    prismatic = ks.SerialChain.from_dh([0.1, 0.0], [0.2, 0.3], [0.4, 0.0], joint_types=["P", "R"], offset=[0.3, 0.1])
    for arm in (puma.arm, urdf, prismatic):
        back = pickle.loads(pickle.dumps(arm))
        assert back == arm
        assert back.joint_names == arm.joint_names and back.joint_types == arm.joint_types
        q = RNG.uniform(-1, 1, arm.dof)
        np.testing.assert_array_equal(back.jacobian(q), arm.jacobian(q))
        np.testing.assert_array_equal(back.fk(q), arm.fk(q))


def test_reprs(puma):
    assert repr(puma.arm) == (
        "SerialChain(dof=6, joints='RRRRRR', names=[\"joint1\", \"joint2\", \"joint3\", \"joint4\", \"joint5\", \"joint6\"])"
    )
    s = ks.screw_of_wrench([0, 0, 1, 0, 0, 0.5], point=[1, 0, 0])
    assert repr(s) == "Screw(direction=[0.0, 0.0, 1.0], point=[1.0, 0.0, 0.0], pitch=0.5, magnitude=1.0)"
    assert repr(ks.Screw.zero()) == "Screw.zero()"


def test_chain_state_version_is_checked(puma):
    fn, (state,) = puma.arm.__reduce__()
    with pytest.raises(ks.InvalidInputError):
        fn((99,) + tuple(state[1:]))


# ---------------------------------------------------------------- screws


def test_screw_of_wrench_finite():
    # A force along z through (1, 0, 0) plus a moment 0.5 about z: pitch 0.5.
    s = ks.screw_of_wrench([0, 0, 2.0, 0, -2.0, 1.0])  # about the origin: m = λ f + p × f
    assert s.kind == "finite"
    np.testing.assert_allclose(s.direction, [0, 0, 1])
    np.testing.assert_allclose(s.point, [1, 0, 0], atol=1e-15)
    assert s.pitch == pytest.approx(0.5) and s.magnitude == pytest.approx(2.0)


def test_degenerate_screws_are_values():
    couple = ks.screw_of_wrench([0, 0, 0, 0, 3.0, 0])
    assert couple.kind == "infinite_pitch" and couple.pitch == np.inf and couple.point is None
    np.testing.assert_array_equal(couple.direction, [0, 1, 0])
    assert couple.magnitude == 3.0
    slide = ks.screw_of_twist([1.0, 0, 0, 0, 0, 0])
    assert slide.kind == "infinite_pitch" and slide.magnitude == 1.0
    zero = ks.screw_of_twist(np.zeros(6))
    assert zero.kind == "zero" and zero.pitch is None and zero.direction is None and zero.magnitude == 0.0
    assert zero == ks.Screw.zero()
    np.testing.assert_array_equal(zero.to_wrench(), np.zeros(6))


def test_screw_errors():
    with pytest.raises(ks.NonFiniteError):
        ks.screw_of_wrench([np.nan, 0, 0, 0, 0, 0])
    with pytest.raises(ks.NonFiniteError):
        ks.screw_of_twist([0, 0, 0, 0, 0, 1.0], point=[np.inf, 0, 0])
    with pytest.raises(ks.DimensionError):
        ks.screw_of_wrench([1.0, 0, 0])
    with pytest.raises(ks.DegenerateGeometryError):
        ks.Screw([0, 0, 0], [0, 0, 0], 0.1, 1.0)
    with pytest.raises(ks.InvalidInputError):
        ks.Screw([0, 0, 1], [0, 0, 0], 0.1, -1.0)
    with pytest.raises(ks.NonFiniteError):
        ks.Screw([0, 0, 1], [0, 0, 0], np.nan, 1.0)
    with pytest.raises(ks.InvalidInputError):
        ks.Screw.infinite_pitch([0, 0, 1], 0.0)


def test_screw_pickle():
    for s in (
        ks.Screw([0, 1, 1], [1, 2, 3], -0.2, 4.0),
        ks.Screw.infinite_pitch([1, 0, 0], 2.0),
        ks.Screw.zero(),
    ):
        back = pickle.loads(pickle.dumps(s))
        assert back == s and back.kind == s.kind


# ---------------------------------------------------------------- shifts and adjoints


def rigid(rng) -> np.ndarray:
    w = rng.normal(size=3)
    K = ks.skew(w)
    th = np.linalg.norm(w)
    R = np.eye(3) + np.sin(th) / th * K + (1 - np.cos(th)) / th**2 * K @ K
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, rng.normal(size=3)
    return T


def test_shifts_preserve_the_pairing():
    for _ in range(20):
        t, w = RNG.normal(size=6), RNG.normal(size=6)
        p, q = RNG.normal(size=3), RNG.normal(size=3)
        tq, wq = ks.twist_at(t, p, q), ks.wrench_at(w, p, q)
        assert ks.reciprocal_product(tq, wq) == pytest.approx(ks.reciprocal_product(t, w), rel=1e-12, abs=1e-12)
        np.testing.assert_allclose(ks.twist_shift(q - p) @ t, tq, atol=1e-13)
        np.testing.assert_allclose(ks.wrench_shift(q - p) @ w, wq, atol=1e-13)


def test_compliance_and_stiffness_shifts_round_trip():
    A = RNG.normal(size=(6, 6))
    C = A @ A.T
    p, q = RNG.normal(size=3), RNG.normal(size=3)
    np.testing.assert_allclose(ks.compliance_at(ks.compliance_at(C, p, q), q, p), C, atol=1e-12)
    K = np.linalg.inv(C)
    np.testing.assert_allclose(
        ks.stiffness_at(K, p, q), np.linalg.inv(ks.compliance_at(C, p, q)), rtol=1e-8, atol=1e-8 * np.abs(K).max()
    )


def test_adjoint_composes_and_dual_is_inverse_transpose():
    T1, T2 = rigid(RNG), rigid(RNG)
    np.testing.assert_allclose(ks.adjoint(T1 @ T2), ks.adjoint(T1) @ ks.adjoint(T2), atol=1e-12)
    np.testing.assert_allclose(ks.adjoint_dual(T1), np.linalg.inv(ks.adjoint(T1)).T, atol=1e-12)


def test_skew():
    v, x = RNG.normal(size=3), RNG.normal(size=3)
    np.testing.assert_allclose(ks.skew(v) @ x, np.cross(v, x), atol=1e-15)
