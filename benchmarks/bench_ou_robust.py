"""ms per series of integrated_ou_mle on 3000 samples (0.1 s data, step 1 s); statsmodels for scale.

Timed with smoothing_s "auto" (the default: five extra fits), 0 and a known 1 s span.

Run: ``PYTHONPATH=src python benchmarks/bench_ou_robust.py``. Target <= 50 ms per series.
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import time
import warnings

import numpy as np

from wavetime.stats.integrated_ou import (
    integrated_ou_loglik,
    integrated_ou_mle,
    simulate_integrated_ou,
    statsmodels_loglik,
)


def main() -> None:
    series = [
        simulate_integrated_ou(0.5, 0.0, 0.012, 0.1, 3000, s, tau0_s=2.0)[0] for s in range(20)
    ]
    timings = {}
    for label, span in (("auto", "auto"), ("none", 0.0), ("1 s known", 1.0)):
        integrated_ou_mle(series[0], 0.1, smoothing_s=span)  # numba compile / cache load
        t0 = time.perf_counter()
        for y in series:
            integrated_ou_mle(y, 0.1, smoothing_s=span)
        timings[label] = (time.perf_counter() - t0) / len(series) * 1e3
    y = np.ascontiguousarray(series[0][::10])
    t0 = time.perf_counter()
    for _ in range(200):
        integrated_ou_loglik(y, 1.0, 0.5, 0.0, 0.012, 3e-4)
    us_own = (time.perf_counter() - t0) / 200 * 1e6
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        t0 = time.perf_counter()
        for _ in range(20):
            statsmodels_loglik(y, 1.0, 0.5, 0.0, 0.012, 3e-4)
        us_sm = (time.perf_counter() - t0) / 20 * 1e6
    for label, ms in timings.items():
        print(
            f"integrated_ou_mle (smoothing_s {label}): {ms:.1f} ms per series of 3000 samples"
            " (target <= 50 ms)"
        )
    print(f"one likelihood, 300 obs: numba {us_own:.0f} us, statsmodels MLEModel {us_sm:.0f} us")


if __name__ == "__main__":
    main()
