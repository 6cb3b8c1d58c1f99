"""CPU ms per series of the whole τ̃ model comparison (wavetime.tau_models.compare_series) on
3000 samples (0.1 s data, step 1 s): six members (iou, ou, ouf and their +speed variants),
auto-detected smoothing, intervals and the selection; and on 400-sample series (40 s, the
length of an NGSIM leader-follower piece). Also one likelihood, banded numba kernel
against statsmodels' state space (the measurement behind the implementation choice in
wavetime.tau_models.likelihood).

Run: ``PYTHONPATH=src python benchmarks/bench_tau_models.py``. Target <= 60 ms CPU per series
of 3000 samples (issue 17).
"""

from __future__ import annotations

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import time
import warnings

import numpy as np

from wavetime.tau_models import compare_series, simulate_member
from wavetime.tau_models.likelihood import increment_loglik, statsmodels_loglik


def _series(
    n_series: int, smooth_points: int = 1, n: int = 3000
) -> list[tuple[np.ndarray, np.ndarray]]:
    """Half ouf, half iou series of ``n`` samples at 0.1 s with 0.3 ms error; optionally the
    τ̃ smoothed by a centred moving average of ``smooth_points`` samples (real data: 2-3 s)."""
    rng = np.random.default_rng(0)
    out = []
    for k in range(n_series):
        member, r, sig = (("ouf", (0.04, 0.58), 0.03), ("iou", (0.5,), 0.012))[k % 2]
        y, _ = simulate_member(member, r, sig, 0.1, n + smooth_points, rng)
        y = np.convolve(y[0], np.ones(smooth_points) / smooth_points, mode="valid")[:n]
        v = 12 + np.cumsum(rng.standard_normal(n)) * 0.05
        out.append((2.0 + y + 3e-4 * rng.standard_normal(n), v))
    return out


def main() -> None:
    data = _series(20)
    compare_series(data[0][0], 0.1, speed_mps=data[0][1])  # numba compile / cache load
    timings = {}
    smoothed = _series(20, smooth_points=21)
    short = _series(60, n=400)
    for label, series, speed in (
        ("auto smoothing, +speed", data, True),
        ("auto, no speed", data, False),
        ("auto, +speed, 2 s average in the data", smoothed, True),
        ("NGSIM length: 400 samples (40 s), auto, +speed", short, True),
    ):
        t0 = time.process_time()
        for tau, v in series:
            compare_series(tau, 0.1, speed_mps=v if speed else None)
        timings[label] = (time.process_time() - t0) / len(series) * 1e3
    y = np.ascontiguousarray(data[0][0][::10])
    x = np.diff(y)
    xm = np.zeros((x.size, 0))
    t0 = time.process_time()
    for _ in range(500):
        increment_loglik("ouf", (0.04, 0.58), 0.03, 9e-8, x, xm, 1.0)
    us_own = (time.process_time() - t0) / 500 * 1e6
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        t0 = time.process_time()
        for _ in range(20):
            statsmodels_loglik("ouf", (0.04, 0.58), 0.03, 3e-4, y, 1.0)
        us_sm = (time.process_time() - t0) / 20 * 1e6
    for label, ms in timings.items():
        if label.startswith("NGSIM"):
            print(f"compare_series ({label}): {ms:.1f} ms CPU per series")
            continue
        print(
            f"compare_series ({label}): {ms:.1f} ms CPU per series of 3000 samples "
            "(target <= 60 ms)"
        )
    print(
        f"one ouf likelihood, 300 obs: banded numba {us_own:.0f} us, "
        f"statsmodels MLEModel {us_sm:.0f} us (set-up included)"
    )


if __name__ == "__main__":
    main()
