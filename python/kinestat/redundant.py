"""Redundant arms (n > 6): the null-space basis the self-motion stiffness is written in, and the elbow drift.

For ``n > 6`` joints the target compliance fixes only part of the joint stiffness; the stiffness of the
self-motion, ``Nᵀ k N`` for an orthonormal basis ``N`` of the null space of ``J`` (``k = k_p + k_c`` in the
parallel arrangement), is free. ``ks.synthesize(..., nullspace_stiffness=k_n)`` (and ``ks.synthesize_batch``,
``ks.Synthesizer``; a fixed-size engine for 7 joints) sets it while the tool compliance stays exactly the
target; ``SynthesisResult.self_motion_stiffness`` is the one that results, in the basis of :func:`null_basis`.

Under a tool wrench ``w`` the joints move by ``δq = k⁻¹ Jᵀ w``; its self-motion part ``Nᵀ δq`` (the elbow
drift) is :func:`self_motion_drift`. In the parallel arrangement it is inversely proportional to the
requested self-motion stiffness.

>>> import numpy as np, kinestat as ks
>>> panda = ks.examples.panda()
>>> res = ks.synthesize(panda.arm, panda.q, panda.kp, panda.cd, panda.cr, nullspace_stiffness=500.0)
>>> round(float(res.self_motion_stiffness[0, 0]), 6)
500.0
>>> N = null_basis(res.J)
>>> d500 = self_motion_drift(res.J, N, res.total, [0, 10.0, 0, 0, 0, 0])   # 10 N sideways
>>> stiff = ks.synthesize(panda.arm, panda.q, panda.kp, panda.cd, panda.cr, nullspace_stiffness=2000.0)
>>> d2000 = self_motion_drift(stiff.J, N, stiff.total, [0, 10.0, 0, 0, 0, 0])
>>> round(float(d500[0] / d2000[0]), 9)    # four times stiffer, a quarter of the drift
4.0
"""

from __future__ import annotations

from typing import Any

import numpy as np

from . import _native

__all__ = ["null_basis", "self_motion_drift"]


def null_basis(J: Any) -> np.ndarray:
    """An orthonormal basis ``(n, n−6)`` of the null space of a rank-6 Jacobian ``J`` ``(6, n)``.

    From the Householder QR of ``Jᵀ`` (the basis of ``nullspace_stiffness`` and ``self_motion_stiffness``;
    the signs are the factorisation's, and those two quantities do not depend on them for ``n = 7``).

    >>> import numpy as np, kinestat as ks
    >>> panda = ks.examples.panda()
    >>> J = panda.arm.jacobian(panda.q)
    >>> N = null_basis(J)
    >>> N.shape, bool(np.abs(J @ N).max() < 1e-14), bool(np.allclose(N.T @ N, np.eye(1)))
    ((7, 1), True, True)
    """
    return _native._null_basis(J)


def self_motion_drift(J: Any, basis: Any, k: Any, w: Any) -> np.ndarray:
    """The self-motion coordinates ``Nᵀ k⁻¹ Jᵀ w`` (rad) of the joint displacement under the tool wrench ``w``.

    ``J`` ``(6, n)`` at the tool point, ``basis`` ``N`` ``(n, n−6)`` (:func:`null_basis`), ``k`` the total
    joint stiffness ``(n, n)`` (``SynthesisResult.total``), ``w`` ``[f; m]`` at the tool point. Raises
    ``SingularMatrixError`` for a singular ``k``, ``DimensionError`` for shapes that do not fit.

    >>> import numpy as np
    >>> J = np.hstack([np.eye(6), np.zeros((6, 1))])
    >>> N = np.eye(7)[:, 6:]
    >>> k = 100.0 * np.eye(7); k[0, 6] = k[6, 0] = 10.0
    >>> float(self_motion_drift(J, N, k, [1, 0, 0, 0, 0, 0])[0]) == -10.0 / 9900.0
    True
    """
    return _native._self_motion_drift(J, basis, k, w)
