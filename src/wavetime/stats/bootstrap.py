"""Percentile bootstrap interval of a median (for the medians of Tables 1-2 style summaries)."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import input_error
from ..results import MedianInterval

__all__ = ["median_interval"]


def median_interval(
    values: np.ndarray, n_boot: int, seed: int, level: float = 0.95
) -> MedianInterval:
    """Percentile bootstrap of the median, resampling the series (one value each) with replacement.

    Parameters
    ----------
    values
        One value per series (NaN dropped).
    n_boot
        Number of bootstrap resamples (>= 1).
    seed
        Seed of ``numpy.random.default_rng``.
    level
        Coverage of the interval, in (0, 1).

    Returns
    -------
    MedianInterval
        ``median, low, high, n, n_boot, level``; NaN numbers when no finite value is given.
    """
    where = "wavetime.stats.median_interval"
    if int(n_boot) < 1 or not (0.0 < level < 1.0):
        raise input_error(
            where, "arguments", f"n_boot={n_boot}, level={level}", "n_boot >= 1, 0 < level < 1"
        )
    x = np.asarray(values, dtype=float).ravel()
    x = x[np.isfinite(x)]
    out: dict[str, Any] = {
        "median": np.nan,
        "low": np.nan,
        "high": np.nan,
        "n": int(x.size),
        "n_boot": int(n_boot),
        "level": float(level),
    }
    if x.size == 0:
        return MedianInterval(**out)
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, x.size, size=(int(n_boot), x.size))
    meds = np.median(x[idx], axis=1)
    lo, hi = np.quantile(meds, [(1.0 - level) / 2.0, (1.0 + level) / 2.0])
    out.update(median=float(np.median(x)), low=float(lo), high=float(hi))
    return MedianInterval(**out)
