"""The time response in MuJoCo: the MJCF model of a chain with joint springs, and its simulation under a load
sequence."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Optional, Tuple

import numpy as np
from numpy.typing import ArrayLike

from .. import _native
from .._native import SerialChain
from ..errors import DimensionError, InvalidInputError, NonFiniteError
from .loads import Load, LoadSequence, paper_load_sequence

#: Joint damping as a fraction of the joint stiffness, in seconds (Verotti et al. 2016 §11.2: ``1e-3·k_p`` N m s/rad).
PAPER_DAMPING_FACTOR = 1e-3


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
