"""Side-by-side benchmark of the 6-DoF PUMA control-stiffness synthesis (Verotti et al. 2016 §10-11).

    python python/bench/bench.py [--n 100000] [--single 2000] [--repeat 3] [--accuracy]

In one process, on identical postures, it times (best of ``--repeat``) kinestat's public names against their
peers and prints the ratios:

* batch (ns/posture): ``ks.synthesize_batch`` with its default outputs (``J, Kp, Kc, kc``), the same into
  reused arrays (``ks.Synthesizer.synthesize_batch(..., out=)``), and with ``outputs=("kc",)``, against the best
  numpy-batched implementations written here (stacked ``np.linalg.inv`` + matmul over ``(N, 6, 6)``): the same
  formulas as kinestat (one inverse of ``J``) and the textbook route (``inv(C_p)``);
* one posture per call: ``ks.synthesize`` and ``ks.Synthesizer.synthesize`` (each reading ``.kc``), numpy one
  posture at a time and -- when ``import pinocchio`` works -- Pinocchio ``computeFrameJacobian`` + the same numpy
  algebra; and the cost of a result's ``.report`` on first access (then cached) and on a later access.

Every baseline is checked numerically against kinestat before its time is printed (max relative difference
of ``K_p`` and ``k_c`` over the postures kinestat accepts), so the comparison is honest. Timings are reported,
never asserted. ``--accuracy`` adds the relative error of each route against a 50-digit mpmath reference for
postures approaching the wrist singularity (``q5 → 0``, ``cond(J)`` up to ~1e6).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path
from typing import Any, Callable, Dict, List, Optional, Tuple

import numpy as np

import kinestat as ks

# Verotti et al. 2016 Table 2 (standard DH), as in kinestat.examples.puma_verotti2016().
D = np.array([0.0, 0.0, 0.15, 0.4318, 0.0, 0.0])
A = np.array([0.0, 0.4318, 0.0203, 0.0, 0.0, 0.2])
ALPHA = np.radians([90.0, 0.0, -90.0, 90.0, -90.0, 0.0])
URDF = Path(__file__).resolve().parents[2] / "tests" / "data" / "puma.urdf"


def best(f: Callable[[], Any], repeat: int) -> Tuple[float, Any]:
    """Smallest wall-clock time of ``repeat`` runs, and the last result."""
    times, out = [], None
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = f()
        times.append(time.perf_counter() - t0)
    return min(times), out


def rel(a: np.ndarray, b: np.ndarray) -> float:
    """max |a - b| / max |b| (over all entries)."""
    return float(np.abs(a - b).max() / np.abs(b).max())


# ---------------------------------------------------------------------------------------------------------
# numpy baselines
# ---------------------------------------------------------------------------------------------------------
def np_jacobian_batch(Q: np.ndarray) -> np.ndarray:
    """Geometric Jacobian at the origin of DH frame 6, linear-first, for every row of ``Q`` (N, 6)."""
    n = Q.shape[0]
    R = np.broadcast_to(np.eye(3), (n, 3, 3)).copy()
    p = np.zeros((n, 3))
    zs, os_ = [], []
    ca, sa = np.cos(ALPHA), np.sin(ALPHA)
    for i in range(6):
        zs.append(R[:, :, 2].copy())
        os_.append(p.copy())
        c, s = np.cos(Q[:, i]), np.sin(Q[:, i])
        # A_i = Rz(θ) Tz(d) Tx(a) Rx(α): rotation Rz(θ) Rx(α), translation (a cos θ, a sin θ, d).
        M = np.empty((n, 3, 3))
        M[:, 0, 0], M[:, 0, 1], M[:, 0, 2] = c, -s * ca[i], s * sa[i]
        M[:, 1, 0], M[:, 1, 1], M[:, 1, 2] = s, c * ca[i], -c * sa[i]
        M[:, 2, 0], M[:, 2, 1], M[:, 2, 2] = 0.0, sa[i], ca[i]
        t = np.stack([A[i] * c, A[i] * s, np.full(n, D[i])], axis=1)
        p = p + np.einsum("nij,nj->ni", R, t)
        R = R @ M
    J = np.empty((n, 6, 6))
    for i in range(6):
        J[:, :3, i] = np.cross(zs[i], p - os_[i])
        J[:, 3:, i] = zs[i]
    return J


def np_synthesis_batch(J: np.ndarray, kp: np.ndarray, kt: np.ndarray) -> Dict[str, np.ndarray]:
    """kinestat's fast formulas, stacked: X = J⁻¹, K_p = Xᵀ k_p X, K_c = K_t − K_p, k_c = Jᵀ K_t J − k_p."""
    X = np.linalg.inv(J)
    Kp = np.matmul(X.transpose(0, 2, 1), kp[None, :, None] * X)
    Kc = np.diag(kt)[None] - Kp
    kc = np.matmul(J.transpose(0, 2, 1), kt[None, :, None] * J) - np.diag(kp)[None]
    cond_f = np.linalg.norm(J, axis=(1, 2)) * np.linalg.norm(X, axis=(1, 2))
    return {"Kp": Kp, "Kc": Kc, "kc": kc, "cond": cond_f}


def np_textbook_batch(J: np.ndarray, kp: np.ndarray, kt: np.ndarray) -> Dict[str, np.ndarray]:
    """Verotti et al. 2016 as written, stacked: C_p = J k_p⁻¹ Jᵀ, K_p = inv(C_p), K_c = K_t − K_p, k_c = Jᵀ K_c J."""
    Cp = np.matmul(J / kp[None, None, :], J.transpose(0, 2, 1))
    Kp = np.linalg.inv(Cp)
    Kc = np.diag(kt)[None] - Kp
    kc = np.matmul(J.transpose(0, 2, 1), np.matmul(Kc, J))
    return {"Kp": Kp, "Kc": Kc, "kc": kc}


def np_jacobian_one(q: np.ndarray) -> np.ndarray:
    """The same Jacobian for one posture, with 4×4 homogeneous matrices."""
    T = np.eye(4)
    z, o = [], []
    for i in range(6):
        z.append(T[:3, 2].copy())
        o.append(T[:3, 3].copy())
        c, s, ca, sa = np.cos(q[i]), np.sin(q[i]), np.cos(ALPHA[i]), np.sin(ALPHA[i])
        Ai = np.array(
            [
                [c, -s * ca, s * sa, A[i] * c],
                [s, c * ca, -c * sa, A[i] * s],
                [0.0, sa, ca, D[i]],
                [0.0, 0.0, 0.0, 1.0],
            ]
        )
        T = T @ Ai
    p = T[:3, 3]
    Z = np.array(z).T  # (3, 6): joint axes as columns
    R = p[:, None] - np.array(o).T  # (3, 6): P − o_i
    J = np.empty((6, 6))
    # z × r for all six columns at once (np.cross costs ~10 µs per call on 3-vectors).
    J[0] = Z[1] * R[2] - Z[2] * R[1]
    J[1] = Z[2] * R[0] - Z[0] * R[2]
    J[2] = Z[0] * R[1] - Z[1] * R[0]
    J[3:] = Z
    return J


def np_synthesis_one(J: np.ndarray, kp: np.ndarray, kt: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """Fast formulas for one posture: (K_p, k_c)."""
    X = np.linalg.inv(J)
    Kp = X.T @ (kp[:, None] * X)
    kc = J.T @ (kt[:, None] * J) - np.diag(kp)
    return Kp, kc


# ---------------------------------------------------------------------------------------------------------
# the benchmark
# ---------------------------------------------------------------------------------------------------------
def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--n", type=int, default=100_000, help="postures in the batch runs")
    ap.add_argument("--single", type=int, default=2000, help="postures in the one-call-per-posture runs")
    ap.add_argument("--repeat", type=int, default=3, help="runs per measurement (the best is reported)")
    ap.add_argument("--accuracy", action="store_true", help="also measure errors against mpmath")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)

    ex = ks.examples.puma_verotti2016()
    arm, kp, cd, cr = ex.arm, np.asarray(ex.kp, dtype=float), ex.cd, ex.cr
    kt = np.array([1 / cd] * 3 + [1 / cr] * 3)
    rng = np.random.default_rng(args.seed)
    Q = rng.uniform(-np.pi, np.pi, size=(args.n, 6))
    print(f"PUMA (Verotti et al. 2016 §11), local isotropy, parallel arrangement; {args.n} postures, "
          f"{os.cpu_count()} CPUs, numpy {np.__version__}, best of {args.repeat}")

    rows: List[Tuple[str, float, str]] = []  # (label, ns/posture, agreement note)

    # --- batch -------------------------------------------------------------------------------------------
    t_def, fb = best(lambda: ks.synthesize_batch(arm, Q, kp, cd, cr, on_error="mask"), args.repeat)
    ok = np.asarray(fb.ok)
    rows.append((f"ks.synthesize_batch, default outputs {fb.outputs}", t_def / args.n * 1e9,
                 f"{int(ok.sum())} accepted"))
    # The same with the caller's arrays reused from call to call (a sweep's loop): no fresh memory to zero.
    synth = ks.Synthesizer(arm, kp, cd, cr)
    reuse = {name: np.empty((args.n, 6, 6)) for name in fb.outputs}
    t_reuse, fr = best(lambda: synth.synthesize_batch(Q, out=reuse, on_error="mask"), args.repeat)
    same = all(np.array_equal(getattr(fr, k)[ok], getattr(fb, k)[ok]) for k in reuse)
    rows.append(("ks.Synthesizer.synthesize_batch, same outputs, out= reused", t_reuse / args.n * 1e9,
                 f"= fresh arrays: {same}"))
    t_kc, fkc = best(lambda: ks.synthesize_batch(arm, Q, kp, cd, cr, on_error="mask", outputs=("kc",)),
                     args.repeat)
    assert np.array_equal(fkc.kc[ok], fb.kc[ok])
    rows.append(('ks.synthesize_batch, outputs=("kc",)', t_kc / args.n * 1e9, "= default outputs"))
    # The memory floor of the default outputs: new arrays of the same shapes, every entry written once (no
    # arithmetic), kept alive as a result's are (so the allocator cannot hand back the pages it just wrote).
    # A batch that returns fresh arrays cannot be faster than this on this machine.
    def floor() -> List[np.ndarray]:
        arrays = [np.empty((args.n, 6, 6)) for _ in fb.outputs]
        for a in arrays:
            a.fill(1.0)
        return arrays

    t_floor, _ = best(floor, args.repeat)
    rows.append((f"  (floor: {len(fb.outputs)} new (N, 6, 6) arrays, each written once)",
                 t_floor / args.n * 1e9, "memory only"))

    # np.linalg.inv raises for a stack with one singular matrix: the numpy baselines run on the postures
    # kinestat accepts (kinestat's own time includes refusing the others).
    Qok = Q[ok]
    n_ok_b = len(Qok)

    def numpy_fast() -> Dict[str, np.ndarray]:
        return np_synthesis_batch(np_jacobian_batch(Qok), kp, kt)

    def numpy_textbook() -> Dict[str, np.ndarray]:
        return np_textbook_batch(np_jacobian_batch(Qok), kp, kt)

    t_np, nb = best(numpy_fast, args.repeat)
    d_j = rel(np_jacobian_batch(Qok), fb.J[ok])
    d_kp = rel(nb["Kp"], fb.Kp[ok])
    d_kc = rel(nb["kc"], fb.kc[ok])
    rows.append(("numpy batched, J⁻¹ route (same formulas)", t_np / n_ok_b * 1e9,
                 f"J {d_j:.1e}, Kp {d_kp:.1e}, kc {d_kc:.1e}"))
    t_tb, tb = best(numpy_textbook, args.repeat)
    # The textbook route loses ε·cond(J)² in K_p and k_c: compare where cond(J) < 1e3 only.
    well = fb.cond[ok] < 1e3
    d_tkp = rel(tb["Kp"][well], fb.Kp[ok][well])
    d_tkc = rel(tb["kc"][well], fb.kc[ok][well])
    rows.append(("numpy batched, textbook inv(C_p) route", t_tb / n_ok_b * 1e9,
                 f"Kp {d_tkp:.1e}, kc {d_tkc:.1e} (cond<1e3)"))
    best_np = min(t_np, t_tb) / n_ok_b * 1e9
    ref_batch = t_def / args.n * 1e9

    # --- single posture per call ----------------------------------------------------------------------------
    m = min(args.single, args.n)
    Qs = Q[:m]
    oks = ok[:m]
    Qgood = [q for q, good in zip(Qs, oks) if good]
    n_ok = len(Qgood)

    def loop_synthesize() -> List[Any]:
        return [ks.synthesize(arm, q, kp, cd, cr).kc for q in Qgood]

    def loop_synth() -> List[Any]:
        return [synth.synthesize(q).kc for q in Qgood]

    def loop_numpy() -> List[Any]:
        return [np_synthesis_one(np_jacobian_one(q), kp, kt)[1] for q in Qgood]

    ref_kc = fb.kc[:m][oks]
    rows_single: List[Tuple[str, float, str]] = []
    t1_call, kc1 = best(loop_synthesize, args.repeat)
    # The batch runs packs of postures with fused multiply-adds where the CPU has them: equal to the single
    # call within rounding (1e-12), not bit for bit.
    d_single = rel(np.array(kc1), ref_kc)
    assert d_single <= 1e-12, f"single call and batch differ by {d_single:.1e}"
    t1_obj, kco = best(loop_synth, args.repeat)
    rows_single.append(("ks.Synthesizer.synthesize(q).kc (validated once)", t1_obj / n_ok * 1e9,
                        f"= ks.synthesize: {np.array_equal(np.array(kco), np.array(kc1))}"))
    rows_single.append(("ks.synthesize(arm, q, ...).kc", t1_call / n_ok * 1e9,
                        f"vs batch kc rel diff {d_single:.1e}"))
    t1_np, kcn = best(loop_numpy, args.repeat)
    rows_single.append(("numpy one posture at a time", t1_np / n_ok * 1e9,
                        f"kc rel diff {rel(np.array(kcn), ref_kc):.1e}"))
    pin_note = ""
    t1_pin: Optional[float] = None
    try:
        import pinocchio as pin  # type: ignore[import-not-found]

        model = pin.buildModelFromUrdf(str(URDF))
        data = model.createData()
        fid = model.getFrameId("tool0")

        def loop_pin() -> List[Any]:
            out = []
            for q in Qgood:
                J = pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED)
                out.append(np_synthesis_one(J, kp, kt)[1])
            return out

        t1_pin, kcp = best(loop_pin, args.repeat)
        J0 = pin.computeFrameJacobian(model, data, Qs[0], fid, pin.LOCAL_WORLD_ALIGNED)
        d_pj = rel(J0, ks.synthesize(arm, Qs[0], kp, cd, cr, max_cond=1e12).J)
        rows_single.append((f"Pinocchio {pin.__version__} computeFrameJacobian + numpy", t1_pin / n_ok * 1e9,
                            f"J {d_pj:.1e}, kc rel diff {rel(np.array(kcp), ref_kc):.1e}"))
        t1_pinj, _ = best(
            lambda: [pin.computeFrameJacobian(model, data, q, fid, pin.LOCAL_WORLD_ALIGNED) for q in Qgood],
            args.repeat,
        )
        rows_single.append(("  (Pinocchio computeFrameJacobian alone)", t1_pinj / n_ok * 1e9, ""))
    except ImportError:
        pin_note = "Pinocchio not importable (pip install pin): skipped"

    # --- the report on first access (then cached) ---------------------------------------------------------------
    results = [synth.synthesize(q) for q in Qgood]
    t0 = time.perf_counter()
    first = [r.report for r in results]
    t_first = (time.perf_counter() - t0) / n_ok * 1e9
    t0 = time.perf_counter()
    again = [r.report for r in results]
    t_again = (time.perf_counter() - t0) / n_ok * 1e9
    assert all(a["all_checks_hold"] == b["all_checks_hold"] for a, b in zip(first, again))

    # --- table -------------------------------------------------------------------------------------------------
    w = 58
    print(f"\nbatch over {args.n} postures{'':>10}ns/posture   vs default batch   agreement with kinestat")
    for label, ns, note in rows:
        print(f"  {label:<{w}} {ns:10.0f}   {ns / ref_batch:8.1f}x        {note}")
    print(f"  => ks.synthesize_batch, default outputs: {best_np / ref_batch:.1f}x faster than the best numpy batch"
          " (target 15x)")
    print(f'  => ks.synthesize_batch, outputs=("kc",): {best_np / (t_kc / args.n * 1e9):.1f}x faster than the best'
          " numpy batch (target 25x)")
    print(f"  => the memory floor of the default outputs alone is {best_np / (t_floor / args.n * 1e9):.1f}x the best"
          " numpy batch")
    ref1 = t1_obj / n_ok * 1e9
    print(f"\none call per posture ({n_ok} postures){'':>20}ns/call   vs Synthesizer")
    for label, ns, note in rows_single:
        print(f"  {label:<{w}} {ns:10.0f}   {ns / ref1:8.1f}x        {note}")
    if t1_pin is not None:
        peer, peer_name = t1_pin / n_ok * 1e9, "Pinocchio + numpy"
    else:
        peer, peer_name = t1_np / n_ok * 1e9, "numpy one at a time"
    print(f"  => ks.synthesize is {peer / (t1_call / n_ok * 1e9):.1f}x faster than {peer_name} (target 8x)")
    print(f"  => ks.Synthesizer.synthesize is {peer / ref1:.1f}x faster than {peer_name} (target 10x)")
    if pin_note:
        print("  " + pin_note)
    print(f"\n.report of a result: first access {t_first:.0f} ns (computed, then cached), "
          f"later access {t_again:.0f} ns (a new dict from the cache)")

    if args.accuracy:
        accuracy(arm, kp, cd, cr, kt)
    return 0


def accuracy(arm: Any, kp: np.ndarray, cd: float, cr: float, kt: np.ndarray) -> None:
    """Relative errors of K_p and k_c against a 50-digit reference, approaching the wrist singularity."""
    try:
        import mpmath as mp  # type: ignore[import-untyped]
    except ImportError:
        print("\naccuracy: mpmath not importable, skipped")
        return
    mp.mp.dps = 50
    qe = np.radians([0.0, 15.0, -40.0, 30.0, 44.0, 66.0])
    print("\naccuracy vs 50-digit mpmath on the same J (max |error| / max |reference|)")
    print(f"  {'q5':>8} {'cond2(J)':>9} | {'ks Kp':>8} {'ks kc':>8} | {'np inv(J) kc':>12} |"
          f" {'np inv(Cp) Kp':>13} {'kc':>8}")
    for q5 in [0.77, 1e-1, 1e-2, 1e-3, 1e-4, 1e-5]:
        q = qe.copy()
        q[4] = q5
        f = ks.synthesize(arm, q, kp, cd, cr, max_cond=1e12)
        J = f.J
        cond = float(np.linalg.cond(J))
        Jm = mp.matrix(J.tolist())
        X = Jm**-1
        Kp_ref = X.T * mp.diag(kp.tolist()) * X
        kc_ref = Jm.T * (mp.diag(kt.tolist()) - Kp_ref) * Jm
        to_np = lambda M: np.array(M.tolist(), dtype=float)  # noqa: E731
        Kp_r, kc_r = to_np(Kp_ref), to_np(kc_ref)

        def err(a: np.ndarray, r: np.ndarray) -> float:
            return float(np.abs(a - r).max() / np.abs(r).max())

        nkp, nkc = np_synthesis_one(J, kp, kt)
        tb = np_textbook_batch(J[None], kp, kt)
        print(f"  {q5:8.0e} {cond:9.1e} | {err(f.Kp, Kp_r):8.1e} {err(f.kc, kc_r):8.1e} |"
              f" {err(nkc, kc_r):12.1e} | {err(tb['Kp'][0], Kp_r):13.1e} {err(tb['kc'][0], kc_r):8.1e}")


if __name__ == "__main__":
    sys.exit(main())
