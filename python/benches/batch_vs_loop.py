"""Benchmark: ks.synthesize_batch (rayon, GIL released) against a Python loop of ks.synthesize.

    python python/benches/batch_vs_loop.py [N]

Prints the wall-clock time of each (best of 3) and checks that the results agree to 1e-12 (relative to the
largest entry). Timing is reported, never asserted (tests must not depend on machine load).
"""

from __future__ import annotations

import sys
import time

import numpy as np

import kinestat as ks


def main(n: int = 1000) -> int:
    ex = ks.examples.puma_verotti2016()
    Q = np.random.default_rng(0).uniform(-np.pi, np.pi, size=(n, 6))

    def loop():
        out = np.full((n, 6, 6), np.nan)
        for i, q in enumerate(Q):
            try:
                out[i] = ks.synthesize(ex.arm, q, ex.kp, ex.cd, ex.cr).Kc
            except ks.SingularPostureError:
                pass
        return out

    def batch():
        return ks.synthesize_batch(ex.arm, Q, ex.kp, ex.cd, ex.cr, on_error="mask").Kc

    def best(f):
        times, result = [], None
        for _ in range(3):
            t0 = time.perf_counter()
            result = f()
            times.append(time.perf_counter() - t0)
        return min(times), result

    t_loop, a = best(loop)
    t_batch, b = best(batch)
    ok = ~np.isnan(a[:, 0, 0])
    assert np.array_equal(ok, ~np.isnan(b[:, 0, 0]))
    err = np.abs(a[ok] - b[ok]).max() / np.abs(a[ok]).max()
    print(f"N = {n} postures ({int(ok.sum())} synthesised, {n - int(ok.sum())} refused as near-singular)")
    print(f"loop of ks.synthesize : {t_loop * 1e3:8.1f} ms  ({t_loop / n * 1e6:.1f} us/posture)")
    print(f"ks.synthesize_batch   : {t_batch * 1e3:8.1f} ms  ({t_batch / n * 1e6:.1f} us/posture)")
    print(f"speed-up {t_loop / t_batch:.1f}x, max relative difference {err:.2e}")
    return 0 if err <= 1e-12 else 1


if __name__ == "__main__":
    sys.exit(main(int(sys.argv[1]) if len(sys.argv) > 1 else 1000))
