"""Closed-loop runs of the spatial impedance controller on a 7-DoF arm in MuJoCo (the Franka Panda example).

The model is :func:`kinestat.sim.build_mjcf` of the Panda chain (bodies at the joint frames, rod inertias from
approximate link masses, no joint springs, gravity off: perfect gravity compensation). Each step reads
``q, q̇`` and ``M(q)`` (``mj_fullM``), asks :class:`kinestat.impedance.ArmImpedanceController` for the torque
and applies it with the external push (``mj_applyFT`` at the tool site).

Runs (``kinestat impedance --robot panda --plot run.png``):

* :func:`run_hold` — hold a pose under a 10 N push at the tool, with or without null-space stiffness: the tool
  error, the elbow drift (joint 4's origin) during and after the push.
* :func:`run_trajectory` — track a slow circle of the virtual frame.
* :func:`run_stiffness_change` — stiffen online under a push through an :class:`~kinestat.impedance.EnergyTank`
  (SPD-interpolated schedule): the tank energy and the stored spring energy.
* :func:`damping_ratios` — release the arm from a small offset along each principal direction of ``(K, Λ)``
  and identify the damping ratio of each modal response (least squares on ``η̈ + 2ζω η̇ + ω² η = 0``).

>>> import kinestat.impedance_sim as isim
>>> setup = isim.panda_setup()
>>> setup.arm.dof
7
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence

import numpy as np
import numpy.typing as npt

from . import examples, sim
from .sim.timedomain import _require_mujoco
from ._native import (
    ArmImpedanceController,
    EnergyTank,
    ImpedanceTick,
    ImpedanceController,
    SerialChain,
    SpatialCompliance,
    orientation_torque,
    matched_orientation_stiffness,
)

__all__ = [
    "PANDA_LINK_MASSES",
    "ImpedanceSetup",
    "RunResult",
    "panda_setup",
    "run_hold",
    "run_trajectory",
    "run_stiffness_change",
    "damping_ratios",
    "orientation_comparison",
    "plot_runs",
    "main",
]

F64 = npt.NDArray[np.float64]

#: Approximate link masses of the Panda, kg (links 1–7, hand not included): the order of magnitude of the
#: published identified values, enough for an inertia-aware controller to be tested against.
PANDA_LINK_MASSES = np.array([4.97, 0.65, 3.23, 3.59, 1.23, 1.67, 0.74])


@dataclass
class ImpedanceSetup:
    """An arm, its nominal posture, the MJCF model and the compliance used by the runs."""

    arm: SerialChain
    q0: F64
    mjcf: str
    k_t: float
    k_r: F64
    timestep: float
    elbow_body: str = "link4"

    def compliance(self, scale: float = 1.0) -> SpatialCompliance:
        """The compliance ``K_t = k_t I``, effective rotational stiffnesses ``k_r``, all times ``scale``."""
        lam = SpatialCompliance.co_stiffnesses_for(self.k_r * scale)
        return SpatialCompliance(np.eye(3), [self.k_t * scale] * 3, lam)

    def controller(
        self,
        null_space_stiffness: float,
        null_space_damping: float = 5.0,
        damping_ratio: Any = 1.0,
        scale: float = 1.0,
        task_damping: Optional[str] = "double",
    ) -> ArmImpedanceController:
        """The controller: eq. 41 without its own damping, inertia-aware damping, the null-space task.
        ``task_damping=None``: no ``M`` needed; eq. 41 then damps with a spatial damping ``2√(k · 2 kg)``
        (the unit-mass rule with a guessed mass, as controllers without a dynamics model do)."""
        n = self.arm.dof
        if task_damping is None:
            from ._native import SpatialDamping

            b_t = 2.0 * math.sqrt(self.k_t * scale * 2.0)
            d = SpatialDamping(np.eye(3), [b_t] * 3, [0.5, 0.5, 0.5])
            base = ImpedanceController(self.arm, self.compliance(scale), damping=d)
        else:
            base = ImpedanceController(self.arm, self.compliance(scale))
        return ArmImpedanceController(
            base,
            null_space_stiffness=np.full(n, float(null_space_stiffness)),
            null_space_damping=np.full(n, float(null_space_damping)),
            rest=self.q0,
            task_damping=task_damping,
            damping_ratio=damping_ratio,
        )


def panda_setup(k_t: float = 800.0, k_r: Sequence[float] = (40.0, 35.0, 30.0), timestep: float = 1e-3) -> ImpedanceSetup:
    """The Panda example (``kinestat.examples.panda()``) at its nominal posture, in MuJoCo."""
    ex = examples.panda()
    q0 = np.asarray(ex.q, dtype=float)
    xml = sim.build_mjcf(
        ex.arm, q0, np.zeros(ex.arm.dof), damping_factor=0.0, link_masses=PANDA_LINK_MASSES,
        link_radius=0.05, armature=0.01, timestep=timestep,
    )
    return ImpedanceSetup(ex.arm, q0, xml, float(k_t), np.asarray(k_r, dtype=float), timestep)


@dataclass
class RunResult:
    """Time histories of one run: ``t`` (T,), ``tool_error`` (T,) m, ``rotation_error`` (T,) rad, ``elbow_drift``
    (T,) m, ``q`` (T, n); ``tank`` and ``stored`` (T,) J for the stiffness-change run."""

    name: str
    t: F64
    tool_error: F64
    rotation_error: F64
    elbow_drift: F64
    q: F64
    tank: Optional[F64] = None
    stored: Optional[F64] = None
    scale: Optional[F64] = None
    summary: Dict[str, float] = field(default_factory=dict)


class _Model:
    """MuJoCo model and data with views of what a step needs."""

    def __init__(self, setup: ImpedanceSetup) -> None:
        self.mj = _require_mujoco()
        self.m = self.mj.MjModel.from_xml_string(setup.mjcf)
        self.d = self.mj.MjData(self.m)
        self.site = self.mj.mj_name2id(self.m, self.mj.mjtObj.mjOBJ_SITE, "tool")
        self.body = int(self.m.site_bodyid[self.site])
        self.elbow = self.mj.mj_name2id(self.m, self.mj.mjtObj.mjOBJ_BODY, setup.elbow_body)
        self.M = np.zeros((self.m.nv, self.m.nv))
        self.q0 = setup.q0
        self.mj.mj_forward(self.m, self.d)

    def inertia(self) -> F64:
        try:  # MuJoCo ≥ 3.3: mj_fullM(m, d, dst)
            self.mj.mj_fullM(self.m, self.d, self.M)
        except TypeError:  # pragma: no cover - older MuJoCo: mj_fullM(m, dst, qM)
            self.mj.mj_fullM(self.m, self.M, self.d.qM)
        return self.M

    def tool_pose(self) -> F64:
        H = np.eye(4)
        H[:3, :3] = self.d.site_xmat[self.site].reshape(3, 3)
        H[:3, 3] = self.d.site_xpos[self.site]
        return H


def _simulate(
    name: str,
    setup: ImpedanceSetup,
    ctl: ArmImpedanceController,
    duration: float,
    push: Any,
    H_v_of_t: Any,
    q_start: Optional[F64] = None,
    on_tick: Any = None,
    stride: int = 5,
    pass_inertia: bool = True,
) -> RunResult:
    """Run ``duration`` s; ``push(t) -> (3,)`` N at the tool (world axes), ``H_v_of_t(t) -> (H_v, v_v)``."""
    md = _Model(setup)
    mj, m, d = md.mj, md.m, md.d
    if q_start is not None:
        d.qpos[:] = q_start - setup.q0
        mj.mj_forward(m, d)
    elbow0 = d.xpos[md.elbow].copy()
    steps = int(round(duration / setup.timestep))
    rows: List[List[float]] = []
    qs: List[F64] = []
    zero3 = np.zeros(3)
    state: Dict[str, Any] = {"ctl": ctl}
    for k in range(steps + 1):
        mj.mj_step1(m, d)
        t = d.time
        q = setup.q0 + d.qpos
        H_v, v_v = H_v_of_t(t)
        M = md.inertia() if pass_inertia else None
        info = state["ctl"].tick(q, d.qvel, H_v, v_v=v_v, M=M)
        if on_tick is not None:
            on_tick(t, q, H_v, info, state)
        d.qfrc_applied[:] = info.tau
        mj.mj_applyFT(m, d, np.asarray(push(t), dtype=float), zero3, d.site_xpos[md.site], md.body, d.qfrc_applied)
        if k % stride == 0:
            H_r = md.tool_pose()
            rot = sim.rotation_vector(H_r[:3, :3] @ H_v[:3, :3].T)
            rows.append([
                t, float(np.linalg.norm(H_r[:3, 3] - H_v[:3, 3])), float(np.linalg.norm(rot)),
                float(np.linalg.norm(d.xpos[md.elbow] - elbow0)),
                *state.get("extra", ()),
            ])
            qs.append(q.copy())
        mj.mj_step2(m, d)
    a = np.asarray(rows)
    return RunResult(name, a[:, 0], a[:, 1], a[:, 2], a[:, 3], np.asarray(qs),
                     tank=a[:, 4] if a.shape[1] > 4 else None,
                     stored=a[:, 5] if a.shape[1] > 5 else None,
                     scale=a[:, 6] if a.shape[1] > 6 else None)


def _push(force: float, t0: float, t1: float, direction: Sequence[float] = (0.0, 1.0, 0.0)) -> Any:
    f = force * np.asarray(direction, dtype=float) / np.linalg.norm(direction)
    zero = np.zeros(3)
    return lambda t: f if t0 <= t < t1 else zero


def run_hold(
    setup: ImpedanceSetup,
    null_space_stiffness: float,
    force: float = 10.0,
    push_window: Sequence[float] = (0.2, 1.2),
    duration: float = 2.0,
    inertia: bool = True,
) -> RunResult:
    """Hold the nominal tool pose; a ``force`` N push along ``y`` at the tool during ``push_window``.

    ``inertia=True``: the dynamically consistent null space and the inertia-aware damping (``M`` passed);
    ``False``: the kinematic null space and a spatial damping (no ``M``), as controllers without a dynamics
    model run.

    ``summary``: ``tool_error_under_push`` (m, mean over the last 0.2 s of the push), ``elbow_drift_max`` (m),
    ``elbow_drift_final`` (m, after the push, the arm settled).
    """
    H_v = setup.arm.fk(setup.q0)
    zero6 = np.zeros(6)
    ctl = setup.controller(null_space_stiffness, task_damping="double" if inertia else None)
    name = f"hold{'' if inertia else ' (no M)'}, null-space stiffness {null_space_stiffness:g} N·m/rad"
    r = _simulate(name, setup, ctl, duration, _push(force, push_window[0], push_window[1]), lambda t: (H_v, zero6),
                  pass_inertia=inertia)
    t0, t1 = push_window
    sel = (r.t > t1 - 0.2) & (r.t < t1)
    r.summary = {
        "tool_error_under_push": float(r.tool_error[sel].mean()),
        "elbow_drift_max": float(r.elbow_drift.max()),
        "elbow_drift_final": float(r.elbow_drift[-1]),
        "tool_error_final": float(r.tool_error[-1]),
    }
    return r


def run_trajectory(
    setup: ImpedanceSetup, null_space_stiffness: float, radius: float = 0.05, period: float = 4.0,
    duration: float = 4.0,
) -> RunResult:
    """Track a circle of ``radius`` m in the base ``yz`` plane, one turn per ``period`` s (slow: the tracking
    error is the spring's answer to the arm's inertia). ``summary``: ``tool_error_rms`` (m),
    ``elbow_drift_max`` (m)."""
    H0 = setup.arm.fk(setup.q0)
    w = 2.0 * math.pi / period

    def target(t: float) -> Any:
        H = H0.copy()
        H[1, 3] += radius * math.sin(w * t)
        H[2, 3] += radius * (1.0 - math.cos(w * t))
        # Body velocity of the virtual frame (its rotation is constant): R_vᵀ ṗ_v.
        pdot = np.array([0.0, radius * w * math.cos(w * t), radius * w * math.sin(w * t)])
        return H, np.concatenate([H[:3, :3].T @ pdot, np.zeros(3)])

    ctl = setup.controller(null_space_stiffness)
    r = _simulate(f"circle, null-space stiffness {null_space_stiffness:g}", setup, ctl, duration,
                  lambda t: np.zeros(3), target)
    r.summary = {
        "tool_error_rms": float(np.sqrt(np.mean(r.tool_error**2))),
        "elbow_drift_max": float(r.elbow_drift.max()),
        # The circle closes at t = period: what is left at the elbow is self-motion, not the tool's path.
        "elbow_drift_final": float(r.elbow_drift[-1]),
    }
    return r


def run_stiffness_change(
    setup: ImpedanceSetup,
    force: float = 10.0,
    soft: float = 0.4,
    stiff: float = 1.6,
    t_change: Sequence[float] = (0.6, 0.9),
    duration: float = 2.0,
    tank_energy: float = 0.02,
    use_tank: bool = True,
    tank_max: float = 1.0,
) -> RunResult:
    """Stiffen from ``soft``× to ``stiff``× the setup's compliance during ``t_change`` while a constant push
    holds the tool away from ``H_v``; the schedule is :meth:`SpatialCompliance.interpolate` (affine-invariant)
    and every step of it must be paid for by the tank (``use_tank=False``: paid by nobody, the energy is
    injected). ``summary``: ``tank_min`` (J), ``injected`` (J, the stored energy the schedule added),
    ``scale_reached``, ``t_reached`` (s, when the schedule completed; NaN if it did not).
    """
    H_v = setup.arm.fk(setup.q0)
    zero6 = np.zeros(6)
    c0, c1 = setup.compliance(soft), setup.compliance(stiff)
    tank = EnergyTank(tank_energy, 0.0, tank_max)
    dt = setup.timestep
    ctl0 = setup.controller(50.0, scale=soft)
    progress: Dict[str, Any] = {"s": 0.0, "c": c0, "injected": 0.0}

    def on_tick(t: float, q: F64, Hv: F64, info: ImpedanceTick, state: Dict[str, Any]) -> None:
        # The damper's dissipation refills the tank.
        v = info.tool_velocity
        tank.dissipated(float(v @ info.task_damping @ v) * dt)
        a, b = t_change
        want = min(max((t - a) / (b - a), 0.0), 1.0)
        if want > progress["s"]:
            target = c0.interpolate(c1, want, "affine-invariant")
            H_r = info.tool_pose
            dv = target.stored_energy(H_r, Hv) - progress["c"].stored_energy(H_r, Hv)
            if (not use_tank) or tank.request(dv):
                progress["injected"] += max(dv, 0.0)
                progress["s"], progress["c"] = want, target
                base = ImpedanceController(setup.arm, target)
                n = setup.arm.dof
                state["ctl"] = ArmImpedanceController(
                    base, null_space_stiffness=np.full(n, 50.0), null_space_damping=np.full(n, 5.0),
                    rest=setup.q0, task_damping="double", damping_ratio=1.0)
        state["extra"] = (tank.energy, progress["c"].stored_energy(info.tool_pose, Hv),
                          soft + (stiff - soft) * progress["s"])

    r = _simulate("stiffness change" + (" with tank" if use_tank else " without tank"), setup, ctl0,
                  duration, _push(force, 0.0, duration + 1.0), lambda t: (H_v, zero6), on_tick=on_tick)
    assert r.tank is not None and r.scale is not None
    r.summary = {
        "tank_min": float(r.tank.min()),
        "injected": float(progress["injected"]),
        "scale_reached": float(r.scale[-1]),
        "t_reached": float(r.t[np.argmax(r.scale >= stiff - 1e-12)]) if r.scale[-1] >= stiff - 1e-12 else float("nan"),
    }
    return r


def damping_ratios(
    setup: ImpedanceSetup, zeta: float = 1.0, amplitude: float = 0.004, duration: float = 0.6,
) -> Dict[str, Any]:
    """Release the arm from ``amplitude`` (m, or rad·m for rotational modes) along each principal direction
    ``φ_i`` of ``(K, Λ)`` and identify ``ζ_i`` of the modal response ``η_i = φ_iᵀ Λ x``.

    Returns ``designed`` (6,), ``measured`` (6,), ``natural_frequencies`` (6,) rad/s (designed) and
    ``measured_frequencies`` (6,).
    """
    H_v = setup.arm.fk(setup.q0)
    M0 = _Model(setup).inertia().copy()
    ctl = setup.controller(0.0, null_space_damping=5.0, damping_ratio=zeta)
    design = ctl.damping_design(setup.q0, H_v, M0)
    Phi, w_design = design.modes, design.natural_frequencies
    Lam = ctl.tick(setup.q0, np.zeros(setup.arm.dof), H_v, M=M0).task_inertia
    measured, freqs = np.zeros(6), np.zeros(6)
    J = setup.arm.jacobian(setup.q0)
    zero6 = np.zeros(6)
    for i in range(6):
        dx = Phi[:, i] / np.linalg.norm(Phi[:, i]) * amplitude
        q_start = setup.q0 + np.linalg.lstsq(J, dx, rcond=None)[0]
        samples: List[F64] = []

        def on_tick(t: float, q: F64, Hv: F64, info: ImpedanceTick, state: Dict[str, Any]) -> None:
            H_r = info.tool_pose
            x = np.concatenate([H_r[:3, 3] - Hv[:3, 3], sim.rotation_vector(H_r[:3, :3] @ Hv[:3, :3].T)])
            samples.append(np.concatenate([[t], x, info.tool_velocity]))

        _simulate(f"mode {i}", setup, ctl, duration, lambda t: np.zeros(3), lambda t: (H_v, zero6),
                  q_start=q_start, on_tick=on_tick, stride=10)
        s = np.asarray(samples)
        t, x, v = s[:, 0], s[:, 1:7], s[:, 7:13]
        eta, eta_d = x @ (Lam @ Phi[:, i]), v @ (Lam @ Phi[:, i])
        eta_dd = np.gradient(eta_d, t)
        keep = slice(2, len(t) - 2)
        A = np.column_stack([eta_d[keep], eta[keep]])
        c, *_ = np.linalg.lstsq(A, -eta_dd[keep], rcond=None)
        w = math.sqrt(max(c[1], 0.0))
        freqs[i], measured[i] = w, c[0] / (2.0 * w) if w > 0 else float("nan")
    return {"designed": np.full(6, zeta), "measured": measured, "natural_frequencies": w_design,
            "measured_frequencies": freqs}


def orientation_comparison(
    angles_deg: Sequence[float] = tuple(range(0, 181, 5)),
    lambda_o: Sequence[float] = (6.0, 4.0, 2.0),
    axis: Sequence[float] = (1.0, 1.0, 1.0),
) -> Dict[str, F64]:
    """Restoring-torque magnitudes of the geometric spring, the quaternion-vector error and the rotation-vector
    error (same small-angle stiffness) for rotations of ``angles_deg`` about ``axis`` from ``R_v = I``, and the
    relative frame discrepancy of each under a 90° motion of the scene (zero for the geometric spring)."""
    a = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    K = matched_orientation_stiffness(lambda_o, np.eye(3))
    sigma = _rot(np.array([1.0, 0.0, 0.0]), math.pi / 2)
    out: Dict[str, List[float]] = {k: [] for k in ("geometric", "quaternion", "rotation-vector",
                                                   "disc_geometric", "disc_quaternion", "disc_rotation-vector")}
    for deg in angles_deg:
        R = _rot(a, math.radians(deg))
        for law, stiff in (("geometric", np.asarray(lambda_o, dtype=float)), ("quaternion", K), ("rotation-vector", K)):
            t = orientation_torque(law, R, np.eye(3), stiff)
            out[law].append(float(np.linalg.norm(t)))
            t2 = orientation_torque(law, sigma @ R, sigma, stiff)
            nt = float(np.linalg.norm(t))
            out["disc_" + law].append(float(np.linalg.norm(t2 - sigma @ t)) / nt if nt > 0 else 0.0)
    res = {k: np.asarray(v) for k, v in out.items()}
    res["angle_deg"] = np.asarray(angles_deg, dtype=float)
    return res


def _rot(axis: F64, angle: float) -> F64:
    from .impedance import se3_exp

    return se3_exp(np.concatenate([np.zeros(3), axis * angle]))[:3, :3]


def plot_runs(runs: Sequence[RunResult], path: str, orientation: Optional[Dict[str, F64]] = None) -> None:
    """Tool error, elbow drift and tank energy of ``runs`` (and the orientation comparison) into ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ncols = 4 if orientation is not None else 3
    fig, ax = plt.subplots(1, ncols, figsize=(4.2 * ncols, 3.6))
    for r in runs:
        ax[0].plot(r.t, r.tool_error * 1e3, label=r.name)
        ax[1].plot(r.t, r.elbow_drift * 1e3, label=r.name)
        if r.tank is not None and r.stored is not None:
            ax[2].plot(r.t, r.tank, label=f"tank ({r.name})")
            ax[2].plot(r.t, r.stored, "--", label=f"stored ({r.name})")
    ax[0].set(xlabel="t [s]", ylabel="tool position error [mm]", title="tool error")
    ax[1].set(xlabel="t [s]", ylabel="elbow drift [mm]", title="elbow drift")
    ax[2].set(xlabel="t [s]", ylabel="energy [J]", title="energy tank")
    for a in ax[:3]:
        a.legend(fontsize=6)
        a.grid(alpha=0.3)
    if orientation is not None:
        th = orientation["angle_deg"]
        for law in ("geometric", "quaternion", "rotation-vector"):
            ax[3].plot(th, orientation[law], label=law)
        ax[3].set(xlabel="rotation [deg]", ylabel="|restoring torque| [N m]", title="orientation errors")
        ax[3].legend(fontsize=7)
        ax[3].grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def _progress(items: Sequence[Any], enabled: bool) -> Any:
    if not enabled:
        return items
    try:
        from tqdm import tqdm

        return tqdm(items, desc="kinestat impedance", unit="run")
    except ImportError:  # pragma: no cover - tqdm is optional
        return items


def main(argv: Optional[List[str]] = None) -> int:
    """``kinestat impedance --robot panda [--plot run.png] [--json] [--quick]``: the closed-loop runs.

    Prints the elbow drift under a 10 N push with and without null-space stiffness (50 N·m/rad), the tracking
    error of a slow circle, the stiffness change through the energy tank, the damping ratios identified along
    the principal directions against the design, and the orientation-law comparison at 30°, 90°, 150°.
    """
    p = argparse.ArgumentParser(prog="kinestat impedance --robot", description=main.__doc__)
    p.add_argument("--robot", choices=["panda"], required=True)
    p.add_argument("--plot", metavar="PNG", help="write the plots here")
    p.add_argument("--json", action="store_true", help="print a JSON document")
    p.add_argument("--null-space-stiffness", type=float, default=50.0)
    p.add_argument("--no-progress", action="store_true")
    args = p.parse_args(argv)
    setup = panda_setup()
    jobs = [
        ("hold_without_null_space", lambda: run_hold(setup, 0.0)),
        ("hold_with_null_space", lambda: run_hold(setup, args.null_space_stiffness)),
        ("circle_without_null_space", lambda: run_trajectory(setup, 0.0)),
        ("circle", lambda: run_trajectory(setup, args.null_space_stiffness)),
        ("stiffness_change", lambda: run_stiffness_change(setup)),
        ("damping", lambda: damping_ratios(setup)),
    ]
    results: Dict[str, Any] = {}
    for key, job in _progress(jobs, not (args.no_progress or args.json)):
        results[key] = job()
    orient = orientation_comparison()
    report: Dict[str, Any] = {k: v.summary for k, v in results.items() if isinstance(v, RunResult)}
    dmp = results["damping"]
    report["damping"] = {k: np.asarray(v).tolist() for k, v in dmp.items()}
    sel = [int(np.argmin(abs(orient["angle_deg"] - a))) for a in (30, 90, 150)]
    report["orientation"] = {k: orient[k][sel].tolist() for k in orient}
    if args.plot:
        runs = [results[k] for k in ("hold_without_null_space", "hold_with_null_space", "circle_without_null_space",
                                     "circle", "stiffness_change")]
        plot_runs(runs, args.plot, orient)
    if args.json:
        print(json.dumps(report, indent=2))
        return 0
    h0, h1 = report["hold_without_null_space"], report["hold_with_null_space"]
    print(f"10 N push at the tool (Panda, K_t = {setup.k_t:g} N/m):")
    print(f"  elbow drift after the push: {h0['elbow_drift_final'] * 1e3:.3f} mm without null-space stiffness, "
          f"{h1['elbow_drift_final'] * 1e3:.3f} mm with {args.null_space_stiffness:g} N·m/rad")
    print(f"  elbow drift, largest:       {h0['elbow_drift_max'] * 1e3:.3f} mm / {h1['elbow_drift_max'] * 1e3:.3f} mm")
    print(f"  tool error under the push:  {h1['tool_error_under_push'] * 1e3:.2f} mm (10 N / K_t = {10.0 / setup.k_t * 1e3:.2f} mm)")
    c, c0 = report["circle"], report["circle_without_null_space"]
    print(f"slow circle (r = 5 cm, 4 s): rms tool error {c['tool_error_rms'] * 1e3:.2f} mm; elbow drift once the "
          f"circle closes {c0['elbow_drift_final'] * 1e3:.3f} mm without null-space stiffness, "
          f"{c['elbow_drift_final'] * 1e3:.3f} mm with")
    s = report["stiffness_change"]
    print(f"stiffness change 0.4× → 1.6× through the tank: reached {s['scale_reached']:.2f}×, "
          f"tank ≥ {s['tank_min']:.4f} J, stored energy paid {s['injected']:.4f} J")
    print("damping ratios along the principal directions (designed 1.0):")
    print("  measured:   " + "  ".join(f"{z:.3f}" for z in dmp["measured"]))
    print("  ω design:   " + "  ".join(f"{w:.1f}" for w in dmp["natural_frequencies"]))
    print("  ω measured: " + "  ".join(f"{w:.1f}" for w in dmp["measured_frequencies"]))
    o = report["orientation"]
    print("orientation laws, |τ| [N m] at 30°, 90°, 150° about (1,1,1):")
    for law in ("geometric", "quaternion", "rotation-vector"):
        print(f"  {law:16s} " + "  ".join(f"{x:7.3f}" for x in o[law])
              + "   frame discrepancy " + "  ".join(f"{x:.3f}" for x in o["disc_" + law]))
    if args.plot:
        print(f"plots written to {args.plot}")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
