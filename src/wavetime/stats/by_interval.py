"""The Δt diagnostic: the paper's Vasicek fit (eq. 14-16) of ξ = Δτ̃/Δt at several Δt.

A true OU ξ sampled directly gives the same α at every Δt. ξ = Δτ̃/Δt is instead the time
average of ξ over the step; its lag-1 autocorrelation is ρ₁ = (1−E)²/(2(αΔ−1+E)),
E = e^{−αΔ} (notes, "The trap of coarse increments"), so the naive α̂ = −log(ρ₁)/Δ falls
with Δ (α = 0.5, Δ = 1 s: 0.32).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pandas as pd

from ..errors import input_error
from .vasicek import vasicek_mle

__all__ = ["vasicek_by_interval", "naive_alpha"]


def naive_alpha(alpha: float, step_s: float) -> float:
    """α that eq. 14-16 converge to on Δτ̃/Δ of an exact integrated OU: −log(ρ₁)/Δ."""
    x = alpha * step_s
    e = float(np.exp(-x))
    rho1 = (1.0 - e) ** 2 / (2.0 * (x - 1.0 + e))
    return float(-np.log(rho1) / step_s)


def vasicek_by_interval(
    tau_tilde_s: np.ndarray,
    dt_s: float,
    intervals_s: Sequence[float] = (0.1, 0.2, 0.5, 1.0, 2.0, 5.0),
    *,
    min_obs: int = 20,
) -> pd.DataFrame:
    """Eq. 14-16 (:func:`wavetime.stats.vasicek_mle`) on ξ = Δτ̃/Δt of τ̃ subsampled every Δt.

    Parameters
    ----------
    tau_tilde_s
        τ̃ on the data grid of step ``dt_s`` (leading/trailing NaN stripped).
    dt_s
        Data step [s].
    intervals_s
        The Δt [s], each a whole multiple of ``dt_s``.
    min_obs
        Passed to :func:`vasicek_mle`.

    Returns
    -------
    pandas.DataFrame
        One row per Δt: ``dt_s, alpha, mu, sigma, n_obs, valid, status``.
    """
    return pd.DataFrame(by_interval_rows(tau_tilde_s, dt_s, intervals_s, min_obs=min_obs))


def by_interval_rows(
    tau_tilde_s: np.ndarray,
    dt_s: float,
    intervals_s: Sequence[float] = (0.1, 0.2, 0.5, 1.0, 2.0, 5.0),
    *,
    min_obs: int = 20,
) -> list[dict[str, Any]]:
    """The rows of :func:`vasicek_by_interval` as dicts (one table per run is built from them
    by :func:`wavetime.pipeline.by_interval_run` at once: a frame per series cost more than
    the fits)."""
    where = "wavetime.stats.vasicek_by_interval"
    if not (np.isfinite(dt_s) and dt_s > 0):
        raise input_error(where, "argument 'dt_s'", repr(dt_s), "a finite step > 0")
    tau = np.asarray(tau_tilde_s, dtype=float)
    if tau.ndim != 1:
        raise input_error(where, "argument 'tau_tilde_s'", f"shape {tau.shape}", "a 1-D array")
    keep = np.flatnonzero(~np.isnan(tau))
    x = tau[keep[0] : keep[-1] + 1] if keep.size else tau[:0]
    rows = []
    for big_d in intervals_s:
        k = int(round(float(big_d) / dt_s))
        if k < 1 or abs(k * dt_s - big_d) > 1e-6 * big_d:
            raise input_error(
                where, "argument 'intervals_s'", repr(big_d), f"multiples of dt_s = {dt_s} s"
            )
        step = k * dt_s
        sub = x[::k]
        xi = np.diff(sub) / step
        r = vasicek_mle(xi, step, min_obs=min_obs)
        rows.append(
            {
                "dt_s": step,
                "alpha": r.alpha,
                "mu": r.mu,
                "sigma": r.sigma,
                "n_obs": r.n_obs,
                "valid": r.valid,
                "status": r.status,
            }
        )
    return rows
