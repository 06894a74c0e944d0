"""Plots (needs the optional extra ``kinestat[plot]``, i.e. matplotlib; never imported by the core).

The compliance ellipsoids of a 6×6 compliance ``C = [[A, D], [Dᵀ, B]]`` (linear-first, at the tool point):
the **translational** ellipsoid ``{A f : |f| = 1}`` (displacements of P under unit forces, metres) and the
**rotational** ellipsoid ``{B m : |m| = 1}`` (rotations under unit moments, radians). An isotropic (local)
compliance makes both spheres of radii ``c_d`` and ``c_r``.

>>> import numpy as np
>>> from kinestat.plot import ellipsoid_points
>>> x, y, z = ellipsoid_points(np.diag([1.0, 2.0, 3.0]), resolution=9)
>>> float(np.max(np.abs(z)))
3.0
"""

from __future__ import annotations

from typing import Any, Optional, Tuple

import numpy as np

__all__ = ["ellipsoid_points", "compliance_ellipsoids", "save_compliance_ellipsoids"]


def _pyplot() -> Any:
    try:
        import matplotlib.pyplot as plt
    except ImportError as e:  # pragma: no cover - exercised only without matplotlib
        raise ImportError(
            "kinestat plots need matplotlib: pip install 'kinestat[plot]'"
        ) from e
    return plt


def ellipsoid_points(m: Any, resolution: int = 24) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The image ``{M u : |u| = 1}`` of the unit sphere under the 3×3 map ``m``, as mesh grids ``(x, y, z)``."""
    m = np.asarray(m, dtype=np.float64)
    if m.shape != (3, 3):
        raise ValueError(f"ellipsoid map: expected shape (3, 3), found {m.shape}")
    u = np.linspace(0.0, 2.0 * np.pi, resolution)
    v = np.linspace(0.0, np.pi, resolution)
    sphere = np.stack(
        [np.outer(np.cos(u), np.sin(v)), np.outer(np.sin(u), np.sin(v)), np.outer(np.ones_like(u), np.cos(v))]
    )
    img = np.einsum("ij,jkl->ikl", m, sphere)
    return img[0], img[1], img[2]


def compliance_ellipsoids(
    C_before: Any,
    C_after: Any,
    title: Optional[str] = None,
    labels: Tuple[str, str] = ("passive $C_p$", "with control $C$"),
) -> Any:
    """A matplotlib figure with the translational and rotational compliance ellipsoids of two compliances.

    Translational in mm/N, rotational in mrad/(N m); ``C_before`` grey wireframe, ``C_after`` coloured surface.
    """
    plt = _pyplot()
    cb = np.asarray(C_before, dtype=np.float64)
    ca = np.asarray(C_after, dtype=np.float64)
    for name, c in (("C_before", cb), ("C_after", ca)):
        if c.shape != (6, 6):
            raise ValueError(f"{name}: expected shape (6, 6), found {c.shape}")
    fig = plt.figure(figsize=(11, 5))
    blocks = (
        ("translational  {A f : |f| = 1}  [mm/N]", slice(0, 3), 1e3),
        ("rotational  {B m : |m| = 1}  [mrad/(N m)]", slice(3, 6), 1e3),
    )
    for k, (name, s, scale) in enumerate(blocks):
        ax = fig.add_subplot(1, 2, k + 1, projection="3d")
        xb, yb, zb = ellipsoid_points(cb[s, s] * scale)
        xa, ya, za = ellipsoid_points(ca[s, s] * scale)
        ax.plot_wireframe(xb, yb, zb, color="0.55", linewidth=0.5, label=labels[0])
        ax.plot_surface(xa, ya, za, color="tab:blue", alpha=0.45, linewidth=0, label=labels[1])
        r = max(np.abs(v).max() for v in (xb, yb, zb, xa, ya, za))
        for setter in (ax.set_xlim, ax.set_ylim, ax.set_zlim):
            setter(-r, r)
        ax.set_box_aspect((1, 1, 1))
        ax.set_xlabel("x")
        ax.set_ylabel("y")
        ax.set_zlabel("z")
        ax.set_title(name, fontsize=10)
        ax.legend(loc="upper left", fontsize=8)
    if title:
        fig.suptitle(title)
    fig.tight_layout()
    return fig


def save_compliance_ellipsoids(path: str, C_before: Any, C_after: Any, title: Optional[str] = None) -> None:
    """Draw :func:`compliance_ellipsoids` and save it to ``path`` (format from the extension, e.g. ``.png``)."""
    plt = _pyplot()
    fig = compliance_ellipsoids(C_before, C_after, title=title)
    fig.savefig(path, dpi=120)
    plt.close(fig)
