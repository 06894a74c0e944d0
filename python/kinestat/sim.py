"""Verify a synthesized compliance by simulation, as Verotti et al. 2016 §11.2 does (its Fig. 9 and 10).

Two models of the same experiment — an arm with joint springs ``k_p`` about a reference posture ``q_e``, a
joint control stiffness ``k_c`` acting in parallel (torque ``−k_c (q − q_e)``), and a dead load at the tool
point:

* :func:`quasi_static` — the nonlinear static equilibrium ``(k_p + k_c)(q − q_e) = J(q)ᵀ w`` solved by the
  Rust core (Newton with the exact tangent, ``isocomp::equilibrium``);
* :func:`simulate` — the time response in MuJoCo: hinge (or slide) joints built from the chain's joint frames
  at ``q_e`` with ``stiffness = k_p`` and ``springref`` at ``q_e``, damping ``1e-3·k_p`` N m s/rad (the paper's
  value), gravity off, small link inertias; the control torque is written to ``qfrc_applied`` every step and
  the load is applied at the *current* tool point with ``mj_applyFT`` (world axes), not at a centre of mass.

The paper's load sequence (:func:`paper_load_sequence`): 0.2 N along x, y, z, then 0.5 N m about x, y, z,
each ramped up smoothly, held, ramped down. :func:`summarize` reports for each load ``|twist|/|load|``, the
angle between them and the cross-talk (rotation under a force, displacement under a moment), from the settled
second half of each hold, next to the quasi-static solution. :func:`plot_fig9` draws the Fig. 9 reproduction
(and, zoomed on the first load, Fig. 10).

Command line: ``kinestat simulate [--plot fig9.png] [--fig10 fig10.png] [--json]`` (:func:`main`; both runs
together take a few seconds). MuJoCo and matplotlib are the
optional extra ``pip install kinestat[sim]``; the quasi-static part needs neither.

Conventions: linear-first ``[δp; θ]`` / ``[f; m]``, base (world) axes; ``δp = P(q) − P(q_e)`` and
``θ = log(R(q) R(q_e)ᵀ)`` (rotation vector), as in the Rust core.

>>> import numpy as np
>>> from kinestat import sim
>>> setup = sim.puma_setup()
>>> qs = sim.quasi_static(setup.arm, setup.q_e, setup.k_total, force=[0.2, 0, 0])
>>> ratio = np.linalg.norm(qs["displacement"]) / 0.2
>>> bool(abs(ratio / setup.c_d - 1) < 0.01)
True
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence, Tuple

import numpy as np
from numpy.typing import ArrayLike

from . import _native
from ._native import SerialChain
from .errors import DimensionError, InvalidInputError, NonFiniteError

__all__ = [
    "Load",
    "LoadSequence",
    "PumaSetup",
    "SimulationResult",
    "build_mjcf",
    "format_summary",
    "local_isotropy_control",
    "main",
    "paper_load_sequence",
    "plot_fig9",
    "puma_setup",
    "quasi_static",
    "rotation_vector",
    "simulate",
    "summarize",
]

#: Joint damping as a fraction of the joint stiffness, in seconds (Verotti et al. 2016 §11.2: ``1e-3·k_p`` N m s/rad).
PAPER_DAMPING_FACTOR = 1e-3


# --------------------------------------------------------------------------------------------------------------
# The PUMA example and its control
# --------------------------------------------------------------------------------------------------------------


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
    from .synthesis import synthesize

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
    from .examples import puma_verotti2016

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


# --------------------------------------------------------------------------------------------------------------
# Loads
# --------------------------------------------------------------------------------------------------------------


def _smooth_step(s: np.ndarray) -> np.ndarray:
    """``10s³ − 15s⁴ + 6s⁵``: 0 → 1 with zero first and second derivatives at both ends."""
    return np.asarray(s**3 * (10.0 + s * (-15.0 + 6.0 * s)))


@dataclass(frozen=True)
class Load:
    """One load of a sequence: ``wrench = [f; m]`` (base axes), raised from ``start`` over ``ramp`` seconds by
    a C² quintic ``10s³ − 15s⁴ + 6s⁵`` (gentle: it excites the lightly damped modes little), held for ``hold``
    seconds, lowered over ``ramp`` seconds."""

    label: str
    wrench: Tuple[float, float, float, float, float, float]
    start: float
    ramp: float
    hold: float

    @property
    def is_force(self) -> bool:
        """Whether the load is a force (else a pure couple)."""
        return bool(np.linalg.norm(self.wrench[:3]) > 0.0)

    @property
    def hold_window(self) -> Tuple[float, float]:
        """The settled part of the hold (its second half), where the static response is read."""
        end = self.start + self.ramp + self.hold
        return end - 0.5 * self.hold, end

    @property
    def end(self) -> float:
        """The time the load is back to zero."""
        return self.start + 2.0 * self.ramp + self.hold

    def scale(self, t: np.ndarray) -> np.ndarray:
        """The load factor in ``[0, 1]`` at times ``t``.

        >>> Load("Fx", (1.0, 0, 0, 0, 0, 0), 0.0, 1.0, 1.0).scale(np.array([0.5, 1.5, 2.5])).tolist()
        [0.5, 1.0, 0.5]
        """
        t = np.asarray(t, dtype=float)
        up = np.clip((t - self.start) / self.ramp, 0.0, 1.0)
        down = np.clip((t - self.start - self.ramp - self.hold) / self.ramp, 0.0, 1.0)
        return np.asarray(_smooth_step(up) - _smooth_step(down))


@dataclass(frozen=True)
class LoadSequence:
    """Loads applied one after the other; ``duration`` is the simulated time."""

    loads: Tuple[Load, ...]
    duration: float

    def wrench(self, t: float) -> np.ndarray:
        """The total wrench ``[f; m]`` at time ``t``."""
        return np.asarray(self.wrench_series(np.array([t]))[0])

    def wrench_series(self, t: np.ndarray) -> np.ndarray:
        """The total wrench at each of the times ``t`` (T,), shape (T, 6)."""
        t = np.asarray(t, dtype=float)
        w = np.zeros((t.size, 6))
        for load in self.loads:
            w += np.outer(load.scale(t), np.asarray(load.wrench, dtype=float))
        return w


def paper_load_sequence(
    force: float = 0.2,
    moment: float = 0.5,
    ramp: float = 0.6,
    hold: float = 1.6,
    pause: float = 0.4,
) -> LoadSequence:
    """Verotti et al. 2016 §11.2: ``force`` N along x, y, z, then ``moment`` N m about x, y, z, each ramped, held, lowered.

    >>> seq = paper_load_sequence()
    >>> [l.label for l in seq.loads]
    ['Fx', 'Fy', 'Fz', 'Mx', 'My', 'Mz']
    >>> seq.wrench(seq.loads[0].start + seq.loads[0].ramp + 0.1)[:3].round(12).tolist()
    [0.2, 0.0, 0.0]
    """
    loads: List[Load] = []
    t = pause
    for kind, magnitude in (("F", force), ("M", moment)):
        for axis, name in enumerate("xyz"):
            w = [0.0] * 6
            w[axis + (0 if kind == "F" else 3)] = magnitude
            loads.append(Load(f"{kind}{name}", tuple(w), t, ramp, hold))  # type: ignore[arg-type]
            t += 2.0 * ramp + hold + pause
    return LoadSequence(tuple(loads), t)


# --------------------------------------------------------------------------------------------------------------
# MuJoCo model and simulation
# --------------------------------------------------------------------------------------------------------------


def _require_mujoco() -> Any:
    try:
        import mujoco  # type: ignore[import-untyped, unused-ignore]
    except ImportError as e:  # pragma: no cover - exercised only without the extra
        raise ImportError(
            "kinestat.sim.simulate needs MuJoCo: pip install 'kinestat[sim]' (or pip install mujoco)"
        ) from e
    return mujoco


# The SO(3) logarithm (axis × angle, |θ| ≤ π) lives in screw-core (`screw_core::lie::so3_log`).
rotation_vector = _native.so3_log


def _full_inertia(mass: float, seg: np.ndarray, radius: float) -> Tuple[np.ndarray, np.ndarray]:
    """Centre of mass and 3×3 inertia (about it) of a solid rod from the origin to ``seg`` of ``radius``;
    a sphere of ``radius`` when the segment is (nearly) empty."""
    length = float(np.linalg.norm(seg))
    if length < radius:
        return np.zeros(3), np.eye(3) * (0.4 * mass * radius**2)
    u = seg / length
    axial = 0.5 * mass * radius**2
    transverse = mass * (3.0 * radius**2 + length**2) / 12.0
    inertia = transverse * (np.eye(3) - np.outer(u, u)) + axial * np.outer(u, u)
    return 0.5 * seg, inertia


def _check_array(what: str, a: np.ndarray, shape: Tuple[int, ...]) -> None:
    """Raise kinestat's DimensionError / NonFiniteError (both ValueError) for a wrong shape or NaN/inf."""
    if a.shape != shape:
        raise DimensionError(f"{what}: expected shape {shape}, found {a.shape}", what=what,
                             expected=shape, found=a.shape)
    if not np.all(np.isfinite(a)):
        raise NonFiniteError(f"{what} is not finite", what=what)


def _fmt(v: ArrayLike) -> str:
    return " ".join(f"{float(x):.17g}" for x in np.asarray(v, dtype=float).ravel())


def build_mjcf(
    arm: SerialChain,
    q_e: ArrayLike,
    k_p: ArrayLike,
    tool_point: Optional[ArrayLike] = None,
    damping_factor: float = PAPER_DAMPING_FACTOR,
    link_masses: Optional[ArrayLike] = None,
    link_radius: float = 0.03,
    armature: float = 1e-3,
    timestep: float = 5e-4,
) -> str:
    """An MJCF model of ``arm`` whose zero configuration is the reference posture ``q_e``.

    Body ``i`` sits at joint frame ``i`` at ``q_e`` (``arm.joint_frames(q_e)``); its joint axis is the Jacobian
    column's axis expressed in that frame, so any chain (DH, URDF, prismatic joints) is reproduced exactly, and
    MuJoCo's ``qpos = q − q_e``. Joint ``i`` has ``stiffness = k_p[i]``, ``springref = 0`` (that is ``q_e``),
    ``damping = damping_factor·k_p[i]`` and rotor inertia ``armature``. Link ``i`` is a solid rod of mass
    ``link_masses[i]`` (default 1.0 kg down to 0.1 kg) from joint ``i`` to joint ``i + 1`` (the tool point for
    the last), radius ``link_radius``. The masses are small so that the lightly damped modes (Verotti et al. 2016's damping
    is only ``1e-3·k_p``) are fast compared with the load ramps: the response is quasi-static. Gravity is off and
    there are no contacts. The tool is the site ``tool`` in the last body, oriented as the tip frame.

    Limit: MuJoCo's compiler merges a body or site with its parent frame when their offset is below its
    ``mjEPS`` (1e-6 m, 1e-6 rad) — its "sameframe" optimisation — so geometry finer than a micrometre or a
    microradian (e.g. a DH length of 1e-7 m) is not reproduced by the MuJoCo model; the Rust core is exact there.

    >>> m = build_mjcf(SerialChain.from_dh([0.0], [1.0], [0.0]), [0.3], [10.0])
    >>> 'stiffness="10"' in m and 'site name="tool"' in m
    True
    """
    q = np.asarray(q_e, dtype=float)
    kp = np.asarray(k_p, dtype=float)
    n = int(arm.dof)
    _check_array("k_p", kp, (n,))
    if np.any(kp < 0.0):
        raise InvalidInputError("k_p: joint stiffnesses must be ≥ 0", what="k_p")
    for name, value in (("damping_factor", damping_factor), ("link_radius", link_radius),
                        ("armature", armature), ("timestep", timestep)):
        if not (math.isfinite(value) and value >= 0.0) or (name in ("link_radius", "timestep") and value == 0.0):
            raise InvalidInputError(f"{name} must be finite and positive (≥ 0 for damping and armature)",
                                    what=name)
    frames = np.asarray(arm.joint_frames(q), dtype=float)  # (n + 1, 4, 4): joints after motion, then the tip
    jac = np.asarray(arm.jacobian(q), dtype=float)
    kinds = list(arm.joint_types)
    masses = np.asarray(
        link_masses if link_masses is not None else np.linspace(1.0, 0.1, n), dtype=float
    )
    _check_array("link_masses", masses, (n,))
    if np.any(masses <= 0.0):
        raise InvalidInputError("link_masses must be positive", what="link_masses")
    tool_local = np.zeros(3) if tool_point is None else np.asarray(tool_point, dtype=float)
    _check_array("tool_point", tool_local, (3,))
    tool_world = frames[-1][:3, :3] @ tool_local + frames[-1][:3, 3]

    lines = [
        '<mujoco model="kinestat">',
        '  <compiler angle="radian" autolimits="true"/>',
        f'  <option timestep="{timestep:.17g}" gravity="0 0 0" integrator="implicitfast">',
        '    <flag contact="disable"/>',
        "  </option>",
        "  <worldbody>",
    ]
    parent = np.eye(4)
    for i in range(n):
        rel = np.linalg.solve(parent, frames[i])
        rot = frames[i][:3, :3]
        quat = _quat_wxyz(rel[:3, :3])
        if kinds[i] == "revolute":
            axis_world = jac[3:, i]
            jtype = "hinge"
        else:
            axis_world = jac[:3, i]
            jtype = "slide"
        axis_local = rot.T @ axis_world
        nxt = frames[i + 1][:3, 3] if i + 1 < n else tool_world
        seg = rot.T @ (nxt - frames[i][:3, 3])
        com, inertia = _full_inertia(float(masses[i]), seg, link_radius)
        indent = "  " * (i + 2)
        lines.append(f'{indent}<body name="link{i + 1}" pos="{_fmt(rel[:3, 3])}" quat="{_fmt(quat)}">')
        lines.append(
            f'{indent}  <joint name="j{i + 1}" type="{jtype}" axis="{_fmt(axis_local)}" '
            f'stiffness="{kp[i]:.17g}" springref="0" damping="{damping_factor * kp[i]:.17g}" '
            f'armature="{armature:.17g}"/>'
        )
        full = [inertia[0, 0], inertia[1, 1], inertia[2, 2], inertia[0, 1], inertia[0, 2], inertia[1, 2]]
        lines.append(
            f'{indent}  <inertial pos="{_fmt(com)}" mass="{masses[i]:.17g}" fullinertia="{_fmt(full)}"/>'
        )
        parent = frames[i]
    last = frames[n - 1]
    tip_rel = np.linalg.solve(last, frames[-1])
    site_pos = tip_rel[:3, :3] @ tool_local + tip_rel[:3, 3]
    indent = "  " * (n + 2)
    lines.append(
        f'{indent}<site name="tool" pos="{_fmt(site_pos)}" quat="{_fmt(_quat_wxyz(tip_rel[:3, :3]))}"/>'
    )
    for i in reversed(range(n)):
        lines.append("  " * (i + 2) + "</body>")
    lines += ["  </worldbody>", "</mujoco>"]
    return "\n".join(lines)


def _quat_wxyz(r: np.ndarray) -> np.ndarray:
    theta = rotation_vector(r)
    angle = float(np.linalg.norm(theta))
    if angle < 1e-300:
        return np.array([1.0, 0.0, 0.0, 0.0])
    axis = theta / angle
    return np.concatenate([[math.cos(angle / 2.0)], math.sin(angle / 2.0) * axis])


@dataclass
class SimulationResult:
    """Time histories of one run, sampled every ``stride`` steps.

    ``t`` (T,), ``wrench`` (T, 6) the applied ``[f; m]``, ``displacement`` (T, 3) ``P − P(q_e)``, ``rotation``
    (T, 3) ``log(R R(q_e)ᵀ)``, ``q`` (T, n) joint coordinates; ``controlled`` tells whether ``k_c`` was on.
    """

    t: np.ndarray
    wrench: np.ndarray
    displacement: np.ndarray
    rotation: np.ndarray
    q: np.ndarray
    controlled: bool
    timestep: float
    mjcf: str = field(repr=False, default="")

    def window_mean(self, t0: float, t1: float) -> Tuple[np.ndarray, np.ndarray]:
        """Mean displacement and rotation over ``t0 ≤ t ≤ t1`` (the settled static response)."""
        sel = (self.t >= t0) & (self.t <= t1)
        if not np.any(sel):
            raise ValueError(f"no samples in [{t0}, {t1}]")
        return self.displacement[sel].mean(axis=0), self.rotation[sel].mean(axis=0)


def simulate(
    arm: SerialChain,
    q_e: ArrayLike,
    k_p: ArrayLike,
    k_c: Optional[np.ndarray] = None,
    sequence: Optional[LoadSequence] = None,
    tool_point: Optional[ArrayLike] = None,
    timestep: float = 5e-4,
    stride: int = 10,
    **model: Any,
) -> SimulationResult:
    """Run the load ``sequence`` (default :func:`paper_load_sequence`) through MuJoCo.

    Each step: kinematics at the current state (``mj_step1``), then ``qfrc_applied = −k_c (q − q_e)`` plus the
    load applied at the current tool point with ``mj_applyFT`` (world axes), then integration (``mj_step2``).
    ``k_c=None`` runs the passive arm. ``model`` is passed to :func:`build_mjcf` (masses, armature, damping).

    >>> import numpy as np
    >>> arm = SerialChain.from_dh([0.0], [1.0], [0.0])
    >>> seq = LoadSequence((Load("Mz", (0, 0, 0, 0, 0, 1.0), 0.0, 0.5, 1.0),), 2.0)
    >>> r = simulate(arm, [0.0], [10.0], sequence=seq, link_masses=[0.01])
    >>> d, th = r.window_mean(*seq.loads[0].hold_window)
    >>> bool(abs(th[2] - 0.1) < 1e-4)   # k θ = m
    True
    """
    mujoco = _require_mujoco()
    seq = sequence if sequence is not None else paper_load_sequence()
    q0 = np.asarray(q_e, dtype=float)
    n = int(arm.dof)
    kc = None if k_c is None else np.asarray(k_c, dtype=float)
    if kc is not None:
        _check_array("k_c", kc, (n, n))
    if stride < 1:
        raise InvalidInputError("stride must be ≥ 1", what="stride")
    xml = build_mjcf(arm, q0, k_p, tool_point=tool_point, timestep=timestep, **model)
    m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    site = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_SITE, "tool")
    body = int(m.site_bodyid[site])
    mujoco.mj_forward(m, d)
    p_ref = d.site_xpos[site].copy()
    r_ref = d.site_xmat[site].reshape(3, 3).copy()

    steps = int(round(seq.duration / timestep))
    samples = steps // stride + 1
    t_out = np.zeros(samples)
    w_out = np.zeros((samples, 6))
    d_out = np.zeros((samples, 3))
    r_out = np.zeros((samples, 3))
    q_out = np.zeros((samples, n))
    qpos = d.qpos  # views into MuJoCo's buffers: no allocation per step
    qfrc = d.qfrc_applied
    # The load at every step, precomputed (d.time = step · timestep from a fresh MjData).
    loads = seq.wrench_series(np.arange(steps + 1) * timestep)
    forces = np.ascontiguousarray(loads[:, :3])
    torques = np.ascontiguousarray(loads[:, 3:])
    k = 0
    for step in range(steps + 1):
        mujoco.mj_step1(m, d)
        w = loads[step]
        if step % stride == 0 and k < samples:
            t_out[k] = d.time
            w_out[k] = w
            d_out[k] = d.site_xpos[site] - p_ref
            r_out[k] = rotation_vector(d.site_xmat[site].reshape(3, 3) @ r_ref.T)
            q_out[k] = q0 + qpos
            k += 1
        if kc is not None:
            np.matmul(kc, qpos, out=qfrc)
            np.negative(qfrc, out=qfrc)
        else:
            qfrc[:] = 0.0
        mujoco.mj_applyFT(m, d, forces[step], torques[step], d.site_xpos[site], body, qfrc)
        mujoco.mj_step2(m, d)
    return SimulationResult(
        t=t_out[:k],
        wrench=w_out[:k],
        displacement=d_out[:k],
        rotation=r_out[:k],
        q=q_out[:k],
        controlled=kc is not None,
        timestep=timestep,
        mjcf=xml,
    )


# --------------------------------------------------------------------------------------------------------------
# Summary, plot, command line
# --------------------------------------------------------------------------------------------------------------


def _angle_deg(a: np.ndarray, b: np.ndarray) -> float:
    na, nb = float(np.linalg.norm(a)), float(np.linalg.norm(b))
    if na == 0.0 or nb == 0.0:
        return float("nan")
    return math.degrees(math.acos(max(-1.0, min(1.0, float(a @ b) / (na * nb)))))


def _response_metrics(load: np.ndarray, displacement: np.ndarray, rotation: np.ndarray) -> Dict[str, float]:
    f, m = load[:3], load[3:]
    is_force = bool(np.linalg.norm(f) > 0.0)
    main, cross, applied = (displacement, rotation, f) if is_force else (rotation, displacement, m)
    return {
        "ratio": float(np.linalg.norm(main) / np.linalg.norm(applied)),
        "angle_deg": _angle_deg(main, applied),
        "cross_talk": float(np.linalg.norm(cross)),
    }


def summarize(
    setup: PumaSetup,
    runs: Sequence[SimulationResult],
    sequence: LoadSequence,
    tool_point: Optional[ArrayLike] = None,
) -> List[Dict[str, Any]]:
    """For each load and each run: the static response at the end of the hold (MuJoCo) and the quasi-static
    solution, as ``ratio = |twist part|/|load|`` (m/N for a force, rad/(N m) for a moment), ``angle_deg``
    between them, ``cross_talk`` (|rotation| under a force in rad, |displacement| under a moment in m), and
    ``mujoco_vs_quasi_static`` = ``|x_mujoco − x_qs| / |x_qs|`` of the loaded part.
    """
    rows: List[Dict[str, Any]] = []
    for load in sequence.loads:
        w = np.asarray(load.wrench, dtype=float)
        row: Dict[str, Any] = {"load": load.label, "wrench": w.tolist()}
        for run in runs:
            k = setup.k_total if run.controlled else setup.k_passive
            qs = quasi_static(setup.arm, setup.q_e, k, w[:3], w[3:], tool_point)
            d_mj, r_mj = run.window_mean(*load.hold_window)
            main_mj = d_mj if load.is_force else r_mj
            main_qs = qs["displacement"] if load.is_force else qs["rotation"]
            entry = {
                "mujoco": _response_metrics(w, d_mj, r_mj),
                "quasi_static": _response_metrics(w, qs["displacement"], qs["rotation"]),
                "mujoco_vs_quasi_static": float(
                    np.linalg.norm(main_mj - main_qs) / np.linalg.norm(main_qs)
                ),
                "mujoco_displacement": d_mj.tolist(),
                "mujoco_rotation": r_mj.tolist(),
                "quasi_static_displacement": np.asarray(qs["displacement"]).tolist(),
                "quasi_static_rotation": np.asarray(qs["rotation"]).tolist(),
                "newton_iterations": int(qs["iterations"]),
            }
            row["with_control" if run.controlled else "without_control"] = entry
        rows.append(row)
    return rows


def format_summary(rows: Sequence[Dict[str, Any]], c_d: float, c_r: float) -> str:
    """The summary as a text table (one line per load and run)."""
    out = [
        f"targets: c_d = {c_d:.4g} m/N, c_r = {c_r:.4g} rad/(N m); static response = mean over the second half "
        "of each hold",
        f"{'load':<5} {'control':<8} {'|t|/|load| MJ':>14} {'QS':>12} {'angle° MJ':>10} {'QS':>8} "
        f"{'cross-talk MJ':>14} {'QS':>10} {'MJ vs QS':>9}",
    ]
    for row in rows:
        for key, name in (("with_control", "with"), ("without_control", "without")):
            if key not in row:
                continue
            e = row[key]
            mj, qs = e["mujoco"], e["quasi_static"]
            out.append(
                f"{row['load']:<5} {name:<8} {mj['ratio']:>14.5e} {qs['ratio']:>12.5e} "
                f"{mj['angle_deg']:>10.3f} {qs['angle_deg']:>8.3f} {mj['cross_talk']:>14.3e} "
                f"{qs['cross_talk']:>10.3e} {100 * e['mujoco_vs_quasi_static']:>8.3f}%"
            )
    out.append("units: ratio m/N (forces) or rad/(N m) (moments); cross-talk rad (forces) or m (moments)")
    return "\n".join(out)


def plot_fig9(
    runs: Sequence[SimulationResult],
    path: str,
    title: Optional[str] = None,
    t_range: Optional[Tuple[float, float]] = None,
) -> str:
    """Verotti et al. 2016 Fig. 9: tip displacement (top), rotation vector (middle) and loads (bottom) against time,
    with control (solid) and without (dashed). ``t_range`` zooms on a time window (Fig. 10 is the first load
    cycle). Writes a PNG to ``path`` and returns it."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    colors = ("tab:red", "tab:green", "tab:blue")
    fig, axes = plt.subplots(3, 1, figsize=(12, 9), sharex=True)
    for run in runs:
        style = "-" if run.controlled else "--"
        tag = "with k_c" if run.controlled else "without k_c"
        for i, c in enumerate(colors):
            axes[0].plot(run.t, 1e3 * run.displacement[:, i], style, color=c, lw=1.2,
                         label=f"u{'xyz'[i]} {tag}")
            axes[1].plot(run.t, 1e3 * run.rotation[:, i], style, color=c, lw=1.2,
                         label=f"Θ{'xyz'[i]} {tag}")
    base = runs[0]
    for i, c in enumerate(colors):
        axes[2].plot(base.t, base.wrench[:, i], "-", color=c, lw=1.2, label=f"F{'xyz'[i]} (N)")
        axes[2].plot(base.t, base.wrench[:, 3 + i], ":", color=c, lw=1.6, label=f"M{'xyz'[i]} (N m)")
    axes[0].set_ylabel("displacement u (mm)")
    axes[1].set_ylabel("rotation Θ (mrad)")
    axes[2].set_ylabel("load")
    axes[2].set_xlabel("time (s)")
    for ax in axes:
        ax.grid(True, alpha=0.3)
        ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    if t_range is not None:
        axes[2].set_xlim(*t_range)
        for ax in axes:  # y limits from the data inside the window only
            ys = [
                line.get_ydata()[(line.get_xdata() >= t_range[0]) & (line.get_xdata() <= t_range[1])]
                for line in ax.get_lines()
            ]
            lo = min(float(np.min(y)) for y in ys if len(y))
            hi = max(float(np.max(y)) for y in ys if len(y))
            pad = 0.05 * (hi - lo) if hi > lo else 1.0
            ax.set_ylim(lo - pad, hi + pad)
    fig.suptitle(title or "PUMA static response (Verotti et al. 2016 Fig. 9): with control (solid), without (dashed)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def main(argv: Optional[List[str]] = None) -> int:
    """``kinestat simulate [--plot fig9.png] [--json]``: the paper's load sequence on the PUMA example in
    MuJoCo, with and without control; prints the numeric summary (or JSON) and optionally writes the plot.

    >>> main(["--help"])  # doctest: +ELLIPSIS
    usage: kinestat simulate ...
    0
    """
    args_in = list(sys.argv[1:] if argv is None else argv)
    if args_in[:1] == ["simulate"]:
        args_in = args_in[1:]
    parser = argparse.ArgumentParser(
        prog="kinestat simulate",
        description="Verotti et al. 2016 §11.2 / Fig. 9: the PUMA example with the synthesized local-isotropy control, "
        "loaded by 0.2 N along x, y, z and 0.5 N m about x, y, z (MuJoCo), with and without control.",
    )
    parser.add_argument("--plot", metavar="PNG", help="write the Fig. 9 reproduction to this PNG file")
    parser.add_argument(
        "--fig10", metavar="PNG", help="also write the first load cycle (Fx) zoomed, as Verotti et al. 2016 Fig. 10"
    )
    parser.add_argument("--json", action="store_true", help="print the summary as JSON")
    parser.add_argument("--force", type=float, default=0.2, help="force magnitude, N (default 0.2)")
    parser.add_argument("--moment", type=float, default=0.5, help="moment magnitude, N m (default 0.5)")
    parser.add_argument("--timestep", type=float, default=5e-4, help="MuJoCo time step, s (default 5e-4)")
    try:
        args = parser.parse_args(args_in)
    except SystemExit as e:  # --help, or bad options: report the status instead of exiting the caller
        return int(e.code or 0)

    setup = puma_setup()
    seq = paper_load_sequence(force=args.force, moment=args.moment)
    runs = [
        simulate(setup.arm, setup.q_e, setup.k_p, setup.k_c, seq, timestep=args.timestep),
        simulate(setup.arm, setup.q_e, setup.k_p, None, seq, timestep=args.timestep),
    ]
    rows = summarize(setup, runs, seq)
    if args.plot:
        plot_fig9(runs, args.plot)
    if args.fig10:
        first = seq.loads[0]
        plot_fig9(
            runs,
            args.fig10,
            title="PUMA static response, load along x (Verotti et al. 2016 Fig. 10)",
            t_range=(0.0, first.end + 0.2),
        )
    if args.json:
        doc = {
            "example": "Verotti et al. 2016 §11 PUMA, local isotropic compliance, parallel arrangement",
            "c_d": setup.c_d,
            "c_r": setup.c_r,
            "timestep": args.timestep,
            "damping_factor": PAPER_DAMPING_FACTOR,
            "loads": rows,
            "plot": args.plot,
            "fig10": args.fig10,
        }
        print(json.dumps(doc, indent=2))
    else:
        print(format_summary(rows, setup.c_d, setup.c_r))
        for path in (args.plot, args.fig10):
            if path:
                print(f"plot written to {path}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
