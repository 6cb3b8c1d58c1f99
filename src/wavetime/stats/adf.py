"""Augmented Dickey-Fuller test of a ξ series (section 3.2); see :mod:`wavetime.stats`."""

from __future__ import annotations

from typing import Any, Literal

import numpy as np

from ..results import ADFTest
from ._shared import _series


def adf_test(
    xi: np.ndarray,
    *,
    regression: Literal["n", "c", "ct", "ctt"] = "c",
    maxlag: int | None = None,
    autolag: str | None = "AIC",
    alpha_level: float = 0.05,
    min_obs: int = 50,
    with_arch: bool = True,
) -> ADFTest:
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
    with_arch
        Also give arch's p-value at the chosen lag (``adf_stat_for_p_arch``, ``p_value_arch``);
        ``False`` leaves them NaN (a caller that needs only statsmodels' p-value). arch's
        ``ADF(x, lags=used_lag, trend=regression)`` fits the same Dickey-Fuller regression
        on the same sample as statsmodels, so its statistic is statsmodels' (equal to
        1e-14 on the NGSIM and Hefei series); what differs is the p-value function. So
        ``adf_stat_for_p_arch`` is that statistic and ``p_value_arch`` is arch's
        ``mackinnonp(stat, regression, num_unit_roots=1)``, exactly what ``ADF.pvalue``
        returns, without arch's second regression: that re-run cost 3-5 ms per series, three
        quarters of the test (measured on the NGSIM pieces before the change;
        ``tests/test_stats.py`` checks both columns against arch's full ``ADF`` on 40 series
        and 3 trends).

    Returns
    -------
    ADFTest
        ``n_obs, adf_stat, p_value, used_lag, adf_stat_for_p_arch, p_value_arch, crit_5pct,
        mean_reverting, status``. ``status`` is ``"ok"``, ``"constant series"``,
        ``"too short: n < …"``, ``"non-finite: …"`` or ``"adf failed: …"``; when not ``"ok"``
        the numbers are NaN, ``used_lag`` is -1 and ``mean_reverting`` is False.
    """
    # lazy: arch (~1.7 s, it loads numba) and statsmodels (~1 s), ADF jobs only
    from arch.unitroot.unitroot import mackinnonp
    from statsmodels.tsa.stattools import adfuller

    x, status = _series(xi, min_obs)
    out: dict[str, Any] = {
        "n_obs": int(x.size),
        "adf_stat": np.nan,
        "p_value": np.nan,
        "used_lag": -1,
        "adf_stat_for_p_arch": np.nan,
        "p_value_arch": np.nan,
        "crit_5pct": np.nan,
        "mean_reverting": False,
        "status": status,
    }
    if status != "ok":
        return ADFTest(**out)
    try:
        fast = _ic_lag(x, maxlag, regression, autolag)
        if fast is None:
            res = adfuller(
                x, maxlag=maxlag, regression=regression, autolag=autolag, result_object=True
            )
        else:  # the same final regression as statsmodels' own search would run
            res = adfuller(x, maxlag=fast, regression=regression, autolag=None, result_object=True)
        lag = int(res.lags)
        stat_arch, p_arch = np.nan, np.nan
        if with_arch:
            stat_arch = float(res.statistic)
            p_arch = float(mackinnonp(stat_arch, regression=regression, num_unit_roots=1))
    except (ValueError, np.linalg.LinAlgError) as exc:
        out["status"] = f"adf failed: {exc}"
        return ADFTest(**out)
    out.update(
        adf_stat=float(res.statistic),
        p_value=float(res.pvalue),
        used_lag=lag,
        adf_stat_for_p_arch=stat_arch,
        p_value_arch=p_arch,
        crit_5pct=float(res.critical_values["5%"]),
        mean_reverting=bool(res.pvalue < alpha_level),
    )
    return ADFTest(**out)


def _ic_lag(x: np.ndarray, maxlag: int | None, regression: str, autolag: str | None) -> int | None:
    """The lag statsmodels' ``adfuller`` would choose by AIC/BIC, from one QR decomposition.

    ``adfuller`` with ``autolag`` fits one OLS (pseudo-inverse) for every lag 0..maxlag on
    the same sample (``_autolag``). The models are nested (columns: trend, level, lagged
    differences), so every residual sum of squares follows from one QR of the largest
    design: ``ssr_k = ||y - Q Q'y||^2 + sum_{i >= k} (Q'y)_i^2``; the criterion is
    statsmodels' ``-2 llf + c * rank`` (``c = 2`` AIC, ``log nobs`` BIC). The chosen lag
    is then refitted by ``adfuller(..., autolag=None)``, which builds the same final
    regression as the search would, so ``adf_stat``, ``p_value`` and ``used_lag`` are
    statsmodels' own. ``None`` (let statsmodels search) when ``autolag`` is neither AIC
    nor BIC, the design is near rank-deficient, or the best two criteria are within
    ``1e-7`` (relative), where rounding could flip the choice.
    """
    from statsmodels.tsa.tsatools import add_trend, lagmat  # lazy: statsmodels (~0.5 s)

    if autolag is None or autolag.lower() not in ("aic", "bic"):
        return None
    nobs = x.shape[0]
    ntrend = len(regression) if regression != "n" else 0
    if maxlag is None:
        maxlag = int(np.ceil(12.0 * np.power(nobs / 100.0, 1 / 4.0)))
        maxlag = min(nobs // 2 - ntrend - 1, maxlag)
        if maxlag < 0:
            return None
    elif maxlag > nobs // 2 - ntrend - 1:
        return None  # statsmodels raises its own error
    xdiff = np.diff(x)
    xdall = lagmat(xdiff[:, None], maxlag, trim="both", original="in")
    n = xdall.shape[0]
    xdall[:, 0] = x[-n - 1 : -1]
    y = xdiff[-n:]
    full = add_trend(xdall, regression, prepend=True) if regression != "n" else xdall
    q, r = np.linalg.qr(full)
    d = np.abs(np.diag(r))
    if d.size == 0 or d.min() <= 1e-10 * d.max():
        return None
    qty = q.T @ y
    tail = np.concatenate([np.cumsum((qty**2)[::-1])[::-1], [0.0]])
    resid = float(np.sum((y - q @ qty) ** 2))
    startlag = full.shape[1] - xdall.shape[1] + 1
    ks = np.arange(startlag, startlag + maxlag + 1)
    ssr = resid + tail[ks]
    if np.any(ssr <= 0):
        return None
    llf = -0.5 * n * (np.log(2 * np.pi) + np.log(ssr / n) + 1.0)
    pen = 2.0 if autolag.lower() == "aic" else np.log(n)
    ic = -2.0 * llf + pen * ks
    order = np.argsort(ic, kind="stable")
    if order.size > 1 and abs(ic[order[1]] - ic[order[0]]) <= 1e-7 * max(1.0, abs(ic[order[0]])):
        return None
    return int(ks[order[0]] - startlag)


# --------------------------------------------------------------------------- Vasicek
