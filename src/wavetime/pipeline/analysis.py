"""The paper's steps applied to whole runs and datasets (tables in, tables out).

The science lives in the concept modules (:mod:`~wavetime.newell`, :mod:`~wavetime.wave`,
:mod:`~wavetime.stats`); this module applies it to the canonical tables the workflow passes
around, one function per pipeline step, so each workflow script is a read–call–write.
Every function here is pure: same inputs, same output rows in the same order.
"""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from ..meta import derive_seed
from ..results import ADF_TABLE, NEWELL_TABLE, VASICEK_TABLE, WTT_TABLE, columns, row
from ..stats import adf_test, exclusion_summary, mean_reverting_share, summary_table, vasicek_mle
from ._shared import _run_of, _series_of

SERIES_KEYS = ["run", "follower", "segment"]
#: newell.parquet's columns (:data:`wavetime.results.NEWELL_TABLE`)
NEWELL_COLUMNS = columns(NEWELL_TABLE)
WTT_COLUMNS = columns(WTT_TABLE)


def pairs_of(canon: pd.DataFrame) -> Iterator[tuple[int, pd.DataFrame, pd.DataFrame]]:
    """Yield ``(follower, leader_rows, follower_rows)`` for every consecutive pair of a run.

    Parameters
    ----------
    canon
        Canonical table of one run (``wavetime.io`` contract: sorted by vehicle, time).
    """
    by_vehicle = {v: g for v, g in canon.groupby("vehicle", sort=True)}
    for follower in _followers(canon["vehicle"].unique(), by_vehicle):
        yield follower, by_vehicle[follower - 1], by_vehicle[follower]


def _followers(vehicles: Iterable[Any], present: Mapping[int, Any]) -> Iterator[int]:
    """The followers of :func:`pairs_of`: every vehicle id whose predecessor id is present."""
    ids = sorted(int(v) for v in vehicles)
    for follower in ids[1:]:
        if follower - 1 in present:
            yield follower


def _pair_arrays(
    canon: pd.DataFrame,
) -> Iterator[tuple[int, np.ndarray, np.ndarray, np.ndarray]]:
    """``(follower, time_s, x_leader_m, x_follower_m)`` of every pair of :func:`pairs_of`.

    The same pairs and samples as ``pairs_of`` (the leader's times; each vehicle's rows in
    table order), cut from the columns as numpy arrays instead of grouped frames: the
    calibration needs only these three arrays, and ``groupby`` cost more than the GA's
    bookkeeping on 30-60 s pieces (``benchmarks/bench_spine_steps.py``).
    """
    veh = canon["vehicle"].to_numpy()
    if veh.size == 0:
        return
    t = np.array(canon["time_s"].to_numpy(), dtype=float)
    x = np.array(canon["position_m"].to_numpy(), dtype=float)
    if veh.size > 1 and not (veh[1:] >= veh[:-1]).all():
        order = np.argsort(veh, kind="stable")  # groupby keeps the table order in a group
        veh, t, x = veh[order], t[order], x[order]
    starts = np.flatnonzero(np.r_[True, veh[1:] != veh[:-1]])
    ends = np.r_[starts[1:], veh.size]
    rows = {int(veh[a]): slice(int(a), int(b)) for a, b in zip(starts, ends, strict=True)}
    for follower in _followers(rows, rows):
        lead, foll = rows[follower - 1], rows[follower]
        yield follower, t[lead], x[lead], x[foll]


# --- step 2: Newell calibration -----------------------------------------------------------


def newell_calibration_kwargs(
    *,
    tau_bounds_s: Sequence[float],
    w_bounds_mps: Sequence[float],
    vmax_mps: float | None,
    n_starts: int,
    ga: Mapping[str, Any],
    seed: int,
) -> dict[str, Any]:
    """Keyword arguments of :func:`wavetime.newell.calibrate_newell` from the ``newell`` config.

    ``ga`` holds :class:`wavetime.ga.GAConfig` fields; ``seed`` is the pair's own seed.
    """
    from ..ga import GAConfig  # lazy: numba GA (~0.5 s), Newell jobs only

    return {
        "tau_bounds_s": tuple(tau_bounds_s),
        "w_bounds_mps": tuple(w_bounds_mps),
        "vmax_mps": vmax_mps,
        "ga": GAConfig.from_mapping(ga, "newell.ga"),
        "seed": int(seed),
        "n_starts": int(n_starts),
    }


def calibrate_run(
    canon: pd.DataFrame,
    *,
    tau_bounds_s: Sequence[float],
    w_bounds_mps: Sequence[float],
    vmax_mps: float | None,
    n_starts: int,
    ga: Mapping[str, Any],
    seed: int,
    dataset: str,
    pool_w: bool = False,
    w_profile_points: int = 41,
) -> pd.DataFrame:
    """Calibrate Newell's (τ, w) by GA for every leader–follower pair of one run (eq. 1–3, 6),
    with how well eq. 6 identifies each w (:mod:`wavetime.wave_speed`).

    Parameters
    ----------
    canon
        Canonical table of one run.
    tau_bounds_s, w_bounds_mps, vmax_mps, n_starts, ga
        Passed to :func:`wavetime.newell.calibrate_newell` (``ga`` as GAConfig fields).
    seed, dataset
        The config seed and the dataset name; each pair's GA seed is
        ``derive_seed(seed, dataset, run, follower)``.
    pool_w
        One wave speed for the whole run (platoon): :func:`wavetime.wave_speed.pooled_w`, and
        each pair's τ re-minimised at it (:func:`wavetime.wave_speed.tau_at_w`).
    w_profile_points
        Grid size of the eq. 6 profile in w (:func:`wavetime.wave_speed.w_profile`).

    Returns
    -------
    pandas.DataFrame
        One row per follower: ``run, follower, tau_s, w_mps, delta_m, rmspe, tau_s_spread,
        w_mps_spread, rmspe_spread, n_starts, n_evals, collapsed, n_samples``, the profile
        interval ``w_low_mps, w_high_mps`` (95 %), ``w_at_bound``, ``m_eff`` (effective
        number of independent spacing errors), ``w_pair_mps`` (the pair's own w) and
        ``w_pooled`` (whether ``w_mps`` is the run's pooled w).
    """
    # lazy: the Newell GA and w profile (numba, ~0.5 s) load only in the Newell jobs
    from ..newell import calibrate_newell
    from ..wave_speed import pooled_w, tau_at_w, w_identification

    run = _run_of(canon)
    rows, profiles, series = [], [], []
    for follower, t, xl, xf in _pair_arrays(canon):
        res = calibrate_newell(
            t,
            xl,
            xf,
            **newell_calibration_kwargs(
                tau_bounds_s=tau_bounds_s,
                w_bounds_mps=w_bounds_mps,
                vmax_mps=vmax_mps,
                n_starts=n_starts,
                ga=ga,
                seed=derive_seed(seed, dataset, run, follower),
            ),
        )
        ide = w_identification(
            t,
            xl,
            xf,
            res,
            tau_bounds_s=tau_bounds_s,
            w_bounds_mps=w_bounds_mps,
            n_grid=w_profile_points,
        )
        profiles.append(ide)
        series.append((t, xl, xf, res.vmax_mps))
        rows.append(
            {
                "run": run,
                "follower": follower,
                **row(res),
                "n_samples": int(len(xf)),
                **row(ide),
                "w_pair_mps": res.w_mps,
                "w_pooled": False,
            }
        )
    if pool_w and rows:
        w = pooled_w([p.profile for p in profiles], [p.m_eff for p in profiles])
        w_lo, w_hi = (float(b) for b in w_bounds_mps)
        tol = 1e-3 * (w_hi - w_lo)
        for r, (t, xl, xf, vmax) in zip(rows, series, strict=True):
            tau, val = tau_at_w(t, xl, xf, w, tau_bounds_s=tau_bounds_s, vmax_mps=vmax)
            r.update(
                tau_s=tau,
                w_mps=w,
                delta_m=tau * w,
                rmspe=val,
                w_at_bound=bool(w <= w_lo + tol or w >= w_hi - tol),
                w_pooled=True,
            )
    return pd.DataFrame(rows, columns=NEWELL_COLUMNS)


def landscape_run(
    canon: pd.DataFrame,
    newell: pd.DataFrame,
    *,
    tau_grid: Sequence[float],
    w_grid: Sequence[float],
    vmax_mps: float | None,
) -> pd.DataFrame:
    """RMSPE of eq. 6 over a (τ, w) grid for every pair of one run (identifiability study).

    ``tau_grid``/``w_grid`` are ``[start, stop, count]`` linspaces. Returns long form
    ``run, follower, tau_s, w_mps, rmspe``.
    """
    from ..newell import rmspe_landscape  # lazy: numba (~0.5 s), this job only

    taus = np.linspace(float(tau_grid[0]), float(tau_grid[1]), int(tau_grid[2]))
    ws = np.linspace(float(w_grid[0]), float(w_grid[1]), int(w_grid[2]))
    run = _run_of(canon)
    parts = [pd.DataFrame(columns=["run", "follower", "tau_s", "w_mps", "rmspe"])]
    for follower, lead, foll in pairs_of(canon):
        vmax = vmax_mps if vmax_mps is not None else 1.1 * float(foll["speed_mps"].max())
        z = rmspe_landscape(
            lead["time_s"].to_numpy(),
            lead["position_m"].to_numpy(),
            foll["position_m"].to_numpy(),
            taus,
            ws,
            vmax,
        )
        tt, ww = np.meshgrid(taus, ws, indexing="ij")
        parts.append(
            pd.DataFrame(
                {
                    "run": run,
                    "follower": follower,
                    "tau_s": tt.ravel(),
                    "w_mps": ww.ravel(),
                    "rmspe": np.asarray(z).ravel(),
                }
            )
        )
    return pd.concat(parts, ignore_index=True)


def landscape_runs(
    canon: Iterable[tuple[str, pd.DataFrame]],
    newell: Iterable[tuple[str, pd.DataFrame]],
    *,
    tau_grid: Sequence[float],
    w_grid: Sequence[float],
    vmax_mps: float | None,
) -> pd.DataFrame:
    """:func:`landscape_run` of every run of a data set, gathered (``run, follower, tau_s,
    w_mps`` order).

    ``canon`` and ``newell`` yield ``(run, table)`` in the same run order (e.g.
    :func:`wavetime.pipeline.batch.iter_canonical` and
    :func:`wavetime.pipeline.batch_tables.iter_batches`), one run in memory at a time.
    """
    parts = []
    for (run, c), (run_n, n) in zip(canon, newell, strict=True):
        if run != run_n:  # the two inputs must list the same runs in the same order
            raise RuntimeError(f"canonical run {run} paired with Newell run {run_n}")
        parts.append(landscape_run(c, n, tau_grid=tau_grid, w_grid=w_grid, vmax_mps=vmax_mps))
    return concat_sorted(parts, ["run", "follower", "tau_s", "w_mps"])


def identifiability_summary(landscape: pd.DataFrame, rel_tol: float = 0.05) -> pd.DataFrame:
    """Summarise how well the RMSPE landscape pins down τ, w and δ = wτ.

    For each pair, the grid points with RMSPE within ``rel_tol`` of the grid minimum form the
    near-optimal set; its ranges of τ, w and δ are reported. A wide w range beside a narrow
    δ range means the spacing data identify the jam spacing δ rather than w.
    """
    rows = []
    for (run, follower), g in landscape.groupby(["run", "follower"], sort=True):
        best = g.loc[g["rmspe"].idxmin()]
        near = g[g["rmspe"] <= best["rmspe"] * (1 + rel_tol)]
        delta = near["tau_s"] * near["w_mps"]
        rows.append(
            {
                "run": run,
                "follower": int(follower),
                "tau_s_best": best["tau_s"],
                "w_mps_best": best["w_mps"],
                "rmspe_min": best["rmspe"],
                "tau_s_range": near["tau_s"].max() - near["tau_s"].min(),
                "w_mps_range": near["w_mps"].max() - near["w_mps"].min(),
                "delta_m_range": delta.max() - delta.min(),
                "rel_tol": rel_tol,
            }
        )
    return pd.DataFrame(rows)


def landscape_grid(
    landscape: pd.DataFrame, run: str, follower: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One pair's long-form landscape as ``(tau_grid_s, w_grid_mps, rmspe[i_tau, j_w])``."""
    g = landscape[(landscape["run"] == run) & (landscape["follower"] == follower)]
    taus = np.unique(g["tau_s"].to_numpy())
    ws = np.unique(g["w_mps"].to_numpy())
    z = g.sort_values(["tau_s", "w_mps"])["rmspe"].to_numpy().reshape(len(taus), len(ws))
    return taus, ws, z


# --- step 3: wave travel time --------------------------------------------------------------


def wave_travel_time_run(
    canon: pd.DataFrame,
    newell: pd.DataFrame,
    *,
    dt_s: float,
    segments: str,
    segment_params: Mapping[str, Any],
) -> pd.DataFrame:
    """τ̃ₙ(t) and ξₙ(t) for every pair of one run, using each pair's calibrated w (eq. 4–5).

    Parameters
    ----------
    canon
        Canonical table of one run.
    newell
        Output of :func:`calibrate_run` for that run (``follower, w_mps``).
    dt_s
        Sampling step.
    segments
        ``"none"`` (one series per pair) or ``"oscillation"`` (cut at the platoon leader's
        oscillation intervals, :func:`wavetime.wave.oscillation_intervals`, paper section 4:
        "each interval includes one oscillation and the following stationary traffic flow").
    segment_params
        Keyword arguments of ``oscillation_intervals``.

    Returns
    -------
    pandas.DataFrame
        ``time_s, follower, segment, tau_tilde_s, xi`` sorted by follower, time.
    """
    # lazy: wave (numba, ~0.2 s) loads only in the tau~ jobs
    from ..wave import oscillation_intervals, wave_travel_time_table

    w_of = dict(zip(newell["follower"].astype(int), newell["w_mps"].astype(float), strict=True))
    seg = None
    if segments == "oscillation" and len(canon):
        # the intervals are the platoon's: cut at the oscillations of the first vehicle
        # (the experiment's leader), so every follower's series covers the same episodes
        head = canon[canon["vehicle"] == canon["vehicle"].min()]
        seg = oscillation_intervals(
            head["time_s"].to_numpy(), head["speed_mps"].to_numpy(), **segment_params
        )
    parts = []
    for follower, lead, foll in pairs_of(canon):
        t = lead["time_s"].to_numpy()
        parts.append(
            wave_travel_time_table(
                t,
                lead["position_m"].to_numpy(),
                foll["position_m"].to_numpy(),
                w_of[follower],
                dt_s,
                follower,
                seg,
                source=f"run {canon['run'].iloc[0]} follower {follower}",
            )
        )
    if not parts:
        return pd.DataFrame(
            {
                c: pd.Series([], dtype="int64" if c in ("follower", "segment") else "float64")
                for c in WTT_COLUMNS
            }
        )
    return pd.concat(parts, ignore_index=True)


# --- steps 4–5: ADF tests and the Vasicek MLE ---------------------------------------------


def stationarity_run(
    wtt: pd.DataFrame, *, run: str, dt_s: float, adf: Mapping[str, Any]
) -> pd.DataFrame:
    """ADF test and Vasicek MLE of every ξ series of one run (eq. 7–16).

    Returns one row per series (``run, follower, segment``) with the ADF columns prefixed
    as in :func:`wavetime.stats.adf_test` and the Vasicek ones of
    :func:`wavetime.stats.vasicek_mle` (``alpha, mu, sigma, t_*, valid, status``).
    """
    rows = []
    # the groupby(["follower", "segment"], sort=True) groups as numpy cuts (_shared._series_of)
    taus = _series_of(wtt, "tau_tilde_s")
    for (follower, segment), xi in _series_of(wtt, "xi").items():
        # leading/trailing NaN (undefined tau~) are stripped by the stats functions; an
        # interior gap is reported in the status, never silently joined
        a = adf_test(
            xi,
            regression=adf.get("regression", "c"),
            maxlag=adf.get("maxlag"),
            autolag=adf.get("autolag"),
            alpha_level=adf.get("alpha_level", 0.05),
        )
        v = vasicek_mle(xi, dt_s)
        out = {
            "run": run,
            "follower": int(follower),
            "segment": int(segment),
            "n_undefined": int(np.isnan(taus[(follower, segment)]).sum()),
        }
        out.update({f"adf_{k}" if k in _SHARED else k: x for k, x in row(a).items()})
        out.update({f"vasicek_{k}" if k in _SHARED else k: x for k, x in row(v).items()})
        rows.append(out)
    if not rows:
        return pd.DataFrame(columns=sorted(set(ADF_COLUMNS) | set(VASICEK_COLUMNS)))
    return pd.DataFrame(rows)


#: the columns both tables have, prefixed in the per-series stationarity rows
_SHARED = ("n_obs", "status")
#: adf.parquet's and vasicek.parquet's columns (:mod:`wavetime.results`), prefixed as in the
#: stationarity rows
ADF_COLUMNS = [f"adf_{c}" if c in _SHARED else c for c in columns(ADF_TABLE)]
VASICEK_COLUMNS = [f"vasicek_{c}" if c in _SHARED else c for c in columns(VASICEK_TABLE)]


def split_stationarity(stats: pd.DataFrame) -> tuple[pd.DataFrame, pd.DataFrame]:
    """Split the per-series stationarity rows into the ``adf`` and ``vasicek`` tables.

    Column names follow the output contract (``n_obs``, ``status`` unprefixed in each).
    """
    stats = stats.sort_values(SERIES_KEYS, kind="stable").reset_index(drop=True)
    adf = stats[[c for c in ADF_COLUMNS if c in stats]].rename(
        columns={"adf_n_obs": "n_obs", "adf_status": "status"}
    )
    vas = stats[[c for c in VASICEK_COLUMNS if c in stats]].rename(
        columns={"vasicek_n_obs": "n_obs", "vasicek_status": "status"}
    )
    return adf, vas


# --- step 6: Tables 1-2 --------------------------------------------------------------------


def paper_table(vasicek: pd.DataFrame, adf: pd.DataFrame) -> tuple[pd.DataFrame, dict[str, Any]]:
    """Table 1/2 in the paper's layout plus the counts a reader needs beside it.

    Returns
    -------
    table
        Rows ``alpha, mu, sigma``: ``sample_size, median, mean, std, mean_abs_t``
        (:func:`wavetime.stats.summary_table`).
    extra
        ``mean_reverting`` (the paper's "618 of 624, 99.04 %" text and counts) and
        ``excluded`` (series left out of the table, by reason).
    """
    table = summary_table(vasicek)
    share = mean_reverting_share(adf)
    excl = exclusion_summary(adf, vasicek)
    extra = {
        "mean_reverting": {
            k: (float(v) if isinstance(v, (float, np.floating)) else v) for k, v in share.items()
        },
        "excluded": excl.to_dict(orient="records"),
    }
    return table, extra


def table_notes(extra: Mapping[str, Any]) -> str:
    """The line under Table 1/2: the ADF share, and the series and runs left out and why.

    ``extra`` is :func:`paper_table`'s second output, optionally with ``rejected_runs``.
    """
    dropped = [r for r in extra["excluded"] if r["excluded_from_table"]]
    excluded = sum(int(r["n_series"]) for r in dropped)
    notes = (
        f"ADF: {extra['mean_reverting']['text']} series mean-reverting. "
        f"{excluded} series excluded from the table"
        + (": " + "; ".join(f"{r['n_series']} {r['reason']}" for r in dropped) if excluded else ".")
    )
    rejected = extra.get("rejected_runs") or []
    if rejected:
        # lazy: the readers (~0.4 s) load only when a table names rejected runs
        from ..io import rejection_counts

        counts = ", ".join(f"{n} {r}" for r, n in rejection_counts(rejected).items())
        notes += (
            f" {len(rejected)} run(s) rejected on input ({counts}; each message, naming its"
            " file, is in the ingest logs and the tables' metadata)."
        )
    return notes


def concat_sorted(frames: Iterable[pd.DataFrame], keys: Sequence[str]) -> pd.DataFrame:
    """Concatenate per-run tables and sort them by ``keys`` (stable), for gathers.

    A column of text that is missing in every row of some tables (read back from Parquet as
    ``object`` None there, as ``str`` elsewhere), i.e. an ``object`` column of text and
    missing values, is made ``str``, so the gathered table is the same whether its rows came
    one run or one batch of runs per file.
    """
    frames = [f for f in frames if len(f)]
    if not frames:
        return pd.DataFrame()
    out = pd.concat(frames, ignore_index=True)
    for col in out.columns:
        if out[col].dtype == object:
            present = out[col].dropna()
            if 0 < len(present) < len(out) and all(isinstance(v, str) for v in present):
                out[col] = out[col].astype("str")
    return out.sort_values(list(keys), kind="stable").reset_index(drop=True)
