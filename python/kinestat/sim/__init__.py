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

The package's modules follow the experiment: :mod:`~kinestat.sim.quasistatic` (the PUMA setup, its control and
the quasi-static solution), :mod:`~kinestat.sim.loads`, :mod:`~kinestat.sim.timedomain` (the MuJoCo model and
run), :mod:`~kinestat.sim.metrics`, :mod:`~kinestat.sim.plot` and :mod:`~kinestat.sim.cli`; every name is
importable from ``kinestat.sim``.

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

from .cli import main
from .loads import Load, LoadSequence, paper_load_sequence
from .metrics import format_summary, summarize
from .plot import plot_fig9
from .quasistatic import PumaSetup, local_isotropy_control, puma_setup, quasi_static
from .timedomain import PAPER_DAMPING_FACTOR, SimulationResult, build_mjcf, rotation_vector, simulate

__all__ = [
    "PAPER_DAMPING_FACTOR",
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
