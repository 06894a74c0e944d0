"""Property tests of screw theory for your own arms: hypothesis strategies and assertion helpers.

The strategies mirror the Rust crate ``screw-core``'s ``proptest-support`` feature: poses, twists, wrenches,
SPD stiffnesses, random DH chains, and chains with a posture away from singularity. The assertions check the
invariants a kinetostatic model must keep, on whatever arm, compliance or controller you give them:

* :func:`assert_parallel` — two vectors are parallel (the test of every kind of isotropy);
* :func:`assert_isotropic` — a compliance shows the given kind of isotropy (Verotti et al. 2016, §6–7) for
  every unit force and moment at its point, or for the task wrench of the screw kinds;
* :func:`assert_power_invariant` — the work ``w·t`` of a wrench on a twist does not depend on the reference
  point or on the axes they are written in.

The strategies need ``hypothesis`` (``pip install hypothesis``); the assertions need only numpy.

>>> import numpy as np, kinestat as ks
>>> from kinestat.testing import assert_isotropic
>>> assert_isotropic(np.diag([2e-3] * 3 + [1.7e-3] * 3), "local")
>>> assert_isotropic(np.diag([2e-3, 2e-3, 3e-3, 1e-3, 1e-3, 1e-3]), "local")
Traceback (most recent call last):
...
AssertionError: local isotropy fails for the unit wrench [0.577 0.577 0.577 0.    0.    0.   ]: force-displacement angle 11.422° > 0.0001°

With hypothesis, a property test of your own arm is a few lines:

>>> from hypothesis import given, settings
>>> from kinestat.testing import twists, wrenches, points
>>> @settings(max_examples=20, deadline=None)
... @given(twists(), wrenches(), points())
... def test_work_is_invariant(t, w, p):
...     assert_power_invariant(t, w, p)
>>> test_work_is_invariant()
"""

from __future__ import annotations

from typing import Any, Optional, Sequence, Tuple

import numpy as np

from . import _native
from .synthesis import classify

__all__ = [
    "assert_parallel",
    "assert_isotropic",
    "assert_power_invariant",
    "vectors3",
    "unit_vectors3",
    "points",
    "poses",
    "twists",
    "wrenches",
    "spd_matrices6",
    "dh_chains",
    "chains_away_from_singularity",
    "postures",
]

_KINDS = ("e3", "local", "screw", "screw-a", "screw-b")


def _angle_deg(a: np.ndarray, b: np.ndarray) -> float:
    """The unsigned angle between two non-zero vectors, in degrees, computed stably (atan2 of |a×b| and a·b)."""
    return float(np.degrees(np.arctan2(np.linalg.norm(np.cross(a, b)), float(np.dot(a, b)))))


def assert_parallel(a: Any, b: Any, *, angle_tol_deg: float = 1e-4, same_sense: bool = False) -> None:
    """Assert that the 3-vectors ``a`` and ``b`` are parallel within ``angle_tol_deg`` degrees.

    With ``same_sense=False`` (the default) antiparallel vectors count as parallel, as in the definitions of
    isotropy. A zero vector is parallel to nothing: it fails, with a message that says so.

    >>> from kinestat.testing import assert_parallel
    >>> assert_parallel([1.0, 0, 0], [-2.0, 0, 0])
    >>> assert_parallel([1.0, 0, 0], [1.0, 0.1, 0])
    Traceback (most recent call last):
    ...
    AssertionError: vectors not parallel: angle 5.711° > 0.0001°
    """
    a = np.asarray(a, dtype=float).reshape(3)
    b = np.asarray(b, dtype=float).reshape(3)
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
        raise AssertionError(f"non-finite vector: {a}, {b}")
    if np.linalg.norm(a) == 0.0 or np.linalg.norm(b) == 0.0:
        raise AssertionError(f"a zero vector is parallel to nothing: {a}, {b}")
    angle = _angle_deg(a, b)
    if not same_sense:
        angle = min(angle, 180.0 - angle)
    if angle > angle_tol_deg:
        raise AssertionError(f"vectors not parallel: angle {angle:.4g}° > {angle_tol_deg:g}°")


def _unit_wrenches() -> np.ndarray:
    """Unit forces and unit moments along the axes and the diagonals: a probe set that catches anisotropy."""
    dirs = [np.eye(3)[i] for i in range(3)]
    dirs += [np.array(v, dtype=float) / np.linalg.norm(v) for v in ([1, 1, 1], [1, -1, 0], [0, 1, -1], [1, 0, 2])]
    rows = [np.concatenate([d, np.zeros(3)]) for d in dirs]
    rows += [np.concatenate([np.zeros(3), d]) for d in dirs]
    return np.array(rows)


def assert_isotropic(
    C: Any,
    kind: str,
    *,
    point: Optional[Sequence[float]] = None,
    wrench: Optional[Sequence[float]] = None,
    wrench_point: Optional[Sequence[float]] = None,
    angle_tol_deg: float = 1e-4,
    distance_tol: float = 1e-8,
) -> None:
    """Assert that the compliance ``C`` (6×6, at ``point``) shows the isotropy ``kind`` (Verotti et al. 2016).

    ``kind`` is ``"e3"``, ``"local"``, ``"screw"``, ``"screw-a"`` or ``"screw-b"``. The E(3) and local kinds
    are properties of ``C`` alone and are checked for a probe set of unit forces and unit moments (along the axes
    and several oblique directions); the screw kinds are tuned to one task wrench, which must be given as
    ``wrench`` (at ``wrench_point``, default ``point``). Tolerances as in :func:`kinestat.classify`.

    >>> import numpy as np, kinestat as ks
    >>> from kinestat.testing import assert_isotropic
    >>> ex = ks.examples.puma_verotti2016()
    >>> res = ks.synthesize(ex.arm, ex.q, ex.kp, ex.cd, ex.cr)
    >>> assert_isotropic(res.C, "local", angle_tol_deg=1e-6)
    """
    key = kind.lower().replace("_", "-")
    if key not in _KINDS:
        raise ValueError(f"unknown kind {kind!r}; expected one of {', '.join(_KINDS)}")
    C = np.asarray(C, dtype=float)
    if C.shape != (6, 6):
        raise ValueError(f"C must be 6x6, got shape {C.shape}")
    if key in ("screw", "screw-a", "screw-b"):
        if wrench is None:
            raise ValueError(f"the {key} kind is tuned to one task wrench: pass wrench=")
        probes = np.asarray(wrench, dtype=float).reshape(1, 6)
    else:
        probes = _unit_wrenches()
    for w in probes:
        v = classify(
            C,
            w,
            point,
            wrench_point=wrench_point,
            angle_tol_deg=angle_tol_deg,
            distance_tol=distance_tol,
        )
        if not v.holds(key):
            why = []
            for name, value, tol, unit in (
                ("force-displacement angle", v.force_displacement_deg, angle_tol_deg, "°"),
                ("moment-rotation angle", v.moment_rotation_deg, angle_tol_deg, "°"),
                ("axes angle", v.axes_deg, angle_tol_deg, "°"),
                ("axes distance", v.axes_distance, distance_tol, " m"),
            ):
                if value is not None and value > tol:
                    why.append(f"{name} {value:.5g}{unit} > {tol:g}{unit}")
            detail = ", ".join(why) if why else f"kinds that hold: {v.kinds}"
            raise AssertionError(f"{key} isotropy fails for the unit wrench {np.round(w, 3)}: {detail}")


def assert_power_invariant(
    t: Any,
    w: Any,
    new_point: Any,
    *,
    point: Optional[Sequence[float]] = None,
    a_from_b: Optional[Any] = None,
    rtol: float = 1e-12,
) -> None:
    """Assert that the work ``w·t`` is the same after moving both to ``new_point`` and, if ``a_from_b`` (4×4)
    is given, after writing both in the axes of frame ``a``.

    ``t = [δp; δθ]`` and ``w = [f; m]`` are referred to ``point`` (default the origin). The reference point moves
    by :func:`kinestat.twist_at` and :func:`kinestat.wrench_at`, the axes by :func:`kinestat.adjoint` and
    :func:`kinestat.adjoint_dual`; a model that gets either map wrong fails here.

    >>> from kinestat.testing import assert_power_invariant
    >>> assert_power_invariant([1.0, 0, 0, 0, 0, 1.0], [0, 2.0, 0, 0, 0, 3.0], [0.5, -1.0, 2.0])
    """
    t = np.asarray(t, dtype=float).reshape(6)
    w = np.asarray(w, dtype=float).reshape(6)
    p = np.zeros(3) if point is None else np.asarray(point, dtype=float)
    work = float(w @ t)
    scale = float(np.linalg.norm(w) * np.linalg.norm(t)) or 1.0
    moved = float(_native.wrench_at(w, p, new_point) @ _native.twist_at(t, p, new_point))
    if abs(moved - work) > rtol * scale:
        raise AssertionError(f"work changed by moving the reference point: {work!r} -> {moved!r}")
    if a_from_b is not None:
        # A twist written in b's axes at b's origin maps by Ad; a wrench by the dual map, so that w·t is kept.
        tb = _native.twist_at(t, p, np.zeros(3))
        wb = _native.wrench_at(w, p, np.zeros(3))
        rotated = float((_native.adjoint_dual(a_from_b) @ wb) @ (_native.adjoint(a_from_b) @ tb))
        if abs(rotated - work) > rtol * scale:
            raise AssertionError(f"work changed by a change of axes: {work!r} -> {rotated!r}")


# ----------------------------------------------------------------------------------------------- strategies
def _st() -> Any:
    try:
        from hypothesis import strategies as st
    except ImportError as e:  # pragma: no cover - depends on the environment
        raise ImportError("kinestat.testing's strategies need hypothesis: pip install hypothesis") from e
    return st


def _floats(lo: float, hi: float) -> Any:
    return _st().floats(lo, hi, allow_nan=False, allow_infinity=False)


def vectors3(scale: float = 1.0) -> Any:
    """3-vectors with components in ``[-scale, scale]`` (float64 arrays)."""
    st = _st()
    return st.tuples(*[_floats(-scale, scale)] * 3).map(lambda v: np.array(v, dtype=float))


def unit_vectors3() -> Any:
    """Unit 3-vectors (drawn from a cube, away from zero, normalised)."""
    return vectors3(1.0).filter(lambda v: np.linalg.norm(v) > 0.1).map(lambda v: v / np.linalg.norm(v))


def points() -> Any:
    """Points within 2 m of the origin in each coordinate."""
    return vectors3(2.0)


def poses() -> Any:
    """Rigid motions as 4×4 homogeneous matrices: a translation within 2 m, a rotation of any angle below π."""
    st = _st()

    def build(args: Tuple[np.ndarray, np.ndarray, float]) -> np.ndarray:
        t, axis, angle = args
        S = _native.skew(axis)
        R = np.eye(3) + np.sin(angle) * S + (1.0 - np.cos(angle)) * (S @ S)  # Rodrigues
        T = np.eye(4)
        T[:3, :3], T[:3, 3] = R, t
        return T

    return st.tuples(vectors3(2.0), unit_vectors3(), _floats(0.0, np.pi)).map(build)


def twists() -> Any:
    """Twists ``[δp; δθ]`` with components in ``[-1, 1]``."""
    return _st().tuples(vectors3(1.0), vectors3(1.0)).map(lambda a: np.concatenate(a))


def wrenches() -> Any:
    """Wrenches ``[f; m]`` with components in ``[-10, 10]``."""
    return _st().tuples(vectors3(10.0), vectors3(10.0)).map(lambda a: np.concatenate(a))


def spd_matrices6(scale: float = 1.0) -> Any:
    """Symmetric positive-definite 6×6 matrices ``scale (A Aᵀ + 0.1 I)``, ``A`` with entries in ``[-1, 1]``."""
    st = _st()
    entries = st.lists(_floats(-1.0, 1.0), min_size=36, max_size=36)
    return entries.map(lambda v: scale * (np.reshape(v, (6, 6)) @ np.reshape(v, (6, 6)).T + 0.1 * np.eye(6)))


def postures(n: int) -> Any:
    """Joint vectors of length ``n`` in ``[-π, π]``."""
    st = _st()
    return st.lists(_floats(-np.pi, np.pi), min_size=n, max_size=n).map(lambda v: np.array(v, dtype=float))


def dh_chains(n: int, *, prismatic: bool = True) -> Any:
    """Random DH chains of ``n`` joints: ``d, a`` in ``[-0.6, 0.6]`` m, ``α`` and offsets in ``[-3.1, 3.1]``
    rad, standard or modified, one joint in five prismatic when ``prismatic``."""
    st = _st()
    row = st.tuples(_floats(-0.6, 0.6), _floats(-0.6, 0.6), _floats(-3.1, 3.1), _floats(-3.1, 3.1),
                    st.booleans() if prismatic else st.just(False))

    def build(args: Tuple[Any, bool]) -> _native.SerialChain:
        rows, modified = args
        d, a, alpha, offset = (np.array([r[i] for r in rows]) for i in range(4))
        kinds = ["prismatic" if r[4] else "revolute" for r in rows]
        return _native.SerialChain.from_dh(d, a, alpha, offset=offset, joint_types=kinds, modified=modified)

    return st.tuples(st.lists(row, min_size=n, max_size=n), st.booleans()).map(build)


def chains_away_from_singularity(n: int = 6, max_cond: float = 1e3) -> Any:
    """Pairs ``(arm, q)``: an all-revolute DH chain of ``n`` joints (``d, a`` in ``[0.1, 0.6]`` m) and a posture
    at which ``cond(J) < max_cond`` at the tip (``n ≥ 6``: rank 6 is required)."""
    st = _st()
    if n < 6:
        raise ValueError("a chain away from singularity in SE(3) needs n >= 6 joints")
    row = st.tuples(_floats(0.1, 0.6), _floats(0.1, 0.6), _floats(-3.1, 3.1))

    def build(args: Tuple[Any, np.ndarray]) -> Tuple[_native.SerialChain, np.ndarray]:
        rows, q = args
        d, a, alpha = (np.array([r[i] for r in rows]) for i in range(3))
        return _native.SerialChain.from_dh(d, a, alpha), q

    def regular(pair: Tuple[_native.SerialChain, np.ndarray]) -> bool:
        s = np.linalg.svd(pair[0].jacobian(pair[1]), compute_uv=False)
        return bool(s[-1] > 0.0 and s[0] / s[-1] < max_cond)

    return st.tuples(st.lists(row, min_size=n, max_size=n), postures(n)).map(build).filter(regular)
