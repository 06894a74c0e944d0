"""The PUMA example of Verotti et al. 2016 §11, its synthesized control, and the quasi-static equilibrium (solved
in Rust)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Dict, Optional

import numpy as np
from numpy.typing import ArrayLike

from .. import _native
from .._native import SerialChain


def local_isotropy_control(
    arm: SerialChain,
    q_e: ArrayLike,
    k_p: ArrayLike,
    c_d: float,
    c_r: float,
    tool_point: Optional[ArrayLike] = None,
) -> np.ndarray:
    """Joint control stiffness ``k_c`` (n×n) of the parallel arrangement for local isotropic compliance.

    Verotti et al. 2016 eq. 56–70: ``K_c = diag(I/c_d, I/c_r) − K_p`` with ``K_p = (J k_p⁻¹ Jᵀ)⁻¹``, then
    ``k_c = Jᵀ K_c J``, with ``J`` at the tool point: :func:`kinestat.synthesize` (the Rust synthesis).

    >>> import numpy as np
    >>> s = puma_setup()
    >>> round(float(s.k_c[0, 3]), 2), round(float(s.k_c[3, 3]), 2)   # Verotti et al. 2016 eq. 89
    (524.0, -163.36)
    """
    from ..synthesis import synthesize

    result = synthesize(
        arm,
        np.asarray(q_e, dtype=float),
        np.asarray(k_p, dtype=float),
        c_d,
        c_r,
        kind="local",
        arrangement="parallel",
        tool_point=None if tool_point is None else np.asarray(tool_point, dtype=float),
    )
    return np.array(result.kc, dtype=float)


@dataclass(frozen=True)
class PumaSetup:
    """Verotti et al. 2016 §11: the PUMA arm, ``k_p`` (N m/rad), ``q_e`` (rad), targets ``c_d``, ``c_r`` and ``k_c`` (eq. 89).

    ``k_total = diag(k_p) + k_c`` is the joint stiffness the controlled arm presents.
    """

    arm: SerialChain
    k_p: np.ndarray
    q_e: np.ndarray
    c_d: float
    c_r: float
    k_c: np.ndarray

    @property
    def k_total(self) -> np.ndarray:
        """``diag(k_p) + k_c``."""
        return np.asarray(np.diag(self.k_p) + self.k_c)

    @property
    def k_passive(self) -> np.ndarray:
        """``diag(k_p)``: the arm without control."""
        return np.diag(self.k_p)


def puma_setup() -> PumaSetup:
    """The §11 example, with ``k_c`` from :func:`local_isotropy_control`.

    >>> s = puma_setup()
    >>> s.arm.dof, s.c_d, s.c_r
    (6, 0.002, 0.0017)
    """
    from ..examples import puma_verotti2016

    ex = puma_verotti2016()
    kc = local_isotropy_control(ex.arm, ex.q, ex.kp, ex.cd, ex.cr)
    return PumaSetup(
        arm=ex.arm,
        k_p=np.asarray(ex.kp, float),
        q_e=np.asarray(ex.q, float),
        c_d=ex.cd,
        c_r=ex.cr,
        k_c=kc,
    )


# --------------------------------------------------------------------------------------------------------------
# Quasi-static solution (Rust)
# --------------------------------------------------------------------------------------------------------------


def quasi_static(
    arm: SerialChain,
    q_e: ArrayLike,
    k: np.ndarray,
    force: ArrayLike = (0.0, 0.0, 0.0),
    moment: ArrayLike = (0.0, 0.0, 0.0),
    tool_point: Optional[ArrayLike] = None,
    **solver: Any,
) -> Dict[str, Any]:
    """Nonlinear static equilibrium ``k (q − q_e) = J(q)ᵀ w`` (the Rust ``isocomp::equilibrium::solve``).

    ``force`` acts at the tool point (which moves with the tool), ``moment`` is a constant couple, both in base
    axes; ``tool_point`` is in tip-frame coordinates (default the tip origin). ``solver`` takes
    ``abs_tolerance``, ``rel_tolerance``, ``max_iterations``, ``load_steps``. Returns a dict with ``q``,
    ``displacement``, ``rotation``, ``reference_point``, ``tool_point``, ``iterations``, ``residual`` and
    ``linear`` (the first-order prediction ``C w`` as ``[δp; θ]``).

    >>> import numpy as np
    >>> arm = SerialChain.from_dh([0.0], [1.0], [0.0])
    >>> r = quasi_static(arm, [0.0], np.array([[10.0]]), moment=[0, 0, 1.0])
    >>> round(float(r["rotation"][2]), 12), r["iterations"]
    (0.1, 1)
    """
    q = np.asarray(q_e, dtype=float)
    kk = np.asarray(k, dtype=float)
    f = np.asarray(force, dtype=float)
    m = np.asarray(moment, dtype=float)
    out = dict(_native.equilibrium_solve(arm, q, kk, f, m, tool_point, **solver))
    out["linear"] = np.asarray(_native.equilibrium_linear_response(arm, q, kk, f, m, tool_point))
    return out
