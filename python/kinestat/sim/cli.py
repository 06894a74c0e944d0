"""``kinestat simulate``: the paper's load sequence on the PUMA example in MuJoCo, with and without control."""

from __future__ import annotations

import argparse
import json
import sys
from typing import List, Optional

from .quasistatic import puma_setup
from .loads import paper_load_sequence
from .timedomain import PAPER_DAMPING_FACTOR, simulate
from .metrics import format_summary, summarize
from .plot import plot_fig9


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
