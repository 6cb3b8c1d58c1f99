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

from .meta import derive_seed

SERIES_KEYS = ["run", "follower", "segment"]
NEWELL_COLUMNS = [
    "run",
    "follower",
    "tau_s",
    "w_mps",
    "delta_m",
    "rmspe",
    "tau_s_spread",
    "w_mps_spread",
    "rmspe_spread",
    "n_starts",
    "n_evals",
    "collapsed",
    "n_samples",
]
WTT_COLUMNS = ["time_s", "follower", "segment", "tau_tilde_s", "xi"]


def _run_of(canon: pd.DataFrame) -> str:
    return str(canon["run"].iloc[0]) if len(canon) else ""


def pairs_of(canon: pd.DataFrame) -> Iterator[tuple[int, pd.DataFrame, pd.DataFrame]]:
    """Yield ``(follower, leader_rows, follower_rows)`` for every consecutive pair of a run.

    Parameters
    ----------
    canon
        Canonical table of one run (``wavetime.io`` contract: sorted by vehicle, time).
    """
    vehicles = sorted(int(v) for v in canon["vehicle"].unique())
    by_vehicle = {v: g for v, g in canon.groupby("vehicle", sort=True)}
    for follower in vehicles[1:]:
        if follower - 1 in by_vehicle:
            yield follower, by_vehicle[follower - 1], by_vehicle[follower]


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
    from .ga import GAConfig

    return {
        "tau_bounds_s": tuple(tau_bounds_s),
        "w_bounds_mps": tuple(w_bounds_mps),
        "vmax_mps": vmax_mps,
        "ga": GAConfig(**ga),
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
) -> pd.DataFrame:
    """Calibrate Newell's (τ, w) by GA for every leader–follower pair of one run (eq. 1–3, 6).

    Parameters
    ----------
    canon
        Canonical table of one run.
    tau_bounds_s, w_bounds_mps, vmax_mps, n_starts, ga
        Passed to :func:`wavetime.newell.calibrate_newell` (``ga`` as GAConfig fields).
    seed, dataset
        The config seed and the dataset name; each pair's GA seed is
        ``derive_seed(seed, dataset, run, follower)``.

    Returns
    -------
    pandas.DataFrame
        One row per follower: ``run, follower, tau_s, w_mps, delta_m, rmspe, tau_s_spread,
        w_mps_spread, rmspe_spread, n_starts, n_evals, collapsed, n_samples``.
    """
    from .newell import calibrate_newell

    run = _run_of(canon)
    rows = []
    for follower, lead, foll in pairs_of(canon):
        res = calibrate_newell(
            lead["time_s"].to_numpy(),
            lead["position_m"].to_numpy(),
            foll["position_m"].to_numpy(),
            **newell_calibration_kwargs(
                tau_bounds_s=tau_bounds_s,
                w_bounds_mps=w_bounds_mps,
                vmax_mps=vmax_mps,
                n_starts=n_starts,
                ga=ga,
                seed=derive_seed(seed, dataset, run, follower),
            ),
        )
        rows.append(
            {
                "run": run,
                "follower": follower,
                "tau_s": float(res["tau_s"]),
                "w_mps": float(res["w_mps"]),
                "delta_m": float(res["tau_s"] * res["w_mps"]),
                "rmspe": float(res["rmspe"]),
                "tau_s_spread": float(res["tau_s_spread"]),
                "w_mps_spread": float(res["w_mps_spread"]),
                "rmspe_spread": float(res["rmspe_spread"]),
                "n_starts": int(res["n_starts"]),
                "n_evals": int(res["n_evals"]),
                "collapsed": bool(res.get("collapsed", False)),
                "n_samples": int(len(foll)),
            }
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
    from .newell import rmspe_landscape

    taus = np.linspace(*tau_grid[:2], int(tau_grid[2]))
    ws = np.linspace(*w_grid[:2], int(w_grid[2]))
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
    from .wave import oscillation_intervals, wave_travel_time_table

    w_of = dict(zip(newell["follower"].astype(int), newell["w_mps"].astype(float)))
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
    from .stats import adf_test, vasicek_mle

    rows = []
    for (follower, segment), g in wtt.groupby(["follower", "segment"], sort=True):
        # leading/trailing NaN (undefined tau~) are stripped by the stats functions; an
        # interior gap is reported in the status, never silently joined
        xi = g["xi"].to_numpy()
        a = adf_test(
            xi,
            regression=adf.get("regression", "c"),
            maxlag=adf.get("maxlag"),
            autolag=adf.get("autolag"),
            alpha_level=adf.get("alpha_level", 0.05),
        )
        v = vasicek_mle(xi, dt_s)
        row = {
            "run": run,
            "follower": int(follower),
            "segment": int(segment),
            "n_undefined": int(g["tau_tilde_s"].isna().sum()),
        }
        row.update({f"adf_{k}" if k in ("status", "n_obs") else k: a[k] for k in a})
        row.update({f"vasicek_{k}" if k in ("status", "n_obs") else k: v[k] for k in v})
        rows.append(row)
    if not rows:
        return pd.DataFrame(columns=sorted(set(ADF_COLUMNS) | set(VASICEK_COLUMNS)))
    return pd.DataFrame(rows)


ADF_COLUMNS = [
    "run",
    "follower",
    "segment",
    "adf_n_obs",
    "adf_stat",
    "p_value",
    "used_lag",
    "adf_stat_arch",
    "p_value_arch",
    "crit_5pct",
    "mean_reverting",
    "adf_status",
    "n_undefined",
]
VASICEK_COLUMNS = [
    "run",
    "follower",
    "segment",
    "vasicek_n_obs",
    "alpha",
    "mu",
    "sigma",
    "t_alpha",
    "t_mu",
    "t_sigma",
    "se_alpha",
    "se_mu",
    "se_sigma",
    "eta1",
    "eta2",
    "loglik",
    "valid",
    "vasicek_status",
]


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
    from .stats import exclusion_summary, mean_reverting_share, summary_table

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
        notes += f" {len(rejected)} run(s) rejected on input: " + "; ".join(rejected)
    return notes


def concat_sorted(frames: Iterable[pd.DataFrame], keys: Sequence[str]) -> pd.DataFrame:
    """Concatenate per-run tables and sort them by ``keys`` (stable), for gathers."""
    frames = [f for f in frames if len(f)]
    if not frames:
        return pd.DataFrame()
    out = pd.concat(frames, ignore_index=True)
    return out.sort_values(list(keys), kind="stable").reset_index(drop=True)


# --- step 7: figure data (Figs. 3-8) -------------------------------------------------------


def pair_windows(
    canon: pd.DataFrame,
    wtt: pd.DataFrame,
    *,
    dataset: str,
    window_s: float,
    min_leader_speed_mps: float = 3.0,
) -> pd.DataFrame:
    """Cut every pair of one run into non-overlapping windows and describe each.

    Only windows where τ̃ is defined throughout and the leader is moving (mean speed at least
    ``min_leader_speed_mps``) are kept: the paper's Figs. 4–6 show car following, not
    standstill.

    Returns
    -------
    pandas.DataFrame
        ``dataset, run, follower, segment, t_start_s, t_end_s, leader_speed_std_mps,
        leader_speed_mean_mps, tau_tilde_std_s, tau_tilde_mean_s``.
    """
    run = _run_of(canon)
    if not len(canon):
        return pd.DataFrame()
    speeds = canon.pivot(index="time_s", columns="vehicle", values="speed_mps")
    rows = []
    for (follower, segment), g in wtt.groupby(["follower", "segment"], sort=True):
        t = g["time_s"].to_numpy()
        tau = g["tau_tilde_s"].to_numpy()
        vl = speeds[int(follower) - 1].reindex(t).to_numpy()
        edges = np.arange(t[0], t[-1] + 1e-9, window_s)
        for a, b in zip(edges[:-1], edges[1:]):
            m = (t >= a) & (t < b)
            if m.sum() < 2 or not np.isfinite(tau[m]).all():
                continue
            if np.nanmean(vl[m]) < min_leader_speed_mps:
                continue
            rows.append(
                {
                    "dataset": dataset,
                    "run": run,
                    "follower": int(follower),
                    "segment": int(segment),
                    "t_start_s": float(a),
                    "t_end_s": float(b),
                    "leader_speed_std_mps": float(np.std(vl[m])),
                    "leader_speed_mean_mps": float(np.mean(vl[m])),
                    "tau_tilde_std_s": float(np.std(tau[m])),
                    "tau_tilde_mean_s": float(np.mean(tau[m])),
                }
            )
    return pd.DataFrame(rows)


def _distinct_pairs(df: pd.DataFrame, n: int) -> pd.DataFrame:
    """First ``n`` rows of ``df`` with distinct (dataset, run, follower)."""
    return df.drop_duplicates(["dataset", "run", "follower"]).head(n)


def select_figure_windows(windows: pd.DataFrame) -> dict[str, pd.DataFrame]:
    """Pick the windows the paper's Figs. 4–7 show, by the paper's criteria (section 3.2).

    * Fig. 4 — the leader's speed fluctuates strongly: the 2 windows with the largest
      leader speed std (distinct pairs).
    * Fig. 5 — the leader's speed is nearly constant: the 4 windows with the smallest leader
      speed std.
    * Fig. 6 — the leader fluctuates strongly yet τ̃ stays nearly constant: among windows in
      the top quartile of leader speed std, the 2 with the smallest τ̃ std.
    * Fig. 7 — ξ of three of these: the first window of Figs. 4, 5 and 6.

    Ties are broken by (dataset, run, follower, t_start_s), so the choice is deterministic.
    """
    keys = ["dataset", "run", "follower", "t_start_s"]
    w = windows.sort_values(keys, kind="stable")
    by_lead = w.sort_values("leader_speed_std_mps", ascending=False, kind="stable")
    fig4 = _distinct_pairs(by_lead, 2)
    fig5 = _distinct_pairs(w.sort_values("leader_speed_std_mps", kind="stable"), 4)
    q75 = w["leader_speed_std_mps"].quantile(0.75)
    strong = w[w["leader_speed_std_mps"] >= q75]
    fig6 = _distinct_pairs(strong.sort_values("tau_tilde_std_s", kind="stable"), 2)
    fig7 = pd.concat([f.head(1) for f in (fig4, fig5, fig6)], ignore_index=True)
    return {
        "fig04": fig4.reset_index(drop=True),
        "fig05": fig5.reset_index(drop=True),
        "fig06": fig6.reset_index(drop=True),
        "fig07": fig7,
    }


def window_series(
    sel: pd.DataFrame,
    canon: Mapping[tuple[str, str], pd.DataFrame],
    wtt: Mapping[tuple[str, str], pd.DataFrame],
) -> pd.DataFrame:
    """The time series behind selected windows, long form, one ``panel`` per window.

    Columns: ``panel, dataset, run, follower, time_s, tau_tilde_s, xi, v_leader_mps,
    v_follower_mps, leader_speed_std_mps, tau_tilde_std_s``.
    """
    parts = []
    for i, r in enumerate(sel.itertuples(index=False)):
        c = canon[(r.dataset, r.run)]
        s = wtt[(r.dataset, r.run)]
        s = s[
            (s["follower"] == r.follower)
            & (s["segment"] == r.segment)
            & (s["time_s"] >= r.t_start_s)
            & (s["time_s"] < r.t_end_s)
        ]
        sp = c.pivot(index="time_s", columns="vehicle", values="speed_mps")
        t = s["time_s"].to_numpy()
        parts.append(
            pd.DataFrame(
                {
                    "panel": i,
                    "dataset": r.dataset,
                    "run": r.run,
                    "follower": r.follower,
                    "time_s": t,
                    "tau_tilde_s": s["tau_tilde_s"].to_numpy(),
                    "xi": s["xi"].to_numpy(),
                    "v_leader_mps": sp[r.follower - 1].reindex(t).to_numpy(),
                    "v_follower_mps": sp[r.follower].reindex(t).to_numpy(),
                    "leader_speed_std_mps": r.leader_speed_std_mps,
                    "tau_tilde_std_s": r.tau_tilde_std_s,
                }
            )
        )
    return pd.concat(parts, ignore_index=True) if parts else pd.DataFrame()


def panels_from_series(series: pd.DataFrame) -> list[dict[str, Any]]:
    """Turn :func:`window_series` output into the panel dicts :mod:`wavetime.plots` takes."""
    panels = []
    for i, (_, g) in enumerate(series.groupby("panel", sort=True)):
        r = g.iloc[0]
        panels.append(
            {
                "label": f"({chr(97 + i)}) {r['dataset']} {r['run']}, follower {r['follower']}",
                "time_s": g["time_s"].to_numpy(),
                "tau_tilde_s": g["tau_tilde_s"].to_numpy(),
                "xi": g["xi"].to_numpy(),
                "v_leader_mps": g["v_leader_mps"].to_numpy(),
                "v_follower_mps": g["v_follower_mps"].to_numpy(),
                "leader_speed_std_mps": float(r["leader_speed_std_mps"]),
                "tau_tilde_std_s": float(r["tau_tilde_std_s"]),
            }
        )
    return panels


# --- robustness: Tables 1-2 under a scaled w and other ADF lag rules ------------------------


def sensitivity_run(
    canon: pd.DataFrame,
    newell: pd.DataFrame,
    *,
    dt_s: float,
    segments: str,
    segment_params: Mapping[str, Any],
    adf: Mapping[str, Any],
    w_scales: Sequence[float],
    adf_variants: Mapping[str, Mapping[str, Any]],
    position_noise_m: Sequence[float] = (),
    seed: int = 0,
) -> pd.DataFrame:
    """Recompute the per-series ADF + Vasicek results of one run under perturbed choices.

    * **w scaled** by each factor in ``w_scales`` (τ held at its calibrated value — τ̃ of
      eq. 4–5 depends on w only, so refitting τ would not change it): τ̃ → ξ → ADF
      (the configured lag rule) → Vasicek.
    * **ADF lag rule** replaced by each entry of ``adf_variants`` (a partial ``adf`` config,
      e.g. ``{"autolag": "BIC"}`` or ``{"autolag": None, "maxlag": 5}``) at w as calibrated;
      the Vasicek fit does not depend on the ADF, so only ``mean_reverting`` moves.
    * **position noise**: independent N(0, s²) added to every recorded position (each
      ``s`` in ``position_noise_m``, seeded by ``seed``) at w as calibrated — how much of
      α and σ is measurement noise / smoothing of the trajectories rather than driving.

    Returns
    -------
    pandas.DataFrame
        One row per series and variant: ``kind`` (``w_scale`` | ``adf``), ``variant``,
        ``w_scale``, the series keys and ``alpha, mu, sigma, valid, mean_reverting``.
    """
    run = _run_of(canon)
    keep = [
        "kind",
        "variant",
        "w_scale",
        "run",
        "follower",
        "segment",
        "alpha",
        "mu",
        "sigma",
        "valid",
        "mean_reverting",
    ]
    if not len(canon):
        return pd.DataFrame(columns=keep)
    rows = []
    base = None
    for scale in w_scales:
        scaled = newell.assign(w_mps=newell["w_mps"] * float(scale))
        wtt = wave_travel_time_run(
            canon, scaled, dt_s=dt_s, segments=segments, segment_params=segment_params
        )
        st = stationarity_run(wtt, run=run, dt_s=dt_s, adf=adf)
        st = st.assign(kind="w_scale", variant=f"w x {scale:g}", w_scale=float(scale))
        rows.append(st)
        if abs(float(scale) - 1.0) < 1e-12:
            base = (wtt, st)
    if base is None:
        wtt = wave_travel_time_run(
            canon, newell, dt_s=dt_s, segments=segments, segment_params=segment_params
        )
        base = (wtt, stationarity_run(wtt, run=run, dt_s=dt_s, adf=adf))
    wtt, st = base
    for name, change in adf_variants.items():
        # the Vasicek fit does not depend on the ADF: only mean_reverting is taken over
        alt = stationarity_run(wtt, run=run, dt_s=dt_s, adf={**dict(adf), **dict(change)})
        rows.append(
            st.assign(
                kind="adf",
                variant=str(name),
                w_scale=1.0,
                mean_reverting=alt["mean_reverting"].to_numpy(),
            )
        )
    rng = np.random.default_rng(seed)
    for s in position_noise_m:
        noisy = canon.assign(
            position_m=canon["position_m"].to_numpy() + rng.normal(0.0, float(s), len(canon))
        )
        wtt_n = wave_travel_time_run(
            noisy, newell, dt_s=dt_s, segments=segments, segment_params=segment_params
        )
        st_n = stationarity_run(wtt_n, run=run, dt_s=dt_s, adf=adf)
        rows.append(
            st_n.assign(kind="position_noise", variant=f"noise {float(s):g} m", w_scale=1.0)
        )
    return pd.concat(rows, ignore_index=True)[keep]


def sensitivity_summary(series: pd.DataFrame) -> pd.DataFrame:
    """Medians of α, μ, σ and the mean-reverting share per variant, and their move vs baseline.

    The baseline is ``w x 1`` (w as calibrated, the configured ADF lag rule).
    Returns ``kind, variant, w_scale, parameter, median, n_valid, share_mean_reverting,
    median_change_rel`` (relative change of the median against the baseline).
    """
    rows = []
    for (kind, variant, scale), g in series.groupby(["kind", "variant", "w_scale"], sort=False):
        valid = g[g["valid"].astype(bool)]
        share = float(g["mean_reverting"].astype(bool).mean()) if len(g) else float("nan")
        for par in ("alpha", "mu", "sigma"):
            rows.append(
                {
                    "kind": kind,
                    "variant": variant,
                    "w_scale": float(scale),
                    "parameter": par,
                    "median": float(valid[par].median()) if len(valid) else float("nan"),
                    "n_valid": int(len(valid)),
                    "n_series": int(len(g)),
                    "share_mean_reverting": share,
                }
            )
    out = pd.DataFrame(rows)
    base = out[(out["kind"] == "w_scale") & (np.isclose(out["w_scale"], 1.0))]
    ref = dict(zip(base["parameter"], base["median"]))
    out["median_change_rel"] = [
        (m - ref.get(p, np.nan)) / abs(ref.get(p, np.nan)) if ref.get(p) else np.nan
        for m, p in zip(out["median"], out["parameter"])
    ]
    return out
