"""The Fig. 9 (and Fig. 10) reproduction of Verotti et al. 2016."""

from __future__ import annotations

from typing import Optional, Sequence, Tuple

import numpy as np

from .timedomain import SimulationResult


def plot_fig9(
    runs: Sequence[SimulationResult],
    path: str,
    title: Optional[str] = None,
    t_range: Optional[Tuple[float, float]] = None,
) -> str:
    """Verotti et al. 2016 Fig. 9: tip displacement (top), rotation vector (middle) and loads (bottom) against time,
    with control (solid) and without (dashed). ``t_range`` zooms on a time window (Fig. 10 is the first load
    cycle). Writes a PNG to ``path`` and returns it."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    colors = ("tab:red", "tab:green", "tab:blue")
    fig, axes = plt.subplots(3, 1, figsize=(12, 9), sharex=True)
    for run in runs:
        style = "-" if run.controlled else "--"
        tag = "with k_c" if run.controlled else "without k_c"
        for i, c in enumerate(colors):
            axes[0].plot(run.t, 1e3 * run.displacement[:, i], style, color=c, lw=1.2,
                         label=f"u{'xyz'[i]} {tag}")
            axes[1].plot(run.t, 1e3 * run.rotation[:, i], style, color=c, lw=1.2,
                         label=f"Θ{'xyz'[i]} {tag}")
    base = runs[0]
    for i, c in enumerate(colors):
        axes[2].plot(base.t, base.wrench[:, i], "-", color=c, lw=1.2, label=f"F{'xyz'[i]} (N)")
        axes[2].plot(base.t, base.wrench[:, 3 + i], ":", color=c, lw=1.6, label=f"M{'xyz'[i]} (N m)")
    axes[0].set_ylabel("displacement u (mm)")
    axes[1].set_ylabel("rotation Θ (mrad)")
    axes[2].set_ylabel("load")
    axes[2].set_xlabel("time (s)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    if t_range is not None:
        axes[2].set_xlim(*t_range)
        for ax in axes:  # y limits from the data inside the window only
            ys = [
                line.get_ydata()[(line.get_xdata() >= t_range[0]) & (line.get_xdata() <= t_range[1])]
                for line in ax.get_lines()
            ]
            lo = min(float(np.min(y)) for y in ys if len(y))
            hi = max(float(np.max(y)) for y in ys if len(y))
            pad = 0.05 * (hi - lo) if hi > lo else 1.0
            ax.set_ylim(lo - pad, hi + pad)
    fig.suptitle(title or "PUMA static response (Verotti et al. 2016 Fig. 9): with control (solid), without (dashed)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
