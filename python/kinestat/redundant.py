"""Redundant (7-DoF) arms: the self-motion stiffness as a design choice, and the 7-joint fast path.

For ``n > 6`` joints the target compliance fixes only part of the joint stiffness; the stiffness of the
self-motion, ``Nᵀ k N`` for an orthonormal basis ``N`` of the null space of ``J`` (``k = k_p + k_c`` in the
parallel arrangement), is free. ``ks.synthesize(..., nullspace_stiffness=k_n)`` sets it while the tool
compliance stays exactly the target. For 7 joints the Rust front door (``isocomp::synthesis::Synthesizer``)
runs a fixed-size engine (every kind, both arrangements, an optional ``nullspace_stiffness``); until
``ks.Synthesizer`` serves every joint count it is reached through the private ``_native._Synthesizer7``, with
``synthesize(q)`` and ``synthesize_batch(Q)`` over ``(N, 7)`` postures on every core.

Under a tool wrench ``w`` the joints move by ``δq = k⁻¹ Jᵀ w``; its self-motion part ``Nᵀ δq`` (the elbow
drift) is :func:`self_motion_drift`. In the parallel arrangement it is inversely proportional to the
requested self-motion stiffness.

>>> import numpy as np, kinestat as ks
>>> panda = ks.examples.panda()
>>> fast = ks._native._Synthesizer7(panda.arm, panda.kp, panda.cd, panda.cr, nullspace_stiffness=500.0)
>>> fast
_Synthesizer7(kind="local", arrangement="parallel", cd=0.001, cr=0.02, nullspace_stiffness=500)
>>> s = fast.synthesize(panda.q)
>>> round(s["self_motion_stiffness"], 6)
500.0
>>> out = fast.synthesize_batch(np.tile(panda.q, (1000, 1)))
>>> out["kc"].shape, bool(out["ok"].all())
((1000, 7, 7), True)
>>> res = ks.synthesize(panda.arm, panda.q, panda.kp, panda.cd, panda.cr, nullspace_stiffness=500.0)
>>> N = null_basis(res.J)
>>> drift = self_motion_drift(res.J, N, res.total, [10.0, 0, 0, 0, 0, 0])   # 10 N along x
>>> drift.shape
(1,)
"""

from __future__ import annotations

from typing import Any

import numpy as np

from . import _native

__all__ = ["null_basis", "self_motion_drift"]


def null_basis(J: Any) -> np.ndarray:
    """An orthonormal basis ``(n, n−6)`` of the null space of a rank-6 Jacobian ``J`` ``(6, n)``.

    From the Householder QR of ``Jᵀ`` (the basis the synthesis report uses; signs are the factorisation's).

    >>> import numpy as np, kinestat as ks
    >>> panda = ks.examples.panda()
    >>> J = panda.arm.jacobian(panda.q)
    >>> N = null_basis(J)
    >>> N.shape, bool(np.abs(J @ N).max() < 1e-14)
    ((7, 1), True)
    """
    return _native._null_basis(J)


def self_motion_drift(J: Any, basis: Any, k: Any, w: Any) -> np.ndarray:
    """The self-motion coordinates ``Nᵀ k⁻¹ Jᵀ w`` (rad) of the joint displacement under the tool wrench ``w``.

    ``J`` ``(6, n)`` at the tool point, ``basis`` ``N`` ``(n, n−6)`` (:func:`null_basis`), ``k`` the total
    joint stiffness ``(n, n)`` (``SynthesisResult.total``), ``w`` ``[f; m]`` at the tool point.

    >>> import numpy as np
    >>> J = np.hstack([np.eye(6), np.zeros((6, 1))])
    >>> N = np.eye(7)[:, 6:]
    >>> k = 100.0 * np.eye(7); k[0, 6] = k[6, 0] = 10.0
    >>> float(self_motion_drift(J, N, k, [1, 0, 0, 0, 0, 0])[0]) == -10.0 / 9900.0
    True
    """
    return _native._self_motion_drift(J, basis, k, w)
