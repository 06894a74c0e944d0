"""The synthesis front door: ks.synthesize, ks.synthesize_batch and ks.Synthesizer on one engine — the 6-joint
fixed-size engine (SIMD packs in the batch) and the general n-joint path under the same names and result classes."""

from __future__ import annotations

import doctest
import json
import pickle

import numpy as np
import pytest

import kinestat as ks

GOLDEN = json.loads(
    (__import__("pathlib").Path(__file__).resolve().parents[1] / "golden" / "puma_verotti2016.json").read_text()
)
EX = ks.examples.puma_verotti2016()
F = np.array([0.3, -0.5, 0.8])
# A task wrench of pitch 0.04 m whose axis passes 0.02 m off P (⊥ f), given at P.
W_OFF = np.concatenate([F, 0.04 * F + np.cross(np.cross(F, [0.0, 0.0, 1.0]) * 0.02, F)])
W_THROUGH = np.concatenate([F, 0.04 * F])  # axis through P: screw-B
R_OFFSET = np.cross(F, [1.0, 0.0, 0.0]) * 0.01  # twist-axis offset ⊥ f
KIND_CASES = [
    ("local", {}),
    ("screw", dict(wrench=W_OFF, twist_axis_offset=R_OFFSET)),
    ("screw-a", dict(wrench=W_OFF)),
    ("screw-b", dict(wrench=W_THROUGH)),
]


def coupled_kp(n: int, seed: int) -> np.ndarray:
    """A full symmetric positive-definite joint stiffness with strong coupling."""
    rng = np.random.default_rng(seed)
    a = rng.normal(size=(n, n))
    return 300.0 * np.eye(n) + 60.0 * (a @ a.T) / n


def arm7() -> ks.SerialChain:
    return ks.SerialChain.from_dh(
        [0.34, 0.0, 0.4, 0.0, 0.4, 0.0, 0.126], [0.0] * 7, np.radians([-90, 90, 90, -90, -90, 90, 0])
    )


Q7 = np.array([0.3, 0.7, -0.4, -1.2, 0.5, 0.9, 0.2])


# ---------------------------------------------------------------- golden values and accuracy


def test_batch_reproduces_the_golden_puma():
    bat = ks.synthesize_batch(EX.arm, EX.q[None, :], EX.kp, EX.cd, EX.cr)
    assert bat.ok.tolist() == [True] and bat.outputs == ("J", "Kp", "Kc", "kc")
    assert np.abs(bat.J[0] - EX.arm.jacobian(EX.q)).max() < 1e-15
    for name, key in (("Kp", "eq87_Kp"), ("Kc", "eq88_Kc"), ("kc", "eq89_kc")):
        want = np.array(GOLDEN[key]["matrix"])
        assert np.abs(np.round(getattr(bat, name)[0], GOLDEN[key]["decimals"]) - want).max() == 0, name


@pytest.mark.parametrize("arrangement", ["parallel", "serial"])
def test_the_engine_agrees_with_the_textbook_formulas(arrangement):
    """K_p against inv(J k_p⁻¹ Jᵀ) (numpy, error O(ε cond²)); k_c against Jᵀ K_c J; the refusals by cond₂."""
    rng = np.random.default_rng(7)
    Q = EX.q + rng.uniform(-1.0, 1.0, (300, 6))
    Q[:5, 4] = 0.0  # wrist singularity: refused
    bat = ks.synthesize_batch(EX.arm, Q, EX.kp, EX.cd, EX.cr, arrangement=arrangement, on_error="mask",
                              outputs=ks.BATCH_OUTPUTS)
    ok = bat.ok
    assert not ok[:5].any() and ok.sum() > 250 and np.isnan(bat.kc[~ok]).all()
    J = np.stack([EX.arm.jacobian(q) for q in Q[ok]])
    cond = np.linalg.cond(J)
    assert (cond <= bat.cond[ok] * (1 + 1e-12)).all() and (bat.cond[ok] <= 6 * cond).all()
    assert (cond[ok[ok]] <= 1e4).all()
    assert np.abs(bat.J[ok] - J).max() < 1e-14
    Cp = J / EX.kp[None, None, :] @ J.transpose(0, 2, 1)
    assert np.abs(bat.Cp[ok] - Cp).max() < 1e-15
    Kp = np.linalg.inv(Cp)
    err = np.abs(bat.Kp[ok] - Kp).max(axis=(1, 2)) / np.abs(Kp).max(axis=(1, 2))
    assert (err <= 1e-14 * cond**2).all()
    kc = J.transpose(0, 2, 1) @ bat.Kc[ok] @ J
    kc_err = np.abs(bat.kc[ok] - kc).max(axis=(1, 2)) / np.abs(kc).max(axis=(1, 2))
    assert (kc_err <= 1e-14 * cond**2).all()
    assert len(bat.refusals) == int((~ok).sum()) and all(0 <= i < len(Q) for i, _ in bat.refusals)


@pytest.mark.parametrize("arrangement", ["parallel", "serial"])
@pytest.mark.parametrize("kind, extra", KIND_CASES)
@pytest.mark.parametrize("n", [6, 7])
def test_coupled_kp_and_a_tool_point_reach_the_target(n, kind, extra, arrangement):
    """A full SPD k_p and a tool point off the flange: the realised C equals the target for every kind, both
    arrangements, 6R (fixed-size engine) and 7R (general path)."""
    arm, q = (EX.arm, EX.q) if n == 6 else (arm7(), Q7)
    kp = coupled_kp(n, 10 * n + len(kind))
    res = ks.synthesize(arm, q, kp, EX.cd, EX.cr, kind, arrangement, tool_point=[0.02, -0.01, 0.05], **extra)
    assert res.dof == n and res.J.shape == (6, n) and res.kc.shape == (n, n)
    np.testing.assert_allclose(res.C, res.C_target, rtol=1e-9, atol=1e-12)
    assert res.report["all_checks_hold"], res.report["checks"]
    assert res.report["target_residual"] < 1e-9
    P = arm.fk(q) @ np.array([0.02, -0.01, 0.05, 1.0])
    np.testing.assert_allclose(res.point, P[:3], atol=1e-15)
    # The synthesizer validated once gives the same bits.
    synth = ks.Synthesizer(arm, kp, EX.cd, EX.cr, kind, arrangement, tool_point=[0.02, -0.01, 0.05], **extra)
    again = synth.synthesize(q)
    for name in ("J", "Cp", "Kp", "Kc", "kc"):
        assert np.array_equal(getattr(again, name), getattr(res, name)), name
    assert again.cond == res.cond


# ---------------------------------------------------------------- one engine under three names


@pytest.mark.parametrize("arrangement", ["parallel", "serial"])
@pytest.mark.parametrize("kind, extra", KIND_CASES)
def test_synthesizer_synthesize_and_batch_agree(kind, extra, arrangement):
    synth = ks.Synthesizer(EX.arm, EX.kp, EX.cd, EX.cr, kind, arrangement, **extra)
    assert repr(synth) == (f"Synthesizer(kind={kind!r}, arrangement={arrangement!r}, dof=6, cd={EX.cd!r}, "
                           f"cr={EX.cr!r}, max_cond=10000.0)")
    rng = np.random.default_rng(11)
    Q = EX.q + rng.uniform(-0.8, 0.8, (41, 6))
    Q[7, 4] = 0.0
    batch = synth.synthesize_batch(Q, outputs=ks.BATCH_OUTPUTS, on_error="mask")
    free = ks.synthesize_batch(EX.arm, Q, EX.kp, EX.cd, EX.cr, kind, arrangement, on_error="mask",
                               outputs=ks.BATCH_OUTPUTS, **extra)
    assert batch.ok.tolist() == free.ok.tolist() and not batch.ok[7] and batch.ok.sum() == 40
    for name in ks.BATCH_OUTPUTS:
        assert np.array_equal(getattr(batch, name), getattr(free, name), equal_nan=True), name
    for i, q in enumerate(Q):
        if not batch.ok[i]:
            with pytest.raises(ks.SingularPostureError):
                synth.synthesize(q)
            continue
        one = synth.synthesize(q)
        ref = ks.synthesize(EX.arm, q, EX.kp, EX.cd, EX.cr, kind, arrangement, **extra)
        for name in ks.BATCH_OUTPUTS:
            # The same Rust call as the free function: bit for bit.
            assert np.array_equal(getattr(one, name), getattr(ref, name)), name
            # The batch runs packs of postures (fused multiply-adds where the CPU has them) for the local kind:
            # within rounding. Serial K_c = C_c⁻¹ inherits cond(C_c): compare against its scale.
            got, want = getattr(batch, name)[i], getattr(one, name)
            assert np.abs(got - want).max() <= 1e-10 * np.abs(want).max(), name
        assert one.cond == ref.cond and batch.cond[i] == pytest.approx(one.cond, rel=1e-12)


def test_a_wrench_at_the_tool_point_moves_with_the_posture():
    """Without wrench_point the task wrench is referred to each posture's own P; with it, to a fixed point."""
    Q = EX.q + np.random.default_rng(2).uniform(-0.5, 0.5, (9, 6))
    bat = ks.synthesize_batch(EX.arm, Q, EX.kp, EX.cd, EX.cr, "screw-a", wrench=W_OFF, outputs=("Kc",))
    P0 = EX.arm.fk(EX.q)[:3, 3]
    fixed = ks.synthesize_batch(EX.arm, Q, EX.kp, EX.cd, EX.cr, "screw-a", wrench=W_OFF, wrench_point=P0,
                                outputs=("Kc",))
    for i, q in enumerate(Q):
        P = EX.arm.fk(q)[:3, 3]
        at_p = ks.synthesize(EX.arm, q, EX.kp, EX.cd, EX.cr, "screw-a", wrench=W_OFF)
        moved = ks.synthesize(EX.arm, q, EX.kp, EX.cd, EX.cr, "screw-a", wrench=ks.wrench_at(W_OFF, P, np.zeros(3)),
                              wrench_point=np.zeros(3))
        np.testing.assert_allclose(at_p.Kc, moved.Kc, rtol=1e-9, atol=1e-6)
        assert np.array_equal(bat.Kc[i], at_p.Kc)
        assert at_p.report["wrench_pitch"] == pytest.approx(0.04, rel=1e-12)
        one_fixed = ks.synthesize(EX.arm, q, EX.kp, EX.cd, EX.cr, "screw-a", wrench=W_OFF, wrench_point=P0)
        assert np.array_equal(fixed.Kc[i], one_fixed.Kc)
    assert not np.allclose(bat.Kc[1:], fixed.Kc[1:])


def test_seven_joints_run_the_seven_joint_engine_under_the_same_names():
    arm = arm7()
    kp = np.full(7, 400.0)
    rng = np.random.default_rng(5)
    Q = Q7 + rng.uniform(-0.3, 0.3, (12, 7))
    Q[4] = 0.0  # joints 1, 3, 5, 7 aligned: singular
    bat = ks.synthesize_batch(arm, Q, kp, EX.cd, EX.cr, on_error="mask", outputs=ks.BATCH_OUTPUTS)
    assert bat.J.shape == (12, 6, 7) and bat.kc.shape == (12, 7, 7) and bat.Kc.shape == (12, 6, 6)
    assert bat.dof == 7 and not bat.ok[4] and bat.ok.sum() == 11
    synth = ks.Synthesizer(arm, kp, EX.cd, EX.cr)
    assert synth.dof == 7
    for i, q in enumerate(Q):
        if not bat.ok[i]:
            assert np.isnan(bat.J[i]).all() and np.isnan(bat.kc[i]).all()
            continue
        one = ks.synthesize(arm, q, kp, EX.cd, EX.cr)
        # The 7-joint engine's refusal test: cond₂(J) ≤ sqrt(‖C_p‖_F ‖K_p‖_F cond(k_p)) ≤ √6 cond₂(J) for the
        # uniform k_p here (cond(k_p) = 1).
        exact = one.report["jacobian_cond"]
        assert type(one) is ks.SynthesisResult and exact <= one.cond * (1 + 1e-12)
        assert one.cond <= np.sqrt(6.0) * exact * (1 + 1e-12)
        again = synth.synthesize(q)
        for name in ks.BATCH_OUTPUTS:
            assert np.array_equal(getattr(bat, name)[i], getattr(one, name)), name
            assert np.array_equal(getattr(again, name), getattr(one, name)), name
        assert bat.cond[i] == one.cond
        np.testing.assert_allclose(one.C, one.C_target, rtol=1e-9, atol=1e-12)
    with pytest.raises(ks.DimensionError):
        ks.Synthesizer(arm, np.full(6, 400.0), EX.cd, EX.cr)
    with pytest.raises(ks.InvalidInputError):
        ks.Synthesizer(ks.SerialChain.from_dh([0.0] * 2, [1.0] * 2, [0.0] * 2), [1.0, 1.0], EX.cd, EX.cr)


@pytest.mark.parametrize("arrangement", ["parallel", "serial"])
@pytest.mark.parametrize("n", [6, 7])
@pytest.mark.parametrize("kind, extra", KIND_CASES)
def test_the_realisation_and_the_report_are_those_of_the_result(kind, extra, arrangement, n):
    """C, K, cc, total and the report come from the result's own synthesis (no second one): the joint-space
    formulas on its J, kp, kc and Cc, with the target reached and the report's numbers those matrices give."""
    arm, q, kp = (EX.arm, EX.q, coupled_kp(6, 4)) if n == 6 else (arm7(), Q7, coupled_kp(7, 4))
    res = ks.synthesize(arm, q, kp, EX.cd, EX.cr, kind, arrangement, **extra)
    J, kc = res.J, res.kc
    np.testing.assert_array_equal(res.kp, kp)
    if arrangement == "parallel":
        assert res.Cc is None and res.cc is None
        np.testing.assert_array_equal(res.total, kp + kc)
        np.testing.assert_allclose(res.C, J @ np.linalg.inv(kp + kc) @ J.T, rtol=1e-9, atol=1e-15)
    else:
        np.testing.assert_allclose(res.Cc, res.C_target - res.Cp, atol=1e-15)
        np.testing.assert_allclose(J @ res.cc @ J.T, res.Cc, rtol=1e-8, atol=1e-12)
        # Entries that cancel to ~0 carry the rounding of the largest ones: compare on the matrix's scale.
        want = np.linalg.inv(np.linalg.inv(kp) + res.cc)
        np.testing.assert_allclose(res.total, want, rtol=1e-8, atol=1e-12 * np.abs(want).max())
    np.testing.assert_allclose(res.K @ res.C, np.eye(6), atol=1e-8)
    np.testing.assert_allclose(res.C, res.C_target, rtol=1e-8, atol=1e-12)
    np.testing.assert_allclose(res.K_target @ res.C_target, np.eye(6), atol=1e-8)
    r = res.report
    residual = np.linalg.norm(res.C - res.C_target) / np.linalg.norm(res.C_target)
    assert r["target_residual"] == pytest.approx(residual, rel=1e-6, abs=1e-15)
    sym = 0.5 * (res.total + res.total.T)
    np.testing.assert_allclose(r["joint_sym_eigenvalues"], np.linalg.eigvalsh(sym), rtol=1e-9)
    assert r["jacobian_cond"] == pytest.approx(np.linalg.cond(J), rel=1e-9)
    assert r["all_checks_hold"] and r["dof"] == n and r["kind"] == kind and r["arrangement"] == arrangement


# ---------------------------------------------------------------- results: outputs, laziness, immutability


def test_outputs_build_only_what_is_asked():
    full = ks.synthesize(EX.arm, EX.q, EX.kp, EX.cd, EX.cr)
    assert full.outputs == ks.OUTPUTS
    lean = ks.synthesize(EX.arm, EX.q, EX.kp, EX.cd, EX.cr, outputs=iter(["kc", "Kp"]))
    assert lean.outputs == ("Kp", "kc")
    assert np.array_equal(lean.kc, full.kc) and np.array_equal(lean.Kp, full.Kp)
    for name in ("J", "Cp", "Kc", "C", "K"):
        with pytest.raises(AttributeError, match="not built"):
            getattr(lean, name)
    # What is not an output stays available: the point, the report, the condition number.
    assert lean.report["all_checks_hold"] and lean.cond == full.cond
    assert set(lean.to_dict()) == {"Kp", "kc", "point", "Cc", "K_target", "C_target", "kp", "cc", "total",
                                   "cond", "report"}
    assert ks.synthesize(EX.arm, EX.q, EX.kp, EX.cd, EX.cr, outputs=[]).outputs == ()
    for bad in ("kc", 5, ["kc", 3], ["kc", "Q"], [b"kc"]):
        with pytest.raises(ks.InvalidInputError):
            ks.synthesize(EX.arm, EX.q, EX.kp, EX.cd, EX.cr, outputs=bad)
    for bad in ("kc", ("K",), ("C",), ["kc", None]):
        with pytest.raises(ks.InvalidInputError):
            ks.synthesize_batch(EX.arm, EX.q[None, :], EX.kp, EX.cd, EX.cr, outputs=bad)
    bat = ks.synthesize_batch(EX.arm, EX.q[None, :], EX.kp, EX.cd, EX.cr, outputs=("kc",))
    assert bat.outputs == ("kc",)
    with pytest.raises(AttributeError, match="not built"):
        bat.Kc
    # Asking for C builds the realisation at the call, so its errors are the call's.
    named = ks.synthesize(EX.arm, EX.q, EX.kp, EX.cd, EX.cr, outputs=("C",))
    np.testing.assert_allclose(named.C, full.C, rtol=0, atol=0)


def test_results_are_immutable():
    res = ks.synthesize(EX.arm, EX.q, EX.kp, EX.cd, EX.cr)
    for name in ("Kc", "kc", "J", "report", "cond", "C"):
        with pytest.raises(AttributeError):
            setattr(res, name, 0)
    with pytest.raises(AttributeError):
        res.extra = 1
    before = res.kc.copy()
    for name in ("J", "Cp", "Kp", "Kc", "kc", "C", "K", "point", "total", "kp"):
        a = getattr(res, name)
        assert not a.flags.writeable, name
        with pytest.raises(ValueError):
            a[0] = 1.0
    assert res.kc is res.kc and np.array_equal(res.kc, before)
    # The report is a new dict each time: changing one leaves the result alone.
    r = res.report
    r["stable"] = "changed"
    r["checks"].clear()
    assert res.report["stable"] is True and len(res.report["checks"]) == 6
    bat = ks.synthesize_batch(EX.arm, np.stack([EX.q, np.zeros(6)]), EX.kp, EX.cd, EX.cr, on_error="mask")
    for name in ("Kc", "ok", "cond", "refusals"):
        with pytest.raises(AttributeError):
            setattr(bat, name, 0)
    for a in (bat.Kc, bat.ok, bat.cond):
        assert not a.flags.writeable
    # Arrays given with out= stay the caller's (writeable).
    buf = np.empty((2, 6, 6))
    mine = ks.synthesize_batch(EX.arm, np.stack([EX.q, EX.q]), EX.kp, EX.cd, EX.cr, outputs=("kc",), out={"kc": buf})
    assert mine.kc is buf and buf.flags.writeable
    with pytest.raises(AttributeError):
        ks.Synthesizer(EX.arm, EX.kp, EX.cd, EX.cr).kind = "screw"


def test_the_report_is_computed_once_and_pickles():
    res = ks.synthesize(EX.arm, EX.q, EX.kp, EX.cd, EX.cr, "screw-a", "serial", W_OFF)
    a, b = res.report, res.report
    assert a.keys() == b.keys() and a["kc_cartesian"] == b["kc_cartesian"] and a["non_conservative"]
    doc = res.to_dict()
    json.dumps(doc)  # plain lists and floats
    assert doc["report"]["checks"][0]["label"] == a["checks"][0]["label"]
    back = pickle.loads(pickle.dumps(res))
    assert repr(back) == repr(res) and back.kind == "screw-a" and back.arrangement == "serial"
    for name in ks.OUTPUTS + ("Cc", "cc", "total", "K_target", "C_target", "kp", "point"):
        assert np.array_equal(getattr(back, name), getattr(res, name)), name
    lean = ks.synthesize(EX.arm, EX.q, EX.kp, EX.cd, EX.cr, outputs=("kc",))
    assert pickle.loads(pickle.dumps(lean)).outputs == ("kc",)


def test_native_docstring_examples():
    runner = doctest.DocTestRunner(optionflags=doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE)
    parser = doctest.DocTestParser()
    names = []
    for name in ("synthesize", "synthesize_batch", "Synthesizer", "SynthesisResult", "BatchResult"):
        doc = getattr(ks._native, name).__doc__ or ""
        assert ">>>" in doc, name
        names.append(name)
        runner.run(parser.get_doctest(doc, {}, f"kinestat._native.{name}", None, 0))
    result = runner.summarize(verbose=False)
    assert result.attempted >= 15 and result.failed == 0


# ---------------------------------------------------------------- arguments and the caller's arrays


def test_batch_validates_its_arguments():
    with pytest.raises(ks.DimensionError):
        ks.synthesize_batch(EX.arm, np.zeros((3, 5)), EX.kp, EX.cd, EX.cr)
    with pytest.raises(ks.InvalidInputError):
        ks.synthesize_batch(EX.arm, EX.q[None, :], -EX.kp, EX.cd, EX.cr)
    Q = np.tile(EX.q, (2, 1))
    Q[1, 0] = np.nan
    with pytest.raises(ks.NonFiniteError):
        ks.synthesize_batch(EX.arm, Q, EX.kp, EX.cd, EX.cr)


def test_synthesizer_refusals_and_validation():
    synth = ks.Synthesizer(EX.arm, EX.kp, EX.cd, EX.cr)
    with pytest.raises(ks.SingularPostureError):
        synth.synthesize(np.zeros(6))  # q5 = 0: wrist singular
    with pytest.raises(ks.DimensionError):
        synth.synthesize(np.zeros(5))
    with pytest.raises(ks.NonFiniteError):
        synth.synthesize(np.full(6, np.nan))
    with pytest.raises(ks.InvalidInputError):
        synth.synthesize_batch(EX.q[None, :], outputs=("K",))
    with pytest.raises(ks.InvalidInputError):
        synth.synthesize(EX.q, outputs="kc")
    with pytest.raises(ks.InvalidInputError):
        ks.Synthesizer(EX.arm, -EX.kp, EX.cd, EX.cr)
    with pytest.raises(ks.InvalidInputError):
        ks.Synthesizer(EX.arm, EX.kp, EX.cd, EX.cr, max_cond=-1.0)
    with pytest.raises(ks.InvalidInputError):
        ks.Synthesizer(EX.arm, EX.kp, 0.0, EX.cr)
    # What the target needs is checked once, at construction.
    with pytest.raises(ks.InvalidInputError) as info:
        ks.Synthesizer(EX.arm, EX.kp, EX.cd, EX.cr, "screw-a")
    assert info.value.kind == "MissingTaskWrench"
    with pytest.raises(ks.DegenerateGeometryError) as dg:
        ks.Synthesizer(EX.arm, EX.kp, EX.cd, EX.cr, "screw-b", wrench=W_OFF)
    assert dg.value.kind == "AxisNotThroughPoint"
    with pytest.raises(ks.DegenerateGeometryError):
        ks.Synthesizer(EX.arm, EX.kp, EX.cd, EX.cr, "screw-a", wrench=[0, 0, 1.0, 0, 0, 0])  # zero pitch


@pytest.mark.parametrize("arrangement", ["parallel", "serial"])
@pytest.mark.parametrize("n", [1, 3, 4, 41])
def test_batch_writes_every_entry_of_every_output(arrangement, n):
    # The batch allocates its outputs with numpy.empty: every entry must be written, values for accepted
    # postures and NaN for refused ones. A sentinel in the caller's arrays shows any entry left unwritten
    # (partial packs of four, refusals in and out of a pack, every output).
    synth = ks.Synthesizer(EX.arm, EX.kp, EX.cd, EX.cr, arrangement=arrangement)
    rng = np.random.default_rng(n)
    Q = EX.q + rng.uniform(-1.0, 1.0, (n, 6))
    Q[::3, 4] = 0.0  # wrist singular: refused
    names = ks.BATCH_OUTPUTS
    sentinel = 7.77e300
    bufs = {name: np.full((n, 6, 6), sentinel) for name in names}
    res = synth.synthesize_batch(Q, outputs=names, out=bufs, on_error="mask")
    fresh = synth.synthesize_batch(Q, outputs=names, on_error="mask")
    assert not res.ok[::3].any() and (n < 2 or res.ok[1])
    for name in names:
        assert not (bufs[name] == sentinel).any(), name
        assert np.isnan(bufs[name][~res.ok]).all(), name
        assert np.isfinite(bufs[name][res.ok]).all(), name
        assert np.array_equal(bufs[name], getattr(fresh, name), equal_nan=True), name


def test_batch_writes_into_the_callers_arrays():
    synth = ks.Synthesizer(EX.arm, EX.kp, EX.cd, EX.cr)
    rng = np.random.default_rng(5)
    Q = EX.q + rng.uniform(-1.0, 1.0, (37, 6))
    Q[3, 4] = 0.0  # refused: NaN rows in the caller's array too
    fresh = synth.synthesize_batch(Q, outputs=("Kp", "kc"), on_error="mask")
    bufs = {"Kp": np.full((37, 6, 6), 7.0), "kc": np.empty((37, 6, 6))}
    res = synth.synthesize_batch(Q, outputs=("Kp", "kc"), out=bufs, on_error="mask")
    assert res.Kp is bufs["Kp"] and res.kc is bufs["kc"]
    for name in ("Kp", "kc"):
        assert np.array_equal(bufs[name], getattr(fresh, name), equal_nan=True)
    assert np.isnan(bufs["kc"][3]).all() and not res.ok[3]
    # An output not in `out` is still allocated; an array for an output not asked for is left alone.
    spare = np.zeros((37, 6, 6))
    res = synth.synthesize_batch(Q, outputs=("kc", "J"), out={"kc": bufs["kc"], "Kc": spare}, on_error="mask")
    assert res.J.shape == (37, 6, 6) and not spare.any()
    with pytest.raises(ks.DimensionError):
        synth.synthesize_batch(Q, out={"kc": np.empty((36, 6, 6))})
    with pytest.raises(ks.InvalidInputError):
        synth.synthesize_batch(Q, out={"kc": np.empty((37, 6, 6), dtype=np.float32)})
    with pytest.raises(ks.InvalidInputError):
        synth.synthesize_batch(Q, out={"kc": np.empty((37, 6, 12))[:, :, ::2]})
    ro = np.empty((37, 6, 6))
    ro.flags.writeable = False
    with pytest.raises(ks.InvalidInputError):
        synth.synthesize_batch(Q, out={"kc": ro})
    same = np.empty((37, 6, 6))
    with pytest.raises(ks.InvalidInputError):
        synth.synthesize_batch(Q, outputs=("Kp", "kc"), out={"Kp": same, "kc": same})
    # n ≠ 6: the caller's arrays have the arm's shapes.
    arm = arm7()
    with pytest.raises(ks.DimensionError):
        ks.synthesize_batch(arm, Q7[None, :], np.full(7, 400.0), EX.cd, EX.cr, outputs=("kc",),
                            out={"kc": np.empty((1, 6, 6))})
    kc7 = np.empty((1, 7, 7))
    assert ks.synthesize_batch(arm, Q7[None, :], np.full(7, 400.0), EX.cd, EX.cr, outputs=("kc",),
                               out={"kc": kc7}).kc is kc7


def test_batch_spanning_blocks_is_the_batch_of_its_pieces():
    # A long batch (many rayon chunks of the Rust batch, refusals at the edges of 16,384-posture spans) is
    # the batch of its pieces: the refusals keep their indices, and every output is what shorter batches give.
    synth = ks.Synthesizer(EX.arm, EX.kp, EX.cd, EX.cr)
    rng = np.random.default_rng(3)
    n, block = 2 * 16_384 + 7, 16_384
    Q = EX.q + rng.uniform(-1.0, 1.0, (n, 6))
    singular = [0, block - 1, block, 2 * block - 1, 2 * block, n - 1]
    Q[singular, 4] = 0.0
    names = ("J", "Kp", "Kc", "kc")
    whole = synth.synthesize_batch(Q, outputs=names, on_error="mask")
    refused = [i for i, _ in whole.refusals]
    assert refused == np.flatnonzero(~whole.ok).tolist() and set(singular) <= set(refused)
    assert np.isnan(whole.cond[refused]).all() and np.isfinite(whole.cond[whole.ok]).all()
    pieces = []
    for start in range(0, n, 5_000):
        piece = synth.synthesize_batch(Q[start:start + 5_000], outputs=names, on_error="mask")
        pieces += [(start + i, str(e)) for i, e in piece.refusals]
        assert np.array_equal(piece.ok, whole.ok[start:start + 5_000])
        assert np.array_equal(piece.cond, whole.cond[start:start + 5_000], equal_nan=True)
        for name in names:
            assert np.array_equal(getattr(piece, name), getattr(whole, name)[start:start + 5_000],
                                  equal_nan=True), name
    assert pieces == [(i, str(e)) for i, e in whole.refusals]
    # A Fortran-ordered Q is copied to rows first: the same results.
    fortran = synth.synthesize_batch(np.asfortranarray(Q), outputs=("kc",), on_error="mask")
    assert np.array_equal(fortran.kc, whole.kc, equal_nan=True)


# ---------------------------------------------------------------- properties (hypothesis)

from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402
from hypothesis.extra.numpy import arrays  # noqa: E402

PROPERTY = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@PROPERTY
@given(
    Q=arrays(np.float64, (5, 6), elements=st.floats(-np.pi, np.pi)),
    kp=arrays(np.float64, 6, elements=st.floats(50.0, 2000.0)),
    cd=st.floats(1e-4, 1e-2),
    cr=st.floats(1e-4, 1e-2),
    case=st.sampled_from(KIND_CASES),
    arrangement=st.sampled_from(["parallel", "serial"]),
)
def test_every_name_gives_the_same_synthesis(Q, kp, cd, cr, case, arrangement):
    """ks.synthesize, ks.Synthesizer.synthesize and each row of the batch are one synthesis: the same refusals
    (class and message), bit-identical single calls, the batch within rounding; k_c = Jᵀ K_c J; the refusal
    test's condition number bounds the report's."""
    kind, extra = case
    bat = ks.synthesize_batch(EX.arm, Q, kp, cd, cr, kind, arrangement, on_error="mask",
                              outputs=ks.BATCH_OUTPUTS, **extra)
    refusals = dict(bat.refusals)
    try:
        synth = ks.Synthesizer(EX.arm, kp, cd, cr, kind, arrangement, **extra)
    except ks.KinestatError:
        synth = None
    for i, q in enumerate(Q):
        try:
            one = ks.synthesize(EX.arm, q, kp, cd, cr, kind, arrangement, **extra)
        except ks.KinestatError as e:
            assert not bat.ok[i] and type(refusals[i]) is type(e) and str(refusals[i]) == str(e)
            assert np.isnan(bat.kc[i]).all()
            if synth is not None:
                with pytest.raises(type(e)):
                    synth.synthesize(q)
            continue
        assert bat.ok[i] and synth is not None
        again = synth.synthesize(q)
        # The batch's packs round differently (fused multiply-adds): serial K_c = C_c⁻¹ and k_c inherit cond(C_c).
        cc_cond = np.linalg.cond(one.Cc) if arrangement == "serial" else 1.0
        for name in ks.BATCH_OUTPUTS:
            a, b = getattr(one, name), getattr(bat, name)[i]
            assert np.array_equal(getattr(again, name), a), name
            tol = max(1e-10, 1e2 * 2.2e-16 * cc_cond) if name in ("Kc", "kc") else 1e-10
            assert np.abs(a - b).max() <= tol * max(np.abs(a).max(), 1e-300), name
        # k_c = Jᵀ K_c J up to the rounding of the product (K_c ~ cond² |k_c|).
        err = np.abs(one.kc - one.J.T @ one.Kc @ one.J).max() / np.abs(one.kc).max()
        assert err <= 1e-13 * one.cond**2, (err, one.cond)
        # The refusal test's bound and the report's exact condition number: cond₂ ≤ cond_F ≤ 6 cond₂.
        exact = one.report["jacobian_cond"]
        assert exact <= one.cond * (1 + 1e-9) and one.cond <= 6 * exact * (1 + 1e-9)
