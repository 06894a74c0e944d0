"""ks.synthesize_batch_fast (isocomp::fast, 6-DoF, local) against the general ks.synthesize_batch."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import kinestat as ks

GOLDEN = json.loads((Path(__file__).resolve().parents[1] / "golden" / "puma_verotti2016.json").read_text())


def test_fast_batch_reproduces_the_golden_puma():
    ex = ks.examples.puma_verotti2016()
    fast = ks.synthesize_batch_fast(ex.arm, ex.q[None, :], ex.kp, ex.cd, ex.cr, outputs=("J", "Kp", "Kc", "kc"))
    assert fast.ok.tolist() == [True]
    assert np.abs(fast.J[0] - ex.arm.jacobian(ex.q)).max() < 1e-15
    res = ks.synthesize(ex.arm, ex.q, ex.kp, ex.cd, ex.cr)
    for name, want in (("Kp", res.Kp), ("Kc", res.Kc), ("kc", res.kc)):
        assert np.allclose(getattr(fast, name)[0], want, rtol=0, atol=1e-9 * np.abs(want).max()), name
    assert round(float(fast.kc[0, 5, 5]), 2) == 78.24  # eq. 89


@pytest.mark.parametrize("arrangement", ["parallel", "serial"])
def test_fast_batch_agrees_with_the_general_batch(arrangement):
    ex = ks.examples.puma_verotti2016()
    rng = np.random.default_rng(7)
    Q = ex.q + rng.uniform(-1.0, 1.0, (300, 6))
    Q[:5, 4] = 0.0  # wrist singularity: refused by both
    gen = ks.synthesize_batch(ex.arm, Q, ex.kp, ex.cd, ex.cr, arrangement=arrangement, on_error="mask")
    fast = ks.synthesize_batch_fast(ex.arm, Q, ex.kp, ex.cd, ex.cr, arrangement=arrangement,
                                    outputs=("J", "Cp", "Kp", "Kc", "kc"))
    assert (fast.ok == gen.ok).all() and not fast.ok[:5].any() and fast.ok.sum() > 250
    ok = fast.ok
    assert np.isnan(fast.kc[~ok]).all()
    assert np.abs(fast.J[ok] - gen.J[ok]).max() < 1e-14
    assert np.abs(fast.Cp[ok] - gen.Cp[ok]).max() < 1e-15
    # The general K_p (Cholesky of C_p) carries an error O(ε cond²(J)); the fast one O(ε cond(J)).
    cond = gen.jacobian_cond[ok]
    scale = np.abs(gen.Kp[ok]).max(axis=(1, 2))
    err = np.abs(fast.Kp[ok] - gen.Kp[ok]).max(axis=(1, 2)) / scale
    assert (err <= 1e-14 * cond**2).all()
    kc_scale = np.abs(gen.kc[ok]).max(axis=(1, 2))
    kc_err = np.abs(fast.kc[ok] - gen.kc[ok]).max(axis=(1, 2)) / kc_scale
    assert (kc_err <= 1e-14 * cond**2).all()
    assert len(fast.errors) == int((~ok).sum()) and all(0 <= i < len(Q) for i, _ in fast.errors)


def test_fast_batch_validates_its_arguments():
    ex = ks.examples.puma_verotti2016()
    with pytest.raises(ks.InvalidInputError):
        ks.synthesize_batch_fast(ex.arm, ex.q[None, :], ex.kp, ex.cd, ex.cr, outputs=("K",))
    with pytest.raises(ks.InvalidInputError):
        ks.synthesize_batch_fast(ex.arm, ex.q[None, :], ex.kp, ex.cd, ex.cr, outputs="kc")
    with pytest.raises(ks.DimensionError):
        ks.synthesize_batch_fast(ex.arm, np.zeros((3, 5)), ex.kp, ex.cd, ex.cr)
    with pytest.raises(ks.KinestatError):
        ks.synthesize_batch_fast(ex.arm, ex.q[None, :], -ex.kp, ex.cd, ex.cr)
    Q = np.tile(ex.q, (2, 1))
    Q[1, 0] = np.nan
    with pytest.raises(ks.KinestatError):
        ks.synthesize_batch_fast(ex.arm, Q, ex.kp, ex.cd, ex.cr)


@pytest.mark.parametrize("arrangement", ["parallel", "serial"])
def test_fast_synthesizer_is_the_fast_path_validated_once(arrangement):
    ex = ks.examples.puma_verotti2016()
    fast = ks.FastSynthesizer(ex.arm, ex.kp, ex.cd, ex.cr, arrangement)
    assert repr(fast) == (f"FastSynthesizer(cd={ex.cd!r}, cr={ex.cr!r}, arrangement={arrangement!r}, "
                          "max_cond=10000.0)")
    rng = np.random.default_rng(11)
    Q = ex.q + rng.uniform(-0.8, 0.8, (64, 6))
    batch = fast.synthesize_batch(Q, outputs=("J", "Cp", "Kp", "Kc", "kc"))
    assert batch.ok.all()
    for i, q in enumerate(Q):
        one = fast.synthesize(q)
        ref = ks._native._synthesize_fast(ex.arm, q, ex.kp, ex.cd, ex.cr, arrangement)
        for name in ("J", "Cp", "Kp", "Kc", "kc"):
            # The same Rust call as the free function: bit for bit.
            assert np.array_equal(one[name], ref[name]), name
            # The batch runs packs of postures (fused multiply-adds where the CPU has them): within rounding.
            # Serial K_c = C_c⁻¹ inherits cond(C_c): compare against its scale.
            got, want = getattr(batch, name)[i], one[name]
            assert np.abs(got - want).max() <= 1e-10 * np.abs(want).max(), name
        assert one["cond_frobenius"] == ref["cond_frobenius"]
    same = ks.synthesize_batch_fast(ex.arm, Q, ex.kp, ex.cd, ex.cr, arrangement, outputs=("kc",))
    assert np.array_equal(same.kc, batch.kc)


def test_fast_synthesizer_refusals_and_validation():
    ex = ks.examples.puma_verotti2016()
    fast = ks.FastSynthesizer(ex.arm, ex.kp, ex.cd, ex.cr)
    with pytest.raises(ks.SingularPostureError):
        fast.synthesize(np.zeros(6))  # q5 = 0: wrist singular
    with pytest.raises(ks.DimensionError):
        fast.synthesize(np.zeros(5))
    with pytest.raises(ks.NonFiniteError):
        fast.synthesize(np.full(6, np.nan))
    with pytest.raises(ks.InvalidInputError):
        fast.synthesize_batch(ex.q[None, :], outputs=("K",))
    with pytest.raises(ks.InvalidInputError):
        fast.synthesize(ex.q, outputs="kc")
    for bad in (5, ["kc", 3], ["kc", "K"], [b"kc"]):
        with pytest.raises(ks.InvalidInputError):
            fast.synthesize(ex.q, outputs=bad)
    assert sorted(fast.synthesize(ex.q, outputs=iter(["Kp", "kc"]))) == ["Kp", "cond_frobenius", "kc"]
    assert sorted(fast.synthesize(ex.q, outputs=[])) == ["cond_frobenius"]
    lean = fast.synthesize(ex.q, outputs=("kc",))
    assert sorted(lean) == ["cond_frobenius", "kc"]
    assert np.array_equal(lean["kc"], fast.synthesize(ex.q)["kc"])
    with pytest.raises(ks.KinestatError):
        ks.FastSynthesizer(ex.arm, -ex.kp, ex.cd, ex.cr)
    with pytest.raises(ks.InvalidInputError):
        ks.FastSynthesizer(ex.arm, ex.kp, ex.cd, ex.cr, max_cond=-1.0)
    arm7 = ks.SerialChain.from_dh(np.zeros(7), np.full(7, 0.1), np.full(7, 0.5))
    with pytest.raises(ks.DimensionError):
        ks.FastSynthesizer(arm7, np.full(7, 100.0), ex.cd, ex.cr)


@pytest.mark.parametrize("arrangement", ["parallel", "serial"])
@pytest.mark.parametrize("n", [1, 3, 4, 41])
def test_fast_batch_writes_every_entry_of_every_output(arrangement, n):
    # The batch allocates its outputs with numpy.empty: every entry must be written, values for accepted
    # postures and NaN for refused ones. A sentinel in the caller's arrays shows any entry left unwritten
    # (partial packs of four, refusals in and out of a pack, every output).
    ex = ks.examples.puma_verotti2016()
    fast = ks.FastSynthesizer(ex.arm, ex.kp, ex.cd, ex.cr, arrangement=arrangement)
    rng = np.random.default_rng(n)
    Q = ex.q + rng.uniform(-1.0, 1.0, (n, 6))
    Q[::3, 4] = 0.0  # wrist singular: refused
    names = ("J", "Cp", "Kp", "Kc", "kc")
    sentinel = 7.77e300
    bufs = {name: np.full((n, 6, 6), sentinel) for name in names}
    res = fast.synthesize_batch(Q, outputs=names, out=bufs)
    fresh = fast.synthesize_batch(Q, outputs=names)
    assert not res.ok[::3].any() and (n < 2 or res.ok[1])
    for name in names:
        assert not (bufs[name] == sentinel).any(), name
        assert np.isnan(bufs[name][~res.ok]).all(), name
        assert np.isfinite(bufs[name][res.ok]).all(), name
        assert np.array_equal(bufs[name], getattr(fresh, name), equal_nan=True), name


def test_fast_batch_writes_into_the_callers_arrays():
    ex = ks.examples.puma_verotti2016()
    fast = ks.FastSynthesizer(ex.arm, ex.kp, ex.cd, ex.cr)
    rng = np.random.default_rng(5)
    Q = ex.q + rng.uniform(-1.0, 1.0, (37, 6))
    Q[3, 4] = 0.0  # refused: NaN rows in the caller's array too
    fresh = fast.synthesize_batch(Q, outputs=("Kp", "kc"))
    bufs = {"Kp": np.full((37, 6, 6), 7.0), "kc": np.empty((37, 6, 6))}
    res = fast.synthesize_batch(Q, outputs=("Kp", "kc"), out=bufs)
    assert res.Kp is bufs["Kp"] and res.kc is bufs["kc"]
    for name in ("Kp", "kc"):
        assert np.array_equal(bufs[name], getattr(fresh, name), equal_nan=True)
    assert np.isnan(bufs["kc"][3]).all() and not res.ok[3]
    # An output not in `out` is still allocated; an array for an output not asked for is left alone.
    spare = np.zeros((37, 6, 6))
    res = fast.synthesize_batch(Q, outputs=("kc", "J"), out={"kc": bufs["kc"], "Kc": spare})
    assert res.J.shape == (37, 6, 6) and not spare.any()
    with pytest.raises(ks.DimensionError):
        fast.synthesize_batch(Q, out={"kc": np.empty((36, 6, 6))})
    with pytest.raises(ks.InvalidInputError):
        fast.synthesize_batch(Q, out={"kc": np.empty((37, 6, 6), dtype=np.float32)})
    with pytest.raises(ks.InvalidInputError):
        fast.synthesize_batch(Q, out={"kc": np.empty((37, 6, 12))[:, :, ::2]})
    ro = np.empty((37, 6, 6))
    ro.flags.writeable = False
    with pytest.raises(ks.InvalidInputError):
        fast.synthesize_batch(Q, out={"kc": ro})
    same = np.empty((37, 6, 6))
    with pytest.raises(ks.InvalidInputError):
        fast.synthesize_batch(Q, outputs=("Kp", "kc"), out={"Kp": same, "kc": same})


def test_fast_batch_spanning_blocks_is_the_batch_of_its_pieces():
    # The binding runs a long batch in blocks of 16,384 postures (one small status buffer): refusals on
    # either side of a block boundary keep their indices, and every output is what shorter batches give.
    ex = ks.examples.puma_verotti2016()
    fast = ks.FastSynthesizer(ex.arm, ex.kp, ex.cd, ex.cr)
    rng = np.random.default_rng(3)
    n, block = 2 * 16_384 + 7, 16_384
    Q = ex.q + rng.uniform(-1.0, 1.0, (n, 6))
    singular = [0, block - 1, block, 2 * block - 1, 2 * block, n - 1]
    Q[singular, 4] = 0.0
    names = ("J", "Kp", "Kc", "kc")
    whole = fast.synthesize_batch(Q, outputs=names)
    refused = [i for i, _ in whole.errors]
    assert refused == np.flatnonzero(~whole.ok).tolist() and set(singular) <= set(refused)
    assert np.isnan(whole.cond_frobenius[refused]).all() and np.isfinite(whole.cond_frobenius[whole.ok]).all()
    pieces = []
    for start in range(0, n, 5_000):
        piece = fast.synthesize_batch(Q[start:start + 5_000], outputs=names)
        pieces += [(start + i, e) for i, e in piece.errors]
        assert np.array_equal(piece.ok, whole.ok[start:start + 5_000])
        assert np.array_equal(piece.cond_frobenius, whole.cond_frobenius[start:start + 5_000], equal_nan=True)
        for name in names:
            assert np.array_equal(getattr(piece, name), getattr(whole, name)[start:start + 5_000],
                                  equal_nan=True), name
    assert pieces == whole.errors
    # A Fortran-ordered Q is copied to rows first: the same results.
    fortran = fast.synthesize_batch(np.asfortranarray(Q), outputs=("kc",))
    assert np.array_equal(fortran.kc, whole.kc, equal_nan=True)
