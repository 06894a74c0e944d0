"""Isotropy under a preload: the unloaded synthesis against the load-aware one, by simulation.

The experiment of Verotti et al. 2016 §11.2 (small forces along each axis, the tool displacement read back),
run about a *preloaded* working posture: the PUMA of §11 pushes with ``w_0`` (default straight down at the
tool) at the posture ``q`` of the paper; each control is set at the joint set-point ``q_e`` that makes the
loaded arm settle at ``q``; then ``δf`` along x, y, z is added and the displacement ``δp`` from the loaded
posture measured. Isotropy means ``δp ∥ δf`` with ``|δp|/|δf| = c_d``.

* the **unloaded** synthesis (:func:`kinestat.synthesize`) is exact only for a vanishing load: the geometric
  stiffness ``G`` of the preload changes its compliance to ``J (k − G)⁻¹ Jᵀ``;
* the **load-aware** synthesis (:func:`kinestat.synthesize_preloaded`) includes ``G``.

:func:`preload_study` sweeps the preload magnitude with the nonlinear equilibrium solver (Rust, exact
tangent); :func:`mujoco_check` runs one magnitude in MuJoCo (``kinestat.sim``); :func:`plot_preload_study`
draws the angle and the ratio against the preload. Command line: ``kinestat simulate --preload 50
[--max 100] [--plot preload.png] [--json] [--no-mujoco]`` (:func:`main`).

>>> from kinestat import preload
>>> s = preload.preload_study(magnitudes=[0.0, 50.0])
>>> bool(s["aware_angle_deg"][1] < 0.15 < s["unloaded_angle_deg"][1])
True
"""

from __future__ import annotations

import argparse
import json
import sys
from typing import Any, Dict, List, Optional, Sequence

import numpy as np
from numpy.typing import ArrayLike

from . import examples
from ._native import SerialChain
from .loaded import synthesize_preloaded
from .synthesis import synthesize

__all__ = [
    "controls",
    "isotropy_errors",
    "main",
    "mujoco_check",
    "plot_preload_study",
    "preload_study",
    "settle",
]

_AXES = "xyz"


def _tool(arm: SerialChain, q: np.ndarray) -> np.ndarray:
    return np.asarray(arm.fk(q)[:3, 3])


def settle(arm: SerialChain, q_e: ArrayLike, k: np.ndarray, wrench: ArrayLike) -> np.ndarray:
    """The equilibrium posture of the arm set at ``q_e`` (total joint stiffness ``k``) under the dead load
    ``wrench`` ``[f; m]`` at the tool point (Newton, tight tolerances).

    >>> import numpy as np
    >>> arm = SerialChain.from_dh([0.0], [1.0], [0.0])
    >>> round(float(settle(arm, [0.0], np.array([[10.0]]), [0, 0, 0, 0, 0, 1.0])[0]), 12)
    0.1
    """
    from .sim import quasi_static

    w = np.asarray(wrench, dtype=float)
    r = quasi_static(arm, q_e, k, force=w[:3], moment=w[3:], abs_tolerance=1e-13, rel_tolerance=1e-14)
    return np.asarray(r["q"])


def isotropy_errors(
    arm: SerialChain,
    q_e: ArrayLike,
    k: np.ndarray,
    preload: ArrayLike,
    c_d: float,
    df: float = 0.2,
) -> Dict[str, Any]:
    """Set the arm at ``q_e``, apply ``preload``: the loaded posture ``q``. Then apply ``preload + δf e_i``
    (``|δf| = df`` N along x, y, z) and read ``δp`` from ``q``. Returns ``q``, ``dp`` (3,3) (row ``i`` for axis
    ``i``), the largest angle between ``δp`` and ``δf`` (``angle_deg``) and ``ratio_error = max | |δp|/(|δf|
    c_d) − 1 |``.

    >>> import numpy as np, kinestat as ks
    >>> ex = ks.examples.puma_verotti2016()
    >>> r = ks.synthesize(ex.arm, ex.q, ex.kp, ex.cd, ex.cr)
    >>> e = isotropy_errors(ex.arm, ex.q, r.total, np.zeros(6), ex.cd)
    >>> bool(e["angle_deg"] < 0.15 and e["ratio_error"] < 3e-3)      # the paper's case, no preload
    True
    """
    w0 = np.asarray(preload, dtype=float)
    q = settle(arm, q_e, k, w0)
    p = _tool(arm, q)
    dp = np.zeros((3, 3))
    angles, ratios = [], []
    for i in range(3):
        w = w0.copy()
        w[i] += df
        dp[i] = _tool(arm, settle(arm, q_e, k, w)) - p
        cos = dp[i, i] / np.linalg.norm(dp[i])
        angles.append(float(np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))))
        ratios.append(abs(float(np.linalg.norm(dp[i])) / (df * c_d) - 1.0))
    return {"q": q, "dp": dp, "angle_deg": max(angles), "ratio_error": max(ratios)}


def controls(
    arm: SerialChain,
    q: ArrayLike,
    kp: ArrayLike,
    c_d: float,
    c_r: float,
    preload: ArrayLike,
) -> Dict[str, Dict[str, np.ndarray]]:
    """The two controls at the working posture ``q`` under ``preload`` (parallel arrangement, local isotropy):
    ``{"unloaded": {...}, "aware": {...}}``, each with ``q_e`` (the set-point that settles at ``q``), ``kc``
    and ``total`` (the total joint stiffness).

    >>> import numpy as np, kinestat as ks
    >>> ex = ks.examples.puma_verotti2016()
    >>> c = controls(ex.arm, ex.q, ex.kp, ex.cd, ex.cr, [0, 0, -50.0, 0, 0, 0])
    >>> bool(np.allclose(c["aware"]["total"] - c["unloaded"]["total"], c["aware"]["G"]))
    True
    """
    qv = np.asarray(q, dtype=float)
    w0 = np.asarray(preload, dtype=float)
    aware = synthesize_preloaded(arm, qv, kp, c_d, c_r, preload=w0)
    u = aware.unloaded
    # The unloaded control's own set-point for the same working posture: total (q − q_e) = J(q)ᵀ w_0.
    q_e_u = qv - np.linalg.solve(u.total, u.J.T @ aware.preload)
    return {
        "unloaded": {"q_e": q_e_u, "kc": np.asarray(u.kc), "total": np.asarray(u.total)},
        "aware": {"q_e": aware.q_e, "kc": aware.kc, "total": aware.total, "G": aware.G},
    }


def preload_study(
    magnitudes: Sequence[float] = tuple(np.linspace(0.0, 100.0, 11)),
    direction: ArrayLike = (0.0, 0.0, -1.0),
    df: float = 0.2,
    progress: bool = False,
) -> Dict[str, Any]:
    """Sweep the preload magnitude on the PUMA example with the nonlinear equilibrium solver: for each
    ``|w_0|`` (N, force along ``direction`` at the tool), the isotropy errors of both controls
    (:func:`isotropy_errors`). Returns arrays over ``magnitude``: ``unloaded_angle_deg``,
    ``unloaded_ratio_error``, ``unloaded_min_tangent_eigenvalue`` (of ``sym(k − G)``: negative once the preload
    has made the unloaded control unstable), ``aware_angle_deg``, ``aware_ratio_error``, ``settle_error`` (max ``|q_s − q|``
    rad of the load-aware control), and ``c_d``, ``df``, ``direction``. ``progress`` shows a bar (tqdm).
    """
    ex = examples.puma_verotti2016()
    d = np.asarray(direction, dtype=float)
    d = d / np.linalg.norm(d)
    mags = np.asarray(magnitudes, dtype=float)
    out: Dict[str, List[float]] = {
        k: []
        for k in (
            "unloaded_angle_deg",
            "unloaded_ratio_error",
            "unloaded_min_tangent_eigenvalue",
            "aware_angle_deg",
            "aware_ratio_error",
            "settle_error",
        )
    }
    it: Any = mags
    if progress:
        try:
            from tqdm import tqdm

            it = tqdm(mags, desc="preload", unit="load")
        except ImportError:  # pragma: no cover - tqdm is in the [sim] extra
            pass
    for m in it:
        w0 = np.concatenate([m * d, np.zeros(3)])
        c = controls(ex.arm, ex.q, ex.kp, ex.cd, ex.cr, w0)
        for name in ("unloaded", "aware"):
            e = isotropy_errors(ex.arm, c[name]["q_e"], c[name]["total"], w0, ex.cd, df)
            out[f"{name}_angle_deg"].append(e["angle_deg"])
            out[f"{name}_ratio_error"].append(e["ratio_error"])
            if name == "aware":
                out["settle_error"].append(float(np.abs(e["q"] - ex.q).max()))
        # Is the unloaded control still stable under the preload? sym(k − G) at q.
        t = c["unloaded"]["total"] - c["aware"]["G"]
        out["unloaded_min_tangent_eigenvalue"].append(float(np.linalg.eigvalsh(0.5 * (t + t.T)).min()))
    res: Dict[str, Any] = {k: np.asarray(v) for k, v in out.items()}
    res.update(magnitude=mags, c_d=ex.cd, df=df, direction=d)
    return res


def mujoco_check(
    magnitude: float = 50.0,
    direction: ArrayLike = (0.0, 0.0, -1.0),
    df: float = 0.2,
    timestep: float = 5e-4,
) -> Dict[str, Dict[str, Any]]:
    """One preload in MuJoCo (:func:`kinestat.sim.simulate`), both controls: the preload is ramped in over
    1 s and held; ``δf`` along x, y, z follows, each ramped, held and lowered as in the paper's sequence. For
    each control: ``settle_error`` (max ``|q − q_work|`` rad before the first ``δf``), ``dp`` (3,3), the
    largest ``angle_deg`` and ``ratio_error`` (as :func:`isotropy_errors`). Needs the ``[sim]`` extra.
    """
    from .sim import Load, LoadSequence, simulate

    ex = examples.puma_verotti2016()
    d = np.asarray(direction, dtype=float)
    d = d / np.linalg.norm(d)
    w0 = np.concatenate([magnitude * d, np.zeros(3)])
    c = controls(ex.arm, ex.q, ex.kp, ex.cd, ex.cr, w0)
    ramp, hold, pause, t0 = 0.6, 1.6, 0.4, 2.5
    loads = []
    for i, axis in enumerate(_AXES):
        w = [0.0] * 6
        w[i] = df
        loads.append(Load(f"F{axis}", tuple(w), t0 + i * (2 * ramp + hold + pause), ramp, hold))  # type: ignore[arg-type]
    duration = loads[-1].end + pause
    pre = Load("preload", tuple(float(x) for x in w0), 0.2, 1.0, duration)  # type: ignore[arg-type]
    seq = LoadSequence((pre, *loads), duration)
    out: Dict[str, Dict[str, Any]] = {}
    for name in ("unloaded", "aware"):
        k_c = c[name]["kc"]
        r = simulate(ex.arm, c[name]["q_e"], ex.kp, k_c, seq, timestep=timestep)
        before = (t0 - pause, t0)
        sel = (r.t >= before[0]) & (r.t <= before[1])
        settle_err = float(np.abs(r.q[sel].mean(axis=0) - ex.q).max())
        dp = np.zeros((3, 3))
        angles, ratios = [], []
        for i, load in enumerate(loads):
            base, _ = r.window_mean(load.start - pause, load.start)
            held, _ = r.window_mean(*load.hold_window)
            dp[i] = held - base
            cos = dp[i, i] / np.linalg.norm(dp[i])
            angles.append(float(np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))))
            ratios.append(abs(float(np.linalg.norm(dp[i])) / (df * ex.cd) - 1.0))
        out[name] = {
            "settle_error": settle_err,
            "dp": dp,
            "angle_deg": max(angles),
            "ratio_error": max(ratios),
        }
    return out


def plot_preload_study(study: Dict[str, Any], path: Optional[str] = None, mujoco: Optional[Dict[str, Any]] = None) -> Any:
    """Angle between ``δp`` and ``δf`` and ``|δp|/(|δf| c_d)`` against the preload, both controls; MuJoCo
    points (from :func:`mujoco_check`) at their magnitude if given. Writes ``path`` if given; returns the
    figure. Needs matplotlib.
    """
    import matplotlib

    if path:
        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    m = study["magnitude"]
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(10, 4))
    for name, label, style in (("unloaded", "unloaded synthesis", "o-"), ("aware", "load-aware synthesis", "s-")):
        a1.plot(m, study[f"{name}_angle_deg"], style, label=label)
        a2.plot(m, 1.0 + np.asarray(study[f"{name}_ratio_error"]), style, label=label)
    if mujoco:
        for name, marker in (("unloaded", "x"), ("aware", "+")):
            mag = mujoco.get("magnitude", 50.0)
            a1.plot([mag], [mujoco[name]["angle_deg"]], marker, ms=12, color="k", label=f"MuJoCo, {name}")
            a2.plot([mag], [1.0 + mujoco[name]["ratio_error"]], marker, ms=12, color="k", label=f"MuJoCo, {name}")
    a1.set_yscale("log")
    a1.set_xlabel("preload |w0| (N)")
    a1.set_ylabel("max angle(δp, δf) (deg)")
    a1.set_title(f"PUMA, |δf| = {study['df']} N along x, y, z")
    a2.set_yscale("log")
    a2.set_xlabel("preload |w0| (N)")
    a2.set_ylabel("max |δp| / (|δf| c_d)  (worst axis: 1 + error)")
    a1.grid(True, which="both", alpha=0.3)
    a2.grid(True, which="both", alpha=0.3)
    a1.legend(fontsize=8)
    fig.tight_layout()
    if path:
        fig.savefig(path, dpi=120)
    return fig


def _table(study: Dict[str, Any]) -> str:
    lines = [
        f"{'|w0| N':>8} {'unloaded angle°':>16} {'unloaded ratio%':>16} {'aware angle°':>13} {'aware ratio%':>13}"
        f" {'settle rad':>11} {'unloaded min eig(k-G)':>22}"
    ]
    for i, m in enumerate(study["magnitude"]):
        lines.append(
            f"{m:8.1f} {study['unloaded_angle_deg'][i]:16.4f} {100 * study['unloaded_ratio_error'][i]:16.3f}"
            f" {study['aware_angle_deg'][i]:13.4f} {100 * study['aware_ratio_error'][i]:13.4f}"
            f" {study['settle_error'][i]:11.2e} {study['unloaded_min_tangent_eigenvalue'][i]:22.2f}"
        )
    return "\n".join(lines)


def _jsonable(x: Any) -> Any:
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, dict):
        return {k: _jsonable(v) for k, v in x.items()}
    return x


def main(argv: Optional[List[str]] = None) -> int:
    """``kinestat simulate --preload F [--max 100] [--steps 11] [--df 0.2] [--plot PNG] [--json] [--no-mujoco]``:
    the preload study on the PUMA example (table or JSON), with a MuJoCo check at ``F`` N.

    >>> main(["--help"])  # doctest: +ELLIPSIS
    usage: kinestat simulate --preload ...
    0
    """
    args_in = list(sys.argv[1:] if argv is None else argv)
    if args_in[:1] == ["simulate"]:
        args_in = args_in[1:]
    parser = argparse.ArgumentParser(
        prog="kinestat simulate --preload",
        description="Isotropy of the PUMA example's compliance about a preloaded posture: the unloaded synthesis "
        "against the load-aware one, |df| along x, y, z on top of the preload (nonlinear equilibrium, and MuJoCo).",
    )
    parser.add_argument("--preload", type=float, required=True, help="preload magnitude for the MuJoCo check, N")
    parser.add_argument("--max", type=float, default=100.0, help="largest preload of the sweep, N (default 100)")
    parser.add_argument("--steps", type=int, default=11, help="preloads in the sweep (default 11)")
    parser.add_argument("--df", type=float, default=0.2, help="probe force, N (default 0.2)")
    parser.add_argument(
        "--direction", type=float, nargs=3, default=(0.0, 0.0, -1.0), help="preload force direction (default 0 0 -1)"
    )
    parser.add_argument("--plot", metavar="PNG", help="write the figure to this PNG file")
    parser.add_argument("--json", action="store_true", help="print the results as JSON")
    parser.add_argument("--no-mujoco", action="store_true", help="skip the MuJoCo check")
    try:
        args = parser.parse_args(args_in)
    except SystemExit as e:
        return int(e.code or 0)
    mags = sorted(set(np.linspace(0.0, args.max, max(args.steps, 2)).tolist() + [args.preload]))
    study = preload_study(mags, args.direction, args.df, progress=not args.json)
    mj: Optional[Dict[str, Any]] = None
    if not args.no_mujoco:
        mj = dict(mujoco_check(args.preload, args.direction, args.df))
        mj["magnitude"] = args.preload
    if args.plot:
        plot_preload_study(study, args.plot, mj)
    if args.json:
        print(json.dumps(_jsonable({"study": study, "mujoco": mj, "plot": args.plot}), indent=2))
    else:
        print(_table(study))
        if mj is not None:
            for name in ("unloaded", "aware"):
                r = mj[name]
                print(
                    f"MuJoCo {args.preload:g} N, {name}: settles at q to {r['settle_error']:.2e} rad, angle "
                    f"{r['angle_deg']:.4f}°, |δp|/|δf| off c_d by {100 * r['ratio_error']:.4f} %"
                )
        if args.plot:
            print(f"plot written to {args.plot}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
