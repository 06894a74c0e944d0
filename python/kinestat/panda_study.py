"""The Franka Panda verified by simulation: isotropic tool compliance and a chosen elbow (self-motion) stiffness.

Two experiments on the Panda example (:func:`kinestat.examples.panda`) with the synthesized control of the
parallel arrangement, in MuJoCo (:func:`kinestat.sim.simulate`, the same model builder and loads as the PUMA
check of Verotti et al. 2016 §11.2) and quasi-statically (the Rust Newton solver):

* :func:`load_sequence_study` — the paper's load sequence (0.2 N along x, y, z, then 0.5 N m about x, y, z) at
  the nominal posture: ``|δp|/|F|`` against ``c_d``, the angle between displacement and force, the rotation
  under a force.
* :func:`elbow_drift_study` — a 10 N push at the flange for several self-motion stiffnesses ``k_n``
  (``ks.synthesize(..., nullspace_stiffness=k_n)``): the self-motion coordinate ``n̂ᵀ(q − q_e)`` (the elbow
  drift, ``n̂`` the unit null vector of ``J`` at ``q_e``) from MuJoCo and from the quasi-static solution,
  against the first-order prediction ``n̂ᵀ k⁻¹ Jᵀ w`` (:func:`kinestat.redundant.self_motion_drift`), which is
  inversely proportional to ``k_n``. The tool displacement is the same for every ``k_n``: only the elbow moves.

:func:`plot_study` draws both; ``kinestat panda-study [--plot study.png] [--json]`` runs it (:func:`main`, about
ten seconds). MuJoCo and matplotlib are the optional extra ``pip install kinestat[sim]``.

>>> import kinestat as ks
>>> from kinestat import panda_study
>>> setup = panda_study.panda_setup(nullspace_stiffness=2000.0)
>>> setup.arm.dof, round(setup.self_motion_stiffness, 6)
(7, 2000.0)
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence

import numpy as np

from . import sim
from .redundant import null_basis, self_motion_drift
from .synthesis import synthesize

__all__ = [
    "PandaSetup",
    "panda_setup",
    "load_sequence_study",
    "elbow_drift_study",
    "plot_study",
    "main",
    "PUSH",
    "DAMPING_FACTOR",
    "LINK_MASSES",
]

#: Joint damping as a fraction of ``k_p`` (s) and the link masses (kg) of the Panda's MuJoCo model. The Panda's
#: passive joint springs are some 20 times stiffer than the PUMA's while the controlled arm is as soft, so the
#: paper's damping ``1e-3·k_p`` would leave the soft modes of ``k_p + k_c`` (eigenvalues near 1 N m/rad) to
#: settle over tens of seconds; ``1e-5·k_p`` and links of 0.2 to 0.02 kg settle each hold to about 0.1 %.
DAMPING_FACTOR = 1e-5
LINK_MASSES = tuple(float(m) for m in 0.2 * np.linspace(1.0, 0.1, 7))

#: The push of the elbow-drift study: 10 N sideways (base y, out of the plane of the arm at its nominal
#: posture) at the flange, ``[f; m]`` in base axes. A push in that plane (x or z) moves no self-motion there,
#: by the symmetry of the posture.
PUSH = (0.0, 10.0, 0.0, 0.0, 0.0, 0.0)


@dataclass(frozen=True)
class PandaSetup(sim.PumaSetup):
    """:class:`kinestat.sim.PumaSetup` for the Panda: ``arm``, ``k_p``, ``q_e``, ``c_d``, ``c_r``, ``k_c``, and the
    self-motion stiffness ``n̂ᵀ (k_p + k_c) n̂`` that the control gives (N m/rad), the unit null vector ``null``
    of ``J(q_e)``."""

    self_motion_stiffness: float = 0.0
    null: np.ndarray = field(default_factory=lambda: np.zeros(7))


def panda_setup(nullspace_stiffness: Optional[float] = None) -> PandaSetup:
    """The Panda example with the synthesized local-isotropy control (parallel arrangement), with the
    self-motion stiffness ``nullspace_stiffness`` (N m/rad) or, for ``None``, what the synthesis leaves
    (``n̂ᵀ k_p n̂``)."""
    from .examples import panda

    ex = panda()
    res = synthesize(ex.arm, ex.q, ex.kp, ex.cd, ex.cr, nullspace_stiffness=nullspace_stiffness)
    n = null_basis(res.J)[:, 0]
    return PandaSetup(
        arm=ex.arm,
        k_p=np.asarray(ex.kp, float),
        q_e=np.asarray(ex.q, float),
        c_d=ex.cd,
        c_r=ex.cr,
        k_c=np.asarray(res.kc, float),
        self_motion_stiffness=float(res.report["self_motion_stiffness"][0, 0]),
        null=n,
    )


def load_sequence_study(
    force: float = 0.2, moment: float = 0.5, timestep: float = 2e-4
) -> Dict[str, Any]:
    """The paper's load sequence on the controlled Panda at its nominal posture (MuJoCo and quasi-static).

    Returns ``rows`` (:func:`kinestat.sim.summarize`, with control), ``run`` (the MuJoCo time histories) and
    the figures the check reads: ``ratio_error`` (max over the forces of ``| |δp|/|F| / c_d − 1 |``),
    ``force_angle_deg`` (max angle between displacement and force), ``rotation_under_force`` (max rad),
    ``moment_ratio_error`` and ``moment_angle_deg`` (the same for the moments against ``c_r``).
    """
    setup = panda_setup()
    seq = sim.paper_load_sequence(force=force, moment=moment)
    run = sim.simulate(setup.arm, setup.q_e, setup.k_p, setup.k_c, seq, timestep=timestep,
                       damping_factor=DAMPING_FACTOR, link_masses=LINK_MASSES)
    rows = sim.summarize(setup, [run], seq)
    forces = [r["with_control"]["mujoco"] for r in rows if r["load"].startswith("F")]
    moments = [r["with_control"]["mujoco"] for r in rows if r["load"].startswith("M")]
    return {
        "rows": rows,
        "run": run,
        "c_d": setup.c_d,
        "c_r": setup.c_r,
        "ratio_error": max(abs(f["ratio"] / setup.c_d - 1.0) for f in forces),
        "force_angle_deg": max(f["angle_deg"] for f in forces),
        "rotation_under_force": max(f["cross_talk"] for f in forces),
        "moment_ratio_error": max(abs(m["ratio"] / setup.c_r - 1.0) for m in moments),
        "moment_angle_deg": max(m["angle_deg"] for m in moments),
    }


def elbow_drift_study(
    stiffnesses: Sequence[float] = (500.0, 1000.0, 2000.0, 5000.0, 10000.0),
    push: Sequence[float] = PUSH,
    timestep: float = 2e-4,
    ramp: float = 0.4,
    hold: float = 1.6,
) -> List[Dict[str, Any]]:
    """The elbow drift ``n̂ᵀ(q − q_e)`` (rad) under the tool wrench ``push`` for each self-motion stiffness.

    One row per ``k_n``: ``nullspace_stiffness``, ``predicted`` (first order, ``n̂ᵀ k⁻¹ Jᵀ w``),
    ``quasi_static`` (the nonlinear equilibrium), ``mujoco`` (mean over the second half of the hold),
    ``tool_displacement`` (MuJoCo, m) and ``default`` (whether ``k_n`` is the synthesis' own, ``None`` passed).
    """
    w = np.asarray(push, dtype=float)
    load = sim.Load("push", tuple(float(x) for x in w), 0.1, ramp, hold)  # type: ignore[arg-type]
    seq = sim.LoadSequence((load,), load.end + 0.05)
    rows: List[Dict[str, Any]] = []
    for kn in [None, *stiffnesses]:
        setup = panda_setup(kn)
        J = setup.arm.jacobian(setup.q_e)
        k = setup.k_total
        predicted = float(self_motion_drift(J, setup.null[:, None], k, w)[0])
        qs = sim.quasi_static(setup.arm, setup.q_e, k, w[:3], w[3:])
        run = sim.simulate(setup.arm, setup.q_e, setup.k_p, setup.k_c, seq, timestep=timestep,
                           damping_factor=DAMPING_FACTOR, link_masses=LINK_MASSES)
        t0, t1 = load.hold_window
        sel = (run.t >= t0) & (run.t <= t1)
        q_mj = run.q[sel].mean(axis=0)
        d_mj, _ = run.window_mean(t0, t1)
        rows.append(
            {
                "nullspace_stiffness": setup.self_motion_stiffness,
                "default": kn is None,
                "predicted": predicted,
                "quasi_static": float(setup.null @ (np.asarray(qs["q"]) - setup.q_e)),
                "mujoco": float(setup.null @ (q_mj - setup.q_e)),
                "tool_displacement": d_mj.tolist(),
            }
        )
    return rows


def plot_study(load: Dict[str, Any], drift: Sequence[Dict[str, Any]], path: str) -> str:
    """Left: the Panda's tool displacement and rotation under the paper's load sequence (MuJoCo); right: the
    elbow drift against the self-motion stiffness, MuJoCo and quasi-static points on the predicted
    ``∝ 1/k_n`` line. Writes a PNG to ``path`` and returns it."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    run = load["run"]
    fig, axes = plt.subplots(1, 2, figsize=(14, 5.5))
    ax = axes[0]
    colors = ("tab:red", "tab:green", "tab:blue")
    for i, c in enumerate(colors):
        ax.plot(run.t, 1e3 * run.displacement[:, i], "-", color=c, lw=1.2, label=f"u{'xyz'[i]} (mm)")
        ax.plot(run.t, 1e3 * run.rotation[:, i], ":", color=c, lw=1.6, label=f"Θ{'xyz'[i]} (mrad)")
    ax.set_xlabel("time (s)")
    ax.set_title(
        f"Panda, 0.2 N / 0.5 N m load sequence: |δp|/|F| within {100 * load['ratio_error']:.3f} % of c_d, "
        f"angle ≤ {load['force_angle_deg']:.2g}°",
        fontsize=9,
    )
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, ncol=2)
    ax = axes[1]
    rows = sorted(drift, key=lambda r: r["nullspace_stiffness"])
    kn = np.array([r["nullspace_stiffness"] for r in rows])
    grid = np.geomspace(kn.min() / 1.5, kn.max() * 1.5, 100)
    c = rows[0]["predicted"] * rows[0]["nullspace_stiffness"]
    ax.loglog(grid, np.abs(c / grid) * 1e3, "-", color="0.4", label="prediction n̂ᵀ k⁻¹ Jᵀ w  (∝ 1/k_n)")
    ax.loglog(kn, [abs(r["mujoco"]) * 1e3 for r in rows], "o", color="tab:blue", label="MuJoCo")
    ax.loglog(kn, [abs(r["quasi_static"]) * 1e3 for r in rows], "x", color="tab:red", ms=9,
              label="quasi-static (Newton)")
    for r in rows:
        if r["default"]:
            ax.annotate("default (n̂ᵀ k_p n̂)", (r["nullspace_stiffness"], abs(r["mujoco"]) * 1e3),
                        textcoords="offset points", xytext=(8, 8), fontsize=8)
    ax.set_xlabel("self-motion stiffness k_n = n̂ᵀ k n̂ (N m/rad)")
    ax.set_ylabel("elbow drift |n̂ᵀ(q − q_e)| (mrad)")
    ax.set_title("10 N sideways push at the flange: elbow drift against nullspace_stiffness", fontsize=9)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main(argv: Optional[List[str]] = None) -> int:
    """``kinestat panda-study [--plot PNG] [--json]``: both experiments, their figures, optionally the plot.

    >>> main(["--help"])  # doctest: +ELLIPSIS
    usage: kinestat panda-study ...
    0
    """
    args_in = list(sys.argv[1:] if argv is None else argv)
    parser = argparse.ArgumentParser(
        prog="kinestat panda-study",
        description="The Franka Panda example with the synthesized local-isotropy control in MuJoCo: the "
        "load sequence of Verotti et al. 2016 §11.2, and the elbow drift under a 10 N push against the "
        "self-motion stiffness (nullspace_stiffness).",
    )
    parser.add_argument("--plot", metavar="PNG", help="write both experiments to this PNG file")
    parser.add_argument("--json", action="store_true", help="print the figures as JSON")
    try:
        args = parser.parse_args(args_in)
    except SystemExit as e:
        return int(e.code or 0)
    load = load_sequence_study()
    drift = elbow_drift_study()
    if args.plot:
        plot_study(load, drift, args.plot)
    figures = {k: v for k, v in load.items() if k not in ("rows", "run")}
    if args.json:
        print(json.dumps({"load_sequence": figures, "elbow_drift": drift, "plot": args.plot}, indent=2))
    else:
        print(
            f"load sequence (c_d = {load['c_d']:g} m/N, c_r = {load['c_r']:g} rad/(N m)): "
            f"| |dp|/|F| / c_d - 1 | <= {load['ratio_error']:.3e}, angle(dp, F) <= {load['force_angle_deg']:.3e} deg, "
            f"rotation under force <= {load['rotation_under_force']:.3e} rad, "
            f"| |theta|/|M| / c_r - 1 | <= {load['moment_ratio_error']:.3e}"
        )
        print(f"{'k_n (N m/rad)':>14} {'predicted':>12} {'quasi-static':>13} {'MuJoCo':>12}  (elbow drift, rad)")
        for r in drift:
            tag = "  (default)" if r["default"] else ""
            print(f"{r['nullspace_stiffness']:>14.6g} {r['predicted']:>12.5e} {r['quasi_static']:>13.5e} "
                  f"{r['mujoco']:>12.5e}{tag}")
        if args.plot:
            print(f"plot written to {args.plot}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
