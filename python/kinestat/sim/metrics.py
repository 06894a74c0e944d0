"""The response metrics of Verotti et al. 2016 §11.2 from a simulation (``|twist|/|load|``, the angle between
them, the cross-talk), beside the quasi-static solution."""

from __future__ import annotations

import math
from typing import Any, Dict, List, Optional, Sequence

import numpy as np
from numpy.typing import ArrayLike

from .quasistatic import PumaSetup, quasi_static
from .loads import LoadSequence
from .timedomain import SimulationResult


def _angle_deg(a: np.ndarray, b: np.ndarray) -> float:
    na, nb = float(np.linalg.norm(a)), float(np.linalg.norm(b))
    if na == 0.0 or nb == 0.0:
        return float("nan")
    return math.degrees(math.acos(max(-1.0, min(1.0, float(a @ b) / (na * nb)))))


def _response_metrics(load: np.ndarray, displacement: np.ndarray, rotation: np.ndarray) -> Dict[str, float]:
    f, m = load[:3], load[3:]
    is_force = bool(np.linalg.norm(f) > 0.0)
    main, cross, applied = (displacement, rotation, f) if is_force else (rotation, displacement, m)
    return {
        "ratio": float(np.linalg.norm(main) / np.linalg.norm(applied)),
        "angle_deg": _angle_deg(main, applied),
        "cross_talk": float(np.linalg.norm(cross)),
    }


def summarize(
    setup: PumaSetup,
    runs: Sequence[SimulationResult],
    sequence: LoadSequence,
    tool_point: Optional[ArrayLike] = None,
) -> List[Dict[str, Any]]:
    """For each load and each run: the static response at the end of the hold (MuJoCo) and the quasi-static
    solution, as ``ratio = |twist part|/|load|`` (m/N for a force, rad/(N m) for a moment), ``angle_deg``
    between them, ``cross_talk`` (|rotation| under a force in rad, |displacement| under a moment in m), and
    ``mujoco_vs_quasi_static`` = ``|x_mujoco − x_qs| / |x_qs|`` of the loaded part.
    """
    rows: List[Dict[str, Any]] = []
    for load in sequence.loads:
        w = np.asarray(load.wrench, dtype=float)
        row: Dict[str, Any] = {"load": load.label, "wrench": w.tolist()}
        for run in runs:
            k = setup.k_total if run.controlled else setup.k_passive
            qs = quasi_static(setup.arm, setup.q_e, k, w[:3], w[3:], tool_point)
            d_mj, r_mj = run.window_mean(*load.hold_window)
            main_mj = d_mj if load.is_force else r_mj
            main_qs = qs["displacement"] if load.is_force else qs["rotation"]
            entry = {
                "mujoco": _response_metrics(w, d_mj, r_mj),
                "quasi_static": _response_metrics(w, qs["displacement"], qs["rotation"]),
                "mujoco_vs_quasi_static": float(
                    np.linalg.norm(main_mj - main_qs) / np.linalg.norm(main_qs)
                ),
                "mujoco_displacement": d_mj.tolist(),
                "mujoco_rotation": r_mj.tolist(),
                "quasi_static_displacement": np.asarray(qs["displacement"]).tolist(),
                "quasi_static_rotation": np.asarray(qs["rotation"]).tolist(),
                "newton_iterations": int(qs["iterations"]),
            }
            row["with_control" if run.controlled else "without_control"] = entry
        rows.append(row)
    return rows


def format_summary(rows: Sequence[Dict[str, Any]], c_d: float, c_r: float) -> str:
    """The summary as a text table (one line per load and run)."""
    out = [
        f"targets: c_d = {c_d:.4g} m/N, c_r = {c_r:.4g} rad/(N m); static response = mean over the second half "
        "of each hold",
        f"{'load':<5} {'control':<8} {'|t|/|load| MJ':>14} {'QS':>12} {'angle° MJ':>10} {'QS':>8} "
        f"{'cross-talk MJ':>14} {'QS':>10} {'MJ vs QS':>9}",
    ]
    for row in rows:
        for key, name in (("with_control", "with"), ("without_control", "without")):
            if key not in row:
                continue
            e = row[key]
            mj, qs = e["mujoco"], e["quasi_static"]
            out.append(
                f"{row['load']:<5} {name:<8} {mj['ratio']:>14.5e} {qs['ratio']:>12.5e} "
                f"{mj['angle_deg']:>10.3f} {qs['angle_deg']:>8.3f} {mj['cross_talk']:>14.3e} "
                f"{qs['cross_talk']:>10.3e} {100 * e['mujoco_vs_quasi_static']:>8.3f}%"
            )
    out.append("units: ratio m/N (forces) or rad/(N m) (moments); cross-talk rad (forces) or m (moments)")
    return "\n".join(out)
