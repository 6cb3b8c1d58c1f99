"""Empirical oscillation growth: sigma_v(n) by platoon position, its bands and its shape.

``sigma_v(n)`` is the standard deviation over time (ddof 0) of the speed of the vehicle at
platoon position ``n`` over the run, the statistic of eq. 27 / Fig. 10 (and of
:func:`wavetime.calibration.platoon_targets`). Bands:

* **one run** - moving-block bootstrap in time (blocks of ``block_s``, the same blocks for every
  position, so a resampled curve is a curve), 5-95 % quantiles;
* **pooled** - ``sqrt(mean over runs of sigma_v(n)^2)`` over the runs that have position ``n``
  (the run-average variance), runs resampled, 5-95 %.

**Oscillation intervals** (data sets with ``segments: oscillation``, paper section 4): the
same per interval (labelled ``{run}@{start}-{end}s``) and pooled over the intervals of all runs
(``pooled intervals``); over a whole run the leader's own speed changes can dominate sigma_v.

**Growth shape.** ``sigma_v ~ c n^p`` fitted by least squares on ``log sigma`` against ``log
n`` over the followers, ``n = position - 1`` (the car number of the theorem, leader 0); eq. 26
is ``p = 1/2``. ``p`` with its bootstrap interval (the same resamples): *no growth* if the
interval reaches 0 or lies below 0.1 (less than a 26 % rise over a tenfold n), else
*concave* if it lies below 1, *convex* if above, *linear* otherwise (the issue's three
shapes). The √n of eq. 26 is drawn through the first follower: ``sigma_v(1) sqrt(n)``.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Sequence

import numpy as np

from ._results import GrowthShape, SpeedSd
from .platoons import Platoon


def speed_sd(speed_mps: np.ndarray) -> np.ndarray:
    """``(V,)`` time std (ddof 0) of each row of ``(V, T)`` speeds."""
    return np.asarray(speed_mps, dtype=float).std(axis=-1)


def block_bootstrap_sd(
    speed_mps: np.ndarray, block: int, n_boot: int, rng: np.random.Generator
) -> np.ndarray:
    """``(n_boot, V)`` sigma_v of moving-block resamples of the time axis (common blocks)."""
    v = np.asarray(speed_mps, dtype=float)
    t = v.shape[1]
    block = max(1, min(int(block), t))
    n_blocks = math.ceil(t / block)
    starts = rng.integers(0, t - block + 1, size=(n_boot, n_blocks))
    idx = (starts[:, :, None] + np.arange(block)[None, None, :]).reshape(n_boot, -1)[:, :t]
    out = np.empty((n_boot, v.shape[0]))
    for b in range(n_boot):
        out[b] = v[:, idx[b]].std(axis=1)
    return out


def growth_exponent(sd_by_position: np.ndarray) -> float:
    """``p`` of ``log sd = c + p log n`` over followers ``n = 1..N`` (positions 2..N+1)."""
    return float(growth_exponents(np.asarray(sd_by_position, dtype=float)[None, :])[0])


def growth_exponents(curves: np.ndarray) -> np.ndarray:
    """:func:`growth_exponent` of each row of ``(B, V)`` (least squares, positions with a
    non-positive or missing sd left out; NaN with fewer than two)."""
    s = np.asarray(curves, dtype=float)[:, 1:]
    x = np.broadcast_to(np.log(np.arange(1, s.shape[1] + 1, dtype=float)), s.shape)
    ok = np.isfinite(s) & (s > 0)
    y = np.where(ok, np.log(np.where(ok, s, 1.0)), 0.0)
    w = ok.astype(float)
    n = w.sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        mx = (w * x).sum(axis=1) / n
        my = (w * y).sum(axis=1) / n
        dx = (x - mx[:, None]) * w
        p = (dx * (y - my[:, None])).sum(axis=1) / (dx * dx).sum(axis=1)
    return np.where(n >= 2, p, np.nan)


def _shape(low: float, high: float) -> str:
    if not (math.isfinite(low) and math.isfinite(high)):
        return "undetermined"
    if low <= 0.0 or high < 0.1:
        return "no growth"
    if high < 1.0:
        return "concave"
    if low > 1.0:
        return "convex"
    return "linear"


def growth_shape(run: str, source: str, sd: np.ndarray, boot: np.ndarray) -> GrowthShape:
    """The :class:`GrowthShape` of one sigma_v curve and its bootstrap curves ``(B, V)``."""
    p = growth_exponent(sd)
    ps = growth_exponents(boot)
    ps = ps[np.isfinite(ps)]
    lo, hi = np.quantile(ps, [0.05, 0.95]) if ps.size else (math.nan, math.nan)
    n_f = int(np.asarray(sd).size - 1)
    ratio = float(sd[-1] / sd[1]) if n_f >= 1 and sd[1] > 0 else math.nan
    return GrowthShape(
        run,
        source,
        p,
        float(lo),
        float(hi),
        _shape(float(lo), float(hi)),
        ratio,
        math.sqrt(n_f),
        n_f,
    )


def _rows(run: str, source: str, sd: np.ndarray, boot: np.ndarray) -> list[SpeedSd]:
    lo, hi = np.nanquantile(boot, [0.05, 0.95], axis=0)
    return [
        SpeedSd(run, i + 1, float(sd[i]), float(lo[i]), float(hi[i]), source)
        for i in range(sd.size)
    ]


def pooled_sd(curves: Sequence[np.ndarray], n_positions: int | None = None) -> np.ndarray:
    """``sqrt(mean over runs of sd^2)`` per position (runs shorter than the longest count only
    at the positions they have; ``n_positions``: the output length, default the longest)."""
    v = n_positions or max(c.size for c in curves)
    stack = np.full((len(curves), v), np.nan)
    for i, c in enumerate(curves):
        stack[i, : c.size] = c
    with warnings.catch_warnings():  # a position no resampled run has: NaN
        warnings.simplefilter("ignore", RuntimeWarning)
        return np.sqrt(np.nanmean(stack**2, axis=0))


def observed_growth(
    platoons: Sequence[Platoon],
    *,
    block_s: float,
    n_boot: int,
    rng: np.random.Generator,
    pooled_label: str = "pooled",
) -> tuple[list[SpeedSd], list[GrowthShape]]:
    """sigma_v(n) per run (block bootstrap) and pooled (runs resampled), with growth shapes;
    the pooled rows are labelled ``pooled_label``."""
    rows: list[SpeedSd] = []
    shapes: list[GrowthShape] = []
    curves = []
    for p in platoons:
        sd = speed_sd(p.speed_mps)
        boot = block_bootstrap_sd(p.speed_mps, round(block_s / p.dt_s), n_boot, rng)
        rows += _rows(p.run, "observed", sd, boot)
        shapes.append(growth_shape(p.run, "observed", sd, boot))
        curves.append(sd)
    if curves:
        sd = pooled_sd(curves)
        pick = rng.integers(0, len(curves), size=(n_boot, len(curves)))
        boot = np.array([pooled_sd([curves[i] for i in row], sd.size) for row in pick])
        rows += _rows(pooled_label, "observed", sd, boot)
        shapes.append(growth_shape(pooled_label, "observed", sd, boot))
    return rows, shapes


def interval_slices(platoon: Platoon, intervals: Sequence[tuple[float, float]]) -> list[Platoon]:
    """The platoon cut at ``[start, end)`` (the last interval includes its end), one
    :class:`Platoon` per interval, run labelled ``{run}@{start:.0f}-{end:.0f}s``."""
    out = []
    t = platoon.time_s
    for k, (a, b) in enumerate(intervals):
        keep = (t >= a) & ((t < b) if k < len(intervals) - 1 else (t <= b))
        if keep.sum() < 2:
            continue
        out.append(
            Platoon(
                f"{platoon.run}@{a:.0f}-{b:.0f}s",
                t[keep],
                platoon.position_m[:, keep],
                platoon.speed_mps[:, keep],
                platoon.dt_s,
            )
        )
    return out
