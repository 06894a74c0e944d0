"""Stiffness from measurements: fit a Cartesian stiffness, calibrate joint stiffnesses, design the experiment.

The inverse of kinestat's forward models (``C = J k⁻¹ Jᵀ`` and the loaded equilibrium of
:func:`kinestat.sim.quasi_static`), from logged loads and deflections to stiffness with error bars:

* :func:`fit_stiffness` — the symmetric positive-definite Cartesian stiffness ``K`` with ``W ≈ D Kᵀ``;
* :func:`identify_joint_stiffness` — the joint stiffnesses ``k`` of an arm from tool deflections under known
  loads at many postures (the result's ``k`` goes straight into :func:`kinestat.synthesize`);
* :func:`design_postures` — which postures to measure (greedy D-optimal), so 20 do the work of 200;
* :func:`simulate_measurements` — synthetic data from the equilibrium solver, to rehearse a calibration;
* :func:`load_measurements` / :func:`save_measurements` — the CSV format of ``kinestat identify``.

Conventions: linear-first twists ``[δp; δθ]`` (m, rad) and wrenches ``[f; m]`` (N, N m), base axes. For the
joint calibration the wrench is about the *undeformed* tool point ``P(q_e)``, ``δp = P(q) − P(q_e)`` and
``δθ`` is the rotation vector of ``R(q) R(q_e)ᵀ`` (what a tracker measuring the tool frame reports).

>>> import numpy as np, kinestat as ks
>>> ex = ks.examples.puma_verotti2016()
>>> rng = np.random.default_rng(0)
>>> Q = rng.uniform(-2.5, 2.5, size=(30, 6))
>>> W, D = ks.identify.simulate_measurements(ex.arm, ex.kp, Q, force=0.1, rng=rng)
>>> fit = ks.identify_joint_stiffness(ex.arm, np.repeat(Q, 3, axis=0), W, D)
>>> bool(np.allclose(fit.k, ex.kp, rtol=1e-3))
True
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
from dataclasses import dataclass, field
from typing import List, Optional, Sequence, Tuple

import numpy as np
from numpy.typing import ArrayLike

from . import _native
from ._native import SerialChain
from .errors import DimensionError, InvalidInputError, KinestatError

__all__ = [
    "ExcitationWarning",
    "JointStiffnessFit",
    "PostureDesign",
    "StiffnessFit",
    "design_postures",
    "fit_stiffness",
    "identify_joint_stiffness",
    "load_measurements",
    "main",
    "save_measurements",
    "simulate_measurements",
]


def _fmt_vec(v: np.ndarray, digits: int = 4) -> str:
    return "[" + ", ".join(f"{x:.{digits}g}" for x in v) + "]"


@dataclass(frozen=True)
class ExcitationWarning:
    """The data do not excite all six directions (see :func:`fit_stiffness`).

    ``rank`` directions (of 6) are excited above ``1e-3`` of the strongest; ``directions`` ``(6 − rank, 6)``
    are the weak twist directions ``[δp; δθ]``. Along them the fitted stiffness rests on the positive-definite
    constraint, not on data, and its standard errors are large or infinite.

    >>> ExcitationWarning(5, np.zeros((1, 6)))
    ExcitationWarning(rank=5, weak directions=1)
    """

    rank: int
    directions: np.ndarray = field(repr=False)

    def __repr__(self) -> str:
        return f"ExcitationWarning(rank={self.rank}, weak directions={len(self.directions)})"


@dataclass(frozen=True)
class StiffnessFit:
    """The result of :func:`fit_stiffness`.

    ``K`` ``(6, 6)`` the symmetric positive-definite stiffness about ``point`` ``(3,)``, ``stderr`` ``(6, 6)``
    the standard errors of its entries, ``residual_rms`` ``(2,)`` the RMS residual ``[N, N m]``,
    ``excitation`` ``(6,)`` the singular values of the normalised displacements relative to the largest,
    ``warning`` an :class:`ExcitationWarning` or ``None``, ``constrained`` whether the positive-definiteness
    constraint was active, ``iterations`` of projected gradient (0 when it was not).

    >>> d = np.vstack([np.eye(6), 2 * np.eye(6)]) * 1e-3
    >>> fit = fit_stiffness(d, d @ np.diag([1e4, 1e4, 1e4, 50, 50, 50]))
    >>> fit
    StiffnessFit(K diag=[1e+04, 1e+04, 1e+04, 50, 50, 50], constrained=False, warning=None)
    """

    K: np.ndarray
    stderr: np.ndarray
    residual_rms: np.ndarray
    excitation: np.ndarray
    warning: Optional[ExcitationWarning]
    constrained: bool
    iterations: int
    point: np.ndarray

    def __repr__(self) -> str:
        return (
            f"StiffnessFit(K diag={_fmt_vec(np.diag(self.K))}, constrained={self.constrained}, "
            f"warning={self.warning!r})"
        )


@dataclass(frozen=True)
class JointStiffnessFit:
    """The result of :func:`identify_joint_stiffness`.

    ``k`` ``(n,)`` joint stiffnesses (N m/rad), ``stderr`` ``(n,)`` their standard errors, ``residual_rms``
    ``(2,)`` the RMS deflection residual ``[m, rad]``, ``cond`` the condition number of the (column-scaled)
    regression, ``weights`` ``(m,)`` each measurement's weight in the final fit (``< 1`` for outliers when
    ``robust``), ``iterations``.

    >>> JointStiffnessFit(np.array([500.0]), np.array([2.0]), np.zeros(2), 1.0, np.ones(3), 1)
    JointStiffnessFit(k=[500 ± 2], cond=1, residual_rms=[0 m, 0 rad])
    """

    k: np.ndarray
    stderr: np.ndarray
    residual_rms: np.ndarray
    cond: float
    weights: np.ndarray = field(repr=False)
    iterations: int

    def __repr__(self) -> str:
        pairs = ", ".join(f"{k:.4g} ± {s:.2g}" for k, s in zip(self.k, self.stderr))
        return (
            f"JointStiffnessFit(k=[{pairs}], cond={self.cond:.3g}, "
            f"residual_rms=[{self.residual_rms[0]:.3g} m, {self.residual_rms[1]:.3g} rad])"
        )

    def table(self, nominal: Optional[ArrayLike] = None) -> str:
        """A text table of ``k ± stderr`` per joint (with the relative difference to ``nominal`` if given).

        >>> print(JointStiffnessFit(np.array([500.0]), np.array([2.0]), np.zeros(2), 1.0, np.ones(3), 1).table())
        joint          k (N m/rad)      stderr
            1               500.00        2.00
        """
        nom = None if nominal is None else np.asarray(nominal, dtype=float)
        head = f"{'joint':>5} {'k (N m/rad)':>20} {'stderr':>11}" + ("   nominal   diff %" if nom is not None else "")
        lines = [head]
        for j, (k, s) in enumerate(zip(self.k, self.stderr)):
            line = f"{j + 1:>5} {k:>20.2f} {s:>11.2f}"
            if nom is not None:
                line += f" {nom[j]:>9.1f} {100.0 * (k / nom[j] - 1.0):>8.3f}"
            lines.append(line)
        return "\n".join(lines)


@dataclass(frozen=True)
class PostureDesign:
    """The result of :func:`design_postures`: ``indices`` into the candidates in the order chosen, ``log_det``
    ``(count,)`` of the information matrix after each choice, ``information`` ``(n, n)``.

    >>> PostureDesign([4, 1], np.array([1.0, 2.5]), np.eye(2))
    PostureDesign(indices=[4, 1], log_det=2.5)
    """

    indices: List[int]
    log_det: np.ndarray
    information: np.ndarray = field(repr=False)

    def __repr__(self) -> str:
        return f"PostureDesign(indices={self.indices}, log_det={float(self.log_det[-1]):.4g})"


def fit_stiffness(D: ArrayLike, W: ArrayLike, point: Optional[ArrayLike] = None) -> StiffnessFit:
    """The symmetric positive-definite Cartesian stiffness that best explains ``W ≈ D Kᵀ``.

    ``D`` ``(m, 6)``: small tool displacements ``[δp; δθ]`` (m, rad); ``W`` ``(m, 6)``: the wrenches
    ``[f; m]`` (N, N m) that held them, both about ``point`` (default the origin) and in the same axes.
    Least squares in unit-free weights (the fit is the same in mm or kN, as a congruence), with positive
    definiteness enforced *in* the fit (accelerated projected gradient over ``K ⪰ εI`` when the unconstrained
    solution is not positive definite), standard errors from the regression, and an
    :class:`ExcitationWarning` when the data do not excite all six directions.

    Raises ``DimensionError``, ``NonFiniteError``, ``InvalidInputError`` (fewer than 4 measurements, or none
    nonzero).

    >>> rng = np.random.default_rng(1)
    >>> K = np.diag([2e4, 2e4, 1e4, 80.0, 80.0, 40.0])
    >>> D = rng.normal(size=(40, 6)) * 1e-3
    >>> fit = fit_stiffness(D, D @ K.T)
    >>> bool(np.allclose(fit.K, K, rtol=0, atol=1e-9 * 2e4)), fit.warning
    (True, None)
    """
    r = _native.identify_fit_stiffness(np.asarray(D, dtype=float), np.asarray(W, dtype=float), point)
    warning = (
        ExcitationWarning(int(r["rank"]), np.asarray(r["directions"])) if r["warning"] is not None else None
    )
    return StiffnessFit(
        K=np.asarray(r["K"]),
        stderr=np.asarray(r["stderr"]),
        residual_rms=np.asarray(r["residual_rms"]),
        excitation=np.asarray(r["excitation"]),
        warning=warning,
        constrained=bool(r["constrained"]),
        iterations=int(r["iterations"]),
        point=np.asarray(r["point"]),
    )


def identify_joint_stiffness(
    arm: SerialChain,
    Q: ArrayLike,
    W: ArrayLike,
    D: ArrayLike,
    tool_point: Optional[ArrayLike] = None,
    loaded: bool = False,
    robust: bool = False,
    *,
    huber_threshold: Optional[float] = None,
    max_iterations: int = 100,
) -> JointStiffnessFit:
    """Joint stiffnesses of ``arm`` from ``m`` measurements, with standard errors.

    Row ``i``: at the reference posture ``Q[i]`` ``(n,)`` (unloaded joint coordinates) the wrench ``W[i]``
    ``[f; m]`` (base axes, about the undeformed tool point) deflected the tool by ``D[i] = [δp; δθ]``. The
    deflection is linear in the joint compliances, ``δx = J diag(1/k) Jᵀ w``, so all postures form one linear
    least squares (QR). Rows are weighted by the inverse RMS deflection of their kind, so the fit does not
    depend on units; a kind whose deflections are all zero (a position-only tracker) is left out.
    ``tool_point`` ``(3,)`` is in tip-frame coordinates. ``loaded=True`` models heavy loads through their
    geometric stiffness: each measurement is predicted by the nonlinear equilibrium
    ``k (q − q_e) = J(q)ᵀ w`` (tangent ``k − G(q)``, the conservative congruence transformation) and fitted by
    Gauss–Newton. ``robust=True`` uses a Huber loss on each measurement (iteratively reweighted), so a few
    corrupted measurements do not pull the fit; ``huber_threshold`` (default 3.55 robust standard deviations).

    Raises ``DimensionError``, ``NonFiniteError``, ``InvalidInputError`` (too few measurements, no deflection,
    a fitted compliance ≤ 0), ``SingularMatrixError`` (the data do not separate the joints),
    ``ConvergenceError``.

    >>> import kinestat as ks
    >>> ex = ks.examples.panda()
    >>> Q = np.random.default_rng(2).uniform(-2, 2, size=(20, 7))
    >>> tool = [0.05, 0.0, 0.1]   # off the flange axis: forces on the axis would never load joint 7
    >>> W, D = simulate_measurements(ex.arm, ex.kp, Q, force=1.0, tool_point=tool)
    >>> fit = identify_joint_stiffness(ex.arm, np.repeat(Q, 3, axis=0), W, D, tool_point=tool)
    >>> bool(np.all(np.abs(fit.k / ex.kp - 1) < 1e-3)), fit.k.shape
    (True, (7,))
    """
    r = _native.identify_joint_stiffness_native(
        arm,
        np.asarray(Q, dtype=float),
        np.asarray(W, dtype=float),
        np.asarray(D, dtype=float),
        tool_point,
        bool(loaded),
        bool(robust),
        huber_threshold=huber_threshold,
        max_iterations=int(max_iterations),
    )
    return JointStiffnessFit(
        k=np.asarray(r["k"]),
        stderr=np.asarray(r["stderr"]),
        residual_rms=np.asarray(r["residual_rms"]),
        cond=float(r["cond"]),
        weights=np.asarray(r["weights"]),
        iterations=int(r["iterations"]),
    )


def design_postures(
    arm: SerialChain,
    candidates: ArrayLike,
    count: int,
    loads: Optional[ArrayLike] = None,
    tool_point: Optional[ArrayLike] = None,
    angular_weight: float = 1.0,
    k: Optional[ArrayLike] = None,
) -> PostureDesign:
    """Choose ``count`` of the ``candidates`` ``(N, n)`` postures for a joint-stiffness calibration: greedy
    D-optimal (each step adds the posture that most increases ``det`` of the information matrix of the
    compliance regression; within ``1 − 1/e`` of the best subset). ``loads`` ``(L, 6)`` are the wrenches
    applied at each posture (default unit forces along x, y, z); ``angular_weight`` (m/rad) weighs a measured
    rotation against a measured translation (0 for a position-only tracker). With nominal stiffnesses ``k``
    ``(n,)`` (a data sheet's), rows are weighted as :func:`identify_joint_stiffness` weighs them (by the
    predicted RMS deflection of each kind) instead. The choice does not otherwise depend on the stiffnesses.

    Raises ``DimensionError``, ``NonFiniteError``, ``InvalidInputError`` (``count`` not in
    ``1..N``, no loads, negative ``angular_weight``).

    >>> import kinestat as ks
    >>> ex = ks.examples.puma_verotti2016()
    >>> cands = np.random.default_rng(3).uniform(-2.5, 2.5, size=(200, 6))
    >>> design = design_postures(ex.arm, cands, 20)
    >>> len(design.indices), bool(np.all(np.diff(design.log_det) > 0))
    (20, True)
    """
    r = _native.identify_design_postures(
        arm,
        np.asarray(candidates, dtype=float),
        int(count),
        None if loads is None else np.asarray(loads, dtype=float),
        tool_point,
        float(angular_weight),
        None if k is None else np.asarray(k, dtype=float),
    )
    return PostureDesign(
        indices=[int(i) for i in r["indices"]],
        log_det=np.asarray(r["log_det"]),
        information=np.asarray(r["information"]),
    )


def simulate_measurements(
    arm: SerialChain,
    k: ArrayLike,
    Q: ArrayLike,
    force: float = 1.0,
    directions: Optional[ArrayLike] = None,
    tool_point: Optional[ArrayLike] = None,
    noise: float = 0.0,
    rng: Optional[np.random.Generator] = None,
) -> Tuple[np.ndarray, np.ndarray]:
    """Synthetic calibration data from the nonlinear equilibrium solver (:func:`kinestat.sim.quasi_static`).

    At each posture of ``Q`` ``(p, n)`` a force of ``force`` N is applied at the tool point along each of
    ``directions`` ``(L, 3)`` (default x, y, z) on an arm with joint springs ``k`` ``(n,)``; returns ``W``
    ``(p·L, 6)`` and ``D`` ``(p·L, 6)``, rows ordered posture by posture (``np.repeat(Q, L, axis=0)`` are
    the matching postures). ``noise`` adds Gaussian noise of that fraction of the RMS deflection (of each
    kind, translation and rotation) from ``rng``.

    >>> import kinestat as ks
    >>> ex = ks.examples.puma_verotti2016()
    >>> W, D = simulate_measurements(ex.arm, ex.kp, [ex.q], force=0.2)
    >>> W.shape, D.shape
    ((3, 6), (3, 6))
    """
    q = np.atleast_2d(np.asarray(Q, dtype=float))
    kk = np.diag(np.asarray(k, dtype=float))
    dirs = np.eye(3) if directions is None else np.atleast_2d(np.asarray(directions, dtype=float))
    if dirs.ndim != 2 or dirs.shape[1] != 3:
        raise DimensionError(f"directions: expected shape (L, 3), found {dirs.shape}", what="directions")
    rows_w: List[np.ndarray] = []
    rows_d: List[np.ndarray] = []
    for qi in q:
        for u in dirs:
            f = force * np.asarray(u, dtype=float)
            r = _native.equilibrium_solve(arm, qi, kk, f, np.zeros(3), tool_point)
            rows_w.append(np.concatenate([f, np.zeros(3)]))
            rows_d.append(np.concatenate([r["displacement"], r["rotation"]]))
    W = np.array(rows_w)
    D = np.array(rows_d)
    if noise < 0.0 or not np.isfinite(noise):
        raise InvalidInputError("noise must be finite and ≥ 0", what="noise")
    if noise > 0.0:
        gen = rng if rng is not None else np.random.default_rng()
        for c0 in (0, 3):
            scale = noise * float(np.sqrt(np.mean(np.sum(D[:, c0:c0 + 3] ** 2, axis=1))))
            D[:, c0:c0 + 3] += scale * gen.standard_normal(D[:, c0:c0 + 3].shape)
    return W, D


# --------------------------------------------------------------------------------------------------------------
# CSV and command line
# --------------------------------------------------------------------------------------------------------------

_WRENCH_COLUMNS = ("fx", "fy", "fz", "mx", "my", "mz")
_TWIST_COLUMNS = ("dx", "dy", "dz", "rx", "ry", "rz")

CSV_HELP = """\
measurements CSV: one row per measurement, a header row naming the columns (any order, extra columns ignored):
  q1 ... qn     the reference (unloaded) joint coordinates, rad (m for prismatic joints)
  fx fy fz      the applied force, N, base axes
  mx my mz      the applied moment about the undeformed tool point, N m, base axes
  dx dy dz      the tool point's deflection P(q) - P(q_e), m, base axes
  rx ry rz      the tool's rotation vector log(R(q) R(q_e)^T), rad, base axes
A file without rx ry rz (a position-only tracker) fits the joints from the translations alone."""


def load_measurements(path: str, dof: int) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Read ``(Q, W, D)`` from a CSV with the columns of ``CSV_HELP`` (``q1..q{dof}``, ``fx..mz``,
    ``dx..rz``; missing ``rx ry rz`` read as zero rotations, which the fit then leaves out).

    >>> import tempfile, os
    >>> path = os.path.join(tempfile.mkdtemp(), "m.csv")
    >>> save_measurements(path, np.zeros((2, 1)), np.ones((2, 6)), np.full((2, 6), 1e-3))
    >>> [a.shape for a in load_measurements(path, 1)]
    [(2, 1), (2, 6), (2, 6)]
    """
    with open(path, newline="") as fh:
        reader = csv.DictReader(fh)
        if reader.fieldnames is None:
            raise InvalidInputError(f"{path}: empty file (no header row)", what="csv")
        names = [n.strip().lower() for n in reader.fieldnames]
        reader.fieldnames = names
        q_cols = [f"q{j + 1}" for j in range(dof)]
        required = q_cols + list(_WRENCH_COLUMNS) + list(_TWIST_COLUMNS[:3])
        missing = [c for c in required if c not in names]
        if missing:
            raise InvalidInputError(f"{path}: missing columns {missing}\n{CSV_HELP}", what="csv")
        has_rot = all(c in names for c in _TWIST_COLUMNS[3:])
        rows = list(reader)
    if not rows:
        raise InvalidInputError(f"{path}: no measurements", what="csv")

    def column_block(cols: Sequence[str]) -> np.ndarray:
        try:
            return np.array([[float(r[c]) for c in cols] for r in rows], dtype=float)
        except (TypeError, ValueError) as e:
            raise InvalidInputError(f"{path}: a value is not a number ({e})", what="csv") from e

    Q = column_block(q_cols)
    W = column_block(_WRENCH_COLUMNS)
    D = column_block(_TWIST_COLUMNS if has_rot else _TWIST_COLUMNS[:3])
    if not has_rot:
        D = np.hstack([D, np.zeros((len(rows), 3))])
    return Q, W, D


def save_measurements(path: str, Q: ArrayLike, W: ArrayLike, D: ArrayLike) -> None:
    """Write ``(Q, W, D)`` in the CSV format of :func:`load_measurements`."""
    q = np.atleast_2d(np.asarray(Q, dtype=float))
    w = np.asarray(W, dtype=float)
    d = np.asarray(D, dtype=float)
    header = [f"q{j + 1}" for j in range(q.shape[1])] + list(_WRENCH_COLUMNS) + list(_TWIST_COLUMNS)
    with open(path, "w", newline="") as fh:
        out = csv.writer(fh)
        out.writerow(header)
        for qi, wi, di in zip(q, w, d):
            out.writerow([repr(float(x)) for x in np.concatenate([qi, wi, di])])


def _parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="kinestat identify",
        description="Identify an arm's joint stiffnesses from measured loads and tool deflections.",
        epilog=CSV_HELP,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    p.add_argument("csv", nargs="?", help="measurements CSV (see below); omit with --demo")
    p.add_argument("--robot", default="puma", help="the arm: puma, panda or iiwa14 (default puma)")
    p.add_argument("--tool-point", nargs=3, type=float, metavar=("X", "Y", "Z"),
                   help="tool point in the flange frame, m (default the flange origin; it must be off the last "
                        "joint's axis, or forces there never load that joint)")
    p.add_argument("--loaded", action="store_true", help="model the loads' geometric stiffness (heavy loads)")
    p.add_argument("--robust", action="store_true", help="Huber loss: down-weight outlier measurements")
    p.add_argument("--json", action="store_true", help="print the result as JSON")
    p.add_argument("--demo", type=int, metavar="POSTURES",
                   help="instead of a CSV, simulate POSTURES postures x 3 loads with 1 %% noise on the robot's "
                        "nominal k_p (and write them to CSV if a path is given)")
    return p


def main(argv: Optional[List[str]] = None) -> int:
    """``kinestat identify measurements.csv --robot puma``: print ``k`` with standard errors.

    >>> main(["--demo", "20", "--robot", "puma"])  # doctest: +ELLIPSIS
    robot puma: 60 measurements, ...
    0
    """
    from . import examples

    args = _parser().parse_args(argv)
    try:
        ex = examples.by_name(args.robot)
    except Exception as e:  # noqa: BLE001 - report any lookup failure as a usage error
        print(f"kinestat identify: {e}", file=sys.stderr)
        return 2
    n = int(ex.arm.dof)
    if args.demo is not None:
        rng = np.random.default_rng(0)
        posture_q = rng.uniform(-2.5, 2.5, size=(args.demo, n))
        W, D = simulate_measurements(ex.arm, ex.kp, posture_q, force=0.1 if n == 6 else 1.0,
                                     tool_point=args.tool_point, noise=0.01, rng=rng)
        Q = np.repeat(posture_q, 3, axis=0)
        if args.csv:
            save_measurements(args.csv, Q, W, D)
    elif args.csv:
        Q, W, D = load_measurements(args.csv, n)
    else:
        print("kinestat identify: a measurements CSV (or --demo N) is required", file=sys.stderr)
        return 2
    try:
        fit = identify_joint_stiffness(ex.arm, Q, W, D, tool_point=args.tool_point, loaded=args.loaded,
                                       robust=args.robust)
    except KinestatError as e:
        print(f"kinestat identify: {e}", file=sys.stderr)
        return 1
    if args.json:
        print(json.dumps({
            "robot": args.robot,
            "measurements": int(len(Q)),
            "k": fit.k.tolist(),
            "stderr": fit.stderr.tolist(),
            "residual_rms": fit.residual_rms.tolist(),
            "cond": fit.cond,
            "outliers": int(np.sum(fit.weights < 0.5)),
        }))
        return 0
    print(f"robot {args.robot}: {len(Q)} measurements, regression condition number {fit.cond:.3g}, "
          f"residual rms {fit.residual_rms[0]:.3g} m, {fit.residual_rms[1]:.3g} rad")
    print(fit.table(nominal=ex.kp if args.demo is not None else None))
    if args.robust:
        print(f"{int(np.sum(fit.weights < 0.5))} measurements down-weighted as outliers")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
