"""Adequacy of the Vasicek model of ξ (eq. 7, 11-16): residual whiteness and stationarity.

* :func:`ljung_box_vasicek` — Ljung–Box on the one-step residuals of the fitted eq. 11
  (statsmodels ``acorr_ljungbox``, ``model_df = 1`` for the fitted AR coefficient).
* :func:`stationarity_agreement` — ADF (:func:`wavetime.stats.adf_test`, H0 unit root),
  Phillips–Perron (arch ``PhillipsPerron``, H0 unit root) and KPSS (statsmodels ``kpss``,
  H0 stationarity; its p-value is interpolated in [0.01, 0.1] and clipped outside) and
  their agreement: ``"stationary"`` when ADF and PP reject and KPSS does not,
  ``"unit root"`` when neither ADF nor PP rejects and KPSS does, ``"conflict"`` otherwise.
"""

from __future__ import annotations

import warnings
from typing import Any, Literal

import numpy as np

from ..results import LjungBoxTest, StationarityAgreement
from ._shared import _series
from .adf import adf_test
from .vasicek import vasicek_mle

__all__ = ["ljung_box_vasicek", "stationarity_agreement"]


def ljung_box_vasicek(
    xi: np.ndarray, dt_s: float, *, lags: int = 10, level: float = 0.05
) -> LjungBoxTest:
    """Ljung–Box test of the eq. 11 residuals ξ(m) − a − b ξ(m−1) of the eq. 14-16 fit.

    Returns
    -------
    LjungBoxTest
        ``statistic, p_value, lags, passes`` (p >= ``level``: residuals white), ``status``
        (that of the Vasicek fit; NaN and ``passes=False`` when it is not valid).
    """
    from statsmodels.stats.diagnostic import acorr_ljungbox  # lazy: statsmodels (~1 s)

    fit = vasicek_mle(xi, dt_s)
    out: dict[str, Any] = {
        "statistic": np.nan,
        "p_value": np.nan,
        "lags": int(lags),
        "passes": False,
        "status": fit.status,
    }
    if not fit.valid:
        return LjungBoxTest(**out)
    x, _ = _series(xi, 3)
    b = float(np.exp(-fit.alpha * dt_s))
    res = x[1:] - fit.mu * (1.0 - b) - b * x[:-1]
    lb = acorr_ljungbox(res, lags=[int(lags)], model_df=1)
    stat, p = float(lb["lb_stat"].iloc[0]), float(lb["lb_pvalue"].iloc[0])
    out.update(statistic=stat, p_value=p, passes=bool(p >= level))
    return LjungBoxTest(**out)


def stationarity_agreement(
    xi: np.ndarray, *, regression: Literal["n", "c", "ct"] = "c", level: float = 0.05
) -> StationarityAgreement:
    """ADF, Phillips–Perron and KPSS on one series and whether they agree (module doc).

    Returns
    -------
    StationarityAgreement
        ``adf_p, pp_p, kpss_p, adf_rejects, pp_rejects, kpss_rejects, verdict, status``.
    """
    # lazy: arch (~1.6 s, it loads numba) and statsmodels (~1 s), adequacy jobs only
    from arch.unitroot import PhillipsPerron
    from statsmodels.tsa.stattools import kpss

    x, status = _series(xi, 50)
    out: dict[str, Any] = {
        "adf_p": np.nan,
        "pp_p": np.nan,
        "kpss_p": np.nan,
        "adf_rejects": False,
        "pp_rejects": False,
        "kpss_rejects": False,
        "verdict": "not tested",
        "status": status,
    }
    if status != "ok":
        return StationarityAgreement(**out)
    # statsmodels' p-value is all that is used here: arch's re-run is skipped
    adf = adf_test(x, regression=regression, alpha_level=level, with_arch=False)
    try:
        pp = PhillipsPerron(x, trend=regression)
        pp_p = float(pp.pvalue)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # InterpolationWarning at the table's ends
            kpss_p = float(kpss(x, regression="c" if regression != "ct" else "ct", nlags="auto")[1])
    except (ValueError, np.linalg.LinAlgError) as exc:
        out["status"] = f"test failed: {exc}"
        return StationarityAgreement(**out)
    a_rej = bool(adf.p_value < level)
    p_rej = bool(pp_p < level)
    k_rej = bool(kpss_p < level)
    if a_rej and p_rej and not k_rej:
        verdict = "stationary"
    elif not a_rej and not p_rej and k_rej:
        verdict = "unit root"
    else:
        verdict = "conflict"
    out.update(
        adf_p=float(adf.p_value),
        pp_p=pp_p,
        kpss_p=kpss_p,
        adf_rejects=a_rej,
        pp_rejects=p_rej,
        kpss_rejects=k_rej,
        verdict=verdict,
    )
    return StationarityAgreement(**out)
