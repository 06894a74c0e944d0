"""Workspace-sweep benchmarks (timings reported, never asserted).

    python python/bench/sweep_bench.py local [--n 10000000]        # in-process: bare batch vs sweep metrics
    python python/bench/sweep_bench.py dask  [--n 10000000]        # LocalCluster, 2 worker processes, loopback
    python python/bench/sweep_bench.py zarr  [--n 100000000] [--path /tmp/sweep.zarr]   # streamed, peak RSS

``local`` times, on the same PUMA postures (Verotti et al. 2016 §11 arm, uniform in [−π, π]⁶), chunk by chunk:
the bare fast batch (``ks.FastSynthesizer.synthesize_batch`` with the one output ``kc``), ``ks.sweep`` with
the synthesis metrics (``feasible``, ``stability_margin``, ``kc_max``, ``passive_angle``) and with every metric;
it prints postures/s, per core, and the ratio to the bare batch. ``dask`` runs ``ks.sweep`` on a
``LocalCluster(n_workers=2, processes=True, host="127.0.0.1")`` with one rayon thread per worker (one core
each), checks the result against the in-process sweep bit for bit, and prints the per-core throughput of both.
``zarr`` streams a lazy sweep to a zarr store in this process (dask's synchronous scheduler: one chunk at a time,
the kernel on every core) and prints the time and the peak resident memory (``ru_maxrss``).
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import time
from typing import Any, Callable, Dict, Tuple

import numpy as np

import kinestat as ks

SYNTHESIS_METRICS = ["feasible", "stability_margin", "kc_max", "passive_angle"]


def cores() -> int:
    return int(os.environ.get("RAYON_NUM_THREADS", os.cpu_count() or 1))


def timed(f: Callable[[], Any]) -> Tuple[float, Any]:
    t0 = time.perf_counter()
    out = f()
    return time.perf_counter() - t0, out


def line(name: str, n: int, seconds: float, ref: float = 0.0) -> None:
    rate = n / seconds
    extra = f"   {rate / ref:5.2f}x bare batch" if ref else ""
    print(f"{name:38s} {seconds:8.2f} s  {rate / 1e6:7.2f} M postures/s  "
          f"{rate / cores() / 1e6:6.2f} M/s per core{extra}", flush=True)


def bench_local(n: int, chunk: int, each: bool) -> None:
    ex = ks.examples.puma_verotti2016()
    src = ks.samples(ex.arm, n, seed=0)
    Q = src.block(0, n)
    print(f"{n} PUMA postures, chunks of {chunk}, {cores()} rayon threads")
    fast = ks.FastSynthesizer(ex.arm, ex.kp, ex.cd, ex.cr)
    buf = np.empty((chunk, 6, 6))

    def bare() -> None:
        for s in range(0, n, chunk):
            q = Q[s:s + chunk]
            fast.synthesize_batch(q, outputs=["kc"], out={"kc": buf[: len(q)]})

    def sweep(metrics: Any) -> Any:
        return ks.sweep(ex.arm, Q, ex.kp, ex.cd, ex.cr, metrics=metrics, chunk=chunk, progress=False)

    bare()  # warm-up: page in the buffers and the pool
    t_bare, _ = timed(bare)
    line("bare batch (k_c only)", n, t_bare)
    ref = n / t_bare
    t_syn, _ = timed(lambda: sweep(SYNTHESIS_METRICS))
    line("sweep, synthesis metrics", n, t_syn, ref)
    t_all, ds = timed(lambda: sweep(None))
    line("sweep, all metrics", n, t_all, ref)
    for m in ("cond", "sigma_min", "manipulability", "stability_margin", "passive_angle") if each else ():
        t, _ = timed(lambda: sweep([m]))
        line(f"sweep, {m} only", n, t, ref)
    print(f"feasible fraction {float(ds.feasible.mean()):.4f}")


def bench_dask(n: int, chunk: int) -> None:
    import distributed

    ex = ks.examples.puma_verotti2016()
    src = ks.samples(ex.arm, n, seed=0)
    t_loc, loc = timed(lambda: ks.sweep(ex.arm, src, ex.kp, ex.cd, ex.cr, chunk=chunk, progress=False))
    line("in-process sweep, all metrics", n, t_loc)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None, env={"RAYON_NUM_THREADS": "1"}) as cluster, \
            distributed.Client(cluster) as client:
        # Warm the workers (imports, the pool) on a small sweep.
        client.compute(ks.sweep(ex.arm, ks.samples(ex.arm, 10_000), ex.kp, ex.cd, ex.cr, client=client)).result()
        lazy = ks.sweep(ex.arm, src, ex.kp, ex.cd, ex.cr, chunk=chunk, client=client)
        t_d, got = timed(lambda: client.compute(lazy).result())
    rate_loc, rate_d = n / t_loc / cores(), n / t_d / 2
    print(f"{'dask, 2 workers x 1 core':38s} {t_d:8.2f} s  {n / t_d / 1e6:7.2f} M postures/s  "
          f"{rate_d / 1e6:6.2f} M/s per core   {rate_d / rate_loc:5.2f}x in-process per core")
    same = all(
        np.array_equal(np.asarray(got[m].values).view(np.uint8), np.asarray(loc[m].values).view(np.uint8))
        for m in list(loc.data_vars) + list(loc.coords)
    )
    print(f"bit-identical to in-process: {same}")


def bench_zarr(n: int, chunk: int, path: str, metrics: Any) -> None:
    import dask

    ex = ks.examples.puma_verotti2016()
    shutil.rmtree(path, ignore_errors=True)
    lazy = ks.sweep(ex.arm, ks.samples(ex.arm, n, seed=0).to_dask(chunk), ex.kp, ex.cd, ex.cr, chunk=chunk,
                    metrics=metrics)
    print(f"{n} postures, metrics {list(lazy.data_vars)}, chunks of {chunk}")
    with dask.config.set(scheduler="synchronous"):
        t, _ = timed(lambda: lazy.to_zarr(path, mode="w"))
    rss_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    line("streamed to zarr", n, t)
    size = sum(os.path.getsize(os.path.join(d, f)) for d, _, fs in os.walk(path) for f in fs)
    print(f"peak RSS {rss_mb:.0f} MB; store {size / 1e9:.2f} GB at {path}")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("what", choices=["local", "dask", "zarr"])
    p.add_argument("--n", type=float, help="postures (default 1e7; zarr 1e8)")
    p.add_argument("--chunk", type=int, default=1 << 18)
    p.add_argument("--path", default="/tmp/kinestat-sweep.zarr")
    p.add_argument("--metrics", nargs="+", help="zarr: the metrics to write (default all)")
    p.add_argument("--each", action="store_true", help="local: also time each costly metric alone")
    a = p.parse_args()
    n = int(a.n) if a.n else (100_000_000 if a.what == "zarr" else 10_000_000)
    runs: Dict[str, Callable[[], None]] = {
        "local": lambda: bench_local(n, a.chunk, a.each),
        "dask": lambda: bench_dask(n, a.chunk),
        "zarr": lambda: bench_zarr(n, a.chunk, a.path, a.metrics),
    }
    runs[a.what]()


if __name__ == "__main__":
    main()
