"""The SSA-type comparison model of the paper's section 7 (Fig. 14) — a reconstruction.

Section 7 of Tian et al. cites Tian et al. (2019): the follower's acceleration
:math:`a_n(t)` and the lagged speed difference
:math:`\\Delta v_n(t-\\tau) = v_{n-1}(t-\\tau) - v_n(t-\\tau)` are strikingly similar;
:math:`\\lambda` is found by the linear regression :math:`a_n(t) = \\lambda\\,\\Delta v_n(t-\\tau)`,
and the residual :math:`\\zeta(t) = a_n(t) - \\lambda\\,\\Delta v_n(t-\\tau)` is a mean-reverting
process. The Stochastic Speed Adaptation (SSA) model was built on that. **The original SSA
equations and parameter values are not available to us**; this module builds the SSA-*type*
model that section 7 describes, and states every reconstructed piece here.

What is taken from the paper (section 7)
----------------------------------------
* the regression :math:`a_n(t) = \\lambda\\Delta v_n(t-\\tau)`, without intercept, as printed;
* the residual :math:`\\zeta(t)` modelled as a mean-reverting (Ornstein–Uhlenbeck / Vasicek,
  eq. 7) process, fitted with the same MLE as :math:`\\xi` (eq. 13–16,
  :func:`wavetime.stats.vasicek_mle`);
* the comparison: simulate a leader–follower pair, extract :math:`\\tilde\\tau_n(t)` (eq. 4–5)
  and :math:`\\xi_n(t)` from the simulated trajectories and run the ADF test and the Vasicek MLE
  on :math:`\\xi_n` (Fig. 14: the paper reports :math:`\\alpha = 0.71`, :math:`\\sigma = 0.022`).

What is reconstructed (our choices, not the paper's)
----------------------------------------------------
Estimation (:func:`fit_speed_adaptation`, :func:`fit_speed_adaptation_pairs`):

* **acceleration**: the follower's speed is optionally smoothed by a centred moving average of
  ``round(smooth_s / dt_s)`` samples rounded up to the next odd number (default
  ``smooth_s = 0.5`` s, i.e. 5 samples at 10 Hz; ``smooth_s = 0`` disables it), and
  differentiated by the central difference :math:`a(t) = (v(t+dt) - v(t-dt)) / (2dt)`. Samples
  whose smoothing window or difference stencil leaves the record are dropped (no edge padding).
  Smoothing is applied to the acceleration only; :math:`\\Delta v` uses the raw speeds.
  ``difference="forward"`` uses :math:`(v(t+dt) - v(t))/dt` instead, the exact inverse of the
  speed update of :func:`simulate_ssa_pair`. The central difference averages two consecutive
  accelerations, i.e. :math:`\\hat\\zeta_m \\approx (\\zeta_m + \\zeta_{m-1})/2`; for an OU
  :math:`\\zeta` with white innovations this raises the lag-1 correlation from
  :math:`\\phi = e^{-\\alpha dt}` to :math:`(1+\\phi)/2` and so biases :math:`\\alpha_\\zeta`
  down (about halves it at :math:`\\alpha dt = 0.1`) unless other white noise (e.g. a rough
  leader speed) offsets it. :math:`\\lambda` and :math:`\\tau` are hardly affected
  (:math:`\\tau` may move by one grid step). Smoothing biases :math:`\\alpha_\\zeta` further
  the same way. On measured (already smooth GPS) speeds the effect is small.
* **lag** :math:`\\tau`: if ``lag_s`` is None it is chosen on ``lag_grid_s`` (multiples of
  ``dt_s``) as the lag with the largest :math:`R^2`. All lags of the grid are compared on the
  *same* samples (those for which the largest lag of the grid is available), so maximising
  :math:`R^2` is exactly minimising the residual sum of squares; ties go to the smallest lag.
* :math:`R^2` is the centred coefficient of determination
  :math:`1 - \\sum(a - \\lambda\\Delta v)^2 / \\sum(a - \\bar a)^2` of the no-intercept fit
  (the fraction of the acceleration's variance explained; it can be negative).
* :math:`\\lambda = \\sum a\\,\\Delta v / \\sum \\Delta v^2` (least squares without intercept).
* :math:`\\zeta` is fitted with :func:`wavetime.stats.vasicek_mle` at step ``dt_s``, giving its
  own :math:`\\alpha_\\zeta`, :math:`\\mu_\\zeta`, :math:`\\sigma_\\zeta`.
* **pooling over pairs**: one :math:`\\lambda` and one :math:`\\tau` for all pairs, from the
  pooled least squares (each pair lagged within itself, never across pair boundaries; the
  pooled :math:`R^2` uses the pooled mean). The OU parameters of :math:`\\zeta` are the
  **medians of the per-pair fits** (each pair's residual under the common :math:`\\lambda,\\tau`,
  fitted separately, only fits with ``valid`` True), because a single OU fit on concatenated
  series would treat the jump between pairs as an OU step.

Simulation (:func:`simulate_ssa_pair`), on a grid of step :math:`dt`, :math:`k = \\tau/dt`:

1. :math:`\\zeta_{m+1} = \\zeta_m e^{-\\alpha_\\zeta dt} + \\sigma_\\zeta
   \\sqrt{(1 - e^{-2\\alpha_\\zeta dt}) / (2\\alpha_\\zeta)}\\, N(0, 1)` — the exact
   discretisation of OU(:math:`\\alpha_\\zeta`, 0, :math:`\\sigma_\\zeta`) (eq. 11–12 with
   :math:`\\mu = 0`); :math:`\\zeta_0` is drawn from the stationary law
   :math:`N(0, \\sigma_\\zeta^2 / (2\\alpha_\\zeta))`.
2. SSA acceleration :math:`a^{\\rm SSA}_m = \\lambda\\,(v_{n-1,m-k} - v_{n,m-k}) + \\zeta_m`;
   before the record starts the pair is taken to have been in its initial state
   (:math:`\\Delta v_{m<0} = \\Delta v_0`).
3. optional upper spacing bound (``time_gap_max_s``, default ``inf`` = off; a reconstruction
   of Tian et al.'s "spacing indifference": the driver ignores the spacing only inside a
   band): where the net gap exceeds :math:`s_{\\rm jam} + v_m T_{\\max}` the acceleration is
   at least the free acceleration :math:`a_{\\max}(1 - v_m/v_{\\max})` (the form of eq. 20).
   Without it the spacing under pure speed adaptation drifts like an integrated OU process
   (std growing like :math:`\\sigma_\\zeta/(\\lambda\\alpha_\\zeta)\\sqrt{t}`, i.e. to
   ~100 m over a Hefei run with the Hefei fit), bounded below by the safety bound only.
4. comfort/free-flow bounds: the acceleration is clipped to :math:`[-b_{\\max}, a_{\\max}]`,
   :math:`v^{\\rm des} = \\min(v_{\\max}, v_m + a\\,dt)`.
5. **safety bound** (a Newell/Krauss-style hard bound, our choice over Gipps' safe speed because
   it holds for any — also real, measured — leader trajectory): the leader moves first, and the
   follower's next position must keep a net gap of at least
   :math:`s_{\\rm jam} + v_{m+1} T` (``time_gap_s``) behind the leader's next position:
   :math:`x_{m+1} = x_m + v_{m+1} dt \\le x_{n-1,m+1} - l_{\\rm veh} - s_{\\rm jam} - v_{m+1}T`,
   i.e. :math:`v_{m+1} \\le v^{\\rm safe} = (x_{n-1,m+1} - l_{\\rm veh} - s_{\\rm jam} - x_m) /
   (dt + T)`. Braking for safety may exceed the comfortable :math:`b_{\\max}` (emergency).
6. no reversing: :math:`v_{m+1} = \\max(0, \\min(v^{\\rm des}, v^{\\rm safe}))`, and the position
   update is :math:`x_{m+1} = x_m + v_{m+1}\\,dt` (Krauss-type, so a stopped car does not move).

If the initial net gap is at least :math:`s_{\\rm jam}` (checked) and the leader does not move
backwards, the net gap never falls below :math:`s_{\\rm jam}` (induction: a net gap
:math:`\\ge s_{\\rm jam} + v_m T` at step :math:`m` implies :math:`v^{\\rm safe}_{m+1} \\ge 0`);
with a measured leader that jitters backwards by a few cm the gap can dip below
:math:`s_{\\rm jam}` by that much, never overlap for ``s_jam_m`` larger than the jitter.
Parameters are supplied by the caller (e.g. :func:`fit_speed_adaptation_pairs` on the Hefei
pairs for :math:`\\lambda, \\tau, \\alpha_\\zeta, \\sigma_\\zeta`); none is hard-coded.

Wave-travel-time analysis (:func:`ssa_wave_travel_time_analysis`): the spine's own
:func:`wavetime.wave.wave_travel_time`, :func:`wavetime.wave.wave_travel_time_rate`,
:func:`wavetime.stats.adf_test` and :func:`wavetime.stats.vasicek_mle` run on the simulated
pair; :math:`w` is given, or calibrated with :func:`wavetime.newell.calibrate_newell`.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, fields
from typing import Any

import numpy as np
import pandas as pd

from .arrays import as_finite_1d
from .errors import input_error
from .grid import constant_step
from .stats import adf_test, vasicek_mle
from .wave import wave_travel_time, wave_travel_time_rate

__all__ = [
    "BOUND_CODES",
    "SSAParams",
    "fit_speed_adaptation",
    "fit_speed_adaptation_pairs",
    "simulate_ssa_pair",
    "ssa_wave_travel_time_analysis",
]

#: Which rule set the follower's speed at each step of :func:`simulate_ssa_pair`.
BOUND_CODES: dict[int, str] = {
    0: "ssa",  # a = lambda * dv(t - tau) + zeta, unbounded
    1: "a_max",  # SSA acceleration clipped at a_max
    2: "b_max",  # SSA deceleration clipped at the comfortable b_max
    3: "vmax",  # free-flow speed bound
    4: "safety",  # safety (minimum time gap) bound
    5: "standstill",  # no reversing: speed clipped at 0
    6: "free",  # spacing above the indifference bound: free acceleration a_max (1 - v/vmax)
}

_DEFAULT_LAG_GRID_S = np.arange(0.0, 3.01, 0.1)
_MIN_OBS = 20
_TOL = 1e-6


# --------------------------------------------------------------------------------------------
# validation helpers
# --------------------------------------------------------------------------------------------
def _as_series(x: Any, name: str, source: str) -> np.ndarray:
    return as_finite_1d(x, name, source)


def _positive(value: Any, name: str, source: str, *, allow_zero: bool = False) -> float:
    try:
        val = float(value)
    except (TypeError, ValueError):
        raise input_error(source, f"argument '{name}'", repr(value), "a number") from None
    ok = np.isfinite(val) and (val >= 0 if allow_zero else val > 0)
    if not ok:
        raise input_error(
            source,
            f"argument '{name}'",
            repr(value),
            "a finite number >= 0" if allow_zero else "a finite number > 0",
        )
    return val


def _lag_steps(lag_s: float, dt_s: float, name: str, source: str) -> int:
    lag = float(lag_s)
    k = int(round(lag / dt_s))
    if not np.isfinite(lag) or lag < 0 or abs(k * dt_s - lag) > _TOL * max(1.0, lag):
        raise input_error(
            source, f"argument '{name}'", repr(lag_s), f"a non-negative multiple of dt_s = {dt_s}"
        )
    return k


def _check_pair(
    time_s: Any, v_leader_mps: Any, v_follower_mps: Any, dt_s: float, source: str
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    t = _as_series(time_s, "time_s", source)
    vl = _as_series(v_leader_mps, "v_leader_mps", source)
    vf = _as_series(v_follower_mps, "v_follower_mps", source)
    if not (t.size == vl.size == vf.size):
        raise input_error(
            source,
            "arguments 'time_s', 'v_leader_mps', 'v_follower_mps'",
            f"lengths {t.size}, {vl.size}, {vf.size}",
            "equal lengths",
        )
    if t.size >= 2:
        # tolerance: relative to max(1 s, dt), plus the rounding of large absolute times
        scale = max(1.0, dt_s)
        constant_step(
            t,
            source=source,
            dt_s=dt_s,
            rtol=_TOL * scale / dt_s,
            atol=1e-9 * float(np.abs(t).max()),
        )
    return t, vl, vf


def _smooth_window(smooth_s: float, dt_s: float) -> int:
    n = int(round(smooth_s / dt_s))
    return n if n % 2 == 1 else n + 1  # 0 -> 1 (no smoothing), 4 -> 5, 5 -> 5


def _follower_acceleration(
    v_follower_mps: np.ndarray, dt_s: float, smooth_s: float, difference: str = "central"
) -> np.ndarray:
    """Acceleration of the (optionally smoothed) follower speed; NaN where undefined.

    ``central``: (v[m+1] - v[m-1]) / (2 dt); ``forward``: (v[m+1] - v[m]) / dt.
    """
    v = v_follower_mps
    win = _smooth_window(smooth_s, dt_s)
    if win > 1:
        vs = np.full_like(v, np.nan)
        if v.size >= win:
            half = win // 2
            vs[half : v.size - half] = np.convolve(v, np.ones(win) / win, mode="valid")
        v = vs
    a = np.full_like(v, np.nan)
    if difference == "forward":
        a[:-1] = (v[1:] - v[:-1]) / dt_s
    elif v.size >= 3:
        a[1:-1] = (v[2:] - v[:-2]) / (2.0 * dt_s)
    return a


def _regression_samples(a: np.ndarray, k_max: int) -> np.ndarray:
    """Indices m with a[m] defined and m - k_max >= 0 (common to every lag <= k_max)."""
    idx = np.flatnonzero(np.isfinite(a))
    return idx[idx >= k_max]


def _lag_grid(
    lag_s: float | None, lag_grid_s: Sequence[float] | np.ndarray, dt_s: float, source: str
) -> np.ndarray:
    if lag_s is not None:
        return np.array([_lag_steps(lag_s, dt_s, "lag_s", source)])
    grid = np.atleast_1d(np.asarray(lag_grid_s, dtype=float))
    if grid.ndim != 1 or grid.size == 0:
        raise input_error(
            source,
            "argument 'lag_grid_s'",
            f"shape {grid.shape}",
            "a non-empty 1-D grid of lags in s",
        )
    return np.array([_lag_steps(g, dt_s, "lag_grid_s", source) for g in grid])


def _ou_fit(zeta: np.ndarray, dt_s: float) -> dict[str, Any]:
    return dict(vasicek_mle(zeta, dt_s))


# --------------------------------------------------------------------------------------------
# estimation
# --------------------------------------------------------------------------------------------
def _pair_design(
    time_s: Any,
    v_leader_mps: Any,
    v_follower_mps: Any,
    dt_s: float,
    smooth_s: float,
    difference: str,
    source: str,
) -> tuple[np.ndarray, np.ndarray]:
    _, vl, vf = _check_pair(time_s, v_leader_mps, v_follower_mps, dt_s, source)
    return _follower_acceleration(vf, dt_s, smooth_s, difference), vl - vf


def _check_difference(difference: str, source: str) -> str:
    if difference not in ("central", "forward"):
        raise input_error(
            source, "argument 'difference'", repr(difference), "'central' or 'forward'"
        )
    return difference


def _pooled_regression(
    designs: list[tuple[np.ndarray, np.ndarray]], steps: np.ndarray, sources: list[str]
) -> dict[str, Any]:
    """Pooled no-intercept LS of a(t) on dv(t - k dt) for every k in ``steps``; best k by R²."""
    k_max = int(steps.max())
    idxs = []
    for (a, _), src in zip(designs, sources, strict=True):
        idx = _regression_samples(a, k_max)
        if idx.size < _MIN_OBS:
            raise input_error(
                src,
                "the series",
                f"{idx.size} usable samples after smoothing, "
                f"differencing and a lag of {k_max} steps",
                f"at least {_MIN_OBS}",
            )
        idxs.append(idx)
    y = np.concatenate([a[idx] for (a, _), idx in zip(designs, idxs, strict=True)])
    sst = float(np.sum((y - y.mean()) ** 2))
    if not sst > 0:
        raise input_error(
            ", ".join(sources),
            "the follower speed",
            "a constant acceleration",
            "a varying follower speed",
        )
    r2 = np.empty(steps.size)
    lam = np.empty(steps.size)
    for j, k in enumerate(steps):
        x = np.concatenate([dv[idx - k] for (_, dv), idx in zip(designs, idxs, strict=True)])
        sxx = float(x @ x)
        if not sxx > 0:
            lam[j], r2[j] = np.nan, -np.inf
            continue
        lam[j] = float(x @ y) / sxx
        r2[j] = 1.0 - float(np.sum((y - lam[j] * x) ** 2)) / sst
    if not np.isfinite(r2).any():
        raise input_error(
            ", ".join(sources),
            "the speed difference v_leader - v_follower",
            "zero everywhere",
            "a speed difference that varies",
        )
    best = int(np.argmax(r2))  # first maximum -> smallest lag on ties
    return {
        "best": best,
        "k": int(steps[best]),
        "lambda": float(lam[best]),
        "r2": float(r2[best]),
        "r2_by_lag": r2,
        "lambda_by_lag": lam,
        "idxs": idxs,
    }


def fit_speed_adaptation(
    time_s: Any,
    v_leader_mps: Any,
    v_follower_mps: Any,
    *,
    lag_s: float | None = None,
    lag_grid_s: Sequence[float] | np.ndarray = _DEFAULT_LAG_GRID_S,
    dt_s: float = 0.1,
    smooth_s: float = 0.5,
    difference: str = "central",
    source: str = "<arrays>",
) -> dict[str, Any]:
    """Fit the speed-adaptation regression of section 7 on one leader–follower pair.

    :math:`a_n(t) = \\lambda\\,\\Delta v_n(t-\\tau) + \\zeta(t)` with
    :math:`\\Delta v_n = v_{n-1} - v_n`, :math:`\\lambda` by least squares without intercept (as
    printed in section 7), and :math:`\\zeta` fitted as a Vasicek/OU process (eq. 7, MLE eq.
    13–16, :func:`wavetime.stats.vasicek_mle`). See the module docstring for the reconstructed
    choices (smoothing, lag selection, :math:`R^2`).

    Parameters
    ----------
    time_s, v_leader_mps, v_follower_mps
        1-D arrays of equal length on a constant time grid of step ``dt_s``.
    lag_s
        The delay :math:`\\tau` (a multiple of ``dt_s``); None chooses it on ``lag_grid_s`` by
        the largest :math:`R^2` (all lags compared on the same samples).
    lag_grid_s
        Candidate delays in s, multiples of ``dt_s`` (default 0, 0.1, …, 3.0 s).
    dt_s
        Sampling step in s.
    smooth_s
        Width of the centred moving average applied to the follower speed before the central
        difference (rounded to an odd number of samples; 0 disables smoothing).
    source
        Name of the data (e.g. the file) used in error messages.

    Returns
    -------
    dict
        ``lambda_per_s``, ``lag_s``, ``r2``, ``zeta_alpha_per_s``, ``zeta_mu``, ``zeta_sigma``,
        ``n_obs`` (samples in the regression), plus ``zeta_valid``, ``zeta_status`` (from
        :func:`~wavetime.stats.vasicek_mle`), ``lag_grid_s``, ``r2_by_lag``, ``lambda_by_lag``.

    Raises
    ------
    WavetimeInputError
        Non-finite or mismatched inputs, a non-constant time step, lags that are not multiples
        of ``dt_s``, too few samples, or no variation in the speed difference.
    """
    dt_s = _positive(dt_s, "dt_s", source)
    smooth_s = _positive(smooth_s, "smooth_s", source, allow_zero=True)
    steps = _lag_grid(lag_s, lag_grid_s, dt_s, source)
    difference = _check_difference(difference, source)
    a, dv = _pair_design(time_s, v_leader_mps, v_follower_mps, dt_s, smooth_s, difference, source)
    reg = _pooled_regression([(a, dv)], steps, [source])
    idx = reg["idxs"][0]
    zeta = a[idx] - reg["lambda"] * dv[idx - reg["k"]]
    ou = _ou_fit(zeta, dt_s)
    return {
        "lambda_per_s": reg["lambda"],
        "lag_s": reg["k"] * dt_s,
        "r2": reg["r2"],
        "zeta_alpha_per_s": float(ou["alpha"]),
        "zeta_mu": float(ou["mu"]),
        "zeta_sigma": float(ou["sigma"]),
        "n_obs": int(idx.size),
        "zeta_valid": bool(ou.get("valid", True)),
        "zeta_status": str(ou.get("status", "")),
        "lag_grid_s": steps * dt_s,
        "r2_by_lag": reg["r2_by_lag"],
        "lambda_by_lag": reg["lambda_by_lag"],
    }


def fit_speed_adaptation_pairs(
    pairs: Iterable[tuple[Any, Any, Any]],
    *,
    lag_s: float | None = None,
    lag_grid_s: Sequence[float] | np.ndarray = _DEFAULT_LAG_GRID_S,
    dt_s: float = 0.1,
    smooth_s: float = 0.5,
    difference: str = "central",
    names: Sequence[str] | None = None,
) -> dict[str, Any]:
    """Fit one :math:`\\lambda` and one :math:`\\tau` pooled over several pairs (section 7).

    The pooled no-intercept least squares of :math:`a_n(t)` on :math:`\\Delta v_n(t-\\tau)`
    (each pair lagged within itself) gives :math:`\\lambda`; :math:`\\tau` maximises the pooled
    :math:`R^2` on ``lag_grid_s`` unless ``lag_s`` is given. Each pair's residual
    :math:`\\zeta` under the common :math:`\\lambda, \\tau` is fitted separately with
    :func:`wavetime.stats.vasicek_mle`; the reported OU parameters are the medians over the
    pairs whose fit is ``valid``.

    Parameters
    ----------
    pairs
        Iterable of ``(time_s, v_leader_mps, v_follower_mps)`` tuples (see
        :func:`fit_speed_adaptation`).
    lag_s, lag_grid_s, dt_s, smooth_s
        As in :func:`fit_speed_adaptation`.
    names
        Optional pair names (e.g. file stems) for error messages and the per-pair table.

    Returns
    -------
    dict
        ``lambda_per_s``, ``lag_s``, ``r2`` (pooled), ``zeta_alpha_per_s``, ``zeta_mu``,
        ``zeta_sigma`` (medians over valid per-pair fits, NaN if none is valid), ``n_obs``
        (pooled samples), ``n_pairs``, ``n_valid_zeta``, ``lag_grid_s``, ``r2_by_lag``,
        ``lambda_by_lag`` and ``per_pair`` — a DataFrame with columns ``pair, n_obs, r2,
        zeta_alpha_per_s, zeta_mu, zeta_sigma, zeta_valid, zeta_status`` (``r2`` of the common
        :math:`\\lambda, \\tau` on that pair).
    """
    pairs = list(pairs)
    if not pairs:
        raise input_error("<pairs>", "argument 'pairs'", "no pairs", "at least one pair")
    if names is None:
        names = [f"pair {i}" for i in range(len(pairs))]
    names = [str(n) for n in names]
    if len(names) != len(pairs):
        raise input_error(
            "<pairs>",
            "argument 'names'",
            f"{len(names)} names",
            f"one name per pair ({len(pairs)})",
        )
    dt_s = _positive(dt_s, "dt_s", "<pairs>")
    smooth_s = _positive(smooth_s, "smooth_s", "<pairs>", allow_zero=True)
    steps = _lag_grid(lag_s, lag_grid_s, dt_s, "<pairs>")
    difference = _check_difference(difference, "<pairs>")
    designs = []
    for pair, name in zip(pairs, names, strict=True):
        try:
            t, vl, vf = pair
        except (TypeError, ValueError):
            raise input_error(
                name,
                "the pair",
                f"{type(pair).__name__}",
                "a (time_s, v_leader_mps, v_follower_mps) tuple",
            ) from None
        designs.append(_pair_design(t, vl, vf, dt_s, smooth_s, difference, name))
    reg = _pooled_regression(designs, steps, names)
    lam, k = reg["lambda"], reg["k"]
    rows = []
    for (a, dv), idx, name in zip(designs, reg["idxs"], names, strict=True):
        y = a[idx]
        zeta = y - lam * dv[idx - k]
        sst = float(np.sum((y - y.mean()) ** 2))
        ou = _ou_fit(zeta, dt_s)
        rows.append(
            {
                "pair": name,
                "n_obs": int(idx.size),
                "r2": 1.0 - float(zeta @ zeta) / sst if sst > 0 else np.nan,
                "zeta_alpha_per_s": float(ou["alpha"]),
                "zeta_mu": float(ou["mu"]),
                "zeta_sigma": float(ou["sigma"]),
                "zeta_valid": bool(ou.get("valid", True)),
                "zeta_status": str(ou.get("status", "")),
            }
        )
    per_pair = pd.DataFrame(rows)
    ok = per_pair[per_pair["zeta_valid"]]

    def _median(col: str) -> float:
        return float(np.median(ok[col])) if len(ok) else float("nan")

    return {
        "lambda_per_s": lam,
        "lag_s": k * dt_s,
        "r2": reg["r2"],
        "zeta_alpha_per_s": _median("zeta_alpha_per_s"),
        "zeta_mu": _median("zeta_mu"),
        "zeta_sigma": _median("zeta_sigma"),
        "n_obs": int(sum(idx.size for idx in reg["idxs"])),
        "n_pairs": len(pairs),
        "n_valid_zeta": int(len(ok)),
        "lag_grid_s": steps * dt_s,
        "r2_by_lag": reg["r2_by_lag"],
        "lambda_by_lag": reg["lambda_by_lag"],
        "per_pair": per_pair,
    }


# --------------------------------------------------------------------------------------------
# model
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class SSAParams:
    """Parameters of the reconstructed SSA-type model (section 7; see the module docstring).

    Attributes
    ----------
    lambda_per_s
        Speed-adaptation sensitivity :math:`\\lambda` (> 0), 1/s.
    lag_s
        Delay :math:`\\tau` of the speed difference (>= 0, a multiple of the simulation step).
    zeta_alpha_per_s, zeta_sigma
        Mean-reversion speed (1/s, > 0) and volatility (m/s^2/sqrt(s), >= 0) of the residual
        acceleration :math:`\\zeta` (OU with mean 0).
    vmax_mps
        Free-flow (maximum) speed.
    a_max_mps2, b_max_mps2
        Maximum acceleration and comfortable maximum deceleration (both > 0) bounding the SSA
        acceleration; safety braking may exceed ``b_max_mps2``.
    s_jam_m
        Minimum net gap at standstill (> 0).
    time_gap_s
        Minimum time gap of the safety bound (>= 0): net gap >= ``s_jam_m + v * time_gap_s``.
    l_veh_m
        Leader length (net gap = position difference − ``l_veh_m``), default 5 m as in section 6.
    time_gap_max_s
        Upper bound of the spacing-indifference region (> ``time_gap_s``; ``inf`` = none, the
        default): where the net gap exceeds ``s_jam_m + v * time_gap_max_s`` the follower
        accelerates at least at the free rate ``a_max (1 - v / vmax)`` (eq. 20 form).
    """

    lambda_per_s: float
    lag_s: float
    zeta_alpha_per_s: float
    zeta_sigma: float
    vmax_mps: float
    a_max_mps2: float
    b_max_mps2: float
    s_jam_m: float
    time_gap_s: float
    l_veh_m: float = 5.0
    time_gap_max_s: float = math.inf

    def __post_init__(self) -> None:
        non_negative = {"lag_s", "zeta_sigma", "time_gap_s", "l_veh_m"}
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name == "time_gap_max_s":
                try:
                    val = float(value)
                except (TypeError, ValueError):
                    val = float("nan")
                if not (val > float(self.time_gap_s)):  # inf allowed, NaN rejected
                    raise input_error(
                        "SSAParams",
                        "field 'time_gap_max_s'",
                        repr(value),
                        f"a number > time_gap_s = {self.time_gap_s} (or inf)",
                    )
                object.__setattr__(self, f.name, val)
                continue
            try:
                val = float(value)
            except (TypeError, ValueError):
                raise input_error(
                    "SSAParams", f"field '{f.name}'", repr(value), "a number"
                ) from None
            ok = np.isfinite(val) and (val >= 0 if f.name in non_negative else val > 0)
            if not ok:
                raise input_error(
                    "SSAParams",
                    f"field '{f.name}'",
                    repr(value),
                    "a finite number >= 0" if f.name in non_negative else "a finite number > 0",
                )
            object.__setattr__(self, f.name, val)

    @classmethod
    def from_fit(cls, fit: Mapping[str, Any], **bounds: float) -> SSAParams:
        """Build the parameters from a :func:`fit_speed_adaptation` (``_pairs``) result.

        ``lambda_per_s``, ``lag_s``, ``zeta_alpha_per_s`` and ``zeta_sigma`` come from
        ``fit`` (the fitted :math:`\\mu_\\zeta` is not used: the simulated OU has mean 0);
        ``bounds`` gives the other fields (``vmax_mps``, ``a_max_mps2``, ``b_max_mps2``,
        ``s_jam_m``, ``time_gap_s``, optionally ``l_veh_m``, ``time_gap_max_s``).
        """
        missing = [
            k for k in ("lambda_per_s", "lag_s", "zeta_alpha_per_s", "zeta_sigma") if k not in fit
        ]
        if missing:
            raise input_error(
                "SSAParams.from_fit",
                "argument 'fit'",
                f"no keys {missing}",
                "the output of fit_speed_adaptation(_pairs)",
            )
        return cls(
            lambda_per_s=fit["lambda_per_s"],
            lag_s=fit["lag_s"],
            zeta_alpha_per_s=fit["zeta_alpha_per_s"],
            zeta_sigma=fit["zeta_sigma"],
            **bounds,
        )


def simulate_ssa_pair(
    leader_position_m: Any,
    leader_speed_mps: Any,
    params: SSAParams,
    *,
    dt_s: float = 0.1,
    seed: int,
    x0_m: float,
    v0_mps: float,
) -> dict[str, np.ndarray]:
    """Simulate a follower behind a given leader with the reconstructed SSA-type model.

    :math:`a_n(t) = \\lambda\\,\\Delta v_n(t-\\tau) + \\zeta(t)` (section 7), :math:`\\zeta` an
    exact-discretisation OU(:math:`\\alpha_\\zeta`, 0, :math:`\\sigma_\\zeta`) (eq. 11–12), with
    the spacing, comfort, free-flow, safety and no-reversing bounds of the module docstring
    (steps 1–6).

    Parameters
    ----------
    leader_position_m, leader_speed_mps
        The leader's trajectory, shape ``(T,)``, on the simulation grid (step ``dt_s``).
    params
        Model parameters; ``params.lag_s`` must be a multiple of ``dt_s``.
    dt_s
        Simulation step in s.
    seed
        Seed of ``numpy.random.default_rng``; the same seed gives identical output.
    x0_m, v0_mps
        The follower's initial position and speed (``0 <= v0 <= vmax``, initial net gap
        ``>= s_jam_m``).

    Returns
    -------
    dict
        ``time_s`` (``m * dt_s``), ``position_m``, ``speed_mps``, ``acceleration_mps2`` (the
        acceleration applied over ``[t_m, t_{m+1})``, NaN at the last sample), ``zeta_mps2``
        (the OU residual), ``gap_m`` (net gap to the leader) and ``bound`` (int8, which rule set
        the speed ``v_m``: see :data:`BOUND_CODES`; -1 at ``m = 0``), all of shape ``(T,)``.
    """
    src = "simulate_ssa_pair"
    if not isinstance(params, SSAParams):
        raise input_error(src, "argument 'params'", type(params).__name__, "an SSAParams")
    xl = _as_series(leader_position_m, "leader_position_m", src)
    vl = _as_series(leader_speed_mps, "leader_speed_mps", src)
    if xl.size != vl.size or xl.size < 2:
        raise input_error(
            src,
            "arguments 'leader_position_m', 'leader_speed_mps'",
            f"lengths {xl.size}, {vl.size}",
            "equal lengths >= 2",
        )
    dt = _positive(dt_s, "dt_s", src)
    k = _lag_steps(params.lag_s, dt, "params.lag_s", src)
    x0 = float(x0_m)
    v0 = float(v0_mps)
    if not (np.isfinite(v0) and 0.0 <= v0 <= params.vmax_mps):
        raise input_error(
            src, "argument 'v0_mps'", repr(v0_mps), f"a speed in [0, vmax_mps = {params.vmax_mps}]"
        )
    gap0 = xl[0] - x0 - params.l_veh_m
    if not (np.isfinite(x0) and gap0 >= params.s_jam_m):
        raise input_error(
            src,
            "argument 'x0_m'",
            f"{x0_m!r} (initial net gap {gap0:.3f} m)",
            f"a net gap to the leader >= s_jam_m = {params.s_jam_m} m",
        )

    n = xl.size
    rng = np.random.default_rng(seed)
    z = rng.standard_normal(n)
    alpha, sigma = params.zeta_alpha_per_s, params.zeta_sigma
    phi = np.exp(-alpha * dt)
    sd_step = sigma * np.sqrt((1.0 - phi * phi) / (2.0 * alpha))
    zeta = np.empty(n)
    zeta[0] = sigma / np.sqrt(2.0 * alpha) * z[0]
    for m in range(1, n):
        zeta[m] = zeta[m - 1] * phi + sd_step * z[m]

    lam, amax, bmax = params.lambda_per_s, params.a_max_mps2, params.b_max_mps2
    vmax, lead = params.vmax_mps, params.l_veh_m + params.s_jam_m
    denom = dt + params.time_gap_s
    tmax = params.time_gap_max_s
    has_upper = math.isfinite(tmax)
    x = np.empty(n)
    v = np.empty(n)
    acc = np.full(n, np.nan)
    bound = np.full(n, -1, dtype=np.int8)
    x[0], v[0] = x0, v0
    for m in range(n - 1):
        j = m - k if m >= k else 0
        a_ssa = lam * (vl[j] - v[j]) + zeta[m]
        code = 0
        if has_upper and xl[m] - x[m] - params.l_veh_m > params.s_jam_m + v[m] * tmax:
            a_free = amax * (1.0 - v[m] / vmax)
            if a_free > a_ssa:
                a_ssa, code = a_free, 6
        if a_ssa > amax:
            a_ssa, code = amax, 1
        elif a_ssa < -bmax:
            a_ssa, code = -bmax, 2
        v_new = v[m] + a_ssa * dt
        if v_new > vmax:
            v_new, code = vmax, 3
        v_safe = (xl[m + 1] - lead - x[m]) / denom
        if v_new > v_safe:
            v_new, code = v_safe, 4
        if v_new < 0.0:
            v_new, code = 0.0, 5
        v[m + 1] = v_new
        x[m + 1] = x[m] + v_new * dt
        acc[m] = (v_new - v[m]) / dt
        bound[m + 1] = code
    return {
        "time_s": np.arange(n) * dt,
        "position_m": x,
        "speed_mps": v,
        "acceleration_mps2": acc,
        "zeta_mps2": zeta,
        "gap_m": xl - x - params.l_veh_m,
        "bound": bound,
    }


# --------------------------------------------------------------------------------------------
# wave travel time of the simulated pair (Fig. 14)
# --------------------------------------------------------------------------------------------
def _longest_finite_run(x: np.ndarray) -> tuple[int, int]:
    """[start, stop) of the longest run of consecutive finite values (first one on ties)."""
    finite = np.isfinite(x)
    if not finite.any():
        return 0, 0
    edges = np.diff(np.concatenate([[0], finite.astype(np.int8), [0]]))
    starts, stops = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1)
    i = int(np.argmax(stops - starts))
    return int(starts[i]), int(stops[i])


def ssa_wave_travel_time_analysis(
    sim: Mapping[str, Any],
    leader_position_m: Any,
    time_s: Any,
    w_mps: float | None,
    dt_s: float = 0.1,
    adf_kwargs: Mapping[str, Any] | None = None,
    *,
    newell_kwargs: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """Wave travel time, its rate and their statistics for a simulated SSA pair (Fig. 14).

    Runs the spine's own functions on the simulated pair: :math:`\\tilde\\tau_n(t)` by
    :func:`wavetime.wave.wave_travel_time` (eq. 4–5, Fig. 1), :math:`\\xi_n` by
    :func:`wavetime.wave.wave_travel_time_rate`, the ADF test by
    :func:`wavetime.stats.adf_test` and the Vasicek MLE (eq. 13–16) by
    :func:`wavetime.stats.vasicek_mle`. The statistics are computed on the longest run of
    consecutive finite :math:`\\xi` values (``xi`` is NaN where :math:`\\tilde\\tau` is
    undefined, e.g. at the start of the record).

    Parameters
    ----------
    sim
        Output of :func:`simulate_ssa_pair` (uses ``position_m``).
    leader_position_m
        The leader's positions on the same grid.
    time_s
        The common time grid.
    w_mps
        Newell's wave speed for :math:`\\tilde\\tau`. If None, it is calibrated on the
        simulated pair with :func:`wavetime.newell.calibrate_newell` called with
        ``newell_kwargs`` (its keyword arguments: ``tau_bounds_s``, ``w_bounds_mps``,
        ``vmax_mps``, ``ga``, ``seed``, ``n_starts``).
    dt_s
        Sampling step for :math:`\\xi` and the Vasicek MLE.
    adf_kwargs
        Keyword arguments of :func:`wavetime.stats.adf_test` (``regression``, ``maxlag``,
        ``autolag``, ``alpha_level``).
    newell_kwargs
        Keyword arguments of :func:`wavetime.newell.calibrate_newell` (only if ``w_mps`` is None).

    Returns
    -------
    dict
        ``w_mps``, ``newell`` (the calibration dict, or None), ``tau_tilde_s`` and ``xi``
        (shape ``(T,)``), ``xi_start``/``xi_stop`` (the analysed slice), ``n_obs``, ``adf`` and
        ``vasicek`` (the full dicts), and the summary ``adf_stat``, ``p_value``,
        ``mean_reverting``, ``alpha_per_s``, ``mu``, ``sigma``, ``vasicek_valid``.
    """
    src = "ssa_wave_travel_time_analysis"
    t = _as_series(time_s, "time_s", src)
    xl = _as_series(leader_position_m, "leader_position_m", src)
    if "position_m" not in sim:
        raise input_error(
            src,
            "argument 'sim'",
            f"keys {sorted(sim)}",
            "the output of simulate_ssa_pair (with 'position_m')",
        )
    xf = _as_series(sim["position_m"], "sim['position_m']", src)
    if not (t.size == xl.size == xf.size):
        raise input_error(
            src,
            "arguments 'time_s', 'leader_position_m', sim['position_m']",
            f"lengths {t.size}, {xl.size}, {xf.size}",
            "equal lengths",
        )
    dt = _positive(dt_s, "dt_s", src)
    newell = None
    if w_mps is None:
        from .newell import calibrate_newell

        newell = dict(calibrate_newell(t, xl, xf, **dict(newell_kwargs or {})))
        w = float(newell["w_mps"])
    else:
        w = _positive(w_mps, "w_mps", src)
    tau_tilde = np.asarray(wave_travel_time(t, xl, xf, w), dtype=float)
    xi = np.asarray(wave_travel_time_rate(tau_tilde, dt), dtype=float)
    start, stop = _longest_finite_run(xi)
    seg = xi[start:stop]
    if seg.size < _MIN_OBS:
        raise input_error(
            src,
            "the simulated pair",
            f"{seg.size} consecutive finite xi values",
            f"at least {_MIN_OBS} (is w_mps = {w} sensible for this pair?)",
        )
    adf = dict(adf_test(seg, **dict(adf_kwargs or {})))
    ou = dict(vasicek_mle(seg, dt))
    return {
        "w_mps": w,
        "newell": newell,
        "tau_tilde_s": tau_tilde,
        "xi": xi,
        "xi_start": start,
        "xi_stop": stop,
        "n_obs": int(seg.size),
        "adf": adf,
        "vasicek": ou,
        "adf_stat": float(adf["adf_stat"]),
        "p_value": float(adf["p_value"]),
        "mean_reverting": bool(adf["mean_reverting"]),
        "alpha_per_s": float(ou["alpha"]),
        "mu": float(ou["mu"]),
        "sigma": float(ou["sigma"]),
        "vasicek_valid": bool(ou.get("valid", True)),
    }
