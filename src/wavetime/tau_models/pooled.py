"""Pooled fits: the series of a data set (or a named group) share one parameter vector.

What one short series cannot identify (two rates from a 30 - 60 s NGSIM piece) a group can:
the rates, σ and the error variance are shared, the log-likelihoods of the series'
increments are summed (series are independent), σ² is profiled over all increments and
``iou``'s drift μ is profiled per series (counted in ``n_params``). Scipy's Nelder-Mead on the
summed concentrated likelihood (a Python loop over series: a pooled fit runs once per group).
The intervals come from the observed information as for one series
(:mod:`wavetime.tau_models.fit`). ``selected`` is by AICc among the valid pooled members; the
unit-root critical values are tabulated for one series, not for a sum, so the pooled choice
across the boundary is the AICc one and the LR is reported beside it.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..stats.integrated_ou import _num_hessian
from .fit import (
    Series,
    _bounds,
    _design,
    _lam0,
    _rates,
    _report_chart,
    _start_grid,
    _validity,
    _wald,
    rate_fields,
)
from .likelihood import _gls, sums
from .results import PooledFit

__all__ = ["pooled_fit", "pooled_compare"]

_LOG_2PI = math.log(2.0 * math.pi)


def _pooled_parts(
    series: Sequence[Series], base: str, r: tuple[float, ...], lam: float, data: list
) -> tuple[float, float, int] | None:
    """(Σ log d, Σ RSS, N) over the series at (rates, λ); None if any is not PD."""
    s_log, rss, n = 0.0, 0.0, 0
    for s, (x, xmat) in zip(series, data, strict=True):
        s_logd, s_ww, s_xw, s_xx = sums(base, r, lam, (x, xmat), step_s=s.step_s, smooth=s.smooth)
        if not math.isfinite(s_logd):
            return None
        try:
            red = _gls(s_xw, s_xx)[1]
        except np.linalg.LinAlgError:
            return None
        s_log += s_logd
        rss += s_ww - red
        n += x.size
    return s_log, rss, n


def pooled_fit(series: Sequence[Series], model: str, *, group: str = "") -> PooledFit:
    """Fit one plain member (``iou``, ``ou``, ``ouf``) to a group of series (module docstring).

    Parameters
    ----------
    series
        Prepared series (:func:`wavetime.tau_models.prepare_series`) of one step and smoothing.
    model
        The member.
    group
        Label of the group (data set).
    """
    from scipy.optimize import minimize

    base = model
    out = PooledFit(group=group, model=model, n_series=len(series))
    if not series:
        return out.replace(status="no series")
    d = series[0].step_s
    lam0 = _lam0(base, d)
    data = [(np.ascontiguousarray(np.diff(s.y)), _design(s, base, False)) for s in series]
    n_means = len(series) if base == "iou" else 0
    k_par = {"iou": 3, "ou": 3, "ouf": 4}[base] + n_means

    def negll(th: np.ndarray) -> float:
        parts = _pooled_parts(series, base, _rates(base, th), lam0 * math.sinh(th[-1]), data)
        if parts is None or not parts[1] > 0:
            return 1e300
        s_log, rss, n = parts
        return 0.5 * (n * _LOG_2PI + s_log + n * math.log(rss / n) + n)

    best = min(_start_grid(base, None), key=negll)
    res = minimize(
        negll,
        best,
        method="Nelder-Mead",
        bounds=_bounds(base),
        options={"xatol": 1e-5, "fatol": 1e-7, "maxfev": 4000},
    )
    parts = _pooled_parts(series, base, _rates(base, res.x), lam0 * math.sinh(res.x[-1]), data)
    if parts is None or not res.fun < 1e299:
        return out.replace(status="optimizer failed")
    s_log, rss, n = parts
    sig2 = rss / n
    ll = -float(res.fun)
    n_tot = sum(s.y.size for s in series)
    rates = _rates(base, res.x)
    noise_var = lam0 * math.sinh(res.x[-1]) * sig2
    fields: dict[str, object] = {
        "n_obs": n_tot,
        "loglik": ll,
        "n_params": k_par,
        "aicc": -2 * ll + 2 * k_par + 2 * k_par * (k_par + 1) / max(n - k_par - 1, 1),
        "step_s": d,
        "noise_s": math.copysign(math.sqrt(abs(noise_var)), noise_var),
    }
    fields.update(rate_fields(base, rates, math.sqrt(sig2)))
    fields.pop("a0", None)
    fields.pop("a1", None)
    chart, back = _report_chart(base, rates)
    k = chart.size

    def ll_full(c: np.ndarray) -> float:
        s2 = math.exp(2 * c[k])
        parts = _pooled_parts(series, base, back(c[:k]), lam0 * math.sinh(c[k + 1]), data)
        if parts is None:
            return -math.inf
        return -0.5 * (parts[2] * _LOG_2PI + parts[0] + parts[2] * math.log(s2) + parts[1] / s2)

    hess = -_num_hessian(ll_full, np.r_[chart, 0.5 * math.log(sig2), res.x[-1]])
    status = "ok"
    try:
        ok = bool(np.all(np.isfinite(hess)) and np.all(np.linalg.eigvalsh(hess) > 0))
        cov = np.linalg.inv(hess) if ok else None
    except np.linalg.LinAlgError:
        cov = None
    fit = out.replace(**fields)
    if cov is None:
        return fit.replace(status="information not positive definite")
    se = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    names = {"iou": ["alpha"], "ou": ["kappa"], "ouf": ["alpha", "kappa"]}[base]
    iv: dict[str, Any] = {}
    for j, name in enumerate(names):
        iv[f"{name}_low"], iv[f"{name}_high"] = _wald(float(chart[j]), float(se[j]))
    if base == "ouf" and math.isfinite(fit.period_s):
        iv["kappa_low"], iv["kappa_high"] = iv["alpha_low"], iv["alpha_high"]
    fit = fit.replace(**iv)
    dur = float(np.median([s.duration_s for s in series]))
    return fit.replace(**_validity(fit, names, dur, status))


def pooled_compare(series: Sequence[Series], *, group: str = "") -> list[PooledFit]:
    """:func:`pooled_fit` of ``iou``, ``ou``, ``ouf``; ``selected`` by AICc among valid fits."""

    fits = [pooled_fit(series, m, group=group) for m in ("iou", "ou", "ouf")]
    pool = [f for f in fits if f.valid] or [f for f in fits if math.isfinite(f.loglik)]
    win = min(pool, key=lambda f: f.aicc).model if pool else "iou"
    return [f.replace(selected=f.model == win) for f in fits]
