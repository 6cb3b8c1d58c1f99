"""The processing-robust OU fit, the Δt diagnostic and the adequacy tests, applied to whole runs.

What α measures (docs/ALPHA.md): the paper's Vasicek (eq. 14-16) on ξ = Δτ̃/Δt at Δt = 0.1 s is
dominated by the short-lag content that smoothing, GPS noise and the τ̃ extraction put into the
data. Per series (``run, follower, segment``) of one run this module computes

* the robust fit :func:`wavetime.stats.integrated_ou_mle` (τ̃ as the integral of an OU ξ observed
  with measurement error, exact likelihood at ``step_s``), with 95 % intervals, and the same fit
  with τ̃ re-extracted at the ends of the pair's 95 % w interval (``newell.parquet``
  ``w_low_mps, w_high_mps``; τ̃ depends on w only) — how far the estimate moves over what eq. 6
  leaves undetermined;
* the Δt diagnostic :func:`wavetime.stats.vasicek_by_interval` (eq. 14-16 at each Δt);
* the adequacy of the Vasicek model: Ljung–Box on its residuals
  (:func:`wavetime.stats.ljung_box_vasicek`) and ADF / Phillips–Perron / KPSS agreement
  (:func:`wavetime.stats.stationarity_agreement`).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, Literal

import numpy as np
import pandas as pd

from ..errors import input_error
from ..results import (
    ADEQUACY_TABLE,
    LJUNG_BOX_RENAME,
    ROBUST_TABLE,
    IntegratedOUFit,
    columns,
    row,
)
from ..stats import ljung_box_vasicek, median_interval, stationarity_agreement, summary_table
from ..stats.by_interval import by_interval_rows
from ._shared import _series_of
from .analysis import pairs_of, paper_table

#: ou_robust.parquet's columns (:data:`wavetime.results.ROBUST_TABLE`)
ROBUST_COLUMNS = columns(ROBUST_TABLE)
INTERVAL_COLUMNS = [
    "run",
    "follower",
    "segment",
    "dt_s",
    "alpha",
    "mu",
    "sigma",
    "n_obs",
    "valid",
    "status",
]
#: adequacy.parquet's columns (:data:`wavetime.results.ADEQUACY_TABLE`)
ADEQUACY_COLUMNS = columns(ADEQUACY_TABLE)


def _empty(columns: Sequence[str]) -> pd.DataFrame:
    return pd.DataFrame({c: pd.Series([], dtype=object) for c in columns})


def _tau_series(wtt: pd.DataFrame) -> dict[tuple[int, int], np.ndarray]:
    return _series_of(wtt, "tau_tilde_s")


def robust_run(
    wtt: pd.DataFrame,
    canon: pd.DataFrame,
    newell: pd.DataFrame,
    *,
    run: str,
    dt_s: float,
    step_s: float,
    min_obs: int,
    smoothing_s: float | str = "auto",
) -> pd.DataFrame:
    """The robust OU fit of every τ̃ series of one run, and its spread over the w interval.

    Parameters
    ----------
    wtt
        ``wave_travel_time/{run}.parquet`` (``time_s, follower, segment, tau_tilde_s, xi``).
    canon, newell
        The run's canonical table and calibration (with ``w_low_mps, w_high_mps``), for τ̃
        at the ends of each pair's w interval: the same rows of τ̃ at the other w
        (:func:`_tau_at_w_ends`), not cut into segments again, so the segment settings
        ``wtt`` was extracted with are not needed here.
    run, dt_s
        Run name and data step.
    step_s, min_obs, smoothing_s
        Passed to :func:`wavetime.stats.integrated_ou_mle` (``smoothing_s``: a known
        moving-average span of the positions, 0, or ``"auto"``). With ``"auto"`` the fits at
        the ends of the w interval use the span adopted at the pair's own w: only w moves.

    Returns
    -------
    pandas.DataFrame
        :data:`ROBUST_COLUMNS`, one row per series.
    """
    from ..stats import integrated_ou_mle  # lazy: numba kernels (~0.15 s)

    def fit(tau: np.ndarray, smoothing: float | str = smoothing_s) -> IntegratedOUFit:
        return integrated_ou_mle(tau, dt_s, step_s=step_s, min_obs=min_obs, smoothing_s=smoothing)

    w_of = {
        c: dict(zip(newell["follower"].astype(int), newell[c].astype(float), strict=True))
        for c in ("w_mps", "w_low_mps", "w_high_mps")
    }
    at_w = _tau_at_w_ends(wtt, canon, w_of)
    rows = []
    for (follower, segment), tau in _tau_series(wtt).items():
        res = fit(tau)
        # the ends of the w interval move w only: the processing model (the moving-average
        # span "auto" adopted for the pair's own w) is held, not searched again
        held = float(res.smoothing_s) if smoothing_s == "auto" and res.valid else smoothing_s
        lo = fit(at_w["w_low_mps"][(follower, segment)], held)
        hi = fit(at_w["w_high_mps"][(follower, segment)], held)
        rows.append(
            {
                "run": run,
                "follower": follower,
                "segment": segment,
                **row(res),
                "w_mps": float(w_of["w_mps"][follower]),
                "w_low_mps": float(w_of["w_low_mps"][follower]),
                "w_high_mps": float(w_of["w_high_mps"][follower]),
                "alpha_at_w_low": lo.alpha,
                "alpha_at_w_high": hi.alpha,
                "sigma_at_w_low": lo.sigma,
                "sigma_at_w_high": hi.sigma,
                "smoothing_s": float(res.smoothing_s),
            }
        )
    if not rows:
        return _empty(ROBUST_COLUMNS)
    return pd.DataFrame(rows, columns=ROBUST_COLUMNS)


def _tau_at_w_ends(
    wtt: pd.DataFrame, canon: pd.DataFrame, w_of: Mapping[str, Mapping[int, float]]
) -> dict[str, dict[tuple[int, int], np.ndarray]]:
    """τ̃ of every series of ``wtt`` at each pair's ``w_low_mps`` and ``w_high_mps`` (eq. 4-5).

    What :func:`_tau_series` of :func:`wavetime.pipeline.wave_travel_time_run` at those w
    gives, in one pass over the pairs: τ̃ is computed over the pair's whole record and a
    series (segment) is a set of its rows, which depends on the leader's speed, not on w
    (:func:`wavetime.wave.wave_travel_time_table`); so each series is τ̃ at the new w on the
    rows (times) it has in ``wtt``. Two extractions as whole tables cost 7 ms per NGSIM pair
    (loaded machine), mostly pandas; this costs about 2 (the tests check equality).
    """
    from ..wave import wave_travel_time  # lazy: wave (numba, ~0.14 s)

    times = _series_of(wtt, "time_s")
    by_follower: dict[int, list[tuple[int, np.ndarray]]] = {}
    for (follower, segment), t_series in times.items():
        by_follower.setdefault(follower, []).append((segment, t_series))
    out: dict[str, dict[tuple[int, int], np.ndarray]] = {"w_low_mps": {}, "w_high_mps": {}}
    run = canon["run"].iloc[0] if len(canon) else ""
    for follower, lead, foll in pairs_of(canon):
        if follower not in by_follower:
            continue
        t = lead["time_s"].to_numpy()
        xl, xf = lead["position_m"].to_numpy(), foll["position_m"].to_numpy()
        rows = []
        for segment, t_series in by_follower[follower]:
            pos = np.searchsorted(t, t_series)
            if not (pos.size and pos.max() < t.size and np.array_equal(t[pos], t_series)):
                raise input_error(
                    f"run {run} follower {follower}",
                    f"wave_travel_time rows of segment {segment}",
                    "times not in the canonical table",
                    "the table wave_travel_time_run made from this run",
                )
            rows.append((segment, pos))
        for end, res in out.items():
            tau = wave_travel_time(
                t, xl, xf, w_of[end][follower], source=f"run {run} follower {follower}"
            )
            for segment, pos in rows:
                res[(follower, segment)] = tau[pos]
    return out


def by_interval_run(
    wtt: pd.DataFrame, *, run: str, dt_s: float, intervals_s: Sequence[float]
) -> pd.DataFrame:
    """The Δt diagnostic of every τ̃ series of one run (eq. 14-16 at each Δt).

    Returns
    -------
    pandas.DataFrame
        :data:`INTERVAL_COLUMNS`, one row per series and Δt.
    """
    rows = [
        {"run": run, "follower": follower, "segment": segment, **r}
        for (follower, segment), tau in _tau_series(wtt).items()
        for r in by_interval_rows(tau, dt_s, intervals_s)
    ]
    if not rows:
        return _empty(INTERVAL_COLUMNS)
    return pd.DataFrame(rows, columns=INTERVAL_COLUMNS)


#: Phillips-Perron and KPSS know no quadratic trend: the ADF config's "ctt" uses "ct" there.
_PP_TREND: dict[str, Literal["n", "c", "ct"]] = {"n": "n", "c": "c", "ct": "ct", "ctt": "ct"}


def adequacy_run(
    wtt: pd.DataFrame, *, run: str, dt_s: float, lags: int, regression: str = "c"
) -> pd.DataFrame:
    """Ljung–Box on the Vasicek residuals and ADF/PP/KPSS agreement of every ξ series.

    Returns
    -------
    pandas.DataFrame
        :data:`ADEQUACY_COLUMNS`, one row per series.
    """
    rows = []
    for (follower, segment), xi in _series_of(wtt, "xi").items():
        lb = ljung_box_vasicek(xi, dt_s, lags=lags)
        st = stationarity_agreement(xi, regression=_PP_TREND.get(regression, "c"))
        rows.append(
            {
                "run": run,
                "follower": int(follower),
                "segment": int(segment),
                **row(lb, LJUNG_BOX_RENAME),
                **row(st),
            }
        )
    if not rows:
        return _empty(ADEQUACY_COLUMNS)
    return pd.DataFrame(rows, columns=ADEQUACY_COLUMNS)


PAPER_ESTIMATOR = "paper: eq. 14-16 on xi at dt = 0.1 s"
ROBUST_ESTIMATOR = "robust: integrated OU + measurement error"


def _with_median_intervals(
    table: pd.DataFrame, fits: pd.DataFrame, *, n_boot: int, seed: int
) -> pd.DataFrame:
    lows, highs = [], []
    for k, p in enumerate(table["parameter"]):
        ci = median_interval(fits[p].to_numpy(dtype=float), n_boot, seed + k)
        lows.append(ci.low)
        highs.append(ci.high)
    return table.assign(median_low=lows, median_high=highs)


def both_estimators_table(
    vasicek: pd.DataFrame,
    adf: pd.DataFrame,
    robust: pd.DataFrame,
    adequacy: pd.DataFrame,
    newell: pd.DataFrame,
    *,
    n_boot: int,
    seed: int,
) -> tuple[pd.DataFrame, dict[str, Any]]:
    """Table 1/2 with both estimators: the paper's (its values unchanged) and the robust one.

    Parameters
    ----------
    vasicek, adf
        The gathered per-series results of the paper's method (``vasicek.parquet``,
        ``adf.parquet``) of the table's datasets.
    robust, adequacy
        ``ou_robust.parquet`` and ``adequacy.parquet`` of the same datasets.
    newell
        ``newell.parquet`` of the same datasets (for the w-at-bound count).
    n_boot, seed
        Percentile bootstrap of each median, resampling series
        (:func:`wavetime.stats.median_interval`).

    Returns
    -------
    table
        Rows ``estimator`` × ``parameter`` (α, μ, σ): ``sample_size, median, mean, std,
        mean_abs_t`` (NaN for the robust fit, whose intervals are in ``ou_robust.parquet``),
        and ``median_low, median_high`` (95 % bootstrap interval of the median).
    extra
        :func:`wavetime.pipeline.paper_table`'s counts, plus ``robust`` (valid fits, share of
        series whose 95 % interval excludes the paper estimate, median α at the ends of the w
        intervals), ``adequacy`` (Ljung–Box pass share, ADF/PP/KPSS agreement shares) and
        ``w_at_bound`` (pairs whose w sits on a calibration bound).
    """
    paper, extra = paper_table(vasicek, adf)
    paper = _with_median_intervals(
        paper, vasicek[vasicek["valid"].astype(bool)], n_boot=n_boot, seed=seed
    )
    rob = _with_median_intervals(
        summary_table(robust, t_statistics=False),
        robust[robust["valid"].astype(bool)],
        n_boot=n_boot,
        seed=seed + 100,
    )
    table = pd.concat(
        [paper.assign(estimator=PAPER_ESTIMATOR), rob.assign(estimator=ROBUST_ESTIMATOR)],
        ignore_index=True,
    )
    table = table.loc[:, ["estimator", *[c for c in table.columns if c != "estimator"]]]
    ok = robust[robust["valid"].astype(bool)]
    step = float(ok["dt_s"].iloc[0]) if len(ok) else float("nan")
    extra["robust"] = {
        "n_series": int(len(robust)),
        "n_valid": int(len(ok)),
        "step_s": step,
        "alpha_median_at_w_low": float(np.nanmedian(ok["alpha_at_w_low"])) if len(ok) else None,
        "alpha_median_at_w_high": float(np.nanmedian(ok["alpha_at_w_high"])) if len(ok) else None,
        "status_counts": {str(k): int(v) for k, v in robust["status"].value_counts().items()},
    }
    n_ad = int(len(adequacy))
    verdicts = adequacy["verdict"].value_counts() if n_ad else pd.Series(dtype=int)
    extra["adequacy"] = {
        "n_series": n_ad,
        "ljung_box_pass": int(adequacy["ljung_box_passes"].astype(bool).sum()) if n_ad else 0,
        "verdicts": {str(k): int(v) for k, v in verdicts.items()},
    }
    extra["w_at_bound"] = {
        "n_pairs": int(len(newell)),
        "n_at_bound": int(newell["w_at_bound"].astype(bool).sum()) if "w_at_bound" in newell else 0,
    }
    return table, extra


def robust_notes(extra: Mapping[str, Any]) -> str:
    """The lines under the table about the robust fit, model adequacy and w (see
    :func:`both_estimators_table`)."""
    r, a, w = extra["robust"], extra["adequacy"], extra["w_at_bound"]
    parts = [
        f"Robust fit (dt = {r['step_s']:g} s): {r['n_valid']} of {r['n_series']} series valid."
    ]
    if r["alpha_median_at_w_low"] is not None:
        parts.append(
            f"Over the 95 % w intervals its alpha median moves "
            f"{r['alpha_median_at_w_low']:.3g} - {r['alpha_median_at_w_high']:.3g} 1/s."
        )
    if a["n_series"]:
        v = a["verdicts"]
        parts.append(
            f"Adequacy: Ljung-Box passes {a['ljung_box_pass']} of {a['n_series']}; "
            f"ADF/PP/KPSS agree stationary {v.get('stationary', 0)}, unit root "
            f"{v.get('unit root', 0)}, conflict {v.get('conflict', 0)}."
        )
    if w["n_at_bound"]:
        parts.append(
            f"WARNING: w on a calibration bound for {w['n_at_bound']} of {w['n_pairs']} pairs "
            "(newell.parquet:w_at_bound; eq. 6 does not identify w there)."
        )
    return " ".join(parts)


def interval_summary(
    by_interval: Mapping[str, pd.DataFrame], robust: Mapping[str, pd.DataFrame]
) -> pd.DataFrame:
    """The data behind ``figures/ou_by_interval.png``: per dataset and Δt, the median and
    interquartile range over series of the paper's α and σ, and the robust fit's medians.

    Parameters
    ----------
    by_interval, robust
        ``{dataset: ou_by_interval.parquet}`` and ``{dataset: ou_robust.parquet}``.

    Returns
    -------
    pandas.DataFrame
        ``dataset, estimator, dt_s, parameter, median, q25, q75, n_series``; the robust rows
        have ``estimator = "robust"`` and the Δt of the robust fit.
    """

    def quartiles(ds: str, estimator: str, dt: float, par: str, v: np.ndarray) -> dict[str, Any]:
        return {
            "dataset": ds,
            "estimator": estimator,
            "dt_s": float(dt),
            "parameter": par,
            "median": float(np.median(v)),
            "q25": float(np.quantile(v, 0.25)),
            "q75": float(np.quantile(v, 0.75)),
            "n_series": int(v.size),
        }

    rows = []
    for ds in sorted(by_interval):
        d = by_interval[ds]
        d = d[d["valid"].astype(bool)]
        for dt, g in d.groupby("dt_s", sort=True):
            for par in ("alpha", "sigma"):
                rows.append(quartiles(ds, "paper eq. 14-16", dt, par, g[par].to_numpy(float)))
        r = robust.get(ds)
        if r is not None:
            r = r[r["valid"].astype(bool)]
            for par in ("alpha", "sigma"):
                if len(r):
                    rows.append(
                        quartiles(ds, "robust", r["dt_s"].iloc[0], par, r[par].to_numpy(float))
                    )
    return pd.DataFrame(
        rows,
        columns=["dataset", "estimator", "dt_s", "parameter", "median", "q25", "q75", "n_series"],
    )


def table_display(table: pd.DataFrame) -> pd.DataFrame:
    """Table 1/2 of :func:`both_estimators_table` as printed in the PNG: one row per estimator and
    parameter, labelled ``"paper alpha"``, ``"robust sigma"`` …, the other columns as they are."""
    label = [
        f"{e.split(':')[0]} {q}"
        for e, q in zip(table["estimator"], table["parameter"], strict=True)
    ]
    return table.assign(row=label).drop(columns=["estimator", "parameter"]).set_index("row")
