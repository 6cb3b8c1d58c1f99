"""Pooled fits: the series of a data set (or a named group) share one parameter vector.

What one short series cannot identify (two rates from a 30 - 60 s NGSIM piece) a group can:
the rates, σ and the error variance are shared, the log-likelihoods of the series'
increments are summed (series are independent), σ² is profiled over all increments and
``iou``'s drift μ is profiled per series (counted in ``n_params``). Scipy's Nelder-Mead on the
summed concentrated likelihood.
The intervals come from the observed information as for one series
(:mod:`wavetime.tau_models.fit`).

Selection (:func:`wavetime.tau_models.pooled_boot.pooled_compare`), as per series but with
the boundary test of the group: (1) ``iou`` against ``ouf`` (κ = 0, a unit root of τ̃) by a
parametric bootstrap under the fitted pooled ``iou`` of LR = 2(ℓ(ouf+drift) − ℓ(iou)),
``ouf`` with ``iou``'s per-series drifts so that the two are nested (:mod:`.pooled_boot`
says why): ``ouf`` survives only if p < 0.05 (the per-series critical values do not apply
to a sum: the null law of LR moves with the number of series); (2) AICc among the
survivor and ``ou``, valid fits first. Where the bootstrap is off (``reps = 0``) or over
its budget, plain AICc among the valid fits, and ``rule`` says so.

Speed: the summed likelihood is one compiled call (:func:`_summed`: the series' banded sums
and each series' drift in one loop), scipy's Nelder-Mead around it (its Python overhead is
small next to a group's likelihood); the same arithmetic as the former Python loop, so the
fits are unchanged to the bit, and ≈ 30 % faster (ZalaZone's three fits 1.67 → 1.11 s CPU),
which the bootstrap's replicates need.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit

from ..stats.integrated_ou import _num_hessian
from . import _kernels
from .family import MEMBERS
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
from .likelihood import _gls, bandwidth, sums
from .results import PooledFit

__all__ = ["drifts", "ouf_start", "pooled_fit"]

_LOG_2PI = math.log(2.0 * math.pi)


@dataclass(frozen=True)
class _Group:
    """A group's increments and designs of one base member, concatenated for the compiled
    summed likelihood (series i is rows ``bounds[i]:bounds[i + 1]``)."""

    kind: int
    x: np.ndarray
    xmat: np.ndarray
    bounds: np.ndarray
    step: np.ndarray
    dt: np.ndarray
    m: np.ndarray
    h0: np.ndarray


def _group(series: Sequence[Series], base: str, drift: bool) -> _Group:
    xs = [np.diff(s.y) for s in series]
    cols = "iou" if drift else base  # the design: iou's drift μΔ, or none
    return _Group(
        kind=MEMBERS[base],
        x=np.ascontiguousarray(np.concatenate(xs)),
        xmat=np.ascontiguousarray(np.concatenate([_design(s, cols, False) for s in series])),
        bounds=np.concatenate([[0], np.cumsum([x.size for x in xs])]).astype(np.int64),
        step=np.array([s.step_s for s in series], dtype=np.float64),
        dt=np.array([float(s.smooth[1]) for s in series], dtype=np.float64),
        m=np.array([int(s.smooth[0]) for s in series], dtype=np.int64),
        h0=np.array([bandwidth(base, s.smooth, s.step_s)[0] for s in series], dtype=np.int64),
    )


@njit(cache=True)
def _summed(kind, r1, r2, lam, x, xmat, bounds, step, dt, m, h0):  # pragma: no cover - numba
    """(Σ log d, Σ RSS, N, ok) over the series at (rates, λ): :func:`_kernels.sums_at` per
    series, the drift (k <= 1 column) profiled per series as ``likelihood._gls`` does."""
    s_log = 0.0
    rss = 0.0
    for i in range(bounds.size - 1):
        a = bounds[i]
        b = bounds[i + 1]
        s_logd, s_ww, s_xw, s_xx = _kernels.sums_at(
            kind, r1, r2, lam, x[a:b], xmat[a:b], step[i], dt[i], m[i], h0[i]
        )
        if not math.isfinite(s_logd):
            return math.nan, math.nan, x.size, False
        red = 0.0
        if s_xw.size == 1:
            if s_xx[0, 0] == 0.0:  # singular: np.linalg.inv raises
                return math.nan, math.nan, x.size, False
            inv = 1.0 / s_xx[0, 0]
            red = s_xw[0] * (inv * s_xw[0])
        s_log += s_logd
        rss += s_ww - red
    return s_log, rss, x.size, True


def _pooled_parts(grp: _Group, r: tuple[float, ...], lam: float) -> tuple[float, float, int] | None:
    """(Σ log d, Σ RSS, N) over the series at (rates, λ); None if any is not PD."""
    r2 = float(r[1]) if len(r) > 1 else 0.0
    s_log, rss, n, ok = _summed(
        grp.kind,
        float(r[0]),
        r2,
        float(lam),
        grp.x,
        grp.xmat,
        grp.bounds,
        grp.step,
        grp.dt,
        grp.m,
        grp.h0,
    )
    return (float(s_log), float(rss), int(n)) if ok else None


def drifts(series: Sequence[Series], fit: PooledFit) -> np.ndarray:
    """Each series' drift μ̂ (ξ's mean) profiled at a pooled ``iou`` fit's rate and error."""
    lam = math.copysign(fit.noise_s**2, fit.noise_s) / fit.sigma**2
    out = np.empty(len(series))
    for i, s in enumerate(series):
        x = np.ascontiguousarray(np.diff(s.y))
        s_xw, s_xx = sums(
            "iou",
            (fit.alpha,),
            lam,
            (x, _design(s, "iou", False)),
            step_s=s.step_s,
            smooth=s.smooth,
        )[2:]
        out[i] = float(_gls(s_xw, s_xx)[0][0])
    return out


def pooled_fit(
    series: Sequence[Series],
    model: str,
    *,
    group: str = "",
    intervals: bool = True,
    drift: bool = False,
    starts: Sequence[np.ndarray] = (),
) -> PooledFit:
    """Fit one plain member (``iou``, ``ou``, ``ouf``) to a group of series (module docstring).

    Parameters
    ----------
    series
        Prepared series (:func:`wavetime.tau_models.prepare_series`) of one step and smoothing.
    model
        The member.
    group
        Label of the group (data set).
    intervals
        False: the optimum only (no information, no validity: status "ok (no intervals)"),
        as the bootstrap's replicates need it.
    drift
        ``ouf`` with one drift per series, as ``iou`` has (labelled ``ouf+drift``): the
        alternative of the κ = 0 test (:mod:`.pooled_boot`), which nests ``iou`` at κ = 0.
    starts
        Further starting points θ = (rates chart, p): Nelder-Mead runs from the coarse
        grid's best and from each, and the best optimum is kept (:func:`ouf_start`).
    """
    from scipy.optimize import minimize  # lazy: scipy.optimize (~0.4 s) loads only for this fit

    base = model
    drift = drift and base == "ouf"
    out = PooledFit(group=group, model=model + "+drift" * drift, n_series=len(series))
    if not series:
        return out.replace(status="no series")
    d = series[0].step_s
    lam0 = _lam0(base, d)
    grp = _group(series, base, drift)
    n_means = len(series) if base == "iou" or drift else 0
    k_par = {"iou": 3, "ou": 3, "ouf": 4}[base] + n_means

    def negll(th: np.ndarray) -> float:
        parts = _pooled_parts(grp, _rates(base, th), lam0 * math.sinh(th[-1]))
        if parts is None or not parts[1] > 0:
            return 1e300
        s_log, rss, n = parts
        return 0.5 * (n * _LOG_2PI + s_log + n * math.log(rss / n) + n)

    best = min(_start_grid(base, None), key=negll)
    runs = [
        minimize(
            negll,
            th0,
            method="Nelder-Mead",
            bounds=_bounds(base),
            options={"xatol": 1e-5, "fatol": 1e-7, "maxfev": 4000},
        )
        for th0 in [best, *starts]
    ]
    res = min(runs, key=lambda r: r.fun)  # the first of equal optima: the grid's
    parts = _pooled_parts(grp, _rates(base, res.x), lam0 * math.sinh(res.x[-1]))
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
    if not intervals:
        return out.replace(**fields, status="ok (no intervals)")
    chart, back = _report_chart(base, rates)
    k = chart.size

    def ll_full(c: np.ndarray) -> float:
        s2 = math.exp(2 * c[k])
        parts = _pooled_parts(grp, back(c[:k]), lam0 * math.sinh(c[k + 1]))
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


def ouf_start(fit: PooledFit) -> np.ndarray:
    """A pooled ``ouf`` fit's optimum θ = (log a₀, log a₁, p): the second start of the nested
    fit of the κ = 0 test (:mod:`.pooled_boot`), whose coarse grid alone misses that basin
    (on ZalaZone it ended at α = 50 s⁻¹, 4700 below ``iou``; from the ``ouf`` optimum it
    reaches 73 above plain ``ouf``, which it nests)."""
    lam = math.copysign(fit.noise_s**2, fit.noise_s) / fit.sigma**2
    p = math.asinh(lam / _lam0("ouf", fit.step_s))
    if math.isfinite(fit.period_s):  # complex roots ζ ± iω
        a0, a1 = fit.alpha**2 + (2 * math.pi / fit.period_s) ** 2, 2 * fit.alpha
    else:
        a0, a1 = fit.alpha * fit.kappa, fit.alpha + fit.kappa
    return np.array([math.log(a0), math.log(a1), p])
