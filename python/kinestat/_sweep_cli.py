"""``kinestat sweep``: a workspace study from the command line (in-process, or on a Dask cluster).

Default: the PUMA example of Verotti et al. 2016 §11 (local isotropy, parallel arrangement), 100,000 random
postures. Angles on the command line in degrees.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from typing import Any, Dict, List, Optional

import numpy as np

from .errors import KinestatError
from .synthesis import ARRANGEMENTS, KINDS


def _parser() -> argparse.ArgumentParser:
    from .sweep import METRICS

    p = argparse.ArgumentParser(
        prog="kinestat sweep",
        description=(
            "Sweep the workspace of an arm: where the isotropic compliance of Verotti et al. 2016 is feasible "
            "and stable, the joint gains it needs, the distance from singularity and the passive arm's "
            "anisotropy. In-process by default; --scheduler runs the chunks on a Dask cluster (same numbers)."
        ),
    )
    src = p.add_argument_group("arm (default: the PUMA of Verotti et al. 2016 Table 2)")
    src.add_argument("--robot", choices=["puma", "panda", "xarm7"], default=None, help="a built-in example")
    src.add_argument("--urdf", metavar="FILE", help="URDF file of the arm (with --base, --tip, --kp)")
    src.add_argument("--base", metavar="LINK", help="base link (with --urdf)")
    src.add_argument("--tip", metavar="LINK", help="tip link (with --urdf)")
    p.add_argument("--kp", nargs="+", type=float, metavar="K", help="passive joint stiffnesses, N m/rad")
    p.add_argument("--cd", type=float, help="translational compliance c_d, m/N (default: the example's)")
    p.add_argument("--cr", type=float, help="rotational compliance c_r, rad/(N m) (default: the example's)")
    p.add_argument("--kind", default="local", choices=KINDS, help="kind of isotropic compliance (default local)")
    p.add_argument("--arrangement", default="parallel", choices=ARRANGEMENTS, help="default parallel")
    p.add_argument("--max-cond", type=float, default=1e4, help="refuse postures with cond(J) above (1e4)")
    pos = p.add_mutually_exclusive_group()
    pos.add_argument("--samples", type=int, metavar="N", help="N uniform random postures (default 100000)")
    pos.add_argument(
        "--grid", nargs="+", metavar="LO:HI:STEPS",
        help=("a joint grid, one LO:HI:STEPS per joint, degrees (STEPS 1 holds the joint at LO), separated by "
              "spaces or commas; write --grid=-90:90:19,... when the first bound is negative"),
    )
    p.add_argument("--seed", type=int, default=0, help="seed of the random postures (default 0)")
    p.add_argument("--metrics", nargs="+", choices=METRICS, help="metrics to compute (default all)")
    p.add_argument("--chunk", type=int, help="postures per chunk (default 262144)")
    p.add_argument("--out", metavar="ZARR", help="write the dataset to this zarr store (streamed)")
    p.add_argument("--plot", metavar="PNG", help="slice maps, histograms and the feasible fraction (matplotlib)")
    p.add_argument("--slice", nargs=2, type=int, default=[2, 3], metavar=("JA", "JB"),
                   help="the two joints (1-based) of the slice maps, the others at the nominal posture (2 3)")
    p.add_argument("--slice-steps", type=int, default=91, help="grid steps per joint of the slice maps (91)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="a dask.distributed scheduler, e.g. tcp://host:8786")
    p.add_argument("--reproducible", action="store_true", help="CPU-independent bits (about a third slower)")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--json", action="store_true", help="print the summary as JSON")
    return p


def _arm(args: argparse.Namespace) -> Any:
    """``(arm, kp, cd, cr, q_nominal, name)`` from the arguments."""
    from . import examples
    from ._native import SerialChain
    from .errors import InvalidInputError

    if args.urdf:
        if args.robot:
            raise InvalidInputError("--robot and --urdf are exclusive")
        if not (args.base and args.tip):
            raise InvalidInputError("--urdf needs --base and --tip")
        arm = SerialChain.from_urdf(args.urdf, args.base, args.tip)
        if args.kp is None or args.cd is None or args.cr is None:
            raise InvalidInputError("--urdf needs --kp, --cd and --cr")
        return arm, np.asarray(args.kp), args.cd, args.cr, np.zeros(arm.dof), args.urdf
    ex = examples.by_name(args.robot or "puma")
    kp = np.asarray(args.kp) if args.kp is not None else ex.kp
    cd = args.cd if args.cd is not None else ex.cd
    cr = args.cr if args.cr is not None else ex.cr
    return ex.arm, kp, cd, cr, ex.q, ex.name


def _grid_axes(specs: List[str]) -> Any:
    from .errors import InvalidInputError
    from .sweep import grid

    axes = []
    for s in [a for spec in specs for a in spec.split(",") if a]:
        parts = s.split(":")
        if len(parts) != 3:
            raise InvalidInputError(f"--grid {s!r}: expected LO:HI:STEPS")
        try:
            lo, hi, steps = math.radians(float(parts[0])), math.radians(float(parts[1])), int(parts[2])
        except ValueError:
            raise InvalidInputError(f"--grid {s!r}: expected numbers LO:HI:STEPS") from None
        axes.append((lo, hi, steps))
    return grid(axes)


def _summary(ds: Any, seconds: float) -> Dict[str, Any]:
    """Counts, the feasible fraction and min / mean / max of each metric's finite values (lazy-friendly: a
    dataset opened from zarr is reduced chunk by chunk)."""
    count = int(ds.sizes["posture"])
    out: Dict[str, Any] = {"postures": count, "seconds": round(seconds, 3)}
    if seconds > 0:
        out["postures_per_s"] = round(count / seconds)
    for m in ds.data_vars:
        v = ds[m]
        if m == "feasible":
            out["feasible_fraction"] = float(v.mean()) if count else float("nan")
            continue
        finite = np.isfinite(v)
        n = int(finite.sum())
        f = v.where(finite)
        out[m] = (
            {"min": float(f.min()), "mean": float(f.mean()), "max": float(f.max()), "finite": n}
            if n else {"finite": 0}
        )
    return out


def run_sweep(argv: Optional[List[str]] = None) -> int:
    """Run ``kinestat sweep`` with ``argv``; returns the exit status."""
    args = _parser().parse_args(argv)
    try:
        return _run(args)
    except KinestatError as e:
        print(f"kinestat sweep: {type(e).__name__}: {e}", file=sys.stderr)
        return 1
    except ImportError as e:
        print(f"kinestat sweep: {e}", file=sys.stderr)
        return 1


def _run(args: argparse.Namespace) -> int:
    from .sweep import grid, plot_sweep, samples, sweep
    from .errors import InvalidInputError

    arm, kp, cd, cr, q0, name = _arm(args)
    if args.grid:
        Q: Any = _grid_axes(args.grid)
    else:
        Q = samples(arm, 100_000 if args.samples is None else args.samples, seed=args.seed)
    opts: Dict[str, Any] = dict(kind=args.kind, arrangement=args.arrangement, max_cond=args.max_cond, metrics=args.metrics,
                chunk=args.chunk, reproducible=args.reproducible)
    progress = not args.no_progress and not args.json
    t0 = time.perf_counter()
    if args.scheduler:
        distributed = __import__("distributed")
        with distributed.Client(args.scheduler) as client:
            lazy = sweep(arm, Q, kp, cd, cr, client=client, progress=False, **opts)
            if args.out:
                fut = client.compute(lazy.to_zarr(args.out, mode="w", compute=False))
                if progress:
                    distributed.progress(fut)
                fut.result()
                ds = _open_zarr(args.out)
            else:
                fut = client.compute(lazy)
                if progress:
                    distributed.progress(fut)
                ds = fut.result()
            seconds = time.perf_counter() - t0
            summary = _summary(ds, seconds)
    else:
        if args.out:
            # Streamed: one chunk at a time through the kernel (which uses every core), straight to zarr.
            dask = __import__("dask")
            lazy = sweep(arm, Q.to_dask(args.chunk), kp, cd, cr, progress=False, **opts)
            with dask.config.set(scheduler="synchronous"):
                delayed = lazy.to_zarr(args.out, mode="w", compute=False)
                if progress:
                    with __import__("dask.diagnostics").diagnostics.ProgressBar():
                        delayed.compute()
                else:
                    delayed.compute()
            seconds = time.perf_counter() - t0
            ds = _open_zarr(args.out)
        else:
            ds = sweep(arm, Q, kp, cd, cr, progress=progress, **opts)
            seconds = time.perf_counter() - t0
        summary = _summary(ds, seconds)
    summary["robot"] = name
    summary["scheduler"] = args.scheduler or "in-process"
    if args.plot:
        ja, jb = args.slice
        if not (1 <= ja <= arm.dof and 1 <= jb <= arm.dof and ja != jb):
            raise InvalidInputError(f"--slice {ja} {jb}: two different joints in 1..{arm.dof}")
        axes = [(float(v), float(v), 1) for v in q0]
        for j in (ja, jb):
            axes[j - 1] = (-math.pi, math.pi, args.slice_steps)
        sl = sweep(arm, grid(axes), kp, cd, cr, progress=False, **opts)
        plot_sweep(ds, args.plot, slice_ds=sl,
                   title=f"{name}: {summary['postures']} postures, feasible {summary['feasible_fraction']:.3f}"
                   if "feasible_fraction" in summary else None)
        summary["plot"] = args.plot
    if args.out:
        summary["out"] = args.out
    if args.json:
        print(json.dumps(summary, indent=2, default=str))
    else:
        _print(summary)
    return 0


def _open_zarr(path: str) -> Any:
    xr = __import__("xarray")
    return xr.open_zarr(path)


def _print(s: Dict[str, Any]) -> None:
    print(f"robot {s['robot']}, {s['postures']} postures, {s['scheduler']}: {s['seconds']:.2f} s"
          + (f" ({s['postures_per_s']:,} postures/s)" if "postures_per_s" in s else ""))
    if "feasible_fraction" in s:
        print(f"feasible fraction {s['feasible_fraction']:.4f}")
    for k, v in s.items():
        if isinstance(v, dict) and v.get("finite"):
            print(f"  {k:17s} min {v['min']:.4g}  mean {v['mean']:.4g}  max {v['max']:.4g}"
                  f"  ({v['finite']} finite)")
    if "out" in s:
        print(f"wrote {s['out']}")
    if "plot" in s:
        print(f"wrote {s['plot']}")
