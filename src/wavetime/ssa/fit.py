"""The speed-adaptation regression of section 7 and the OU fit of its residual.

See :mod:`wavetime.ssa` for the reconstructed choices (smoothing, lag selection, pooling).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
import pandas as pd

from ..checks import check_pair
from ..errors import input_error
from ..results import SpeedAdaptationFit, SpeedAdaptationPoolFit
from ..stats import VasicekFit, vasicek_mle
from ._shared import _MIN_OBS, _TOL, _lag_steps, _positive

_DEFAULT_LAG_GRID_S = np.arange(0.0, 3.01, 0.1)


def _speed_pair(
    time_s: Any, v_leader_mps: Any, v_follower_mps: Any, dt_s: float, source: str
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The pair's speeds on the grid of step ``dt_s`` (:func:`wavetime.checks.check_pair`)."""
    t = np.asarray(time_s, dtype=float)
    # tolerance: relative to max(1 s, dt), plus the rounding of large absolute times
    atol = 1e-9 * float(np.abs(t).max()) if t.ndim == 1 and t.size else 0.0
    t, vl, vf, _ = check_pair(
        time_s,
        v_leader_mps,
        v_follower_mps,
        names=("time_s", "v_leader_mps", "v_follower_mps"),
        source=source,
        dt_s=dt_s,
        rtol=_TOL * max(1.0, dt_s) / dt_s,
        atol=atol,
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


def _ou_fit(zeta: np.ndarray, dt_s: float) -> VasicekFit:
    return vasicek_mle(zeta, dt_s)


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
    _, vl, vf = _speed_pair(time_s, v_leader_mps, v_follower_mps, dt_s, source)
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
) -> SpeedAdaptationFit:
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
    SpeedAdaptationFit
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
    return SpeedAdaptationFit(
        lambda_per_s=reg["lambda"],
        lag_s=reg["k"] * dt_s,
        r2=reg["r2"],
        zeta_alpha_per_s=float(ou.alpha),
        zeta_mu=float(ou.mu),
        zeta_sigma=float(ou.sigma),
        n_obs=int(idx.size),
        zeta_valid=bool(ou.valid),
        zeta_status=str(ou.status),
        lag_grid_s=steps * dt_s,
        r2_by_lag=reg["r2_by_lag"],
        lambda_by_lag=reg["lambda_by_lag"],
    )


def fit_speed_adaptation_pairs(
    pairs: Iterable[tuple[Any, Any, Any]],
    *,
    lag_s: float | None = None,
    lag_grid_s: Sequence[float] | np.ndarray = _DEFAULT_LAG_GRID_S,
    dt_s: float = 0.1,
    smooth_s: float = 0.5,
    difference: str = "central",
    names: Sequence[str] | None = None,
) -> SpeedAdaptationPoolFit:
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
    SpeedAdaptationPoolFit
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
                "zeta_alpha_per_s": float(ou.alpha),
                "zeta_mu": float(ou.mu),
                "zeta_sigma": float(ou.sigma),
                "zeta_valid": bool(ou.valid),
                "zeta_status": str(ou.status),
            }
        )
    per_pair = pd.DataFrame(rows)
    ok = per_pair[per_pair["zeta_valid"]]

    def _median(col: str) -> float:
        return float(np.median(ok[col])) if len(ok) else float("nan")

    return SpeedAdaptationPoolFit(
        lambda_per_s=lam,
        lag_s=k * dt_s,
        r2=reg["r2"],
        zeta_alpha_per_s=_median("zeta_alpha_per_s"),
        zeta_mu=_median("zeta_mu"),
        zeta_sigma=_median("zeta_sigma"),
        n_obs=int(sum(idx.size for idx in reg["idxs"])),
        n_pairs=len(pairs),
        n_valid_zeta=int(len(ok)),
        lag_grid_s=steps * dt_s,
        r2_by_lag=reg["r2_by_lag"],
        lambda_by_lag=reg["lambda_by_lag"],
        per_pair=per_pair,
    )
