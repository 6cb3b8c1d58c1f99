"""Proper scores of a simulated ensemble against the recorded trajectory.

* **CRPS** of an ensemble ``x_1..x_m`` for the observation ``y`` - the CRPS of the ensemble's
  empirical distribution (what ``properscoring.crps_ensemble`` computes, cross-checked in
  tests/test_prediction_scores.py):
  ``CRPS = (1/m) sum_i |x_i - y| - (1/(2 m^2)) sum_i sum_j |x_i - x_j|``, the double sum by the
  sorted form ``sum_ij |x_i - x_j| = 2 sum_i (2 i - m - 1) x_(i)`` (``i = 1..m``). Units of the
  variable (m for positions, m/s for speeds); lower is better; a deterministic prediction
  scores its absolute error.
* **Coverage** - whether ``y`` lies in the ensemble's central ``50 %`` / ``90 %`` band, the
  band's ends the ensemble quantiles ``0.25, 0.75`` / ``0.05, 0.95`` (numpy's default linear
  interpolation).

:func:`score_series` returns the time means of both over a follower's samples. Hand-written
in numba (one pass per sample: a sort of the ``m`` members) because the pipeline scores
``R = 200`` members at every 0.1 s sample of every follower and model
(benchmarks/bench_prediction.py).
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange


@njit(cache=True)
def _quantile_sorted(xs, q):
    m = xs.size
    h = (m - 1) * q
    lo = int(np.floor(h))
    hi = lo + 1 if lo + 1 < m else lo
    return xs[lo] + (h - lo) * (xs[hi] - xs[lo])


@njit(cache=True)
def _crps_sorted(xs, y):
    m = xs.size
    a = 0.0
    b = 0.0
    for i in range(m):
        a += abs(xs[i] - y)
        b += (2.0 * (i + 1) - m - 1.0) * xs[i]
    return a / m - b / (m * m)


@njit(cache=True, parallel=True)
def _score_kernel(ens, obs, out_crps, out_c50, out_c90):
    """``ens (R, T)``, ``obs (T,)``: per sample CRPS and band indicators."""
    n_t = obs.size
    for t in prange(n_t):
        xs = np.sort(ens[:, t])
        y = obs[t]
        out_crps[t] = _crps_sorted(xs, y)
        out_c50[t] = 1.0 if _quantile_sorted(xs, 0.25) <= y <= _quantile_sorted(xs, 0.75) else 0.0
        out_c90[t] = 1.0 if _quantile_sorted(xs, 0.05) <= y <= _quantile_sorted(xs, 0.95) else 0.0


def crps_ensemble(observation: np.ndarray, ensemble: np.ndarray) -> np.ndarray:
    """Per-sample CRPS of ``ensemble (R, T)`` for ``observation (T,)`` (module docstring)."""
    crps, _, _ = _per_sample(observation, ensemble)
    return crps


def band_cover(observation: np.ndarray, ensemble: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per-sample 0/1: ``observation`` inside the central 50 % and 90 % ensemble bands."""
    _, c50, c90 = _per_sample(observation, ensemble)
    return c50, c90


def _per_sample(
    observation: np.ndarray, ensemble: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    y = np.ascontiguousarray(observation, dtype=float)
    e = np.asarray(ensemble, dtype=float)
    if e.ndim != 2 or e.shape[1] != y.size or e.shape[0] < 1:
        raise ValueError(f"ensemble shape {e.shape} does not match observation {y.shape}")
    out = [np.empty(y.size) for _ in range(3)]
    _score_kernel(e, y, out[0], out[1], out[2])
    return out[0], out[1], out[2]


def score_series(observation: np.ndarray, ensemble: np.ndarray) -> tuple[float, float, float]:
    """Time means of the CRPS, the 50 % and the 90 % coverage over the samples."""
    crps, c50, c90 = _per_sample(observation, ensemble)
    return float(crps.mean()), float(c50.mean()), float(c90.mean())
