"""Semivariograms of τ̃: empirical, the models' at fitted parameters, parametric-bootstrap bands.

Comparing the same statistic (the trap of ``ouf.md``): the empirical semivariogram
``γ̂(h) = ½ mean_t (y_{t+h} − y_t)²`` of the *observed* samples is an unbiased estimate of
``γ(h) = ½ E[(y_{t+h} − y_t)²]`` for every member (all have stationary increments), bounded
or not, so it is compared with the model's γ of the *observed* samples — smoothing, the white
error and ``iou``'s drift included: ``γ(h) = ½σ²·Var₁(ȳ(t+h) − ȳ(t)) + ½μ²h²`` with Var₁
the increments' variance at unit diffusion over the lag h (the kernel's ``γ(0)`` at
``d = h``, + 2λ). No division by a sample variance (which grows with the record under κ = 0
and is biased low for a stationary τ̃). Across series: the median and the interquartile range
at each lag, over the series whose half record reaches it; the model curve is aggregated the
same way (median of the per-series curves at their own fitted parameters), and the bands
are the 2.5 / 97.5 % quantiles of that median over parametric-bootstrap replicates (each
series redrawn from its fitted model, exact Gaussian increments, same length).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pandas as pd

from . import _kernels
from .family import MEMBERS
from .results import MemberFit

__all__ = ["empirical_semivariogram", "model_semivariogram", "variogram_table"]


def empirical_semivariogram(y: np.ndarray, max_lag: int) -> np.ndarray:
    """γ̂(h), h = 1 … ``max_lag`` samples, of one series (or each row of a 2-D array)."""
    a = np.asarray(y, dtype=float)
    out = np.empty(a.shape[:-1] + (int(max_lag),))
    for h in range(1, int(max_lag) + 1):
        out[..., h - 1] = 0.5 * np.mean((a[..., h:] - a[..., :-h]) ** 2, axis=-1)
    return out


def _kernel_args(fit: MemberFit) -> tuple[int, float, float, float]:
    base = fit.model.split("+")[0]
    if base == "iou":
        return MEMBERS[base], fit.alpha, 0.0, fit.sigma
    if base == "ou":
        return MEMBERS[base], fit.kappa, 0.0, fit.sigma_tau
    return MEMBERS[base], fit.a0, fit.a1, fit.sigma


def model_semivariogram(fit: MemberFit, lags_s: np.ndarray, dt_s: float) -> np.ndarray:
    """γ(h) [s²] of the observed samples under a fitted (plain) member (module docstring)."""
    kind, r1, r2, sig = _kernel_args(fit)
    lam = math.copysign(fit.noise_s**2, fit.noise_s) / sig**2
    m = int(round(fit.smoothing_s / dt_s)) + 1 if fit.smoothing_s > 0 else 1
    out = np.empty(len(lags_s))
    for i, h in enumerate(np.asarray(lags_s, dtype=float)):
        g0 = _kernels.increment_gammas(kind, r1, r2, lam, float(h), float(dt_s), m, 1)[0]
        out[i] = 0.5 * sig**2 * g0
    if kind == 0 and math.isfinite(fit.mu):
        out += 0.5 * fit.mu**2 * np.asarray(lags_s, dtype=float) ** 2
    return out


def _draw_increments(
    fit: MemberFit, n: int, dt_s: float, reps: int, rng: np.random.Generator
) -> np.ndarray:
    """``reps`` exact draws of the n − 1 observed increments under a fitted member."""
    kind, r1, r2, sig = _kernel_args(fit)
    lam = math.copysign(fit.noise_s**2, fit.noise_s) / sig**2
    m = int(round(fit.smoothing_s / dt_s)) + 1 if fit.smoothing_s > 0 else 1
    g = _kernels.increment_gammas(kind, r1, r2, lam, fit.step_s, float(dt_s), m, n - 1)
    # lazy: scipy.linalg (~0.25 s) only for the variogram bands
    from scipy.linalg import toeplitz

    cov = toeplitz(g * sig**2)
    try:
        root = np.linalg.cholesky(cov)
    except np.linalg.LinAlgError:
        w, v = np.linalg.eigh(cov)
        root = v * np.sqrt(np.clip(w, 0.0, None))
    x = rng.standard_normal((reps, n - 1)) @ root.T
    if kind == 0 and math.isfinite(fit.mu):
        x += fit.mu * fit.step_s
    return x


def _aggregate(curves: list[np.ndarray], lags: int) -> np.ndarray:
    """Median, q25, q75 at each lag over the curves that reach it (NaN-padded)."""
    mat = np.full((len(curves), lags), np.nan)
    for i, c in enumerate(curves):
        mat[i, : c.size] = c
    with np.errstate(all="ignore"):
        return np.nanquantile(mat, [0.5, 0.25, 0.75], axis=0)


def variogram_table(
    series: Sequence[np.ndarray],
    fits: Sequence[Sequence[MemberFit]],
    *,
    step_s: float,
    dt_s: float,
    models: Sequence[str] = ("selected", "iou"),
    n_boot: int = 100,
    seed: int = 0,
    dataset: str = "",
) -> pd.DataFrame:
    """The data behind the variogram figure for one data set.

    Parameters
    ----------
    series
        τ̃ of each series subsampled every ``step_s`` (``prepare_series(...)[0].y``).
    fits
        The :func:`wavetime.tau_models.compare_series` rows of each series (same order).
    step_s, dt_s
        Model step and data step [s].
    models
        Curves besides the empirical one: ``"selected"`` (each series' selected member, its
        plain form) and member names (``"iou"``: the paper's model).
    n_boot, seed
        Parametric-bootstrap replicates of each model curve's median, and their seed.
    dataset
        Label put in the ``dataset`` column.

    Returns
    -------
    pandas.DataFrame
        ``dataset, curve, lag_s, median_s2, q25_s2, q75_s2, band_low_s2, band_high_s2,
        n_series`` (``curve``: ``"empirical"`` or the model label; bands NaN for the
        empirical curve).
    """
    maxlags = [max(int(y.size // 2), 1) for y in series]
    lags = max(maxlags) if maxlags else 0
    lag_s = np.arange(1, lags + 1) * step_s
    n_at = np.array([sum(ml >= h for ml in maxlags) for h in range(1, lags + 1)])
    rows = []
    emp = _aggregate(
        [empirical_semivariogram(y, ml) for y, ml in zip(series, maxlags, strict=True)], lags
    )
    rows.append(
        pd.DataFrame(
            {
                "curve": "empirical",
                "lag_s": lag_s,
                "median_s2": emp[0],
                "q25_s2": emp[1],
                "q75_s2": emp[2],
                "band_low_s2": np.nan,
                "band_high_s2": np.nan,
                "n_series": n_at,
            }
        )
    )
    rng = np.random.default_rng(seed)
    for label in models:
        chosen: list[MemberFit | None] = []
        for rows_i in fits:
            if label == "selected":
                sel = [f for f in rows_i if f.selected]
                base = sel[0].model.split("+")[0] if sel else "iou"
            else:
                base = label
            hit = [r for r in rows_i if r.model == base and math.isfinite(r.loglik)]
            chosen.append(hit[0] if hit else None)
        curves, boots = [], []
        for y, ml, fit in zip(series, maxlags, chosen, strict=True):
            if fit is None:
                continue
            curves.append(model_semivariogram(fit, lag_s[:ml], dt_s))
            x = _draw_increments(fit, y.size, dt_s, n_boot, rng)
            ys = np.concatenate([np.zeros((n_boot, 1)), np.cumsum(x, axis=1)], axis=1)
            boots.append(empirical_semivariogram(ys, ml))
        if not curves:
            continue
        mod = _aggregate(curves, lags)
        reps = np.stack([_aggregate([b[k] for b in boots], lags)[0] for k in range(n_boot)])
        with np.errstate(all="ignore"):
            lo, hi = np.nanquantile(reps, [0.025, 0.975], axis=0)
        rows.append(
            pd.DataFrame(
                {
                    "curve": label,
                    "lag_s": lag_s,
                    "median_s2": mod[0],
                    "q25_s2": mod[1],
                    "q75_s2": mod[2],
                    "band_low_s2": lo,
                    "band_high_s2": hi,
                    "n_series": n_at,
                }
            )
        )
    out = pd.concat(rows, ignore_index=True)
    out.insert(0, "dataset", dataset)
    return out
