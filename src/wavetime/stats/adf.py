"""Augmented Dickey-Fuller test of a ξ series (section 3.2); see :mod:`wavetime.stats`."""

from __future__ import annotations

from typing import Any, Literal

import numpy as np

from ._shared import _series


def adf_test(
    xi: np.ndarray,
    *,
    regression: Literal["n", "c", "ct", "ctt"] = "c",
    maxlag: int | None = None,
    autolag: str | None = "AIC",
    alpha_level: float = 0.05,
    min_obs: int = 50,
) -> dict[str, Any]:
    """Augmented Dickey-Fuller test of a ξₙ series (section 3.2).

    Parameters
    ----------
    xi
        The ξ series (leading/trailing NaN are stripped).
    regression
        Deterministic terms, ``"c"``, ``"ct"``, ``"ctt"`` or ``"n"`` (statsmodels names; the
        same string is passed to arch as ``trend``).
    maxlag
        Maximum (``autolag`` set) or exact (``autolag=None``) number of lagged differences;
        ``None``: statsmodels' default ``12·(n/100)^{1/4}``.
    autolag
        ``"AIC"``, ``"BIC"``, ``"t-stat"`` or ``None`` (statsmodels).
    alpha_level
        Significance level: ``mean_reverting = p_value < alpha_level``.
    min_obs
        Series shorter than this are not tested (status ``"too short: n < min_obs"``).

    Returns
    -------
    dict
        ``n_obs, adf_stat, p_value, used_lag, adf_stat_arch, p_value_arch, crit_5pct,
        mean_reverting, status``. ``status`` is ``"ok"``, ``"constant series"``,
        ``"too short: n < …"``, ``"non-finite: …"`` or ``"adf failed: …"``; when not ``"ok"``
        the numbers are NaN, ``used_lag`` is -1 and ``mean_reverting`` is False.
    """
    from arch.unitroot import ADF
    from statsmodels.tsa.stattools import adfuller

    x, status = _series(xi, min_obs)
    out: dict[str, Any] = {
        "n_obs": int(x.size),
        "adf_stat": np.nan,
        "p_value": np.nan,
        "used_lag": -1,
        "adf_stat_arch": np.nan,
        "p_value_arch": np.nan,
        "crit_5pct": np.nan,
        "mean_reverting": False,
        "status": status,
    }
    if status != "ok":
        return out
    try:
        res = adfuller(x, maxlag=maxlag, regression=regression, autolag=autolag, result_object=True)
        lag = int(res.lags)
        arch_res = ADF(x, lags=lag, trend=regression)
        stat_arch, p_arch = float(arch_res.stat), float(arch_res.pvalue)
    except (ValueError, np.linalg.LinAlgError) as exc:
        out["status"] = f"adf failed: {exc}"
        return out
    out.update(
        adf_stat=float(res.statistic),
        p_value=float(res.pvalue),
        used_lag=lag,
        adf_stat_arch=stat_arch,
        p_value_arch=p_arch,
        crit_5pct=float(res.critical_values["5%"]),
        mean_reverting=bool(res.pvalue < alpha_level),
    )
    return out


# --------------------------------------------------------------------------- Vasicek
