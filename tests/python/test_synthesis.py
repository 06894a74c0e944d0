"""isocomp bindings: ks.synthesize, ks.synthesize_batch, ks.classify — golden values, kinds, errors, batch."""

from __future__ import annotations

import pickle
import threading
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import kinestat as ks
from conftest import assert_rounds_to

RNG = np.random.default_rng(98)
LOCAL_C = np.diag([2.0e-3] * 3 + [1.7e-3] * 3)


# ---------------------------------------------------------------- golden values (Verotti et al. 2016 §11)


def test_puma_golden_values(puma, golden):
    res = ks.synthesize(puma.arm, puma.q, puma.kp, puma.cd, puma.cr, kind="local", arrangement="parallel")
    assert_rounds_to(res.J, golden["eq86_J"]["matrix"], golden["eq86_J"]["decimals"])
    assert_rounds_to(res.Kp, golden["eq87_Kp"]["matrix"], golden["eq87_Kp"]["decimals"])
    assert_rounds_to(res.Kc, golden["eq88_Kc"]["matrix"], golden["eq88_Kc"]["decimals"])
    assert_rounds_to(res.kc, golden["eq89_kc"]["matrix"], golden["eq89_kc"]["decimals"])
    m = golden["min_eigenvalue_kp_plus_kc"]
    assert_rounds_to(res.report["min_joint_eigenvalue"], m["value"], m["decimals"])
    assert_rounds_to(np.linalg.eigvalsh(0.5 * (res.total + res.total.T))[0], m["value"], m["decimals"])


def test_puma_example_matches_the_golden_inputs(puma, golden):
    dh = golden["dh"]
    arm = ks.SerialChain.from_dh(dh["d"], dh["a"], np.radians(dh["alpha_deg"]))
    assert arm == puma.arm
    np.testing.assert_array_equal(puma.kp, golden["kp"])
    np.testing.assert_allclose(puma.q, np.radians(golden["q_deg"]), rtol=0, atol=0)
    assert (puma.cd, puma.cr) == (golden["c_d"], golden["c_r"])


def test_puma_result_is_consistent(puma):
    res = ks.synthesize(puma.arm, puma.q, puma.kp, puma.cd, puma.cr)
    n = puma.arm.dof
    for name in ("Cp", "Kp", "Kc", "K", "C", "K_target", "C_target"):
        assert getattr(res, name).shape == (6, 6)
    for name in ("kp", "kc", "total"):
        assert getattr(res, name).shape == (n, n)
    np.testing.assert_allclose(res.Kp @ res.Cp, np.eye(6), atol=1e-9)
    np.testing.assert_allclose(res.Cp, res.J @ np.diag(1 / puma.kp) @ res.J.T, rtol=1e-12, atol=1e-18)
    np.testing.assert_allclose(res.kc, res.J.T @ res.Kc @ res.J, rtol=1e-10, atol=1e-8)
    np.testing.assert_allclose(res.C, LOCAL_C, rtol=0, atol=1e-12)
    np.testing.assert_allclose(res.point, puma.arm.fk(puma.q)[:3, 3], atol=1e-15)
    r = res.report
    assert r["kind"] == "local" and r["arrangement"] == "parallel" and r["dof"] == 6
    assert r["all_checks_hold"] and r["stable"] and not r["non_conservative"]
    assert [c["label"] for c in r["checks"]] == ["f_x", "f_y", "f_z", "m_x", "m_y", "m_z"]
    assert r["target_residual"] < 1e-10


def test_kp_as_a_full_matrix_equals_the_diagonal(puma):
    a = ks.synthesize(puma.arm, puma.q, puma.kp, puma.cd, puma.cr)
    b = ks.synthesize(puma.arm, puma.q, np.diag(puma.kp), puma.cd, puma.cr)
    np.testing.assert_allclose(a.Kc, b.Kc, rtol=1e-12, atol=1e-9)


def test_serial_arrangement_reaches_the_target(puma):
    res = ks.synthesize(puma.arm, puma.q, puma.kp, puma.cd, puma.cr, arrangement="serial")
    assert res.report["arrangement"] == "serial"
    np.testing.assert_allclose(res.C, LOCAL_C, atol=1e-12)
    np.testing.assert_allclose(res.Cc, LOCAL_C - res.Cp, atol=1e-15)
    assert res.cc is not None and res.report["all_checks_hold"]


@pytest.mark.parametrize("arrangement", ["parallel", "serial"])
def test_screw_kinds_reach_their_targets(puma, arrangement):
    P = puma.arm.fk(puma.q)[:3, 3]
    f = np.array([0.3, -0.5, 0.8])
    p = np.cross(f, [0.0, 0.0, 1.0]) * 0.02  # wrench axis off P, ⊥ f
    m = 0.04 * f + np.cross(p, f)  # pitch 0.04 m, axis through P + p
    w = np.concatenate([f, m])
    r = np.cross(f, [1.0, 0.0, 0.0]) * 0.01  # twist-axis offset ⊥ f
    for kind, extra in (("screw", dict(twist_axis_offset=r)), ("screw-a", {})):
        res = ks.synthesize(puma.arm, puma.q, puma.kp, puma.cd, puma.cr, kind, arrangement, w, **extra)
        np.testing.assert_allclose(res.C, res.C_target, rtol=1e-9, atol=1e-12)
        rep = res.report
        assert rep["all_checks_hold"], rep["checks"]
        assert rep["non_conservative"]  # the screw targets are not symmetric: the report must say so
        assert rep["kc_cartesian"]["relative_skew"] > 1e-6
        assert rep["wrench_pitch"] == pytest.approx(0.04, rel=1e-12)
        assert rep["twist_pitch"] == pytest.approx(puma.cd / (puma.cr * 0.04), rel=1e-12)
        v = ks.classify(res.C, w, point=P, wrench_point=P)
        assert v.holds(kind)
    # The same wrench given about the base origin is the same physical wrench.
    w_origin = ks.wrench_at(w, P, np.zeros(3))
    a = ks.synthesize(puma.arm, puma.q, puma.kp, puma.cd, puma.cr, "screw-a", arrangement, w)
    b = ks.synthesize(
        puma.arm, puma.q, puma.kp, puma.cd, puma.cr, "screw-a", arrangement, w_origin, wrench_point=np.zeros(3)
    )
    np.testing.assert_allclose(a.Kc, b.Kc, rtol=1e-9, atol=1e-6)


def test_screw_b_needs_the_axis_through_p(puma):
    w = np.array([0.0, 0.0, 1.0, 0.0, 0.0, 0.05])  # axis through P (moment along f)
    res = ks.synthesize(puma.arm, puma.q, puma.kp, puma.cd, puma.cr, "screw-b", "parallel", w)
    np.testing.assert_allclose(res.C, LOCAL_C, atol=1e-12)
    off = np.array([0.0, 0.0, 1.0, 0.1, 0.0, 0.05])  # the moment has a part ⊥ f: axis off P
    with pytest.raises(ks.DegenerateGeometryError) as info:
        ks.synthesize(puma.arm, puma.q, puma.kp, puma.cd, puma.cr, "screw-b", "parallel", off)
    assert info.value.kind == "AxisNotThroughPoint" and info.value.distance > 0.05


def test_repeated_and_changed_requests_give_fresh_results(puma):
    """ks.synthesize reuses the validated synthesizer of a repeated request: every change of any argument (and
    another arm object) must still give exactly what a synthesizer built for that request gives."""
    other_arm = ks.examples.puma_verotti2016().arm
    kp2 = np.asarray(puma.kp, dtype=float) * 1.5
    f = np.array([0.3, -0.5, 0.8])
    w = np.concatenate([f, 0.04 * f])
    requests = [
        dict(),
        dict(kp=kp2),
        dict(),
        dict(cd=puma.cd * 2),
        dict(kind="screw-a", wrench=w),
        dict(kind="screw-a", wrench=w * 2),
        dict(arrangement="serial"),
        dict(tool_point=[0.0, 0.0, 0.05]),
        dict(arm=other_arm, tool_point=[0.0, 0.0, 0.05]),
        dict(max_cond=5e3),
        dict(),
    ]
    q = np.asarray(puma.q, dtype=float)
    for change in requests:
        args = dict(arm=puma.arm, kp=puma.kp, cd=puma.cd, cr=puma.cr) | change
        arm, kp, cd, cr = args.pop("arm"), args.pop("kp"), args.pop("cd"), args.pop("cr")
        expected = ks.Synthesizer(arm, kp, cd, cr, **args).synthesize(q)
        for _ in range(3):  # first call, the call that builds the synthesizer, a call that reuses it
            got = ks.synthesize(arm, q, kp, cd, cr, **args)
            for name in ("J", "Kp", "Kc", "kc", "C"):
                np.testing.assert_array_equal(getattr(got, name), getattr(expected, name), err_msg=str(change))
            assert got.kind == expected.kind and got.arrangement == expected.arrangement


def test_repeated_request_still_raises_the_posture_error(puma):
    for _ in range(3):
        with pytest.raises(ks.SingularPostureError):
            ks.synthesize(puma.arm, np.zeros(6), puma.kp, puma.cd, puma.cr)
    with pytest.raises(ks.InvalidInputError):
        ks.synthesize(puma.arm, puma.q, puma.kp, -1.0, puma.cr)
    with pytest.raises(ks.InvalidInputError):
        ks.synthesize(puma.arm, puma.q, puma.kp, -1.0, puma.cr)


def test_result_pickles_and_reprs(puma):
    res = ks.synthesize(puma.arm, puma.q, puma.kp, puma.cd, puma.cr)
    back = pickle.loads(pickle.dumps(res))
    np.testing.assert_array_equal(back.Kc, res.Kc)
    assert back.report["checks"][0]["label"] == "f_x"
    assert repr(res).startswith("SynthesisResult(kind='local', arrangement='parallel', dof=6, cond(J)=15")
    d = res.to_dict()
    assert set(["J", "Cp", "Kp", "Kc", "kc", "C", "report"]) <= set(d) and isinstance(d["Kc"], list)


# ---------------------------------------------------------------- degenerate and malformed input


def test_singular_posture(puma):
    with pytest.raises(ks.SingularPostureError) as info:
        ks.synthesize(puma.arm, np.zeros(6), puma.kp, puma.cd, puma.cr)  # wrist singular: joints 4, 6 aligned
    e = info.value
    assert e.kind == "SingularPosture" and e.cond > 1e4 and e.max_cond == 1e4
    assert isinstance(e, ks.KinestatError)
    # Near the singularity: refused by the threshold, accepted when the caller raises it.
    q = np.array([0.0, 15.0, -40.0, 30.0, 1e-3, 66.0]) * np.pi / 180
    with pytest.raises(ks.SingularPostureError):
        ks.synthesize(puma.arm, q, puma.kp, puma.cd, puma.cr)
    res = ks.synthesize(puma.arm, q, puma.kp, puma.cd, puma.cr, max_cond=1e7)
    assert 1e4 < res.report["jacobian_cond"] < 1e7


@pytest.mark.parametrize(
    "field, value, exc",
    [
        ("q", np.array([0.0, np.nan, 0, 0, 0, 0]), ks.NonFiniteError),
        ("q", np.array([0.0, np.inf, 0, 0, 0, 0]), ks.NonFiniteError),
        ("q", np.zeros(7), ks.DimensionError),
        ("q", np.zeros((2, 6)), ks.DimensionError),
        ("q", np.zeros(6, dtype=np.int32), ks.InvalidInputError),
        ("kp", np.ones(5), ks.DimensionError),
        ("kp", np.ones((6, 5)), ks.DimensionError),
        ("kp", np.ones((6, 6, 1)), ks.DimensionError),
        ("kp", np.array([550.0, -1.0, 630, 770, 660, 530]), ks.InvalidInputError),
        ("kp", np.array([550.0, 0.0, 630, 770, 660, 530]), ks.InvalidInputError),
        ("kp", np.array([550.0, np.nan, 630, 770, 660, 530]), ks.NonFiniteError),
        ("kp", np.array([[1.0, 2.0], [2.0, 1.0]]), ks.DimensionError),
        ("kp", -np.eye(6), ks.InvalidInputError),  # not positive definite
        ("kp", np.arange(6, dtype=np.int64), ks.InvalidInputError),
        ("cd", 0.0, ks.InvalidInputError),
        ("cd", -1e-3, ks.InvalidInputError),
        ("cr", np.nan, ks.NonFiniteError),
        ("cr", np.inf, ks.NonFiniteError),
    ],
)
def test_malformed_inputs(puma, field, value, exc):
    args = dict(arm=puma.arm, q=puma.q, kp=puma.kp, cd=puma.cd, cr=puma.cr)
    args[field] = value
    with pytest.raises(exc):
        ks.synthesize(**args)
    Q = np.stack([args["q"]] * 2) if field == "q" and np.ndim(value) == 1 else None
    if field != "q":
        Q = np.stack([puma.q] * 2)
    if Q is not None:
        args.pop("q")
        with pytest.raises(exc):
            ks.synthesize_batch(Q=Q, **args)


@pytest.mark.parametrize(
    "kwargs, exc, kind",
    [
        (dict(kind="isotropic"), ks.InvalidInputError, "InvalidInput"),
        (dict(arrangement="diagonal"), ks.InvalidInputError, "InvalidInput"),
        (dict(kind="screw"), ks.InvalidInputError, "MissingTaskWrench"),
        (dict(kind="screw-a", wrench=np.zeros(6)), ks.DegenerateGeometryError, "ZeroWrench"),
        (dict(kind="screw-a", wrench=[0, 0, 0, 0, 0, 1.0]), ks.DegenerateGeometryError, "PureCouple"),
        (dict(kind="screw-a", wrench=[0, 0, 1.0, 0, 0, 0]), ks.DegenerateGeometryError, "ZeroPitch"),
        (dict(kind="screw-a", wrench=[0, 0, 1.0, 0, 0, np.nan]), ks.NonFiniteError, "NonFinite"),
        (dict(kind="screw-a", wrench=[0, 0, 1.0, 0, 0]), ks.DimensionError, "DimensionMismatch"),
        (
            dict(kind="screw", wrench=[0, 0, 1.0, 0, 0, 0.1], twist_axis_offset=[0, 0, 0.1]),
            ks.DegenerateGeometryError,
            "OffsetNotPerpendicular",
        ),
        (dict(max_cond=-1.0), ks.InvalidInputError, "InvalidInput"),
        (dict(tool_point=[0, 0, np.nan]), ks.NonFiniteError, "NonFinite"),
    ],
)
def test_bad_targets(puma, kwargs, exc, kind):
    with pytest.raises(exc) as info:
        ks.synthesize(puma.arm, puma.q, puma.kp, puma.cd, puma.cr, **kwargs)
    assert info.value.kind == kind


def test_offset_projection_on_request(puma):
    w = [0, 0, 1.0, 0, 0, 0.1]
    res = ks.synthesize(
        puma.arm, puma.q, puma.kp, puma.cd, puma.cr, "screw", "parallel", w, [0.01, 0, 0.1], project_offset=True
    )
    np.testing.assert_allclose(res.report["twist_axis_offset"], [0.01, 0, 0], atol=1e-15)


def test_too_few_joints():
    arm = ks.SerialChain.from_dh([0.0, 0.0], [1.0, 1.0], [0.0, 0.0])
    with pytest.raises(ks.InvalidInputError) as info:
        ks.synthesize(arm, [0.1, 0.2], [100.0, 100.0], 1e-3, 1e-3)
    assert info.value.kind == "TooFewJoints" and info.value.n == 2


CARTESIAN_URDF = """<robot name="cartesian">
  <link name="base"/><link name="l1"/><link name="l2"/><link name="l3"/><link name="l4"/><link name="l5"/>
  <link name="tool"/>
  {joints}
</robot>"""


def cartesian_arm() -> ks.SerialChain:
    """Three prismatic joints along x, y, z, then three revolute joints about x, y, z at one point: J(0) = I."""
    axes = ["1 0 0", "0 1 0", "0 0 1"] * 2
    kinds = ["prismatic"] * 3 + ["revolute"] * 3
    links = ["base", "l1", "l2", "l3", "l4", "l5", "tool"]
    joints = "\n".join(
        f'<joint name="j{i}" type="{kinds[i]}"><parent link="{links[i]}"/><child link="{links[i + 1]}"/>'
        f'<axis xyz="{axes[i]}"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
        for i in range(6)
    )
    return ks.SerialChain.from_urdf_string(CARTESIAN_URDF.format(joints=joints), "base", "tool")


def test_serial_singular_control_compliance():
    """C_target equal to C_p along a direction makes C_c = C_target − C_p singular: a typed error."""
    arm = cartesian_arm()
    q = np.zeros(6)
    np.testing.assert_allclose(arm.jacobian(q), np.eye(6), atol=1e-15)
    cd, cr = 2e-3, 1.7e-3
    kp = np.array([1 / cd, 1 / cd, 1 / cd, 1 / cr, 1 / cr, 1 / cr])
    with pytest.raises(ks.SingularMatrixError) as info:
        ks.synthesize(arm, q, kp, cd, cr, arrangement="serial")
    assert info.value.kind == "Singular" and info.value.cond > 1e10
    # Parallel: K_c = 0 is a valid (zero) control.
    res = ks.synthesize(arm, q, kp, cd, cr, arrangement="parallel")
    np.testing.assert_allclose(res.Kc, np.zeros((6, 6)), atol=1e-9)
    assert res.Cc is None


# ---------------------------------------------------------------- classify


def test_classify_reports_angles():
    C = np.eye(6)
    C[0, 1] = C[1, 0] = 0.2
    v = ks.classify(C, [1.0, 0, 0, 0, 0, 0])
    assert "e3" not in v.kinds and not v.holds("local")
    assert v.force_displacement_deg == pytest.approx(np.degrees(np.arctan(0.2)), rel=1e-9)
    np.testing.assert_allclose(v.twist, C @ [1.0, 0, 0, 0, 0, 0])
    with pytest.raises(ks.NonFiniteError):
        ks.classify(np.full((6, 6), np.nan), np.ones(6))
    with pytest.raises(ks.DimensionError):
        ks.classify(np.eye(5), np.ones(6))
    with pytest.raises(ks.InvalidInputError):
        ks.classify(np.eye(6), np.ones(6), angle_tol_deg=-1.0)


# ---------------------------------------------------------------- batch


def random_postures(n: int, rng: np.random.Generator) -> np.ndarray:
    return rng.uniform(-np.pi, np.pi, size=(n, 6))


BATCH_CASES = [
    ("local", "parallel", None),
    ("local", "serial", None),
    ("screw-a", "parallel", [0.3, -0.5, 0.8, 0.1, 0.02, 0.05]),
]


@pytest.mark.parametrize("kind, arrangement, wrench", BATCH_CASES)
def test_batch_equals_a_loop_for_1000_postures(puma, kind, arrangement, wrench):
    Q = random_postures(1000, np.random.default_rng(1000))
    names = ks.BATCH_OUTPUTS
    bat = ks.synthesize_batch(
        puma.arm, Q, puma.kp, puma.cd, puma.cr, kind, arrangement, wrench, on_error="mask", outputs=names
    )
    assert len(bat) == 1000 and bat.Kc.shape == (1000, 6, 6) and bat.kc.shape == (1000, 6, 6)
    assert bat.ok.sum() > 900  # random postures are rarely within cond 1e4 of a singularity
    refusals = dict(bat.refusals)
    assert sorted(refusals) == np.flatnonzero(~bat.ok).tolist()
    for i, q in enumerate(Q):
        try:
            one = ks.synthesize(puma.arm, q, puma.kp, puma.cd, puma.cr, kind, arrangement, wrench)
        except ks.KinestatError as e:
            assert not bat.ok[i] and type(refusals[i]) is type(e) and str(refusals[i]) == str(e)
            assert refusals[i].details == e.details
            assert np.isnan(bat.Kc[i]).all() and np.isnan(bat.cond[i])
            continue
        assert bat.ok[i] and i not in refusals
        for name in names:
            a, b = getattr(bat, name)[i], getattr(one, name)
            scale = max(1.0, float(np.abs(b).max()))
            assert np.abs(a - b).max() <= 1e-12 * scale, (i, name)
        assert bat.cond[i] == pytest.approx(one.cond, rel=1e-12)


def test_batch_raises_with_the_index(puma):
    Q = np.stack([puma.q, puma.q, np.zeros(6), puma.q])
    with pytest.raises(ks.SingularPostureError) as info:
        ks.synthesize_batch(puma.arm, Q, puma.kp, puma.cd, puma.cr)
    assert info.value.index == 2 and info.value.details["index"] == 2


def test_batch_shapes_and_errors(puma):
    empty = ks.synthesize_batch(puma.arm, np.zeros((0, 6)), puma.kp, puma.cd, puma.cr)
    assert len(empty) == 0 and empty.Kc.shape == (0, 6, 6) and empty.refusals == []
    with pytest.raises(ks.DimensionError):
        ks.synthesize_batch(puma.arm, np.zeros((3, 5)), puma.kp, puma.cd, puma.cr)
    with pytest.raises(ks.DimensionError):
        ks.synthesize_batch(puma.arm, np.zeros(6), puma.kp, puma.cd, puma.cr)
    with pytest.raises(ks.InvalidInputError):
        ks.synthesize_batch(puma.arm, np.zeros((3, 6)), puma.kp, puma.cd, puma.cr, on_error="ignore")
    Q = np.asfortranarray(random_postures(10, RNG))  # Fortran order is fine
    Q[3, 4] = 0.0  # wrist singular: one refusal
    bat = ks.synthesize_batch(puma.arm, Q, puma.kp, puma.cd, puma.cr, on_error="mask")
    assert repr(bat).startswith("BatchResult(N=10, dof=6, kind='local', arrangement='parallel'")
    assert bat.outputs == ("J", "Kp", "Kc", "kc")
    back = pickle.loads(pickle.dumps(bat))
    np.testing.assert_array_equal(back.Kc, bat.Kc)
    np.testing.assert_array_equal(back.ok, bat.ok)
    np.testing.assert_array_equal(back.cond, bat.cond)
    assert repr(back) == repr(bat) and back.outputs == bat.outputs
    assert [(i, type(e), str(e), e.details) for i, e in back.refusals] == [
        (i, type(e), str(e), e.details) for i, e in bat.refusals
    ]
    assert [i for i, _ in bat.refusals] == [3] and isinstance(bat.refusals[0][1], ks.SingularPostureError)


def test_many_python_threads(puma):
    """Calls from many threads at once (GIL released inside) give the same results as one thread, bit for bit."""
    Q = random_postures(64, np.random.default_rng(64))
    synth = ks.Synthesizer(puma.arm, puma.kp, puma.cd, puma.cr, arrangement="serial")

    def singles(call):
        out = np.full((len(Q), 6, 6), np.nan)
        for i, q in enumerate(Q):
            try:
                out[i] = call(q).Kc
            except ks.SingularPostureError:
                pass
        return out

    def batch():
        return ks.synthesize_batch(puma.arm, Q, puma.kp, puma.cd, puma.cr, on_error="mask", outputs=("Kc",)).Kc

    def synth_batch():
        return synth.synthesize_batch(Q, on_error="mask").Kc

    def one():
        return singles(lambda q: ks.synthesize(puma.arm, q, puma.kp, puma.cd, puma.cr))

    def synth_one():
        return singles(synth.synthesize)

    def screw_one():
        w = [0.3, -0.5, 0.8, 0.1, 0.02, 0.05]
        return singles(lambda q: ks.synthesize(puma.arm, q, puma.kp, puma.cd, puma.cr, "screw-a", wrench=w))

    def report():
        # The lazy part too: the report of a shared result, first read from many threads at once.
        return shared.report["kc_joint"]["norm"]

    shared = ks.synthesize(puma.arm, puma.q, puma.kp, puma.cd, puma.cr)
    expected_report = ks.synthesize(puma.arm, puma.q, puma.kp, puma.cd, puma.cr).report["kc_joint"]["norm"]
    work = [batch, synth_batch, one, synth_one, screw_one]
    expected = [f() for f in work]
    barrier = threading.Barrier(8)

    def run(k: int):
        barrier.wait()
        return k, (work + [report] * 3)[k % 8]()

    with ThreadPoolExecutor(max_workers=8) as pool:
        results = list(pool.map(run, range(32)))
    for k, r in results:
        if k % 8 < len(work):
            np.testing.assert_array_equal(r, expected[k % 8])
        else:
            assert r == expected_report


@pytest.mark.parametrize("where", ["gil", "pool"])
def test_a_rust_panic_becomes_internal_error(where):
    """No Rust panic reaches Python as pyo3's PanicException (a BaseException): it is a KinestatError."""
    if not hasattr(ks._native, "_panic_for_tests"):
        pytest.skip("the wheel was built without the test-hooks feature (scripts/test.sh enables it)")
    with pytest.raises(ks.InternalError, match="deliberate panic"):
        ks._native._panic_for_tests(where)
