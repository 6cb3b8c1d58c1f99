"""How well eq. 6 identifies the wave speed w: its profile, an interval, and one w per platoon.

Section 3.2 calibrates ``(tau, w)`` of every pair by the spacing RMPSE of eq. 6
(:func:`wavetime.newell.calibrate_newell`). On real data eq. 6 has a long curved valley in
``(tau, w)``: what the data pin down is ``tau (v + w)``, the spacing at the follower's speed,
not ``w`` itself. This module says how well ``w`` is identified, pair by pair.

* **Profile.** ``R(w) = min_tau RMPSE(tau, w)`` on a grid of ``w`` over the calibration bounds
  (:func:`w_profile`). Along the valley ``tau (v_mean + w)`` stays nearly constant, so the
  search for each ``w`` is centred on ``tau* (v_mean + w*) / (v_mean + w)`` and refined on a
  finer grid (two population calls of the numba objective of :mod:`wavetime.newell`).
* **Interval** (:func:`w_interval`). Treating the relative spacing errors of eq. 6 as Gaussian
  with ``M_eff`` independent samples, ``-2 log L(w) = M_eff log S(w) + const`` with ``S`` the
  sum of squares, ``S ∝ R²``. The profile-likelihood 95 % interval is
  ``{w : 2 M_eff log(R(w)/R_min) <= chi2_1(0.95) = 3.841}``. The spacing errors are strongly
  autocorrelated (a driver's deviation from Newell lasts seconds), so ``M_eff = M / tau_int``
  with the integrated autocorrelation time ``tau_int = 1 + 2 sum_k rho_k`` of the errors at the
  optimum, summed with Sokal's automatic window (the smallest ``K >= 5 tau_int(K)``)
  (:func:`effective_sample_size`). Where the interval reaches a calibration bound it is cut
  there, and ``w_at_bound`` flags an estimate on a bound (within 0.1 % of the box width).
* **One w per platoon** (:func:`pooled_w`, config ``newell.pool_w``): kinematic-wave theory has
  one wave speed per platoon. The pooled ``w`` maximises the sum of the pairs' profile
  log-likelihoods, ``sum_n M_eff,n log R_n(w)`` minimised over the common grid with a parabolic
  refinement, and each pair's ``tau`` is re-minimised at that ``w``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from scipy.optimize import minimize_scalar

from .errors import input_error
from .newell import RmspeObjective
from .results import NewellFit, WaveSpeedIdentification

__all__ = [
    "CHI2_1_95",
    "effective_sample_size",
    "w_profile",
    "w_interval",
    "w_identification",
    "pooled_w",
    "tau_at_w",
]

#: The 95 % quantile of chi-square with one degree of freedom.
CHI2_1_95 = 3.841458820694124
#: An estimate this close to a bound (fraction of the box width) is "at the bound".
AT_BOUND_FRAC = 1e-3
_WHERE = "wavetime.wave_speed"


def effective_sample_size(errors: np.ndarray, c: float = 5.0) -> tuple[float, float]:
    """Effective number of independent samples of an autocorrelated series.

    Parameters
    ----------
    errors
        The series (e.g. eq. 6's relative spacing errors at the optimum).
    c
        Sokal's window constant: the autocorrelations are summed up to the smallest lag
        ``K >= c tau_int(K)``.

    Returns
    -------
    (m_eff, tau_int)
        ``m_eff = N / tau_int`` (at least 1, at most N) and the integrated autocorrelation
        time ``tau_int = 1 + 2 sum_{k=1}^{K} rho_k`` in samples.
    """
    x = np.asarray(errors, dtype=float).ravel()
    x = x[np.isfinite(x)]
    n = x.size
    if n < 3 or not np.ptp(x) > 0:
        return float(max(n, 1)), 1.0
    x = x - x.mean()
    f = np.fft.rfft(x, 2 * n)
    acf = np.fft.irfft(f * np.conj(f))[:n]
    rho = acf / acf[0]
    tau = 1.0
    for k in range(1, n):
        tau += 2.0 * rho[k]
        if k >= c * tau:
            break
    tau = float(min(max(tau, 1.0), n))
    return float(n / tau), tau


def w_profile(
    time_s: np.ndarray,
    x_leader_m: np.ndarray,
    x_follower_m: np.ndarray,
    *,
    tau_s: float,
    w_mps: float,
    tau_bounds_s: Sequence[float],
    w_bounds_mps: Sequence[float],
    vmax_mps: float,
    n_grid: int = 41,
) -> dict[str, np.ndarray]:
    """Profile of eq. 6 in ``w``: ``R(w) = min_tau RMPSE(tau, w)`` on a grid (module doc).

    Parameters
    ----------
    time_s, x_leader_m, x_follower_m
        The pair on a constant grid (s, m, m).
    tau_s, w_mps
        The calibrated optimum (centre of the valley search).
    tau_bounds_s, w_bounds_mps
        The calibration box; the scoring window starts at ``t0 + tau_bounds_s[1]`` as in
        :func:`wavetime.newell.calibrate_newell`.
    vmax_mps
        Free-flow speed of eq. 2 used by the calibration.
    n_grid
        Number of ``w`` values, evenly spaced over the bounds.

    Returns
    -------
    dict
        ``w_mps`` (grid), ``tau_s`` (the minimising ``tau`` at each ``w``) and ``rmspe``
        (``R(w)``, eq. 6 as printed).
    """
    t_hi = float(tau_bounds_s[1])
    obj = RmspeObjective(time_s, x_leader_m, x_follower_m, vmax_mps, t_hi)
    return _profile(obj, tau_s, w_mps, tau_bounds_s, w_bounds_mps, n_grid)


def _profile(
    obj: RmspeObjective,
    tau_s: float,
    w_mps: float,
    tau_bounds_s: Sequence[float],
    w_bounds_mps: Sequence[float],
    n_grid: int,
) -> dict[str, np.ndarray]:
    """:func:`w_profile` of a pair's eq. 6 objective (scoring window from ``tau_bounds_s[1]``)."""
    t, xf = obj.t, obj.xf
    t_lo, t_hi = (float(b) for b in tau_bounds_s)
    w_lo, w_hi = (float(b) for b in w_bounds_mps)
    if int(n_grid) < 3:
        raise input_error(_WHERE, "argument 'n_grid'", repr(n_grid), "an integer >= 3")
    w = np.linspace(w_lo, w_hi, int(n_grid))
    # the follower's mean speed over the scoring window (from its first sample at t0 + t_hi)
    i0 = int(np.searchsorted(t, t[0] + t_hi - 1e-9 * (t[1] - t[0])))
    v_mean = float((xf[-1] - xf[i0]) / (t[-1] - t[i0])) if t.size - i0 > 1 else 0.0
    centre = np.clip(tau_s * (v_mean + w_mps) / (v_mean + w), t_lo, t_hi)
    # coarse: 9 taus within +-35 % of the valley's prediction; fine: +-1 coarse step, 9 taus
    tau = centre
    half = 0.35 * centre
    for _ in range(2):
        offs = np.linspace(-1.0, 1.0, 9)
        grid = np.clip(tau[:, None] + half[:, None] * offs[None, :], t_lo, t_hi)
        ww = np.repeat(w[:, None], offs.size, axis=1)
        r = _scores(obj, grid.ravel(), ww.ravel()).reshape(grid.shape)
        k = np.argmin(r, axis=1)
        tau = grid[np.arange(w.size), k]
        half = half / 4.0
    best = _scores(obj, tau, w)
    return {"w_mps": w, "tau_s": tau, "rmspe": best}


def _scores(obj: RmspeObjective, tau: np.ndarray, w: np.ndarray) -> np.ndarray:
    """:func:`wavetime.newell.newell_rmspe_population` on the objective's pair."""
    tau = np.ascontiguousarray(tau, dtype=float)
    obj.check_tau(tau)
    return obj.score(tau, np.ascontiguousarray(w, dtype=float))


def _crossing(w: np.ndarray, excess: np.ndarray, i_min: int, step: int) -> float:
    """Where ``excess`` (<= 0 inside) first turns positive walking from ``i_min`` by ``step``."""
    i = i_min
    while 0 <= i + step < w.size and excess[i + step] <= 0:
        i += step
    j = i + step
    if not 0 <= j < w.size:
        return float(w[i])
    frac = -excess[i] / (excess[j] - excess[i]) if excess[j] != excess[i] else 0.0
    return float(w[i] + frac * (w[j] - w[i]))


def w_interval(
    profile: dict[str, np.ndarray], rmspe_min: float, m_eff: float, w_hat: float | None = None
) -> tuple[float, float]:
    """The profile-likelihood 95 % interval of ``w`` (module doc).

    Parameters
    ----------
    profile
        Output of :func:`w_profile`.
    rmspe_min
        The calibrated minimum of eq. 6 (at most the profile's minimum).
    m_eff
        Effective number of independent spacing errors (:func:`effective_sample_size`).
    w_hat
        The calibrated ``w``; it joins the grid (with ``R = rmspe_min``) so that an optimum
        between grid points is inside the interval.

    Returns
    -------
    (w_low, w_high)
        Bounds of ``{w : 2 m_eff log(R(w) / R_min) <= 3.841}``, linearly interpolated between
        grid points and cut at the grid's ends (the calibration bounds).
    """
    w = np.asarray(profile["w_mps"], dtype=float)
    r = np.asarray(profile["rmspe"], dtype=float)
    r_min = float(min(rmspe_min, np.nanmin(r)))
    if w_hat is not None and w[0] <= w_hat <= w[-1]:
        k = int(np.searchsorted(w, w_hat))
        w = np.insert(w, k, w_hat)
        r = np.insert(r, k, r_min)
    if not (r_min > 0 and m_eff > 0):
        return float(w[0]), float(w[-1])
    excess = 2.0 * m_eff * np.log(np.maximum(r, r_min) / r_min) - CHI2_1_95
    excess = np.where(np.isfinite(excess), excess, np.inf)
    i_min = int(np.argmin(excess))
    return _crossing(w, excess, i_min, -1), _crossing(w, excess, i_min, +1)


def w_identification(
    time_s: np.ndarray,
    x_leader_m: np.ndarray,
    x_follower_m: np.ndarray,
    fit: NewellFit,
    *,
    tau_bounds_s: Sequence[float],
    w_bounds_mps: Sequence[float],
    n_grid: int = 41,
) -> WaveSpeedIdentification:
    """Profile, effective sample size, interval and bound flag of one calibrated pair.

    Parameters
    ----------
    time_s, x_leader_m, x_follower_m
        The pair (s, m, m).
    fit
        Output of :func:`wavetime.newell.calibrate_newell` (``tau_s``, ``w_mps``, ``rmspe``,
        ``vmax_mps``).
    tau_bounds_s, w_bounds_mps, n_grid
        As in :func:`w_profile`.

    Returns
    -------
    WaveSpeedIdentification
        ``w_low_mps, w_high_mps, w_at_bound, m_eff, tau_int_samples`` and ``profile`` (the
        :func:`w_profile` arrays, for pooling).
    """
    t_hi = float(tau_bounds_s[1])
    w_lo, w_hi = (float(b) for b in w_bounds_mps)
    obj = RmspeObjective(time_s, x_leader_m, x_follower_m, fit.vmax_mps, t_hi)
    prof = _profile(obj, fit.tau_s, fit.w_mps, tau_bounds_s, w_bounds_mps, n_grid)
    e = obj.errors(fit.tau_s, fit.w_mps)
    m_eff, tau_int = effective_sample_size(e)
    low, high = w_interval(prof, fit.rmspe, m_eff, w_hat=fit.w_mps)
    tol = AT_BOUND_FRAC * (w_hi - w_lo)
    at_bound = bool(fit.w_mps <= w_lo + tol or fit.w_mps >= w_hi - tol)
    return WaveSpeedIdentification(
        w_low_mps=low,
        w_high_mps=high,
        w_at_bound=at_bound,
        m_eff=m_eff,
        tau_int_samples=tau_int,
        profile=prof,
    )


def pooled_w(profiles: Sequence[dict[str, np.ndarray]], m_effs: Sequence[float]) -> float:
    """One wave speed for a platoon: ``argmin_w sum_n m_eff,n log R_n(w)`` (module doc).

    Parameters
    ----------
    profiles
        :func:`w_profile` outputs of the platoon's pairs, all on the same ``w`` grid.
    m_effs
        Their effective sample sizes.

    Returns
    -------
    float
        The pooled ``w`` (m/s): the grid minimum refined by a parabola through it and its two
        neighbours (kept on the grid's range).
    """
    if len(profiles) == 0 or len(profiles) != len(m_effs):
        raise input_error(
            _WHERE,
            "arguments 'profiles', 'm_effs'",
            f"{len(profiles)} profiles, {len(m_effs)} sizes",
            "one effective size per profile, at least one",
        )
    w = np.asarray(profiles[0]["w_mps"], dtype=float)
    for p in profiles:
        if not np.array_equal(np.asarray(p["w_mps"], dtype=float), w):
            raise input_error(
                _WHERE, "argument 'profiles'", "different w grids", "one common w grid"
            )
    total = np.zeros_like(w)
    for p, m in zip(profiles, m_effs, strict=True):
        total += float(m) * np.log(np.asarray(p["rmspe"], dtype=float))
    i = int(np.argmin(total))
    if 0 < i < w.size - 1:
        y0, y1, y2 = total[i - 1], total[i], total[i + 1]
        den = y0 - 2.0 * y1 + y2
        if den > 0:
            shift = 0.5 * (y0 - y2) / den
            return float(w[i] + shift * (w[1] - w[0]))
    return float(w[i])


def tau_at_w(
    time_s: np.ndarray,
    x_leader_m: np.ndarray,
    x_follower_m: np.ndarray,
    w_mps: float,
    *,
    tau_bounds_s: Sequence[float],
    vmax_mps: float,
) -> tuple[float, float]:
    """The ``tau`` minimising eq. 6 at a fixed ``w`` (bounded scalar search by scipy).

    Returns
    -------
    (tau_s, rmspe)
    """
    t_lo, t_hi = (float(b) for b in tau_bounds_s)
    obj = RmspeObjective(time_s, x_leader_m, x_follower_m, vmax_mps, t_hi)

    def f(tau: float) -> float:
        return float(_scores(obj, np.array([tau]), np.array([w_mps]))[0])

    res = minimize_scalar(f, bounds=(t_lo, t_hi), method="bounded", options={"xatol": 1e-5})
    tau = float(res.x)
    val = float(res.fun)
    # the bounded search can stop short of a bound optimum: check both ends
    for edge in (t_lo, t_hi):
        fe = f(edge)
        if fe < val:
            tau, val = edge, fe
    if not math.isfinite(val):
        raise input_error(_WHERE, "argument 'w_mps'", repr(w_mps), "a w with a finite eq. 6")
    return tau, val
