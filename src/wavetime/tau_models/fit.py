"""Maximum-likelihood fit of one member to one τ̃ series (scipy's Nelder-Mead on the exact,
concentrated likelihood of :mod:`wavetime.tau_models.likelihood`).

Parameters and optimiser
------------------------
σ² (σ_τ² for ``ou``) and the mean (``iou``'s μ, the speed coefficient b) are profiled in
closed form. The optimiser works on ``log α`` (``iou``), ``log κ`` (``ou``) or
``(log a₀, log a₁)`` (``ouf``: one chart for over- and under-damped roots), and on the error
variance ``s² = λσ²``, ``λ = λ₀ sinh(p)`` (signed: a negative s² is what a moving average
looks like at lags ≥ its span; as :func:`wavetime.stats.integrated_ou_mle`). Start: a coarse
grid, then Nelder-Mead (derivative-free, because the likelihood is −inf outside the
positive-definite region; the robust fit's docstring measured L-BFGS-B failing there).

Intervals
---------
95 % log-scale Wald intervals from the numerical observed information (central differences)
of the mean-profiled log-likelihood in the reported coordinates: ``(log α, log σ, p)``,
``(log κ, log σ_τ, p)``, ``(log α, log κ, log σ, p)`` for real ``ouf`` roots and
``(log ζ, log ω, log σ, p)`` (ζ = a₁/2, ω = √(a₀ − ζ²)) for complex ones; b's interval is
the GLS one conditional on the rates. When the error variance sits at the edge of positive
definiteness the information is taken with s² fixed (status says so).

These intervals are conditional on the τ̃ series. τ̃ itself depends on the wave speed w
calibrated before it, and a wrong w rescales τ̃ (:func:`w_scale_sd`): σ's interval adds that
scale's log-variance (``scale_sd``, the pipeline passes it from the pair's 95 % w interval),
the rates' intervals do not (a scale does not move a rate). Measured on the paper's model
through the pipeline (20 series, w intervals at the search bounds [3, 8] m/s): the log-σ
shift from the pipeline's w has sd 0.085 (its correlation with the predicted scale 0.84),
as large as the conditional standard error (median 0.085), and the conditional intervals
covered 15 of 20 (19 of 20 at the true w).

Validity (never a silently absurd rate)
--------------------------------------
``valid = False`` with a status when: the series is unusable (too short, constant,
non-finite), the optimiser failed, a rate ends on the optimiser's bound, the information is
not positive definite, a rate is outside what the sampling resolves (``rate·step > 10``: the
memory is shorter than a tenth of a step; ``rate·T < 0.1``: longer than ten records), or its
95 % interval spans more than a factor 100 (the data do not identify it). Estimates are kept.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from functools import cached_property
from types import SimpleNamespace
from typing import Any

import numpy as np

from . import _kernels
from .family import MEMBERS, rates_from_car2
from .likelihood import bandwidth, profiled
from .results import MemberFit

__all__ = ["Series", "fit_member", "member_names", "optimum", "w_scale_sd"]

_Z95 = 1.959963984540054
_LOG_R = (math.log(1e-4), math.log(50.0))  # bounds of log α, log κ, log a₁ [log 1/s]
_LOG_A0 = (math.log(1e-8), math.log(2500.0))  # bounds of log a₀ [log 1/s²]
_P = (-30.0, 30.0)
_LAMBDA_SCALE = 1e-4
#: a rate is resolved when rate·step <= _MAX_RATE_STEP and rate·T >= _MIN_RATE_T, and its
#: 95 % interval spans at most a factor _MAX_SPAN
_MAX_RATE_STEP = 10.0
_MIN_RATE_T = 0.1
_MAX_SPAN = 100.0


def member_names(speed: bool) -> list[str]:
    """The member labels: ``iou, ou, ouf`` (and ``+speed`` variants when ``speed``)."""
    base = ["iou", "ou", "ouf"]
    return base + [f"{b}+speed" for b in base] if speed else base


@dataclass(frozen=True)
class Series:
    """One τ̃ series prepared for the fits: subsampled every ``step_s``.

    Attributes
    ----------
    y
        τ̃ every ``step_s`` [s].
    v
        The follower's speed at the same samples [m/s] (None: no speed regressor).
    step_s, dt_s
        Model step and data step [s].
    smooth
        ``(m, dt)``: the m-point moving average on the data grid in the model (1: none).
    """

    y: np.ndarray
    v: np.ndarray | None
    step_s: float
    dt_s: float
    smooth: tuple[int, float]

    @property
    def duration_s(self) -> float:
        """Record length T = (n − 1)·step [s]."""
        return (self.y.size - 1) * self.step_s

    @cached_property
    def x(self) -> np.ndarray:
        """The increments of ``y`` (contiguous), computed once per series."""
        return np.ascontiguousarray(np.diff(self.y))

    @cached_property
    def y_var(self) -> np.floating[Any]:
        """``np.var(y)``, computed once per series."""
        return np.var(self.y)

    @cached_property
    def designs(self) -> dict[tuple[str, bool], np.ndarray]:
        """:func:`_design` per ``(base, speed)``, filled on first use."""
        return {}

    def smoothed(self, smooth: tuple[int, float]) -> Series:
        """The same samples with another moving average ``smooth`` (the increments and
        designs, which do not depend on it, are shared, not recomputed)."""
        out = Series(self.y, self.v, self.step_s, self.dt_s, smooth)
        for name in ("x", "y_var", "designs"):
            if name in self.__dict__:
                out.__dict__[name] = self.__dict__[name]
        return out


def _design(series: Series, base: str, speed: bool) -> np.ndarray:
    """The GLS design of the increments (``iou``: the drift μΔ; ``speed``: b Δv), cached on
    the series (read-only: shared by the fits of one series)."""
    key = (base, speed)
    got = series.designs.get(key)
    if got is None:
        got = series.designs[key] = _new_design(series, base, speed)
    return got


def _new_design(series: Series, base: str, speed: bool) -> np.ndarray:
    cols = []
    n = series.y.size - 1
    if base == "iou":
        cols.append(np.full(n, series.step_s))  # E x = μΔ
    if speed:
        assert series.v is not None
        cols.append(np.diff(series.v))  # E x += b Δv
    return np.ascontiguousarray(np.column_stack(cols) if cols else np.zeros((n, 0)))


def _lam0(base: str, d: float) -> float:
    return _LAMBDA_SCALE * (d if base == "ou" else d**3)


def _rates(base: str, th: np.ndarray) -> tuple[float, ...]:
    if base == "ouf":
        return (math.exp(th[0]), math.exp(th[1]))
    return (math.exp(th[0]),)


def _ouf_grid_rates() -> list[tuple[float, float]]:
    pts = []
    for al in (0.1, 0.3, 1.0, 3.0):
        for ka in (0.003, 0.03, 0.1, 0.3):
            if ka < al:
                pts.append((al * ka, al + ka))
    for z in (0.05, 0.2):
        for per in (20.0, 60.0):
            om = 2 * math.pi / per
            pts.append((z * z + om * om, 2 * z))
    return pts


#: the rate coordinates of the start grid (built once): log rate, or (log a₀, log a₁)
_GRID_RATES: dict[str, list[list[float]]] = {
    "rate": [[float(lr)] for lr in np.linspace(math.log(2e-3), math.log(20), 9)],
    "ouf": [[math.log(a0), math.log(a1)] for a0, a1 in _ouf_grid_rates()],
}


def _start_grid(base: str, p_hint: float | None) -> list[np.ndarray]:
    return list(_start_grid_array(base, p_hint))


def _start_grid_array(base: str, p_hint: float | None) -> np.ndarray:
    """The coarse start grid, G × k: every rate point with each start of p."""
    ps = [p_hint, p_hint + 4.0, p_hint - 4.0] if p_hint is not None else [-4.0, 0.0, 4.0, 8.0]
    if base != "ouf":
        return np.array([r + [p] for r in _GRID_RATES["rate"] for p in ps])
    return np.array([r + [p] for r in _GRID_RATES["ouf"] for p in ps[:2]])


def _bounds(base: str) -> list[tuple[float, float]]:
    return [_LOG_A0, _LOG_R, _P] if base == "ouf" else [_LOG_R, _P]


#: :func:`_bounds` as (lower, upper) arrays, per base
_BOUND_ARRAYS = {
    b: tuple(np.ascontiguousarray(c) for c in np.array(_bounds(b)).T) for b in ("iou", "ou", "ouf")
}


@dataclass(frozen=True)
class _Opt:
    x: np.ndarray
    fun: float
    nfev: int
    success: bool

    @property
    def message(self) -> str:
        return "converged" if self.success else f"no convergence in {self.nfev} evaluations"


def _maximise(
    series: Series,
    base: str,
    xmat: np.ndarray,
    x: np.ndarray,
    p_hint: float | None,
    start: np.ndarray | None = None,
    tol: tuple[float, float] = (1e-4, 1e-6),
) -> _Opt:
    """Coarse grid, then Nelder-Mead (``_kernels.nelder_mead``: scipy's algorithm, compiled,
    because scipy's Python loop cost ~7 ms per fit, more than the likelihood itself)."""
    d, lam0 = series.step_s, _lam0(base, series.step_s)
    m, dt = series.smooth
    h0 = bandwidth(base, series.smooth, d)[0]
    kind = MEMBERS[base]

    if start is None:
        grid = _start_grid_array(base, p_hint)
        best = grid[_kernels.grid_best(kind, grid, lam0, x, xmat, d, dt, m, h0)]
    else:
        best = np.asarray(start, dtype=float)
    lo, hi = _BOUND_ARRAYS[base]
    h = 0.3 if start is None else 0.05  # a warm start needs a smaller first simplex
    step = np.where(best + h <= hi, h, -h)
    th, f, nfev, conv = _kernels.nelder_mead(
        kind, best, step, lo, hi, lam0, x, xmat, d, dt, m, h0, tol[0], tol[1], 4000
    )
    return _Opt(np.asarray(th), float(f), int(nfev), bool(conv))


def _report_chart(base: str, rates: tuple[float, ...]) -> tuple[np.ndarray, Callable[..., Any]]:
    """The reported coordinates at the optimum and the map back to the kernel's rates."""
    if base != "ouf":
        return np.array([math.log(rates[0])]), lambda c: (math.exp(c[0]),)
    a0, a1 = rates
    z = 0.5 * a1
    nu2 = z * z - a0
    if nu2 > 0:
        rr = rates_from_car2(a0, a1)
        return np.array([math.log(rr.alpha), math.log(rr.kappa)]), lambda c: (
            math.exp(c[0] + c[1]),
            math.exp(c[0]) + math.exp(c[1]),
        )
    om = math.sqrt(-nu2)
    return np.array([math.log(z), math.log(om)]), lambda c: (
        math.exp(2 * c[0]) + math.exp(2 * c[1]),
        2 * math.exp(c[0]),
    )


def _chart_form(base: str, rates: tuple[float, ...]) -> int:
    """Which chart :func:`_report_chart` uses: 0 log rate, 1 real ouf roots, 2 complex."""
    if base != "ouf":
        return 0
    z = 0.5 * rates[1]
    return 1 if z * z - rates[0] > 0 else 2


_H = 1e-3  # the central-difference step of the information (stats.integrated_ou._num_hessian)


def _information(
    series: Series,
    base: str,
    x: np.ndarray,
    xmat: np.ndarray,
    chart: np.ndarray,
    form: int,
    log_sig: float,
    p: float,
) -> tuple[np.ndarray | None, str]:
    """Covariance of (chart, log σ) from the observed information; None if not PD.

    The Hessian is one compiled call (:func:`_kernels.info_hessian`, the same central
    differences as ``stats.integrated_ou._num_hessian``)."""
    d, lam0 = series.step_s, _lam0(base, series.step_s)
    k = chart.size
    m, dt = series.smooth
    h0 = bandwidth(base, series.smooth, d)[0]
    kind = MEMBERS[base]
    noise_var = lam0 * math.sinh(p) * math.exp(2 * log_sig)
    th_full = np.empty(k + 2)
    th_full[:k] = chart
    th_full[k] = log_sig
    th_full[k + 1] = p
    for full, th, note in (
        (True, th_full, "ok"),
        (False, th_full[: k + 1].copy(), "ok (intervals conditional on noise_s)"),
    ):
        hess = -_kernels.info_hessian(
            kind, form, th, k, full, lam0, noise_var, x, xmat, d, dt, m, h0, _H, _H**2, 4 * _H * _H
        )
        if not np.all(np.isfinite(hess)):
            continue
        try:
            if np.all(np.linalg.eigvalsh(hess) > 0):
                return np.linalg.inv(hess)[: k + 1, : k + 1], note
        except np.linalg.LinAlgError:
            continue
    return None, "information not positive definite"


def w_scale_sd(w_low_mps: float, w_high_mps: float, speed_mps: float) -> float:
    """Standard deviation of log τ̃'s scale from a 95 % interval [w_low, w_high] of the wave
    speed: ``(log(v̄ + w_high) − log(v̄ + w_low)) / (2 · 1.96)``, v̄ the mean speed [m/s].

    With x_n(t) = x_{n−1}(t − τ̃) − w τ̃, τ̃ extracted at ŵ instead of w is, to first order,
    τ̃ (v + w)/(v + ŵ) (v the leader's speed): a scale that σ, σ_τ and the error inherit and
    the rates do not. 0 where the interval or the speed is not finite."""
    lo, hi, v = float(w_low_mps), float(w_high_mps), float(speed_mps)
    if not (math.isfinite(lo) and math.isfinite(hi) and math.isfinite(v) and v + lo > 0):
        return 0.0
    return abs(math.log((v + hi) / (v + lo))) / (2.0 * _Z95)


def _wald(theta: float, se: float) -> tuple[float, float]:
    if not (math.isfinite(se) and theta + _Z95 * se < 700):
        return math.nan, math.nan
    return math.exp(theta - _Z95 * se), math.exp(theta + _Z95 * se)


def fit_member(
    series: Series,
    model: str,
    *,
    p_hint: float | None = None,
    start: np.ndarray | None = None,
    intervals: bool = True,
    tol: tuple[float, float] = (1e-4, 1e-6),
    scale_sd: float = 0.0,
    labels: dict[str, Any] | None = None,
) -> MemberFit:
    """Fit one member (``"iou"``, ``"ou"``, ``"ouf"``, optionally ``"+speed"``) to a series.

    Parameters
    ----------
    series
        The prepared series (:class:`Series`).
    model
        Member label; ``"+speed"`` adds the follower's speed regressor (needs ``series.v``).
    p_hint
        Optional start of the error parameter p (e.g. from a simpler member's optimum).
    start
        Optional start θ (skips the coarse grid): :func:`optimum` of a related fit.
    intervals
        False: only the optimum (no information, ``status`` "ok (no intervals)").
    tol
        Nelder-Mead's ``(xatol, fatol)`` (θ and log-likelihood); a screening fit may use a
        looser one.
    scale_sd
        Standard deviation of the log of τ̃'s scale from outside the series (the wave speed's
        uncertainty, :func:`w_scale_sd`): added in quadrature to the log-σ standard error
        of σ's (σ_τ's) interval (module docstring). 0: intervals conditional on τ̃.
    labels
        ``run, follower, segment`` put on the row (default: none).

    Returns
    -------
    MemberFit
        Without the selection (set by the caller); module docstring for ``valid`` /
        ``status``.
    """
    base, speed = model.split("+")[0], model.endswith("+speed")
    d, n = series.step_s, series.y.size
    k_par = {"iou": 4, "ou": 3, "ouf": 4}[base] + int(speed)
    # the row is built once from ``kw`` at each exit (a replace per stage cost ~25 µs each)
    kw: dict[str, Any] = {
        **(labels or {}),
        "model": model,
        "step_s": d,
        "n_obs": n,
        "smoothing_s": (series.smooth[0] - 1) * series.smooth[1],
        "n_params": k_par,
    }
    x = series.x
    xmat = _design(series, base, speed)
    try:
        res = _maximise(series, base, xmat, x, p_hint, start, tol)
    except (ValueError, FloatingPointError, ArithmeticError) as exc:
        return MemberFit(**kw, status=f"optimizer failed: {exc}")
    if not (np.all(np.isfinite(res.x)) and res.fun < 1e299):
        return MemberFit(**kw, status=f"optimizer failed: {res.message}")
    rates = _rates(base, res.x)
    lam0 = _lam0(base, d)
    p = float(res.x[-1])
    ll, beta, sig2, inv = profiled(base, rates, lam0 * math.sinh(p), x, xmat, d, series.smooth)
    nn = x.size
    aicc = (
        -2 * ll
        + 2 * k_par
        + (2 * k_par * (k_par + 1) / (nn - k_par - 1) if nn > k_par + 1 else math.inf)
    )
    noise_var = lam0 * math.sinh(p) * sig2
    sig = math.sqrt(sig2)
    kw.update(
        loglik=ll,
        aicc=aicc,
        bic=-2 * ll + k_par * math.log(nn),
        noise_s=math.copysign(math.sqrt(abs(noise_var)), noise_var),
    )
    kw.update(rate_fields(base, rates, sig))
    if base == "iou":
        kw["mu"] = float(beta[0])
    if speed:
        b, vb = float(beta[-1]), float(inv[-1, -1]) * sig2
        assert series.v is not None
        kw.update(
            speed_coef=b,
            speed_coef_low=b - _Z95 * math.sqrt(max(vb, 0.0)),
            speed_coef_high=b + _Z95 * math.sqrt(max(vb, 0.0)),
            speed_share=float(np.var(b * series.v) / series.y_var),
        )
    if not res.success:
        return MemberFit(**kw, status=f"optimizer failed: {res.message}")
    for v, (lo, hi) in zip(res.x[:-1], _bounds(base)[:-1], strict=True):
        if v <= lo + 1e-6 or v >= hi - 1e-6:
            return MemberFit(**kw, status="rate at the optimiser's bound (not identified)")
    if not intervals:
        return MemberFit(**kw, status="ok (no intervals)")
    chart, _ = _report_chart(base, rates)
    form = _chart_form(base, rates)
    cov, status = _information(series, base, x, xmat, chart, form, 0.5 * math.log(sig2), p)
    if cov is None:
        return MemberFit(**kw, status=status)
    se = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    names = {"iou": ["alpha"], "ou": ["kappa"], "ouf": ["alpha", "kappa"]}[base]
    for j, name in enumerate(names):
        kw[f"{name}_low"], kw[f"{name}_high"] = _wald(float(chart[j]), float(se[j]))
    if base == "ouf" and math.isfinite(kw["period_s"]):  # complex: (log ζ, log ω) chart
        kw["kappa_low"], kw["kappa_high"] = kw["alpha_low"], kw["alpha_high"]
    s_name = "sigma_tau" if base == "ou" else "sigma"
    kw[f"{s_name}_low"], kw[f"{s_name}_high"] = _wald(
        0.5 * math.log(sig2), math.hypot(float(se[-1]), float(scale_sd))
    )
    kw.update(_validity(SimpleNamespace(**kw), names, series.duration_s, status))
    return MemberFit(**kw)


def rate_fields(base: str, rates: tuple[float, ...], sig: float) -> dict[str, Any]:
    """The reported rates, diffusion and τ̃'s stationary sd of a plain member at (rates, σ)."""
    if base == "iou":
        return {"alpha": rates[0], "kappa": 0.0, "sigma": sig}
    if base == "ou":
        return {"kappa": rates[0], "sigma_tau": sig, "tau_sd_s": sig / math.sqrt(2 * rates[0])}
    rr = rates_from_car2(*rates)
    return {
        "alpha": rr.alpha,
        "kappa": rr.kappa,
        "sigma": sig,
        "a0": rates[0],
        "a1": rates[1],
        "period_s": rr.period_s,
        "tau_sd_s": sig / math.sqrt(2 * rates[0] * rates[1]),
    }


def _validity(fit: Any, names: list[str], duration_s: float, status: str) -> dict[str, Any]:
    """``valid``/``status`` from the resolvable range and the interval spans (module docstring);
    ``fit``: a result with the rates, their intervals and ``step_s``."""
    for name in names:
        r, lo, hi = (getattr(fit, name + s) for s in ("", "_low", "_high"))
        if r * fit.step_s > _MAX_RATE_STEP:
            return {
                "valid": False,
                "status": f"{name}*step = {r * fit.step_s:.3g} > "
                f"{_MAX_RATE_STEP:g}: faster than the step resolves",
            }
        if r * duration_s < _MIN_RATE_T:
            return {
                "valid": False,
                "status": f"{name}*T = {r * duration_s:.3g} < "
                f"{_MIN_RATE_T:g}: slower than the record resolves",
            }
        if not (math.isfinite(lo) and math.isfinite(hi)) or hi / lo > _MAX_SPAN:
            return {
                "valid": False,
                "status": f"{name} not identified: 95 % interval "
                f"[{lo:.3g}, {hi:.3g}] spans more than a factor {_MAX_SPAN:g}",
            }
    return {"valid": True, "status": status}


def optimum(fit: MemberFit) -> np.ndarray:
    """The optimiser's θ of a fit (a warm start for a related one): log rate(s), p."""
    base = fit.model.split("+")[0]
    sig2 = (fit.sigma_tau if base == "ou" else fit.sigma) ** 2
    lam = math.copysign(fit.noise_s**2, fit.noise_s) / sig2
    p = math.asinh(lam / _lam0(base, fit.step_s))
    if base == "ouf":
        return np.array([math.log(fit.a0), math.log(fit.a1), p])
    return np.array([math.log(fit.alpha if base == "iou" else fit.kappa), p])
