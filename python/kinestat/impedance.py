"""Spatial impedance control (Fasse & Broenink 1997), on top of ``isocomp::impedance``.

Spatially affine families of compliance and damping: the *non-spatial* parameters (translational stiffnesses
``gamma_t``, orientational co-stiffnesses ``lambda_o``, damping coefficients) are chosen once per task phase;
the *spatial* ones (principal directions ``R_t``, the virtual frame ``H_v``) follow the objects. Moving both by
one rigid motion leaves the end-effector wrench unchanged (Claims 1 and 3).

Conventions: poses are 4×4 homogeneous ``world_from_frame`` arrays, rotations 3×3; twists and wrenches are
(6,) **linear-first** (``[v; ω]``, ``[f; m]``; the paper writes body quantities angular-first). Body quantities
are in the frame's own axes about its origin. The compliance wrench is the differential ``dU`` (what the robot
supplies); the spring acts on the end-effector with its negative, and ``τ_a`` contains ``−τ_comp``.

>>> import numpy as np, kinestat as ks
>>> c = ks.impedance.SpatialCompliance(np.eye(3), [1000.0, 1000.0, 500.0], [3.0, 2.0, 1.0])
>>> H_v = np.eye(4)
>>> H_r = ks.impedance.pose(np.eye(3), [0.01, 0.0, 0.0])
>>> c.body_wrench(H_r, H_v).round(12)          # [f; m]: 1000 N/m × 1 cm along e_1
array([10.,  0.,  0.,  0.,  0.,  0.])
>>> round(c.potential(H_r, H_v), 12)           # ½·1000·0.01² − (λ1 + λ2 + λ3)
-5.95
>>> c.effective_rotational_stiffnesses          # λ2+λ3, λ3+λ1, λ1+λ2 (eq. 53)
array([3., 4., 5.])

Classes and functions: :class:`SpatialCompliance` (eq. 15–18, linearisation eq. 52–56, critical points
eq. 23), :class:`SpatialDamping` (eq. 24–29), :class:`ImpedanceController` (eq. 31–41 for a
:class:`~kinestat.SerialChain`), :func:`centre_of_compliance` (§VI), helpers :func:`pose` and :func:`se3_exp`.

For real arms: :class:`ArmImpedanceController` (null space for ``n > 6`` with the kinematic or the dynamically
consistent pseudo-inverse, damping designed from the task-space inertia ``Λ = (J M⁻¹ Jᵀ)⁻¹`` given the user's
``M(q)``), :func:`task_space_inertia`, :func:`null_space_projector`, :func:`damping_double_diagonalization`,
:func:`damping_constant_ratio`; the orientation laws compared (:func:`orientation_torque`,
:func:`orientation_stiffness`: the geometric spring, the quaternion vector part, the rotation vector;
:func:`quaternion_error` hemisphere-safe); passive variable stiffness (:func:`spd_interpolate`,
:meth:`SpatialCompliance.interpolate`, :class:`EnergyTank`). The MuJoCo runs on the Panda are in
:mod:`kinestat.impedance_sim` (``kinestat impedance --robot panda --plot run.png``).

>>> K = np.diag([800.0, 800.0, 800.0, 40.0, 40.0, 40.0])
>>> L = np.diag([3.0, 3.0, 3.0, 0.1, 0.1, 0.1])
>>> d = damping_double_diagonalization(K, L, 1.0)
>>> round(float(d.matrix[0, 0]), 6) == round(2.0 * (800.0 * 3.0) ** 0.5, 6)   # 2ζ√(k m), not 2ζ√k
True
>>> R = se3_exp([0, 0, 0, 0, 0, np.radians(150)])[:3, :3]
>>> [round(float(np.linalg.norm(orientation_torque(law, R, np.eye(3), s))), 3) for law, s in
...  [("geometric", [1.0, 1.0, 1.0]), ("quaternion", 2 * np.eye(3)), ("rotation-vector", 2 * np.eye(3))]]
[1.0, 3.864, 5.236]
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass
from typing import Any, Dict, List, Optional

import numpy as np
import numpy.typing as npt

from . import _native
from ._native import (
    ArmImpedanceController,
    DampingDesign,
    EnergyTank,
    ImpedanceController,
    ImpedanceTick,
    SpatialCompliance,
    SpatialDamping,
    damping_constant_ratio,
    damping_double_diagonalization,
    matched_orientation_stiffness,
    null_space_projector,
    orientation_stiffness,
    orientation_torque,
    quaternion_error,
    spd_interpolate,
    task_space_inertia,
)

__all__ = [
    "SpatialCompliance",
    "SpatialDamping",
    "ImpedanceController",
    "ArmImpedanceController",
    "ImpedanceTick",
    "DampingDesign",
    "EnergyTank",
    "task_space_inertia",
    "null_space_projector",
    "damping_double_diagonalization",
    "damping_constant_ratio",
    "orientation_torque",
    "orientation_stiffness",
    "matched_orientation_stiffness",
    "quaternion_error",
    "spd_interpolate",
    "CentreOfCompliance",
    "centre_of_compliance",
    "pose",
    "se3_exp",
    "main",
]


def _checked(x: npt.ArrayLike, what: str, shape: tuple[int, ...]) -> npt.NDArray[np.float64]:
    """``x`` as a finite float64 array of ``shape``, else ``DimensionError`` / ``NonFiniteError``."""
    from .errors import DimensionError, NonFiniteError

    a = np.asarray(x, dtype=np.float64)
    if a.shape != shape:
        raise DimensionError(
            f"{what}: expected shape {shape}, found {a.shape}", kind="DimensionMismatch", what=what,
            expected=shape, found=a.shape,
        )
    if not np.all(np.isfinite(a)):
        raise NonFiniteError(f"{what} is not finite (contains NaN or inf)", kind="NonFinite", what=what)
    return a


def pose(R: npt.ArrayLike, p: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """The homogeneous matrix ``[[R, p], [0, 1]]`` (eq. 5); ``R`` (3, 3) and ``p`` (3,) must be finite.

    >>> pose(np.eye(3), [1.0, 2.0, 3.0])[:3, 3]
    array([1., 2., 3.])
    """
    H = np.eye(4)
    H[:3, :3] = _checked(R, "R", (3, 3))
    H[:3, 3] = _checked(p, "p", (3,))
    return H


# The SE(3) exponential lives in screw-core (`screw_core::lie`), shared with Rust; re-exported here for the
# finite-difference checks of the potential (`H @ se3_exp(ε ξ)` moves H along the body twist ξ).
se3_exp = _native.se3_exp


@dataclass(frozen=True)
class CentreOfCompliance:
    """The centre of compliance of a symmetric stiffness and its principal axes there (§VI).

    ``point`` (3,); ``stiffness`` (6×6, linear-first, referred to the centre); ``coupling`` (3×3, symmetric:
    zero iff elasticity decouples there); ``translational_axes``/``rotational_axes`` (3×3, unit columns, ascending
    compliance, right-handed) with ``translational_compliances`` [m/N] / ``rotational_compliances`` [rad/(N m)].
    """

    point: npt.NDArray[np.float64]
    stiffness: npt.NDArray[np.float64]
    coupling: npt.NDArray[np.float64]
    translational_axes: npt.NDArray[np.float64]
    translational_compliances: npt.NDArray[np.float64]
    rotational_axes: npt.NDArray[np.float64]
    rotational_compliances: npt.NDArray[np.float64]


def centre_of_compliance(K: npt.ArrayLike, point: Optional[npt.ArrayLike] = None) -> CentreOfCompliance:
    """The point at which the coupling block of the symmetric stiffness ``K`` (6×6, linear-first, referred to
    ``point``, default the origin) is symmetric, and the principal axes of compliance there (§VI).

    With ``K = [[A, B], [Bᵀ, C]]`` the centre is ``point + d`` with ``(tr(A) I − A) d = −vee(B − Bᵀ)``: unique iff
    ``tr(A)`` is not an eigenvalue of ``A`` (else ``DegenerateGeometryError``, ``kind='NoUniqueCentre'``).

    >>> import kinestat as ks
    >>> K = np.diag([100.0, 200.0, 300.0, 1.0, 2.0, 3.0])            # decoupled at c = (0.1, 0.2, 0.3) ...
    >>> K0 = ks.stiffness_at(K, [0.1, 0.2, 0.3], [0.0, 0.0, 0.0])    # ... seen from the origin
    >>> cc = centre_of_compliance(K0)
    >>> cc.point.round(12)
    array([0.1, 0.2, 0.3])
    >>> (1.0 / cc.translational_compliances).round(9)
    array([300., 200., 100.])
    """
    d = _native.centre_of_compliance(K, point)
    return CentreOfCompliance(**d)


def _morse_report(c: SpatialCompliance, H_v: npt.NDArray[np.float64]) -> Dict[str, Any]:
    points = c.critical_points(H_v)
    indices = [int(np.sum(np.linalg.eigvalsh(c.hessian(H, H_v)) > 0.0)) for H in points]
    return {
        "gamma_t": c.gamma_t.tolist(),
        "lambda_o": c.lambda_o.tolist(),
        "effective_rotational_stiffnesses": c.effective_rotational_stiffnesses.tolist(),
        "critical_point_rotations": [H[:3, :3].round(12).tolist() for H in points],
        "morse_indices": indices,
        "stiffness_at_H_v": c.stiffness(H_v, H_v).tolist(),
    }


def main(argv: List[str]) -> int:
    """Entry point of ``kinestat impedance``: the linearisation of a spatial compliance (Claim 2), or with
    ``--robot panda`` the closed-loop MuJoCo runs of :func:`kinestat.impedance_sim.main`.

    ``kinestat impedance --gamma 1000 1000 500 --lambda 3 2 1 [--json]`` prints the effective rotational
    stiffnesses ``λ2+λ3, λ3+λ1, λ1+λ2``, the Morse index (positive Hessian eigenvalues) at each of the four
    critical points of eq. 23, and the 6×6 stiffness at ``H_v = I`` (linear-first). Returns 0, or 2 for invalid
    parameters (the error is printed).

    >>> main(["--gamma", "1", "2", "3", "--lambda", "3", "2", "1"])
    effective rotational stiffnesses (λ2+λ3, λ3+λ1, λ1+λ2): [3.0, 4.0, 5.0]
    Morse indices at H_v, H_v·E1, H_v·E2, H_v·E3: [6, 5, 4, 3]
    stiffness at H_v (linear-first, N/m | N m/rad):
      1.0  0.0  0.0  0.0  0.0  0.0
      0.0  2.0  0.0  0.0  0.0  0.0
      0.0  0.0  3.0  0.0  0.0  0.0
      0.0  0.0  0.0  3.0  0.0  0.0
      0.0  0.0  0.0  0.0  4.0  0.0
      0.0  0.0  0.0  0.0  0.0  5.0
    0
    """
    if any(a == "--robot" or a.startswith("--robot=") for a in argv):
        from . import impedance_sim

        return impedance_sim.main(argv)
    parser = argparse.ArgumentParser(
        prog="kinestat impedance",
        description="Linearisation of a spatial compliance (Fasse & Broenink 1997, Claim 2).",
    )
    parser.add_argument("--gamma", type=float, nargs=3, required=True, metavar="G", help="translational stiffnesses [N/m]")
    parser.add_argument("--lambda", dest="lam", type=float, nargs=3, required=True, metavar="L", help="orientational co-stiffnesses [N m]")
    parser.add_argument("--json", action="store_true", help="print a JSON document instead of text")
    args = parser.parse_args(argv)
    from .errors import KinestatError

    try:
        c = SpatialCompliance(np.eye(3), args.gamma, args.lam)
        report = _morse_report(c, np.eye(4))
    except KinestatError as e:
        print(f"kinestat impedance: {e}", file=sys.stderr)
        return 2
    if args.json:
        print(json.dumps(report, indent=2))
        return 0
    print(f"effective rotational stiffnesses (λ2+λ3, λ3+λ1, λ1+λ2): {report['effective_rotational_stiffnesses']}")
    print(f"Morse indices at H_v, H_v·E1, H_v·E2, H_v·E3: {report['morse_indices']}")
    print("stiffness at H_v (linear-first, N/m | N m/rad):")
    for row in report["stiffness_at_H_v"]:
        print("  " + "  ".join(f"{x + 0.0:.1f}" for x in row))  # + 0.0 prints −0.0 as 0.0
    return 0
