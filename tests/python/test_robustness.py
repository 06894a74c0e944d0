"""Reliability of the Python API: hypothesis fuzzing with NaN/inf/huge/tiny values, wrong shapes and
dtypes, non-contiguous and Fortran-ordered arrays.

Every call must return a correct, finite result or raise a :class:`kinestat.KinestatError` subclass (or the
documented ``ValueError`` / ``TypeError``) — never a ``PanicException``, a crash, or a NaN in a result.
Also: the accuracy of the synthesis near the PUMA wrist singularity against an extended-precision reference
(mpmath), and the ``max_cond`` refusal (docs/errors.md, "Numerical limits").
"""

from __future__ import annotations

import math
from typing import Any, Callable

import numpy as np
import pytest

import kinestat as ks

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, assume, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

SETTINGS = settings(
    max_examples=150,
    deadline=None,
    derandomize=True,  # seeded: the same inputs on every CI run
    suppress_health_check=[HealthCheck.too_slow],
)

SPECIAL = [
    0.0,
    -0.0,
    1.0,
    -1.0,
    math.nan,
    math.inf,
    -math.inf,
    1.7976931348623157e308,
    -1.7976931348623157e308,
    2.2250738585072014e-308,
    5e-324,
    1e-300,
    1e300,
    1e154,
    1e-154,
]

hostile = st.one_of(
    st.sampled_from(SPECIAL),
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=-10.0, max_value=10.0),
)
moderate = st.floats(min_value=-3.0, max_value=3.0, allow_nan=False)


def vec(n: int, elements: Any = hostile) -> Any:
    return st.lists(elements, min_size=n, max_size=n).map(lambda xs: np.array(xs, dtype=np.float64))


# Wrong shapes, dtypes and layouts for an argument that should be a float64 array of `shape`.
def bad_arrays(shape: tuple) -> Any:
    n = int(np.prod(shape))
    return st.sampled_from(
        [
            np.zeros(max(n - 1, 0)),
            np.zeros(n + 1),
            np.zeros((1,) + shape),
            np.zeros(shape + (1,)),
            np.zeros((0,)),
            np.zeros(shape, dtype=np.int64),
            np.zeros(shape, dtype=np.float32),
            np.zeros(shape, dtype=np.complex128),
            np.zeros(shape, dtype=bool),
            np.array(["a"] * n).reshape(shape),
            np.array([object()] * n, dtype=object).reshape(shape),
            "not an array",
            None,
            [[1.0, 2.0], [3.0]],
            {"a": 1},
        ]
    )


def _finite(x: Any) -> bool:
    """Whether every float in a result is finite (arrays, scalars, containers, result objects)."""
    if x is None or isinstance(x, (bool, str, int)):
        return True
    if isinstance(x, float):
        return math.isfinite(x)
    if isinstance(x, np.ndarray):
        return x.dtype.kind not in "fc" or bool(np.all(np.isfinite(x)))
    if isinstance(x, np.generic):
        return bool(np.isfinite(x)) if np.issubdtype(type(x), np.number) else True
    if isinstance(x, dict):
        return all(_finite(v) for v in x.values())
    if isinstance(x, (list, tuple)):
        return all(_finite(v) for v in x)
    if hasattr(x, "__dataclass_fields__"):
        return all(_finite(getattr(x, k)) for k in x.__dataclass_fields__)
    return True


# Values that are legitimately infinite in a result: an infinite pitch, a rank-deficient condition number.
_INFINITE_OK = {"pitch", "jacobian_cond", "cond"}


def _finite_result(x: Any) -> bool:
    if isinstance(x, dict):
        return all(k in _INFINITE_OK or _finite_result(v) for k, v in x.items())
    if hasattr(x, "__dataclass_fields__"):
        return all(k in _INFINITE_OK or _finite_result(getattr(x, k)) for k in x.__dataclass_fields__)
    return _finite(x)


def call(fn: Callable[..., Any], *args: Any, **kwargs: Any) -> Any:
    """Run `fn`: a finite result, or an allowed exception (returned). Fails on a panic or a non-finite result."""
    try:
        out = fn(*args, **kwargs)
    except (ks.KinestatError, ValueError, TypeError) as e:
        assert not isinstance(e, ks.InternalError), f"internal error (a caught Rust panic): {e!r}"
        return e
    except BaseException as e:  # noqa: BLE001 - a PanicException derives from BaseException
        pytest.fail(f"{fn.__name__} raised {type(e).__module__}.{type(e).__name__}: {e}")
    assert _finite_result(out), f"{fn.__name__} returned a non-finite result: {out!r}"
    return out


def screw_is_finite(s: Any) -> bool:
    if isinstance(s, BaseException):
        return True
    parts = [s.magnitude] + [p for p in (s.direction, s.point) if p is not None]
    pitch = s.pitch
    kind_ok = pitch is None or math.isfinite(pitch) or (pitch == math.inf and s.kind != "finite")
    return kind_ok and _finite(parts)


# --------------------------------------------------------------------------------------------- screws


@SETTINGS
@given(w=vec(6), p=vec(3))
def test_screw_decompositions_hostile_values(w, p):
    for fn in (ks.screw_of_wrench, ks.screw_of_twist):
        s = call(fn, w, p)
        if isinstance(s, BaseException):
            assert isinstance(s, ks.NonFiniteError), repr(s)
        else:
            assert np.all(np.isfinite(w)) and np.all(np.isfinite(p))
            assert screw_is_finite(s), (w, p, s)


@SETTINGS
@given(w=vec(6, moderate), p=vec(3, moderate))
def test_screw_round_trip_from_any_layout(w, p):
    # Non-contiguous and Fortran-ordered inputs give the same answer as C-contiguous ones.
    strided = np.empty(12)
    strided[::2] = w
    view = strided[::2]
    assert not view.flags["C_CONTIGUOUS"]
    a = call(ks.screw_of_wrench, w, p)
    b = call(ks.screw_of_wrench, view, np.asfortranarray(p))
    assert a == b
    back = a.to_wrench(p)
    assert np.allclose(back, w, atol=1e-9 * (1 + np.abs(w).max() + np.abs(p).max() * np.abs(w).max()))


@SETTINGS
@given(bad=bad_arrays((6,)))
def test_screw_wrong_shapes_and_dtypes(bad):
    e = call(ks.screw_of_wrench, bad)
    assert isinstance(e, (ks.KinestatError, ValueError, TypeError)), e


@SETTINGS
@given(m=st.lists(hostile, min_size=36, max_size=36), p=vec(3), q=vec(3), fortran=st.booleans())
def test_shifts_and_adjoints_hostile(m, p, q, fortran):
    mat = np.array(m).reshape(6, 6)
    if fortran:
        mat = np.asfortranarray(mat)
    for fn in (ks.compliance_at, ks.stiffness_at):
        out = call(fn, mat, p, q)
        if not isinstance(out, BaseException):
            assert out.shape == (6, 6)
    for fn in (ks.twist_at, ks.wrench_at):
        call(fn, np.array(m[:6]), p, q)
    for fn in (ks.skew, ks.twist_shift, ks.wrench_shift):
        call(fn, p)
    call(ks.reciprocal_product, np.array(m[:6]), np.array(m[6:12]))


def test_shift_layouts_agree():
    rng = np.random.default_rng(9)
    c = rng.normal(size=(6, 6))
    p, q = rng.normal(size=3), rng.normal(size=3)
    ref = ks.compliance_at(c, p, q)
    assert np.array_equal(ks.compliance_at(np.asfortranarray(c), p, q), ref)
    assert np.array_equal(ks.compliance_at(np.ascontiguousarray(c.T).T, p, q), ref)
    big = np.zeros((12, 12))
    big[::2, ::2] = c
    assert np.array_equal(ks.compliance_at(big[::2, ::2], p, q), ref)


@pytest.mark.parametrize("fn", [ks.compliance_at, ks.stiffness_at])
@pytest.mark.parametrize(
    "bad", [np.zeros((5, 6)), np.zeros(36), np.zeros((6, 6), dtype=np.int32), np.zeros((6, 6, 1)), "x"]
)
def test_matrix_wrong_shape_or_dtype(fn, bad):
    e = call(fn, bad, np.zeros(3), np.zeros(3))
    assert isinstance(e, (ks.DimensionError, ks.InvalidInputError, TypeError)), repr(e)


# --------------------------------------------------------------------------------------------- chains


@SETTINGS
@given(
    n=st.integers(1, 7),
    data=st.data(),
)
def test_dh_chain_fk_jacobian_hostile(n, data):
    d, a, alpha = (data.draw(vec(n)) for _ in range(3))
    arm = call(ks.SerialChain.from_dh, d, a, alpha)
    if isinstance(arm, BaseException):
        assert isinstance(arm, (ks.NonFiniteError, ks.DimensionError, ks.InvalidInputError)), repr(arm)
        return
    q = data.draw(vec(n))
    for fn in (arm.fk, arm.joint_frames, arm.jacobian, arm.body_jacobian):
        call(fn, q)
    call(arm.jacobian, q, data.draw(vec(3)))
    call(arm.fk, data.draw(bad_arrays((n,))))


def test_fk_overflow_is_a_typed_error():
    arm = ks.SerialChain.from_dh([1e308, 1e308], [0.0, 0.0], [0.0, 0.0])
    with pytest.raises(ks.NonFiniteError):
        arm.fk([0.0, 0.0])
    with pytest.raises(ks.NonFiniteError):
        arm.jacobian([0.0, 0.0])


URDF_HEAD = '<robot name="r"><link name="a"/><link name="b"/><link name="c"/>'


def _joint(name: str, kind: str, parent: str, child: str, extra: str = "") -> str:
    return (
        f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>{extra}'
        '<limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
    )


@pytest.mark.parametrize(
    "xml, cls",
    [
        ("<robot", ks.UrdfError),
        ("", ks.UrdfError),
        (URDF_HEAD + _joint("j", "revolute", "a", "b", '<origin xyz="nan 0 0"/>') + "</robot>", ks.NonFiniteError),
        (URDF_HEAD + _joint("j", "revolute", "a", "b", '<origin rpy="0 inf 0"/>') + "</robot>", ks.NonFiniteError),
        (URDF_HEAD + _joint("j", "revolute", "a", "b", '<origin xyz="1e400 0 0"/>') + "</robot>", ks.NonFiniteError),
        (URDF_HEAD + _joint("j", "revolute", "a", "b", '<axis xyz="0 0 0"/>') + "</robot>", ks.DegenerateGeometryError),
        (URDF_HEAD + _joint("j", "floating", "a", "b") + "</robot>", ks.UrdfError),
        (URDF_HEAD + _joint("j1", "revolute", "b", "c") + _joint("j2", "revolute", "c", "b") + "</robot>", ks.UrdfError),
        (URDF_HEAD + _joint("j", "revolute", "b", "b") + "</robot>", ks.UrdfError),
        (URDF_HEAD + _joint("j", "revolute", "a", "zz") + "</robot>", ks.UrdfError),
    ],
)
def test_urdf_invalid_input_classes(xml, cls):
    with pytest.raises(cls):
        ks.SerialChain.from_urdf_string(xml, "a", "b")


@SETTINGS
@given(text=st.text(max_size=300), base=st.sampled_from(["a", "b", "base", ""]), tip=st.sampled_from(["b", "c"]))
def test_urdf_arbitrary_text(text, base, tip):
    call(ks.SerialChain.from_urdf_string, text, base, tip)


@SETTINGS
@given(xyz=st.lists(hostile, min_size=3, max_size=3), kind=st.sampled_from(["revolute", "prismatic", "fixed", "planar", "x"]))
def test_urdf_hostile_attributes(xyz, kind):
    attr = " ".join(repr(v) for v in xyz)
    xml = URDF_HEAD + _joint("j", kind, "a", "b", f'<origin xyz="{attr}"/><axis xyz="{attr}"/>') + "</robot>"
    arm = call(ks.SerialChain.from_urdf_string, xml, "a", "b")
    if not isinstance(arm, BaseException):
        call(arm.fk, np.zeros(arm.dof))


# --------------------------------------------------------------------------------------------- synthesis


PUMA = ks.examples.puma_verotti2016()


@SETTINGS
@given(
    q=vec(6),
    kp=vec(6),
    cd=hostile,
    cr=hostile,
    kind=st.sampled_from(list(ks.KINDS) + ["bogus"]),
    arrangement=st.sampled_from(list(ks.ARRANGEMENTS) + ["sideways"]),
    wrench=st.one_of(st.none(), vec(6)),
)
def test_synthesis_hostile_inputs(q, kp, cd, cr, kind, arrangement, wrench):
    call(ks.synthesize, PUMA.arm, q, kp, cd, cr, kind, arrangement, wrench)


@SETTINGS
@given(dq=vec(6, st.floats(-0.3, 0.3)), scale=st.floats(0.2, 5.0), data=st.data())
def test_synthesis_near_the_paper_posture(dq, scale, data):
    kind = data.draw(st.sampled_from(list(ks.KINDS)))
    arrangement = data.draw(st.sampled_from(list(ks.ARRANGEMENTS)))
    if kind == "screw-b":
        # Screw-B needs the task wrench's axis through the tool point P (the wrench is referred to P): m = λ f,
        # with a force and a pitch away from the documented refusals (zero force, zero pitch).
        f = np.array(data.draw(vec(3, st.floats(-2.0, 2.0))))
        assume(np.linalg.norm(f) > 0.1)
        lam = data.draw(st.floats(0.01, 0.5)) * data.draw(st.sampled_from([-1.0, 1.0]))
        wrench = np.r_[f, lam * f]
    else:
        wrench = data.draw(vec(6, st.floats(-2.0, 2.0))) if kind != "local" else None
    res = call(ks.synthesize, PUMA.arm, PUMA.q + dq, PUMA.kp * scale, PUMA.cd, PUMA.cr, kind, arrangement, wrench)
    if kind == "screw-b" and arrangement == "parallel":
        # Parallel screw-B near the paper's posture has no reason to be refused: the draw reaches the numerics.
        assert not isinstance(res, BaseException), res
    if not isinstance(res, BaseException):
        assert res.report["target_residual"] < 1e-6, res.report["target_residual"]


@pytest.mark.parametrize(
    "mutate, cls",
    [
        (lambda a: dict(a, q=a["q"][:5]), ks.DimensionError),
        (lambda a: dict(a, kp=a["kp"][:5]), ks.DimensionError),
        (lambda a: dict(a, q=np.r_[a["q"][:5], np.nan]), ks.NonFiniteError),
        (lambda a: dict(a, kp=np.r_[a["kp"][:5], -1.0]), ks.InvalidInputError),
        (lambda a: dict(a, kp=np.r_[a["kp"][:5], 0.0]), ks.InvalidInputError),
        (lambda a: dict(a, cd=0.0), ks.InvalidInputError),
        (lambda a: dict(a, cr=math.inf), ks.NonFiniteError),
        (lambda a: dict(a, cd=5e-324), ks.NonFiniteError),
        (lambda a: dict(a, q=np.zeros(6)), ks.SingularPostureError),
        (lambda a: dict(a, kind="screw-a"), ks.InvalidInputError),
        (lambda a: dict(a, kind="screw-a", wrench=np.zeros(6)), ks.DegenerateGeometryError),
        (lambda a: dict(a, kind="screw-a", wrench=[0, 0, 0, 0, 0, 1.0]), ks.DegenerateGeometryError),
        (lambda a: dict(a, kind="screw-a", wrench=[0, 0, 1.0, 0, 0, 0]), ks.DegenerateGeometryError),
        (lambda a: dict(a, kind="nope"), (ks.InvalidInputError, ValueError)),
        (lambda a: dict(a, q="abc"), (ks.InvalidInputError, TypeError, ValueError)),
        (lambda a: dict(a, q=np.zeros(6, dtype=np.int64)), (ks.InvalidInputError, TypeError)),
    ],
)
def test_synthesis_invalid_input_classes(mutate, cls):
    args = dict(arm=PUMA.arm, q=PUMA.q, kp=PUMA.kp, cd=PUMA.cd, cr=PUMA.cr)
    args = mutate(args)
    with pytest.raises(cls):
        ks.synthesize(**args)


def test_synthesis_accepts_any_layout():
    ref = ks.synthesize(PUMA.arm, PUMA.q, PUMA.kp, PUMA.cd, PUMA.cr)
    q2 = np.empty(12)
    q2[::2] = PUMA.q
    res = ks.synthesize(PUMA.arm, q2[::2], np.asfortranarray(PUMA.kp), PUMA.cd, PUMA.cr)
    assert np.array_equal(res.kc, ref.kc)
    full = np.diag(PUMA.kp)
    res_full = ks.synthesize(PUMA.arm, PUMA.q, np.asfortranarray(full), PUMA.cd, PUMA.cr)
    assert np.allclose(res_full.kc, ref.kc, rtol=1e-12, atol=1e-9)


@SETTINGS
@given(m=st.lists(hostile, min_size=36, max_size=36), w=vec(6), p=st.one_of(st.none(), vec(3)))
def test_classify_hostile(m, w, p):
    call(ks.classify, np.array(m).reshape(6, 6), w, p)


@SETTINGS
@given(Q=st.lists(vec(6), min_size=1, max_size=4))
def test_synthesize_batch_hostile_postures(Q):
    Q = np.array(Q)
    out = call(ks.synthesize_batch, PUMA.arm, Q, PUMA.kp, PUMA.cd, PUMA.cr, on_error="raise")
    if isinstance(out, BaseException):
        return
    assert len(out) == len(Q)


# --------------------------------------------------------------------------------------------- impedance


@SETTINGS
@given(axis=vec(3), gamma=vec(3), lam=vec(3), p=vec(3), m=st.lists(hostile, min_size=36, max_size=36))
def test_impedance_hostile(axis, gamma, lam, p, m):
    imp = ks.impedance
    R = call(imp.se3_exp, np.r_[np.zeros(3), axis])
    if isinstance(R, BaseException):
        R = np.eye(4)
    c = call(imp.SpatialCompliance, R[:3, :3], gamma, lam)
    if not isinstance(c, BaseException):
        H_r = np.eye(4)
        H_r[:3, 3] = p
        for fn in (c.potential, c.body_wrench, c.wrench, c.body_stiffness, c.stiffness):
            call(fn, H_r, np.eye(4))
    K = np.array(m).reshape(6, 6)
    call(imp.centre_of_compliance, K / 2 + K.T / 2)  # halve first: no numpy overflow warning


# --------------------------------------------------------------------------------------------- numerics


def _mp_puma_jacobian(mp: Any, q: np.ndarray) -> Any:
    """The PUMA Jacobian at the origin of frame 6, base axes, linear-first, in mpmath precision."""
    d = [0, 0, mp.mpf("0.15"), mp.mpf("0.4318"), 0, 0]
    a = [0, mp.mpf("0.4318"), mp.mpf("0.0203"), 0, 0, mp.mpf("0.2")]
    alpha = [mp.pi / 2, 0, -mp.pi / 2, mp.pi / 2, -mp.pi / 2, 0]
    T = mp.eye(4)
    frames = [T]
    for i in range(6):
        th = mp.mpf(float(q[i]))
        ct, st_, ca, sa = mp.cos(th), mp.sin(th), mp.cos(alpha[i]), mp.sin(alpha[i])
        A = mp.matrix(
            [
                [ct, -st_ * ca, st_ * sa, a[i] * ct],
                [st_, ct * ca, -ct * sa, a[i] * st_],
                [0, sa, ca, d[i]],
                [0, 0, 0, 1],
            ]
        )
        T = T * A
        frames.append(T)
    p = mp.matrix([T[0, 3], T[1, 3], T[2, 3]])
    J = mp.matrix(6, 6)
    for i in range(6):
        F = frames[i]
        z = mp.matrix([F[0, 2], F[1, 2], F[2, 2]])
        o = mp.matrix([F[0, 3], F[1, 3], F[2, 3]])
        r = p - o
        lin = mp.matrix([z[1] * r[2] - z[2] * r[1], z[2] * r[0] - z[0] * r[2], z[0] * r[1] - z[1] * r[0]])
        for k in range(3):
            J[k, i] = lin[k]
            J[3 + k, i] = z[k]
    return J


def _rel(mp: Any, approx: np.ndarray, ref: Any) -> float:
    num = mp.mpf(0)
    den = mp.mpf(0)
    for i in range(ref.rows):
        for j in range(ref.cols):
            num += (mp.mpf(float(approx[i, j])) - ref[i, j]) ** 2
            den += ref[i, j] ** 2
    return float(mp.sqrt(num / den))


def test_near_singular_accuracy_and_refusal(capsys):
    """Relative error of K_p, K_c and k_c against a 50-digit reference as the PUMA approaches the wrist
    singularity q5 → 0; the default max_cond = 1e4 refuses the postures where the error exceeds 1e-6."""
    mp = pytest.importorskip("mpmath").mp
    mp.dps = 50
    kp_mp = [mp.mpf(float(k)) for k in PUMA.kp]
    K_target = mp.diag([1 / mp.mpf(PUMA.cd)] * 3 + [1 / mp.mpf(PUMA.cr)] * 3)
    rows = []
    for q5_deg in [44.0, 5.0, 0.5, 5e-2, 5e-3, 5e-4, 5e-5, 5e-6, 5e-7]:
        q = PUMA.q.copy()
        q[4] = math.radians(q5_deg)
        J = _mp_puma_jacobian(mp, q)
        Cp = J * mp.diag([1 / k for k in kp_mp]) * J.T
        Kp = mp.inverse(Cp)
        Kc = K_target - Kp
        kc = J.T * Kc * J
        s = mp.svd_r(J, compute_uv=False)
        cond = float(max(s) / min(s))
        # max_cond=1e300: measure past the default refusal. cond(J) is computed from the Gram matrix J Jᵀ, whose
        # eigenvalue ratio saturates at 1/eps: beyond cond(J) ≈ 1/sqrt(eps) ≈ 6.7e7 it reports inf (refused).
        res = call(ks.synthesize, PUMA.arm, q, PUMA.kp, PUMA.cd, PUMA.cr, max_cond=1e300)
        if isinstance(res, BaseException):
            assert isinstance(res, ks.SingularPostureError) and cond > 1e7, (cond, res)
            rows.append((q5_deg, cond, math.inf, math.nan, math.nan, math.nan))
        else:
            errs = (_rel(mp, res.Kp, Kp), _rel(mp, res.Kc, Kc), _rel(mp, res.kc, kc))
            rows.append((q5_deg, cond, res.report["jacobian_cond"]) + errs)
            # The error grows like eps * cond(J)^2 (C_p = J k^-1 J^T squares the conditioning).
            assert errs[0] <= 1e2 * 2.2e-16 * cond**2 + 1e-14, (q5_deg, cond, errs)
            # ks's own cond(J) (from the eigenvalues of J Jᵀ) agrees with the reference to eps * cond^2; beyond
            # cond(J) ≈ 1/sqrt(eps) the Gram matrix saturates and it is inf, although the six-joint kernels (one LU
            # of J, error eps * cond) still synthesise within the bound above.
            if cond < 6.7e7:
                assert abs(res.report["jacobian_cond"] / cond - 1) <= 1e2 * 2.2e-16 * cond**2 + 1e-12
            else:
                assert res.report["jacobian_cond"] == math.inf
        default = call(ks.synthesize, PUMA.arm, q, PUMA.kp, PUMA.cd, PUMA.cr)
        if cond <= 1e4 * 0.99:
            assert not isinstance(default, BaseException), (cond, default)
            assert max(rows[-1][3:]) < 1e-6, (cond, rows[-1])
        elif cond >= 1e4 * 1.01:
            assert isinstance(default, ks.SingularPostureError), (cond, default)
            assert default.cond > 1e4
    with capsys.disabled():
        print("\n  q5 [deg]   cond(J) ref   cond(J) ks    rel.err K_p  rel.err K_c  rel.err k_c")
        for r in rows:
            print("  %-9.1e  %-12.3e  %-12.3e  %-11.2e  %-11.2e  %-11.2e" % r)


# --------------------------------------------------------------------------------------------- hybrid (3-RPR)


@SETTINGS
@given(l=vec(3), pose=vec(3), previous=vec(3))
def test_wrist_hostile(l, pose, previous):
    hy = ks.hybrid
    w = hy.Wrist3RPR.example()
    modes = call(w.forward_kinematics, l)
    if not isinstance(modes, BaseException):
        for m in modes:
            back = w.inverse_kinematics(m)["lengths"] if isinstance(m, np.ndarray) else None
            if back is not None:
                assert np.allclose(back, l, rtol=1e-6, atol=1e-9), (l, m, back)
    call(w.forward_kinematics_near, l, previous)
    call(w.measured_wrench, l, previous)
    for fn in (w.wrench, w.rigidity, w.leg_lines, w.inverse_kinematics):
        call(fn, pose)
    # singularity() is documented +inf for a singular j or a degenerate leg: never NaN, never a panic.
    try:
        c = w.singularity(pose)
        assert not math.isnan(c), (pose, c)
    except (ks.KinestatError, ValueError, TypeError):
        pass


@SETTINGS
@given(b=vec(6), c=vec(6), k=vec(3), l0=vec(3))
def test_wrist_construction_hostile(b, c, k, l0):
    call(ks.hybrid.Wrist3RPR, b.reshape(3, 2), c.reshape(3, 2), k, l0)


@SETTINGS
@given(K=st.lists(hostile, min_size=9, max_size=9), dw=vec(3), dd=vec(3), at=vec(2), angle=hostile,
       kind=st.sampled_from(["frictionless_point", "point_with_friction", "frictionless_planar"]),
       project=st.booleans())
def test_hybrid_step_hostile(K, dw, dd, at, angle, kind, project):
    hy = ks.hybrid
    contact = call(getattr(hy.ContactModel, kind), at, angle)
    if isinstance(contact, BaseException):
        contact = hy.ContactModel.anchored()
    K = np.array(K).reshape(3, 3)
    call(hy.hybrid_step, K, contact, dw, dd, project=project)
    call(hy.decompose, K, contact, dd)


@SETTINGS
@given(base=vec(2), lengths=vec(3), psi=vec(3), d=vec(3), pose=vec(3))
def test_arm3r_hostile(base, lengths, psi, d, pose):
    arm = call(ks.hybrid.Arm3R, base, lengths)
    if isinstance(arm, BaseException):
        return
    call(arm.wrist_base_pose, psi)
    call(arm.jacobian, psi)
    call(arm.joint_increments, psi, d)
    for elbow in ("up", "down"):
        call(arm.inverse_kinematics, pose, elbow)


def test_fast_paths_stay_accurate_up_to_cond_1e6():
    """The fast single call and the fast batch (packs of postures, fused multiply-adds where the CPU
    has them) against a 50-digit reference from the exact posture, approaching the wrist singularity: K_p and
    K_c = K_t − K_p lose ε·cond(J) (one LU of J), J and k_c = Jᵀ K_t J − k_p stay at rounding level."""
    mp = pytest.importorskip("mpmath").mp
    mp.dps = 50
    kp_mp = [mp.mpf(float(k)) for k in PUMA.kp]
    K_target = mp.diag([1 / mp.mpf(PUMA.cd)] * 3 + [1 / mp.mpf(PUMA.cr)] * 3)
    fast = ks.FastSynthesizer(PUMA.arm, PUMA.kp, PUMA.cd, PUMA.cr, max_cond=1e12)
    eps = 2.2e-16
    for q5_deg in [44.0, 5.0, 0.5, 5e-2, 5e-3, 5e-4, 5e-5]:
        q = PUMA.q.copy()
        q[4] = math.radians(q5_deg)
        J = _mp_puma_jacobian(mp, q)
        X = J**-1
        Kp = X.T * mp.diag(kp_mp) * X
        refs = {"J": J, "Kp": Kp, "Kc": K_target - Kp, "kc": J.T * (K_target - Kp) * J}
        s = mp.svd_r(J, compute_uv=False)
        cond = float(max(s) / min(s))
        one = fast.synthesize(q)
        # Five copies: one full pack of four plus a partial one.
        batch = fast.synthesize_batch(np.stack([q] * 5), outputs=("J", "Kp", "Kc", "kc"))
        assert batch.ok.all()
        for name, ref in refs.items():
            bound = 4 * eps * cond + 1e-15 if name in ("Kp", "Kc") else 8 * eps
            for label, value in (("single", one[name]), ("batch", getattr(batch, name)[4])):
                err = _rel(mp, value, ref)
                assert err <= bound, (label, name, q5_deg, cond, err, bound)
