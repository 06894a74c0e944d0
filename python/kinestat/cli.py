"""The ``kinestat`` command line (also ``python -m kinestat``).

Subcommands: ``synth`` (isotropic-compliance synthesis, Verotti et al. 2016), and ``simulate``, ``hybrid``,
``impedance``, which are dispatched to :func:`kinestat.sim.main`, :func:`kinestat.hybrid.main` and
:func:`kinestat.impedance.main`.

>>> main(["--version"]) == 0
kinestat ...
True
"""

from __future__ import annotations

import importlib
import sys
from typing import List, Optional

# Subcommands implemented in other modules: name -> module whose ``main(argv) -> int`` runs them.
_DISPATCH = {"simulate": "sim", "hybrid": "hybrid", "impedance": "impedance", "sweep": "sweep",
             "panda-study": "panda_study", "identify": "identify"}

_USAGE = """usage: kinestat <command> [options]

commands:
  synth       control-stiffness synthesis for isotropic compliance (Verotti et al. 2016); default: the PUMA example
  simulate    closed-loop simulations (`simulate --preload 50`: isotropy about a preloaded posture)
  panda-study the Franka Panda in MuJoCo: isotropic tool compliance, elbow drift vs nullspace_stiffness
  hybrid      3-RPR wrist: rigidity, hybrid force/position control (Module 5)
  impedance   spatial impedance control (Fasse & Broenink 1997); --robot panda: closed loop in MuJoCo
  sweep       workspace study: feasibility, gains, conditioning over many postures (in-process or Dask)
  identify    joint stiffnesses from measured loads and deflections (measurements.csv --robot puma)

Run `kinestat <command> --help` for the options of a command.
"""


def main(argv: Optional[List[str]] = None) -> int:
    """Run the command line with ``argv`` (default ``sys.argv[1:]``); returns the exit status."""
    args = list(sys.argv[1:] if argv is None else argv)
    if not args or args[0] in ("-h", "--help", "help"):
        print(_USAGE)
        return 0 if args else 2
    if args[0] == "--version":
        from . import __version__

        print(f"kinestat {__version__}")
        return 0
    command, rest = args[0], args[1:]
    if command == "synth":
        from ._synth_cli import run_synth

        return run_synth(rest)
    if command == "simulate" and any(a == "--preload" or a.startswith("--preload=") for a in rest):
        from .preload import main as preload_main

        return int(preload_main(rest))
    if command in _DISPATCH:
        module = importlib.import_module(f"kinestat.{_DISPATCH[command]}")
        return int(module.main(rest))
    print(f"kinestat: unknown command {command!r}\n\n{_USAGE}", file=sys.stderr)
    return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
