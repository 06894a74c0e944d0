"""The 3-RPR compliant wrist and hybrid force/position control (Module 5), in closed loop.

Planar conventions (docs/math.md §1, §6): poses ``(x, y, φ)``; twists / small displacements ``[δr_ox, δr_oy, δφ]``
(the displacement of the origin first); wrenches ``[f_x, f_y, m_O]``; everything in ground coordinates about the
ground origin ``O``. Lengths in metres, forces in newtons.

* :class:`Wrist3RPR` — the spring wrist: ``wrench(pose)`` is eq. 5.6 ``ŵ = Σ k_i (l_i − l_0i) ŝ_i``,
  ``rigidity(pose)`` eq. 5.8 ``K = j k jᵀ + B k(1−ρ) Cᵀ`` (``δŵ = K δD``, not symmetric when preloaded),
  ``forward_kinematics(l)`` every assembly mode, ``forward_kinematics_near`` the tracked one.
* :class:`ContactModel` — Table 1 (frictionless point, point with friction, frictionless planar), the anchored
  workpiece and custom models: bases ``T`` (3, dim T) and ``W`` (3, dim W) with ``Wᵀ T = 0``.
* :func:`hybrid_step` — eq. 5.13 ``δD_G = −K⁻¹ δŵ_a + δD_E``; :func:`decompose` its unique inverse;
  :class:`Arm3R` — the 3R arm, ``δψ = J⁻¹ δD_G`` (eq. 5.14).
* :func:`press_and_slide` — the closed loop (sensor → step → arm → quasi-static equilibrium) of Module 5's
  scenario, per-cycle arrays in a :class:`Run`; :func:`plot_run` draws them (matplotlib, imported lazily).

>>> import numpy as np
>>> from kinestat import hybrid
>>> w = hybrid.Wrist3RPR.example()
>>> pose = np.array([0.0, -0.11, 0.02])            # pushed 1 cm towards the base, turned 0.02 rad
>>> K = w.rigidity(pose)
>>> d = np.array([1e-6, -2e-6, 1e-6])
>>> fd = (w.wrench(pose + [d[0] - d[2] * pose[1], d[1] + d[2] * pose[0], d[2]]) - w.wrench(pose)) / 1.0
>>> bool(np.allclose(fd, K @ d, atol=1e-7))
True
>>> run = hybrid.press_and_slide("frictionless-point", cycles=12)
>>> bool(run.force_error[-1] < 1e-6 * run.force_error[0] and run.position_error[-1] < 1e-6 * run.position_error[0])
True

Command line: ``kinestat hybrid [--contact frictionless-point|point-with-friction|frictionless-planar|anchored]
[--cycles N] [--gain G] [--plot run.png] [--json]`` (:func:`main`).
"""

from __future__ import annotations

import argparse
import json
import sys
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from . import _native
from ._native import Arm3R, ContactModel, Wrist3RPR

__all__ = [
    "Wrist3RPR",
    "ContactModel",
    "Arm3R",
    "CONTACTS",
    "hybrid_step",
    "decompose",
    "Run",
    "press_and_slide",
    "plot_run",
    "main",
]

#: Contact models of the closed-loop scenario (Table 1 and the anchored case of §5.5.1).
CONTACTS = ("frictionless-point", "point-with-friction", "frictionless-planar", "anchored")


def hybrid_step(
    K: ArrayLike, contact: ContactModel, delta_w_a: ArrayLike, delta_D_E: ArrayLike, *, project: bool = False
) -> Dict[str, NDArray[np.float64]]:
    """The wrist-base displacement of eq. 5.13, ``δD_G = −K⁻¹ δŵ_a + δD_E``.

    ``delta_w_a`` (3,) is the force variation of the ground on the workpiece (must lie in ``W``), ``delta_D_E``
    (3,) the workpiece motion (must lie in ``T``); with ``project=True`` the parts outside are dropped and
    reported (``uncontrollable_force``, ``uncontrollable_motion``) instead of raising
    ``InvalidInputError(kind='OutsideSubspace')``.

    >>> import numpy as np
    >>> c = ContactModel.frictionless_point([0.5, 0.0])
    >>> K = np.diag([3000.0, 4000.0, 60.0])
    >>> s = hybrid_step(K, c, [0.0, 2.0, 1.0], [1e-3, 0.0, 0.0])   # 2 N more through P = (0.5, 0); slide 1 mm
    >>> bool(np.allclose(-K @ s["delta_D_F"], [0.0, 2.0, 1.0]))
    True
    """
    return _native.hybrid_step(K, contact, delta_w_a, delta_D_E, project=project)


def decompose(K: ArrayLike, contact: ContactModel, delta_D_G: ArrayLike) -> Dict[str, NDArray[np.float64]]:
    """The unique split (§5.5.2) of ``δD_G`` into ``δD_F = −K⁻¹ W μ`` and ``δD_E = T ε``.

    >>> import numpy as np
    >>> c = ContactModel.frictionless_point([0.0, 0.0])
    >>> d = decompose(np.eye(3), c, [0.1, 0.2, 0.3])
    >>> bool(np.allclose(d["delta_D_F"] + d["delta_D_E"], [0.1, 0.2, 0.3]))
    True
    """
    return _native.hybrid_decompose(K, contact, delta_D_G)


@dataclass(frozen=True)
class Run:
    """Per-cycle record of a closed-loop run (``cycles + 1`` rows; row 0 is the initial state).

    ``force`` is the sensed force ``μ`` in the contact's ``W`` basis (n, dim W), ``position`` the camera's chart
    coordinates ``q`` (n, dim T: arc length of the contact point along the ground and/or the workpiece angle),
    ``reaction`` the true ground reaction ``[f_x, f_y, m_O]`` (n, 3), ``joints`` the arm angles (n, 3).
    """

    contact: str
    gain: float
    cycle: NDArray[np.float64]
    force_error: NDArray[np.float64]
    position_error: NDArray[np.float64]
    force: NDArray[np.float64]
    position: NDArray[np.float64]
    reaction: NDArray[np.float64]
    joints: NDArray[np.float64]
    force_target: NDArray[np.float64]
    position_target: NDArray[np.float64]

    def cycles_to_reduce(self, ratio: float = 1e-6) -> Optional[int]:
        """First cycle at which both errors are ≤ ``ratio`` times their initial values (``None`` if never).

        >>> press_and_slide("frictionless-planar", cycles=8).cycles_to_reduce(1e-6)
        4
        """
        f0 = self.force_error[0] if self.force_error[0] > 0 else 1.0
        p0 = self.position_error[0] if self.position_error[0] > 0 else 1.0
        ok = (self.force_error <= ratio * f0) & (self.position_error <= ratio * p0)
        hits = np.nonzero(ok)[0]
        return int(self.cycle[hits[0]]) if hits.size else None

    def to_dict(self) -> Dict[str, Any]:
        """Plain-Python (JSON-ready) form."""
        out: Dict[str, Any] = {"contact": self.contact, "gain": self.gain}
        for name in ("cycle", "force_error", "position_error", "force", "position", "reaction", "joints",
                     "force_target", "position_target"):
            out[name] = np.asarray(getattr(self, name)).tolist()
        return out


def press_and_slide(contact: str = "frictionless-point", cycles: int = 25, gain: float = 1.0) -> Run:
    """Run Module 5's scenario in closed loop: press the workpiece to a target force while moving it.

    The world (Rust ``hybrid3rpr::closed_loop::press_and_slide``): a 3R arm (base ``(0, 0.6)``, links 0.45, 0.40,
    0.10 m) carries :meth:`Wrist3RPR.example`; the gripped workpiece touches the ground line ``y = 0`` 0.08 m
    below the platform. Targets: normal force 20 N and, by contact, slide +5 cm / rotate +0.1 rad (see the Rust
    docs for the table). Each cycle: leg lengths → forward kinematics → wrench and ``K``; camera → ``q``;
    hybrid step; ``δψ = J⁻¹ δD_G``; re-solve the workpiece equilibrium.

    >>> run = press_and_slide("point-with-friction", cycles=10)
    >>> run.cycles_to_reduce(1e-6) is not None
    True
    """
    if contact not in CONTACTS:
        from .errors import InvalidInputError

        raise InvalidInputError(f"contact: expected one of {CONTACTS}, got {contact!r}", what="contact")
    d = _native.hybrid_press_and_slide(contact, cycles, gain)
    return Run(
        contact=str(d["contact"]),
        gain=float(d["gain"]),
        cycle=d["cycle"],
        force_error=d["force_error"],
        position_error=d["position_error"],
        force=d["force"],
        position=d["position"],
        reaction=d["reaction"],
        joints=d["joints"],
        force_target=d["force_target"],
        position_target=d["position_target"],
    )


def plot_run(run: Run, path: Optional[str] = None) -> Any:
    """Plot the force and position errors of a :class:`Run` per cycle (log scale); save to ``path`` if given.

    matplotlib is imported here only (``pip install kinestat[plot]``). Returns the figure.
    """
    import matplotlib

    if path is not None:
        matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 2, figsize=(10, 4), constrained_layout=True)
    floor = 1e-16
    axes[0].semilogy(run.cycle, np.maximum(run.force_error, floor), "o-")
    axes[0].set_title(f"force error |μ* − μ| ({run.contact})")
    axes[0].set_xlabel("cycle")
    axes[0].set_ylabel("N (N·m for a couple)")
    axes[1].semilogy(run.cycle, np.maximum(run.position_error, floor), "o-", color="C1")
    axes[1].set_title("position error |q* − q|")
    axes[1].set_xlabel("cycle")
    axes[1].set_ylabel("m / rad")
    for ax in axes:
        ax.grid(True, which="both", alpha=0.3)
    if path is not None:
        fig.savefig(path, dpi=120)
    return fig


def _format(run: Run) -> str:
    lines = [
        f"# {run.contact}: gain {run.gain}, force target {run.force_target.tolist()}, "
        f"position target {run.position_target.tolist()}",
        f"{'cycle':>5} {'force_err':>14} {'position_err':>14}",
    ]
    for c, f, p in zip(run.cycle, run.force_error, run.position_error):
        lines.append(f"{int(c):>5} {f:>14.6e} {p:>14.6e}")
    n = run.cycles_to_reduce(1e-6)
    lines.append(f"# both errors below 1e-6 of their initial values after {n} cycles" if n is not None
                 else "# errors not reduced by 1e-6")
    return "\n".join(lines)


def main(argv: Optional[Sequence[str]] = None) -> int:
    """``kinestat hybrid``: run the closed loop, print the per-cycle errors, optionally plot or dump JSON.

    >>> main(["--contact", "frictionless-planar", "--cycles", "3"])  # doctest: +ELLIPSIS
    # frictionless-planar: gain 1.0, ...
    ...
    0
    """
    p = argparse.ArgumentParser(prog="kinestat hybrid", description=__doc__.splitlines()[0] if __doc__ else None)
    p.add_argument("--contact", choices=CONTACTS + ("all",), default="all")
    p.add_argument("--cycles", type=int, default=25)
    p.add_argument("--gain", type=float, default=1.0)
    p.add_argument("--plot", metavar="PATH", help="save a plot of the errors (with several contacts: PATH-<contact>.png)")
    p.add_argument("--json", action="store_true", help="print the runs as JSON")
    args = p.parse_args(list(argv) if argv is not None else None)
    contacts: List[str] = list(CONTACTS) if args.contact == "all" else [args.contact]
    runs = [press_and_slide(c, args.cycles, args.gain) for c in contacts]
    if args.json:
        print(json.dumps([r.to_dict() for r in runs]))
    else:
        print("\n\n".join(_format(r) for r in runs))
    if args.plot:
        for r in runs:
            path = args.plot if len(runs) == 1 else args.plot.replace(".png", "") + f"-{r.contact}.png"
            plot_run(r, path)
            print(f"wrote {path}", file=sys.stderr)
    return 0
