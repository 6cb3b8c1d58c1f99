"""Throughput of the per-series statistics: ADF (+ arch cross-check) and the Vasicek MLE.

Usage: ``python benchmarks/bench_stats.py [n_series] [length]`` (defaults 200, 3000).
Single process; prints series/s for ADF alone, Vasicek alone and both, and the core count.
Series are simulated OU paths (α=0.3, μ=0.001, σ=0.03, dt=0.1) with the repository's ADF
settings (regression "c", maxlag 20, autolag AIC).

statsmodels' ADF is a loop of small least-squares fits; with multi-threaded OpenBLAS on a
busy 2-core machine it ran ~10x slower than single-threaded. Compare
``OPENBLAS_NUM_THREADS=1 python benchmarks/bench_stats.py`` with the unset default.
"""

from __future__ import annotations

import os
import sys
import time

import numpy as np

from wavetime.stats import adf_test, simulate_vasicek, vasicek_mle


def _rate(fn, series: list[np.ndarray]) -> float:
    t0 = time.perf_counter()
    for x in series:
        fn(x)
    return len(series) / (time.perf_counter() - t0)


def main() -> None:
    n = int(sys.argv[1]) if len(sys.argv) > 1 else 200
    length = int(sys.argv[2]) if len(sys.argv) > 2 else 3000
    series = [simulate_vasicek(0.3, 0.001, 0.03, 0.1, length, seed=s) for s in range(n)]

    def adf(x):
        return adf_test(x, regression="c", maxlag=20, autolag="AIC")

    def vas(x):
        return vasicek_mle(x, 0.1)

    adf(series[0]), vas(series[0])  # warm-up (imports)
    r_adf = _rate(adf, series)
    r_vas = _rate(vas, series)
    r_both = _rate(lambda x: (adf(x), vas(x)), series)
    ncpu = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    blas = os.environ.get("OPENBLAS_NUM_THREADS", "unset")
    print(
        f"series: {n} x {length} samples; nproc: {ncpu} (single process used); "
        f"OPENBLAS_NUM_THREADS={blas}"
    )
    print(f"ADF (statsmodels + arch) : {r_adf:9.1f} series/s")
    print(f"Vasicek MLE + t-stats    : {r_vas:9.1f} series/s")
    print(f"ADF + Vasicek            : {r_both:9.1f} series/s")


if __name__ == "__main__":
    main()
