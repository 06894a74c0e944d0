"""Control-stiffness synthesis for isotropic compliance in SE(3) (Verotti et al. 2016 §9–10).

Given an arm, a posture ``q``, passive joint stiffnesses ``kp`` and the target coefficients ``cd`` (m/N) and
``cr`` (rad/(N m)), :func:`synthesize` computes the control stiffness that makes the tool-point compliance

- ``kind="local"``: ``C = diag(cd I, cr I)`` — displacement ∥ force and rotation ∥ moment (eq. 20);
- ``kind="screw"``: twist axis ∥ task-wrench axis, twist axis at ``twist_axis_offset`` r from P (eq. 39–40);
- ``kind="screw-a"``: twist axis on the task-wrench axis (eq. 46–47);
- ``kind="screw-b"``: common axis through P (eq. 48–49; the task wrench axis must pass through P),

with the control in ``arrangement="parallel"`` (``K = K_p + K_c``) or ``"serial"`` (``C = C_p + C_c``) with
the passive stiffness. The screw kinds need a task ``wrench`` ``[f; m]`` (referred to the tool point P, or to
``wrench_point`` in base coordinates); their targets are not symmetric, so the control is non-conservative —
the report says so.

Three names, one engine: :func:`synthesize` (one posture, a frozen :class:`SynthesisResult`),
:func:`synthesize_batch` (``N`` postures in parallel with the GIL released, a frozen :class:`BatchResult`) and
:class:`Synthesizer` (the inputs validated once, for control loops). A 6-joint arm runs the fixed-size engine
(one LU of ``J``, SIMD packs of postures in the batch), a 7-joint arm the fixed-size 7-joint engine (with the
self-motion stiffness ``nullspace_stiffness=`` as a parameter, :mod:`kinestat.redundant`); other arms the general
n-joint synthesis. The realised compliance ``C``, ``K``, the joint totals and the ``report`` are computed on first access.

All Cartesian matrices are linear-first, base axes, referred to the tool point P (the tip origin, or
``tool_point`` in tip coordinates).

>>> import kinestat as ks
>>> ex = ks.examples.puma_verotti2016()
>>> res = ks.synthesize(ex.arm, ex.q, ex.kp, ex.cd, ex.cr)
>>> round(float(res.Kp[0, 0]), 2), round(float(res.Kc[3, 3]), 2), round(float(res.kc[0, 3]), 2)
(22809.98, -2183.7, 524.0)
>>> res.report["all_checks_hold"], res.report["stable"]
(True, True)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Dict, Optional, Sequence, Tuple

import numpy as np

from . import _native
from ._native import BatchResult, SynthesisResult, Synthesizer, synthesize, synthesize_batch

__all__ = [
    "SynthesisResult",
    "BatchResult",
    "Synthesizer",
    "Classification",
    "synthesize",
    "synthesize_batch",
    "classify",
    "KINDS",
    "ARRANGEMENTS",
    "OUTPUTS",
    "BATCH_OUTPUTS",
]

#: The kinds of isotropic compliance accepted by :func:`synthesize`.
KINDS = ("local", "screw", "screw-a", "screw-b")
#: The arrangements of control and passive stiffness.
ARRANGEMENTS = ("parallel", "serial")
#: The matrices ``outputs=`` can name in :func:`synthesize` (all of them by default).
OUTPUTS = ("J", "Cp", "Kp", "Kc", "kc", "C", "K")
#: The matrices ``outputs=`` can name in :func:`synthesize_batch` (default ``J, Kp, Kc, kc``).
BATCH_OUTPUTS = ("J", "Cp", "Kp", "Kc", "kc")


@dataclass(frozen=True)
class Classification:
    """Which kinds of isotropic compliance hold for one wrench (:func:`classify`), and why.

    ``kinds`` lists the kinds that hold, among ``"e3"``, ``"local"``, ``"screw"``, ``"screw-a"``,
    ``"screw-b"``. Angles are in degrees in ``[0, 90]`` (``None`` where a vector is zero or an axis is missing),
    distances in metres; ``wrench`` and ``twist = C w`` are referred to the compliance's point.
    """

    kinds: Tuple[str, ...]
    wrench: np.ndarray = field(repr=False)
    twist: np.ndarray = field(repr=False)
    point: np.ndarray = field(repr=False)
    force_displacement_deg: Optional[float]
    moment_rotation_deg: Optional[float]
    axes_deg: Optional[float]
    axes_distance: Optional[float]
    wrench_axis_distance: Optional[float]
    twist_axis_distance: Optional[float]
    wrench_pitch: Optional[float]
    twist_pitch: Optional[float]

    def holds(self, kind: str) -> bool:
        """Whether ``kind`` (``"e3"``, ``"local"``, ``"screw"``, ``"screw-a"``, ``"screw-b"``) holds."""
        return kind.lower().replace("_", "-") in self.kinds


def _result_from_arguments(args: Tuple[Any, ...], kwargs: Dict[str, Any]) -> SynthesisResult:
    """Unpickle a :class:`SynthesisResult`: the call that made it (the engine is deterministic).

    >>> import pickle, kinestat as ks
    >>> ex = ks.examples.puma_verotti2016()
    >>> res = ks.synthesize(ex.arm, ex.q, ex.kp, ex.cd, ex.cr, outputs=("kc",))
    >>> back = pickle.loads(pickle.dumps(res))
    >>> back.outputs, bool((back.kc == res.kc).all())
    (('kc',), True)
    """
    return synthesize(*args, **kwargs)


def _classification(d: Dict[str, Any]) -> Classification:
    names = (("e3", "e3"), ("local", "local"), ("screw", "screw"), ("screw_a", "screw-a"), ("screw_b", "screw-b"))
    kinds = tuple(label for key, label in names if d[key])
    return Classification(
        kinds=kinds,
        wrench=d["wrench"],
        twist=d["twist"],
        point=d["point"],
        force_displacement_deg=d["force_displacement_deg"],
        moment_rotation_deg=d["moment_rotation_deg"],
        axes_deg=d["axes_deg"],
        axes_distance=d["axes_distance"],
        wrench_axis_distance=d["wrench_axis_distance"],
        twist_axis_distance=d["twist_axis_distance"],
        wrench_pitch=d["wrench_pitch"],
        twist_pitch=d["twist_pitch"],
    )


def classify(
    C: Any,
    w: Any,
    point: Optional[Sequence[float]] = None,
    *,
    wrench_point: Optional[Sequence[float]] = None,
    angle_tol_deg: Optional[float] = None,
    distance_tol: Optional[float] = None,
) -> Classification:
    """Which kinds of isotropic compliance the compliance ``C`` (6,6) shows for the wrench ``w`` (6,).

    ``C`` is referred to ``point`` (default the origin), ``w`` to ``wrench_point`` (default ``point``).
    Parallel means an angle ≤ ``angle_tol_deg`` (default 1e-4°), coincident a distance ≤ ``distance_tol``
    (default 1e-8 m).

    >>> import numpy as np, kinestat as ks
    >>> C = np.diag([2e-3] * 3 + [1.7e-3] * 3)
    >>> v = ks.classify(C, [1.0, 0, 0, 0, 0.5, 0])       # a force x and a moment y: skew axes
    >>> v.kinds, v.force_displacement_deg
    (('e3', 'local'), 0.0)
    >>> ks.classify(C, [0, 0, 1.0, 0, 0, 0.3]).kinds     # a wrench along its own axis through P
    ('e3', 'local', 'screw', 'screw-a', 'screw-b')
    """
    d = _native._classify(C, w, point, wrench_point, angle_tol_deg, distance_tol)
    return _classification(d)
