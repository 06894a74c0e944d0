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
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np

from . import _native
from ._native import SerialChain
from .errors import InvalidInputError

__all__ = [
    "SynthesisResult",
    "BatchResult",
    "Classification",
    "synthesize",
    "synthesize_batch",
    "synthesize_batch_fast",
    "FastBatchResult",
    "classify",
    "KINDS",
    "ARRANGEMENTS",
]

#: The kinds of isotropic compliance accepted by :func:`synthesize`.
KINDS = ("local", "screw", "screw-a", "screw-b")
#: The arrangements of control and passive stiffness.
ARRANGEMENTS = ("parallel", "serial")


@dataclass(frozen=True, repr=False)
class SynthesisResult:
    """The result of :func:`synthesize` (all arrays float64; Cartesian ones linear-first at the tool point).

    ``J`` (6,n) Jacobian at P; ``point`` P in base coordinates; ``Cp``/``Kp`` passive Cartesian compliance and
    stiffness; ``Kc`` Cartesian control stiffness and ``Cc`` its compliance (``None`` if singular, parallel);
    ``K``/``C`` the resulting stiffness and the compliance realised from joint space; ``K_target``/``C_target``;
    ``kp``/``kc`` passive and control joint stiffness (n,n); ``cc`` serial joint control compliance;
    ``total`` total joint stiffness; ``report`` a dict of checks (``jacobian_cond``, ``target_residual``,
    ``checks``, ``all_checks_hold``, ``joint_sym_eigenvalues``, ``stable``, ``non_conservative`` ...).
    """

    J: np.ndarray
    point: np.ndarray
    Cp: np.ndarray
    Kp: np.ndarray
    Kc: np.ndarray
    Cc: Optional[np.ndarray]
    K: np.ndarray
    C: np.ndarray
    K_target: np.ndarray
    C_target: np.ndarray
    kp: np.ndarray
    kc: np.ndarray
    cc: Optional[np.ndarray]
    total: np.ndarray
    report: Dict[str, Any] = field(default_factory=dict)

    def __repr__(self) -> str:
        r = self.report
        return (
            f"SynthesisResult(kind={r.get('kind')!r}, arrangement={r.get('arrangement')!r}, "
            f"dof={r.get('dof')}, cond(J)={r.get('jacobian_cond', float('nan')):.4g}, "
            f"residual={r.get('target_residual', float('nan')):.3g}, "
            f"all_checks_hold={r.get('all_checks_hold')}, stable={r.get('stable')}, "
            f"non_conservative={r.get('non_conservative')})"
        )

    def to_dict(self) -> Dict[str, Any]:
        """Plain nested lists/floats (JSON-ready): ``J, point, Cp, Kp, Kc, Cc, K, C, ..., report``."""
        return {k: _jsonable(getattr(self, k)) for k in self.__dataclass_fields__}


@dataclass(frozen=True, repr=False)
class BatchResult:
    """The result of :func:`synthesize_batch` over ``N`` postures: stacked arrays.

    ``J`` (N,6,n); ``Cp, Kp, Kc, K, C`` (N,6,6); ``kc, total`` (N,n,n); ``point`` (N,3); report scalars
    ``jacobian_cond, target_residual, min_joint_eigenvalue`` (N,) and flags ``stable, all_checks_hold,
    non_conservative, ok`` (N,) bool; ``errors`` the message of each failed posture (``None`` where ``ok``;
    failures only appear with ``on_error="mask"``, their rows are NaN).
    """

    J: np.ndarray
    point: np.ndarray
    Cp: np.ndarray
    Kp: np.ndarray
    Kc: np.ndarray
    K: np.ndarray
    C: np.ndarray
    kc: np.ndarray
    total: np.ndarray
    jacobian_cond: np.ndarray
    target_residual: np.ndarray
    min_joint_eigenvalue: np.ndarray
    stable: np.ndarray
    all_checks_hold: np.ndarray
    non_conservative: np.ndarray
    ok: np.ndarray
    errors: List[Optional[str]]
    kind: str
    arrangement: str

    def __len__(self) -> int:
        return int(self.ok.shape[0])

    def __repr__(self) -> str:
        return (
            f"BatchResult(N={len(self)}, dof={self.kc.shape[1]}, kind={self.kind!r}, "
            f"arrangement={self.arrangement!r}, ok={int(self.ok.sum())}/{len(self)})"
        )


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


def _jsonable(x: Any) -> Any:
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, dict):
        return {k: _jsonable(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_jsonable(v) for v in x]
    if isinstance(x, (np.floating, np.integer, np.bool_)):
        return x.item()
    return x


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


def synthesize(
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
    wrench_point: Optional[Any] = None,
    tool_point: Optional[Any] = None,
    max_cond: float = 1e4,
    project_offset: bool = False,
    nullspace_stiffness: Optional[Any] = None,
) -> SynthesisResult:
    """Synthesise the control stiffness giving ``arm`` at posture ``q`` (rad) an isotropic compliance.

    ``kp``: passive joint stiffness, ``(n,)`` for ``diag(kp)`` or a symmetric positive-definite ``(n, n)``.
    ``cd`` m/N, ``cr`` rad/(N m). ``kind`` in :data:`KINDS`, ``arrangement`` in :data:`ARRANGEMENTS`.
    ``wrench``: the task wrench ``[f; m]`` (6,) of the screw kinds, referred to the tool point P (or to
    ``wrench_point``, base coordinates). ``twist_axis_offset``: r (3,), base axes, from P, ⊥ f (kind
    ``"screw"``; ``project_offset=True`` projects it). ``tool_point``: P in tip coordinates (default the tip
    origin). Postures with ``cond(J) > max_cond`` are refused.

    Redundant arms (n > 6): ``nullspace_stiffness`` (a float ``k_n`` or an ``(n−6, n−6)`` SPD array, N m/rad)
    sets the self-motion stiffness ``Nᵀ k N`` (``N`` an orthonormal null basis of ``J``, ``k`` the total joint
    stiffness) while ``C`` stays the target; ``report["self_motion_stiffness"]`` gives the result either way
    (``None`` for n = 6, where passing ``nullspace_stiffness`` raises :class:`~kinestat.DimensionError`).

    Raises :class:`~kinestat.SingularPostureError` (near-singular posture, ``e.cond``),
    :class:`~kinestat.SingularMatrixError` (serial: ``C_c`` singular), :class:`~kinestat.DimensionError`,
    :class:`~kinestat.NonFiniteError`, :class:`~kinestat.InvalidInputError` (``kp``, ``cd``, ``cr`` ≤ 0,
    unknown kind, missing wrench), :class:`~kinestat.DegenerateGeometryError` (zero/pure-couple/zero-pitch
    task wrench, offset not ⊥ f, screw-B axis not through P).

    >>> import numpy as np, kinestat as ks
    >>> ex = ks.examples.puma_verotti2016()
    >>> res = ks.synthesize(ex.arm, ex.q, ex.kp, ex.cd, ex.cr)
    >>> bool(np.allclose(res.C, np.diag([2e-3] * 3 + [1.7e-3] * 3), atol=1e-12))
    True
    >>> ks.synthesize(ex.arm, np.zeros(6), ex.kp, ex.cd, ex.cr)
    Traceback (most recent call last):
    ...
    kinestat.errors.SingularPostureError: posture too close to a singularity: cond(J) = inf > 1.000e4
    >>> panda = ks.examples.panda()
    >>> res = ks.synthesize(panda.arm, panda.q, panda.kp, panda.cd, panda.cr, nullspace_stiffness=2000.0)
    >>> round(float(res.report["self_motion_stiffness"][0, 0]), 6), res.report["target_residual"] < 1e-12
    (2000.0, True)
    """
    options: Dict[str, Any] = dict(
        kind=kind, arrangement=arrangement, wrench=wrench, twist_axis_offset=twist_axis_offset,
        wrench_point=wrench_point, tool_point=tool_point, max_cond=float(max_cond),
        project_offset=bool(project_offset),
    )
    if nullspace_stiffness is None:
        d = _native._synthesize(arm, q, kp, float(cd), float(cr), **options)
    else:
        d = _native._synthesize_nullspace(arm, q, kp, float(cd), float(cr), nullspace_stiffness, **options)
    return SynthesisResult(**d)


def synthesize_batch(
    arm: SerialChain,
    Q: Any,
    kp: Any,
    cd: float,
    cr: float,
    kind: str = "local",
    arrangement: str = "parallel",
    wrench: Optional[Any] = None,
    twist_axis_offset: Optional[Any] = None,
    *,
    wrench_point: Optional[Any] = None,
    tool_point: Optional[Any] = None,
    max_cond: float = 1e4,
    project_offset: bool = False,
    on_error: str = "raise",
) -> BatchResult:
    """:func:`synthesize` for every row of ``Q`` ``(N, n)``, in parallel over postures, GIL released.

    Same arguments as :func:`synthesize` (a ``wrench`` without ``wrench_point`` is referred to each posture's
    own tool point). ``on_error="raise"`` raises the first failing posture's exception, with ``e.index``;
    ``"mask"`` returns NaN rows, ``ok == False`` and the message in ``errors`` for failed postures.

    >>> import numpy as np, kinestat as ks
    >>> ex = ks.examples.puma_verotti2016()
    >>> bat = ks.synthesize_batch(ex.arm, np.stack([ex.q, np.zeros(6)]), ex.kp, ex.cd, ex.cr, on_error="mask")
    >>> bat.Kc.shape, bat.kc.shape, bat.ok.tolist()
    ((2, 6, 6), (2, 6, 6), [True, False])
    >>> round(float(bat.Kc[0, 0, 0]), 2)
    -22309.98
    """
    d = _native._synthesize_batch(
        arm,
        Q,
        kp,
        float(cd),
        float(cr),
        kind,
        arrangement,
        wrench,
        twist_axis_offset,
        wrench_point,
        tool_point,
        float(max_cond),
        bool(project_offset),
        on_error,
    )
    return BatchResult(**d)


#: The arrays :func:`synthesize_batch_fast` can return.
FAST_OUTPUTS = ("J", "Cp", "Kp", "Kc", "kc")


@dataclass(frozen=True, repr=False)
class FastBatchResult:
    """The result of :func:`synthesize_batch_fast` over ``N`` postures.

    ``arrays`` maps each requested name (``J, Cp, Kp, Kc, kc``) to an ``(N, 6, 6)`` array, NaN rows where a
    posture was refused; ``ok (N,)`` bool; ``cond_frobenius (N,)`` the bound ``‖J‖_F ‖J⁻¹‖_F ≥ cond₂(J)`` (NaN
    where refused); ``errors`` the ``(index, message)`` of each refused posture. Items are also attributes.
    """

    arrays: Dict[str, np.ndarray]
    ok: np.ndarray
    cond_frobenius: np.ndarray
    errors: List[Tuple[int, str]]

    def __getattr__(self, name: str) -> np.ndarray:
        arrays: Dict[str, np.ndarray] = object.__getattribute__(self, "arrays")
        if name in arrays:
            return arrays[name]
        raise AttributeError(name)

    def __len__(self) -> int:
        return int(self.ok.shape[0])

    def __repr__(self) -> str:
        return (f"FastBatchResult(N={len(self)}, outputs={sorted(self.arrays)}, "
                f"refused={int((~self.ok).sum())})")


def synthesize_batch_fast(
    arm: SerialChain,
    Q: Any,
    kp: Any,
    cd: float,
    cr: float,
    arrangement: str = "parallel",
    *,
    tool_point: Optional[Any] = None,
    max_cond: float = 1e4,
    outputs: Sequence[str] = ("kc",),
) -> FastBatchResult:
    """Local isotropic compliance for a 6-DoF arm at every row of ``Q`` (N, 6): the allocation-free fixed-size
    path (``isocomp::fast``), structure-of-arrays, rayon over postures with the GIL released.

    Only the arrays named in ``outputs`` are computed. Refused postures (cond(J) > ``max_cond``) are NaN rows
    with ``ok == False``; nothing is raised per posture. Compared with :func:`synthesize_batch` it returns no
    report, and its ``K_p = J⁻ᵀ k_p J⁻¹`` (one LU of ``J``) is more accurate near singularities (error
    ``O(ε·cond J)`` instead of ``O(ε·cond² J)``); ``k_c`` agrees to rounding. Other kinds, and arms with
    ``n ≠ 6``: use :func:`synthesize_batch`.

    >>> import numpy as np, kinestat as ks
    >>> ex = ks.examples.puma_verotti2016()
    >>> fast = ks.synthesize_batch_fast(ex.arm, np.stack([ex.q, np.zeros(6)]), ex.kp, ex.cd, ex.cr,
    ...                                 outputs=("Kc", "kc"))
    >>> fast.ok.tolist(), round(float(fast.Kc[0, 0, 0]), 2), round(float(fast.kc[0, 3, 3]), 2)
    ([True, False], -22309.98, -163.36)
    """
    return FastSynthesizer(arm, kp, cd, cr, arrangement, tool_point=tool_point,
                           max_cond=max_cond).synthesize_batch(Q, outputs=outputs)


def _check_outputs(outputs: Sequence[str]) -> None:
    """``InvalidInputError`` unless ``outputs`` is a sequence (not a string) of names from ``FAST_OUTPUTS``."""
    if isinstance(outputs, str) or any(o not in FAST_OUTPUTS for o in outputs):
        raise InvalidInputError(f"outputs: expected a sequence of names from {FAST_OUTPUTS}, got {outputs!r}",
                                what="outputs")


class FastSynthesizer:
    """The fast 6-DoF local-isotropy synthesis (``isocomp::fast``) with its inputs validated once, for control
    loops and repeated sweeps: :meth:`synthesize` per posture (a dict of ``J, Cp, Kp, Kc, kc`` ``(6, 6)`` arrays
    and ``cond_frobenius``), :meth:`synthesize_batch` for ``(N, 6)`` postures (see
    :func:`synthesize_batch_fast`). Raises :class:`~kinestat.IsotropyError` subclasses like :func:`synthesize`.

    >>> import kinestat as ks
    >>> ex = ks.examples.puma_verotti2016()
    >>> fast = ks.FastSynthesizer(ex.arm, ex.kp, ex.cd, ex.cr)
    >>> fast
    FastSynthesizer(cd=0.002, cr=0.0017, arrangement='parallel', max_cond=10000.0)
    >>> s = fast.synthesize(ex.q)
    >>> round(float(s["Kp"][0, 0]), 2), round(float(s["kc"][3, 3]), 2)   # Verotti et al. 2016 eq. 87, 89
    (22809.98, -163.36)
    """

    __slots__ = ("_inner",)

    def __init__(
        self,
        arm: SerialChain,
        kp: Any,
        cd: float,
        cr: float,
        arrangement: str = "parallel",
        *,
        tool_point: Optional[Any] = None,
        max_cond: float = 1e4,
    ) -> None:
        self._inner = _native.FastSynthesizer(arm, kp, float(cd), float(cr), arrangement, tool_point,
                                              float(max_cond))

    def synthesize(self, q: Any, outputs: Optional[Sequence[str]] = None) -> Dict[str, Any]:
        """One posture ``q (6,)``: the ``outputs`` among ``J, Cp, Kp, Kc, kc`` (all five by default) as
        ``(6, 6)`` arrays, and ``"cond_frobenius"``. Each array costs a numpy allocation (about 0.2 µs, a
        quarter of the synthesis itself): ask a control loop's call for what it uses, e.g. ``outputs=("kc",)``
        (about 2.5 µs a call, measured by ``python/bench/bench.py``)."""
        # The names are checked by the native call (InvalidInputError), without a list built per call.
        return self._inner.synthesize(q, outputs)

    def synthesize_batch(self, Q: Any, outputs: Sequence[str] = ("kc",), *,
                         out: Optional[Dict[str, np.ndarray]] = None) -> FastBatchResult:
        """Every row of ``Q (N, 6)``; only the arrays named in ``outputs`` are computed (see
        :func:`synthesize_batch_fast`). ``out`` may map output names to your own float64 C-contiguous
        ``(N, 6, 6)`` arrays, written in place and returned (a sweep that reuses them skips allocating fresh
        memory, whose pages the system zeroes on first touch: for large ``N`` a few percent of the call).

        >>> import numpy as np, kinestat as ks
        >>> ex = ks.examples.puma_verotti2016()
        >>> fast = ks.FastSynthesizer(ex.arm, ex.kp, ex.cd, ex.cr)
        >>> buf = np.empty((2, 6, 6))
        >>> res = fast.synthesize_batch(np.stack([ex.q, ex.q]), out={"kc": buf})
        >>> res.kc is buf, round(float(buf[1, 3, 3]), 2)
        (True, -163.36)
        """
        _check_outputs(outputs)
        d = self._inner.synthesize_batch(Q, list(outputs), out)
        arrays = {name: d[name] for name in FAST_OUTPUTS if name in d}
        errors = [(int(i), str(msg)) for i, msg in d["errors"]]
        return FastBatchResult(arrays=arrays, ok=d["ok"], cond_frobenius=d["cond_frobenius"], errors=errors)

    def __repr__(self) -> str:
        return repr(self._inner)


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
