"""Stiffness under load: the tangent stiffness of an arm that carries a wrench, and the load-aware synthesis.

An arm with total joint stiffness ``k`` holding a dead load ``w = [f; m]`` (constant in base axes; the force
applied at the tool point P, ``m`` a constant couple) moves under a small extra wrench ``δw`` by
``(k − G) δq = Jᵀ δw``, with ``G = ∂(J(q)ᵀ w)/∂q`` the geometric stiffness of the load (``G_ij = w · H[:, i, j]``,
``H`` the kinematic Hessian :meth:`SerialChain.hessian`). The tool shows the tangent compliance and stiffness
(the conservative congruence transformation of Chen & Kao 2000)::

    C_w = J (k − G)⁻¹ Jᵀ          K_w = C_w⁻¹   (= J⁻ᵀ (k − G) J⁻¹ for n = 6)

A pure force gives a symmetric ``K_w``; a constant couple is not conservative and gives it a skew part
(:class:`LoadedStiffness` has both). :func:`synthesize_preloaded` designs the control whose tangent compliance
*under a preload* is the isotropic target of Verotti et al. 2016, and the joint set-point ``q_e`` that puts the
loaded arm at the working posture ``q``.

All Cartesian matrices are linear-first, base axes, at the tool point P (the tip origin, or ``tool_point`` in
tip coordinates); a wrench is referred to P unless ``wrench_point`` (base coordinates) is given.

>>> import numpy as np, kinestat as ks
>>> ex = ks.examples.puma_verotti2016()
>>> push = [0, 0, -50.0, 0, 0, 0]          # 50 N straight down at the tool
>>> K = ks.loaded_stiffness(ex.arm, ex.q, ex.kp, push)             # the passive arm, k = diag(kp)
>>> bool(np.allclose(K, K.T, rtol=1e-9, atol=1e-6))                  # a pure force: symmetric
True
>>> C, C0 = (ks.loaded_compliance(ex.arm, ex.q, ex.kp, w) for w in (push, np.zeros(6)))
>>> round(float(C[0, 0] / C0[0, 0]), 2)                              # 11 % softer along x under the push
1.11
"""

from __future__ import annotations

from typing import Any, Optional

import numpy as np

from . import _native
from ._native import SerialChain
from .errors import SingularMatrixError

__all__ = [
    "LoadedStiffness",
    "PreloadedSynthesisResult",
    "loaded",
    "loaded_compliance",
    "loaded_compliance_batch",
    "loaded_stiffness",
    "loaded_stiffness_batch",
    "synthesize_preloaded",
]


LoadedStiffness = _native.LoadedStiffness
PreloadedSynthesisResult = _native.PreloadedSynthesisResult


def loaded(
    arm: SerialChain,
    q: Any,
    k: Any,
    wrench: Any,
    tool_point: Optional[Any] = None,
    *,
    wrench_point: Optional[Any] = None,
    max_cond: float = 1e12,
) -> LoadedStiffness:
    """Everything about the arm at ``q`` with total joint stiffness ``k`` (``(n,)`` diagonal or ``(n, n)``)
    under the dead load ``wrench`` ``[f; m]``: see :class:`LoadedStiffness`.

    Raises :class:`~kinestat.SingularMatrixError` (``kind="Buckling"``, ``e.cond``) when ``k − G`` is singular
    (``cond > max_cond``): the arm buckles under the load.

    >>> import kinestat as ks
    >>> arm = ks.SerialChain.from_dh([0.0], [1.0], [0.0])
    >>> s = ks.loaded(arm, [0.0], [100.0], [10.0, 0, 0, 0, 0, 0])   # pulled outwards: tension stiffens
    >>> float(s.G[0, 0]), float(s.tangent[0, 0])
    (-10.0, 110.0)
    >>> ks.loaded(arm, [0.0], [100.0], [-100.0, 0, 0, 0, 0, 0])     # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    kinestat.errors.SingularMatrixError: the loaded tangent k - G is singular (buckling under the load): ...
    """
    return _native._loaded_compliance(arm, q, k, wrench, tool_point, wrench_point=wrench_point, max_cond=max_cond)


def loaded_compliance(
    arm: SerialChain,
    q: Any,
    k: Any,
    wrench: Any,
    tool_point: Optional[Any] = None,
    *,
    wrench_point: Optional[Any] = None,
    max_cond: float = 1e12,
) -> np.ndarray:
    """The tangent compliance ``C_w = J (k − G)⁻¹ Jᵀ`` (6,6) at P under ``wrench`` (any number of joints).

    >>> import numpy as np, kinestat as ks
    >>> arm = ks.SerialChain.from_dh([0.0], [1.0], [0.0])
    >>> round(float(ks.loaded_compliance(arm, [0.0], [100.0], [10.0, 0, 0, 0, 0, 0])[1, 1]), 6)  # 1/110
    0.009091
    """
    return loaded(arm, q, k, wrench, tool_point, wrench_point=wrench_point, max_cond=max_cond).C


def loaded_stiffness(
    arm: SerialChain,
    q: Any,
    k: Any,
    wrench: Any,
    tool_point: Optional[Any] = None,
    *,
    wrench_point: Optional[Any] = None,
    max_cond: float = 1e12,
) -> np.ndarray:
    """The tangent stiffness ``K_w = C_w⁻¹`` (6,6) at P under ``wrench`` (``J⁻ᵀ (k − G) J⁻¹`` for six joints),
    with its skew part (``(K − Kᵀ)/2`` is the non-conservative effect of a couple; :func:`loaded` splits it).

    Raises :class:`~kinestat.SingularMatrixError` for buckling (``kind="Buckling"``) or when ``C_w`` is
    singular (``kind="NoCartesianStiffness"``: fewer than six joints, singular posture).

    >>> import numpy as np, kinestat as ks
    >>> ex = ks.examples.puma_verotti2016()
    >>> K = ks.loaded_stiffness(ex.arm, ex.q, ex.kp, [0, 0, -50.0, 2.0, 0, 0])   # a couple: not symmetric
    >>> bool(np.abs(K - K.T).max() > 1e-6 * np.abs(K).max())
    True
    """
    s = loaded(arm, q, k, wrench, tool_point, wrench_point=wrench_point, max_cond=max_cond)
    if s.K is None:
        raise SingularMatrixError(
            "the loaded compliance J (k - G)^-1 J^T is singular: no Cartesian stiffness",
            kind="NoCartesianStiffness",
        )
    return s.K


def loaded_compliance_batch(
    arm: SerialChain, Q: Any, k: Any, wrench: Any, tool_point: Optional[Any] = None, *, max_cond: float = 1e12
) -> np.ndarray:
    """:func:`loaded_compliance` for every row of ``Q`` ``(N, n)`` → ``(N, 6, 6)``, in parallel, GIL released.
    ``wrench`` ``[f; m]`` is the same push at each posture's tool point. The first failing posture raises.

    >>> import numpy as np, kinestat as ks
    >>> ex = ks.examples.puma_verotti2016()
    >>> C = ks.loaded_compliance_batch(ex.arm, np.stack([ex.q, ex.q]), ex.kp, [0, 0, -50.0, 0, 0, 0])
    >>> C.shape, bool(np.allclose(C[0], ks.loaded_compliance(ex.arm, ex.q, ex.kp, [0, 0, -50.0, 0, 0, 0])))
    ((2, 6, 6), True)
    """
    c, _ = _native._loaded_compliance_batch(arm, Q, k, wrench, tool_point, max_cond=max_cond)
    return c


def loaded_stiffness_batch(
    arm: SerialChain, Q: Any, k: Any, wrench: Any, tool_point: Optional[Any] = None, *, max_cond: float = 1e12
) -> np.ndarray:
    """:func:`loaded_stiffness` for every row of ``Q`` ``(N, n)`` → ``(N, 6, 6)``, in parallel, GIL released.

    >>> import numpy as np, kinestat as ks
    >>> ex = ks.examples.puma_verotti2016()
    >>> ks.loaded_stiffness_batch(ex.arm, np.stack([ex.q] * 3), ex.kp, np.zeros(6)).shape
    (3, 6, 6)
    """
    _, kk = _native._loaded_compliance_batch(arm, Q, k, wrench, tool_point, max_cond=max_cond)
    if kk is None:
        raise SingularMatrixError(
            "the loaded compliance is singular at some posture: no Cartesian stiffness",
            kind="NoCartesianStiffness",
        )
    return kk


def synthesize_preloaded(
    arm: SerialChain,
    q: Any,
    kp: Any,
    cd: float,
    cr: float,
    kind: str = "local",
    arrangement: str = "parallel",
    wrench: Optional[Any] = None,
    twist_axis_offset: Optional[Any] = None,
    *,
    preload: Any,
    wrench_point: Optional[Any] = None,
    tool_point: Optional[Any] = None,
    max_cond: float = 1e4,
    project_offset: bool = False,
    preload_point: Optional[Any] = None,
) -> PreloadedSynthesisResult:
    """:func:`kinestat.synthesize` (same arguments) for a working posture ``q`` *under* the dead load
    ``preload`` ``[f; m]`` (referred to the tool point P, or to ``preload_point`` in base coordinates).

    The control makes the tangent compliance at ``q`` under the preload equal to the target (every kind, both
    arrangements): with ``k_0`` the unloaded synthesis's total joint stiffness and ``G`` the preload's
    geometric stiffness, the total becomes ``k_0 + G`` (parallel ``k_c = k_c,0 + G``; serial
    ``c_c = (k_0 + G)⁻¹ − k_p⁻¹``). Set the joints at ``q_e``: the preload bends the arm onto ``q``. In the
    serial arrangement ``q_e`` is the control set-point behind both springs (the motor sits at
    ``q − k_p⁻¹ Jᵀ w_0``).

    Raises what :func:`kinestat.synthesize` raises, and :class:`~kinestat.SingularMatrixError` when
    ``k_0 + G`` (or serial ``C_c``) is singular.

    >>> import numpy as np, kinestat as ks
    >>> ex = ks.examples.puma_verotti2016()
    >>> r = ks.synthesize_preloaded(ex.arm, ex.q, ex.kp, ex.cd, ex.cr, preload=[0, 0, -50.0, 0, 0, 0])
    >>> r.target_residual < 1e-9, r.conservative, r.stable
    (True, True, True)
    >>> bool(np.allclose(r.kc, r.unloaded.kc + r.G))
    True
    """
    return _native._synthesize_preloaded(
        arm,
        q,
        kp,
        cd,
        cr,
        preload,
        kind=kind,
        arrangement=arrangement,
        wrench=wrench,
        twist_axis_offset=twist_axis_offset,
        wrench_point=wrench_point,
        tool_point=tool_point,
        max_cond=max_cond,
        project_offset=project_offset,
        preload_point=preload_point,
    )
