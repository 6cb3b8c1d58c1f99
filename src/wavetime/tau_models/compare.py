"""Which process τ̃ follows: fit every member to a series and select one (the rule below).

Selection rule (``selected``: exactly one row per series)
--------------------------------------------------------
1. **Speed regressor.** On the most general member, ``ouf+speed`` against ``ouf``: a
   likelihood-ratio test of b = 0 at 5 % (χ²₁, b is interior); the speed variants compete
   only if it rejects, else the plain ones. (A 5 % test, not AICc, so that a τ̃ without state
   dependence keeps the plain members in ≥ 95 % of series.)
2. **The unit-root boundary.** ``iou`` against ``ouf`` (κ = 0 is a unit root for τ̃): LR =
   2(ℓ_ouf − ℓ_iou) against the 5 % critical value tabulated by simulation for the record
   length (:mod:`wavetime.tau_models.critical`). Below it ``ouf`` is
   dropped (the data do not show mean reversion of τ̃), above it ``iou`` is dropped. Plain
   AICc here would pick ``ouf`` for most series of the paper's model (same parameter count).
3. **AICc among the rest** (the survivor of 2 and ``ou``), valid fits only.

Invalid fits (:mod:`wavetime.tau_models.fit`) do not compete in 3, except that an invalid
``ouf`` still loses step 2 by its likelihood (a κ the data cannot identify is evidence for
``iou``). When no candidate is valid the rule runs on all fits with a finite log-likelihood;
when none has one, ``iou`` (the paper's model) carries the flag, invalid.

Smoothing
---------
``smoothing_s="auto"`` detects a moving average of the positions once per series, with the
plain ``ouf`` (the most general member): the spans of :func:`wavetime.stats.integrated_ou_mle`
(0.5 - 3 s) are tried and the best adopted when its log-likelihood beats none by more than 3
(the robust fit's rule); every member is then fitted with the same span, so their
likelihoods stay comparable.

Two stages. (1) At the model step Δ, as the robust fit. (2) If no span is adopted there, the
spans S ≤ Δ are screened again at the **screen step** Δ_s, the largest multiple of the data
step ≤ Δ/2 (:func:`screen_step`; skipped when that is Δ itself), with the same rule, and
the span adopted there is fitted at Δ. Why: an average over S ≤ Δ changes only the lag-0 and
lag-1 covariances of the increments at Δ, which the signed white error mimics, so it is not
identifiable at Δ (a 1 s average at Δ = 1 s, 400 s of τ̃: gains ≤ 1.6, never adopted; left
out of the model it costs σ −10 % and σ intervals covering 61 – 71 %), while at Δ/2 it spans
two samples (gains 48 – 112; clean τ̃, 5 mm noise and the paper's model: none adopted, gains
≤ 0.1). Spans S > Δ stay decided at Δ, where the model is fitted: on real τ̃ the best span
at Δ/2 is often shorter than the one adopted at Δ (the processing is not exactly a moving
average), and stage 2 answers only the question that Δ cannot.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from ..errors import input_error
from ..stats.integrated_ou import (
    _AUTO_GAIN,
    _AUTO_SPANS_S,
    _ma_points,
    _series,
    _smoothing_arg,
)
from .critical import critical_value
from .fit import Series, fit_member, member_names, optimum
from .results import MemberFit

__all__ = ["compare_series", "prepare_series", "select"]

_WHERE = "wavetime.tau_models.compare_series"
_CHI2_1_95 = 3.841458820694124
#: Nelder-Mead tolerances of the smoothing screen: log-likelihoods to 1e-3 decide a gain of 3
#: (the adopted span's fit is then refined by the member fits, which start from it)
_SCREEN_TOL = (1e-2, 1e-3)


def _subsample_step(dt_s: float, step_s: float) -> int:
    if not (np.isfinite(dt_s) and dt_s > 0):
        raise input_error(_WHERE, "argument 'dt_s'", repr(dt_s), "a finite step > 0")
    k = int(round(step_s / dt_s)) if np.isfinite(step_s) and step_s > 0 else 0
    if k < 1 or abs(k * dt_s - step_s) > 1e-6 * step_s:
        raise input_error(
            _WHERE, "argument 'step_s'", repr(step_s), f"a whole multiple of dt_s = {dt_s} s"
        )
    return k


def prepare_series(
    tau_tilde_s: np.ndarray,
    dt_s: float,
    step_s: float,
    speed_mps: np.ndarray | None = None,
    smoothing_s: float = 0.0,
) -> tuple[Series, str]:
    """Strip leading/trailing NaN, subsample every ``step_s``; a status other than ``"ok"``
    when the series is unusable (interior non-finite values, also in the speed)."""
    k = _subsample_step(dt_s, step_s)
    tau = np.asarray(tau_tilde_s, dtype=float)
    if tau.ndim != 1:
        raise input_error(_WHERE, "argument 'tau_tilde_s'", f"shape {tau.shape}", "a 1-D array")
    v = None
    if speed_mps is not None:
        v = np.asarray(speed_mps, dtype=float)
        if v.shape != tau.shape:
            raise input_error(
                _WHERE, "argument 'speed_mps'", f"shape {v.shape}", f"the shape of tau {tau.shape}"
            )
    keep = np.flatnonzero(~np.isnan(tau))
    lo, hi = (int(keep[0]), int(keep[-1]) + 1) if keep.size else (0, 0)
    x, status = _series(tau)
    y = np.ascontiguousarray(x[::k])
    vs = None if v is None else np.ascontiguousarray(v[lo:hi][::k])
    if vs is not None and status == "ok" and not np.all(np.isfinite(vs)):
        status = f"non-finite speed: {int(np.count_nonzero(~np.isfinite(vs)))} values"
    smooth = (_ma_points(float(smoothing_s), float(dt_s)), float(dt_s))
    return Series(y, vs, k * float(dt_s), float(dt_s), smooth), status


def screen_step(dt_s: float, step_s: float) -> float:
    """The step of the smoothing screen: the largest multiple of ``dt_s`` <= ``step_s``/2
    (``step_s`` when that is finer than the data; module docstring)."""
    k = int(math.floor(0.5 * step_s / dt_s + 1e-9))
    return k * dt_s if k >= 1 else step_s


def _start(fit: MemberFit) -> np.ndarray:
    # a negative error variance that fits no smoothing can be too negative for a moving
    # average (not positive definite): start the candidates from no error instead
    th = optimum(fit)
    th[-1] = max(float(th[-1]), 0.0)
    return th


def _screen(
    series: Series,
    spans: Sequence[float],
    ref: MemberFit,
    fitted: dict[tuple[int, float], MemberFit] | None = None,
) -> tuple[tuple[int, float], MemberFit, float]:
    """The best of ``spans`` for ``ouf`` on ``series`` (started from ``ref``, its fit without
    smoothing): ``(smooth, fit, gain over ref)``; each candidate's fit also into ``fitted``."""
    best, best_fit, th = series.smooth, ref, _start(ref)
    for span in spans:
        m = _ma_points(span, series.dt_s)
        if m <= 1 or (m - 1) * series.dt_s >= 0.25 * series.duration_s:
            continue
        cand = series.smoothed((m, series.dt_s))
        fit = fit_member(cand, "ouf", start=th, intervals=False, tol=_SCREEN_TOL)
        if fitted is not None:
            fitted[cand.smooth] = fit
        if math.isfinite(fit.loglik) and fit.loglik > best_fit.loglik:
            best, best_fit = cand.smooth, fit
    return best, best_fit, best_fit.loglik - ref.loglik


def _detect_smoothing(series: Series, screen: Series) -> tuple[tuple[int, float], MemberFit]:
    """The span adopted by the rule of the module docstring (``screen``: the series at the
    screen step), and the ``ouf`` fit at it on ``series``."""
    base = fit_member(series, "ouf", intervals=False, tol=_SCREEN_TOL)
    if not math.isfinite(base.loglik):
        return series.smooth, base
    at_step: dict[tuple[int, float], MemberFit] = {}
    best, fit, gain = _screen(series, _AUTO_SPANS_S, base, at_step)
    if gain > _AUTO_GAIN or screen.step_s == series.step_s:
        return (best, fit) if gain > _AUTO_GAIN else (series.smooth, base)
    ref = fit_member(screen, "ouf", intervals=False, tol=_SCREEN_TOL)
    short = [
        s
        for s in _AUTO_SPANS_S
        if _ma_points(s, series.dt_s) - 1 <= series.step_s / series.dt_s + 1e-9
    ]
    if not math.isfinite(ref.loglik) or not short:
        return series.smooth, base
    best, _, gain = _screen(screen, short, ref)
    if gain <= _AUTO_GAIN:
        return series.smooth, base
    if best in at_step:  # stage 1 fitted this span at the step from the same start
        return best, at_step[best]
    at = series.smoothed(best)
    return best, fit_member(at, "ouf", start=_start(base), intervals=False, tol=_SCREEN_TOL)


def select(fits: Sequence[MemberFit], *, level: float = 0.05) -> list[MemberFit]:
    """Set ``selected`` on one fit of a series by the rule of the module docstring."""
    by = {f.model: f for f in fits}

    def ll(name: str) -> float:
        f = by.get(name)
        return f.loglik if f is not None and math.isfinite(f.loglik) else -math.inf

    suffix = ""
    speed = "ouf+speed" in by and by["ouf+speed"].valid and by["ouf"].valid
    if speed and 2.0 * (ll("ouf+speed") - ll("ouf")) > _CHI2_1_95:
        suffix = "+speed"
    crit = critical_value(by[f"iou{suffix}"].n_obs, level)
    lr = 2.0 * (ll(f"ouf{suffix}") - ll(f"iou{suffix}"))
    keep = [f"ouf{suffix}" if lr > crit else f"iou{suffix}", f"ou{suffix}"]
    pool = [by[k] for k in keep if by[k].valid]
    if not pool:
        pool = [by[k] for k in keep if math.isfinite(by[k].loglik)]
    winner = min(pool, key=lambda f: f.aicc).model if pool else "iou"
    return [_with_selected(f, f.model == winner) for f in fits]


def _with_selected(fit: MemberFit, selected: bool) -> MemberFit:
    """``fit.replace(selected=selected)`` without re-running the dataclass ``__init__`` over
    its ~45 fields (a plain copy of the instance dict: the same object, 2 µs instead of 25;
    MemberFit has no ``__post_init__``)."""
    out = object.__new__(type(fit))
    out.__dict__.update(fit.__dict__)
    out.__dict__["selected"] = bool(selected)
    return out


def compare_series(
    tau_tilde_s: np.ndarray,
    dt_s: float,
    *,
    step_s: float = 1.0,
    speed_mps: np.ndarray | None = None,
    smoothing_s: float | str = "auto",
    min_obs: int = 30,
    labels: dict[str, Any] | None = None,
    scale_sd: float = 0.0,
) -> list[MemberFit]:
    """Fit ``iou``, ``ou``, ``ouf`` (and their ``+speed`` variants) to one τ̃ series and select.

    Parameters
    ----------
    tau_tilde_s
        τ̃ₙ(t) [s] on the data grid (leading/trailing NaN stripped), as
        :func:`wavetime.wave.wave_travel_time` gives it.
    dt_s, step_s
        Data step and model step [s]; ``step_s`` a whole multiple of ``dt_s``.
    speed_mps
        The follower's speed on the same grid (None: no speed variants).
    smoothing_s
        ``"auto"``, or the known span [s] of a moving average of the positions (0: none).
    min_obs
        Fewer subsampled values: every row invalid, status ``"too short: …"``.
    labels
        ``run, follower, segment`` put on every row.
    scale_sd
        Standard deviation of log τ̃'s scale from the wave speed's uncertainty
        (:func:`wavetime.tau_models.fit.w_scale_sd`): widens the σ / σ_τ intervals (0: the
        intervals are conditional on τ̃).

    Returns
    -------
    list of MemberFit
        One per member, exactly one with ``selected``.
    """
    auto, span = _smoothing_arg(_WHERE, smoothing_s)
    series, status = prepare_series(tau_tilde_s, dt_s, step_s, speed_mps, span)
    names = member_names(speed_mps is not None)
    lab = dict(labels or {})
    if status == "ok" and series.y.size < max(int(min_obs), 8):
        status = f"too short: n < {max(int(min_obs), 8)}"
    if status == "ok" and (np.ptp(series.y) == 0.0 or np.ptp(series.x) == 0.0):
        status = "constant series"
    if status != "ok":
        rows = [
            MemberFit(model=m, step_s=series.step_s, n_obs=int(series.y.size), status=status, **lab)
            for m in names
        ]
        return [r.replace(selected=r.model == "iou") for r in rows]
    warm: dict[str, np.ndarray] = {}
    if auto:
        screen = prepare_series(tau_tilde_s, dt_s, screen_step(float(dt_s), series.step_s))[0]
        smooth, ouf0 = _detect_smoothing(series, screen)
        series = series.smoothed(smooth)
        if math.isfinite(ouf0.loglik):
            warm["ouf"] = optimum(ouf0)  # the detection's ouf optimum at the adopted span
    fits: dict[str, MemberFit] = {}
    for m in names:
        # the +speed variant starts from its plain member's optimum; ouf's grid from iou's p
        plain = fits.get(m.split("+")[0])
        start = optimum(plain) if plain is not None and math.isfinite(plain.loglik) else None
        start = warm.get(m, start)
        hint = fits["iou"] if m == "ouf" and math.isfinite(fits["iou"].loglik) else None
        p_hint = float(optimum(hint)[-1]) if hint is not None else None
        fits[m] = fit_member(series, m, start=start, p_hint=p_hint, scale_sd=scale_sd, labels=lab)
    return select(list(fits.values()))
