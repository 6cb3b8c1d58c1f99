"""Figure and table data for the workflow: Figs. 3-8 windows and panels, Table 3 and the
stochastic model's figure panels (Figs. 10, 13, 14), tables in, tables out."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from ._shared import _run_of
from .analysis import concat_sorted

# --- step 7: figure data (Figs. 3-8) -------------------------------------------------------


#: the columns of :func:`pair_windows` (also when no window qualifies)
WINDOW_COLUMNS = [
    "dataset",
    "run",
    "follower",
    "segment",
    "t_start_s",
    "t_end_s",
    "leader_speed_std_mps",
    "leader_speed_mean_mps",
    "tau_tilde_std_s",
    "tau_tilde_mean_s",
]
#: the columns of :func:`window_series` (also when nothing is selected)
SERIES_COLUMNS = [
    "panel",
    "dataset",
    "run",
    "follower",
    "time_s",
    "tau_tilde_s",
    "xi",
    "v_leader_mps",
    "v_follower_mps",
    "leader_speed_std_mps",
    "tau_tilde_std_s",
]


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
        return pd.DataFrame(columns=WINDOW_COLUMNS)
    speeds = canon.pivot(index="time_s", columns="vehicle", values="speed_mps")
    rows = []
    for (follower, segment), g in wtt.groupby(["follower", "segment"], sort=True):
        t = g["time_s"].to_numpy()
        tau = g["tau_tilde_s"].to_numpy()
        vl = speeds[int(follower) - 1].reindex(t).to_numpy()
        for a, b in _defined_windows(t, tau, window_s):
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
    return pd.DataFrame(rows, columns=WINDOW_COLUMNS)


def _defined_windows(t: np.ndarray, tau: np.ndarray, window_s: float) -> list[tuple[float, float]]:
    """Consecutive windows ``[a, a + window_s)`` inside each stretch where τ̃ is defined.

    τ̃ (eq. 4) is undefined at a series' start, until the leader has passed the follower's
    position, and wherever the leader has not; so each window starts at the first sample of
    a stretch of defined τ̃ (not at the series' first sample) and ends within it.
    """
    idx = np.flatnonzero(np.isfinite(tau))
    if not idx.size:
        return []
    cut = np.flatnonzero(np.diff(idx) > 1)
    out = []
    for s, e in zip(np.r_[idx[0], idx[cut + 1]], np.r_[idx[cut], idx[-1]], strict=True):
        edges = np.arange(t[s], t[e] + 1e-9, window_s)
        out += [(float(a), float(b)) for a, b in zip(edges[:-1], edges[1:], strict=True)]
    return out


_PAIR = ["dataset", "run", "follower"]


def _distinct_pairs(df: pd.DataFrame, n: int) -> pd.DataFrame:
    """First ``n`` rows of ``df`` with distinct (dataset, run, follower)."""
    return df.drop_duplicates(_PAIR).head(n)


def _first_unseen_pairs(rankings: Sequence[pd.DataFrame]) -> pd.DataFrame:
    """For each ranking in turn, its best window whose pair no earlier pick has (Fig. 7).

    A ranking whose every pair is taken contributes nothing.
    """
    seen: set[tuple[Any, ...]] = set()
    picks = []
    for ranked in rankings:
        best = ranked.drop_duplicates(_PAIR)
        for i, pair in enumerate(best[_PAIR].itertuples(index=False, name=None)):
            if pair not in seen:
                seen.add(pair)
                picks.append(best.iloc[[i]])
                break
    if not picks:
        return rankings[0].head(0).reset_index(drop=True)
    return pd.concat(picks, ignore_index=True)


def figure_windows(
    canon: Mapping[tuple[str, str], pd.DataFrame],
    wtt: Mapping[tuple[str, str], pd.DataFrame],
    pairs: Sequence[tuple[str, str]],
    window_s: float,
) -> pd.DataFrame:
    """:func:`pair_windows` of every ``(dataset, run)`` of ``pairs``, in one table sorted by
    ``dataset, run, follower, t_start_s``; with no window anywhere (every run shorter than
    ``window_s``, or excluded), an empty table with the columns :data:`WINDOW_COLUMNS`."""
    windows = concat_sorted(
        [pair_windows(canon[k], wtt[k], dataset=k[0], window_s=window_s) for k in pairs],
        ["dataset", "run", "follower", "t_start_s"],
    )
    return windows if len(windows.columns) else pd.DataFrame(columns=WINDOW_COLUMNS)


def no_window_note(datasets: Sequence[str], window_s: float) -> str:
    """Why Figs. 4–7 have no panel (:func:`figure_windows` found no window)."""
    return (
        f"No window of {window_s:g} s with τ̃ defined throughout and the leader moving, in "
        f"{', '.join(sorted(set(datasets)))}: every pair is shorter than that, was excluded, "
        "or has τ̃ undefined or a standing leader in each window. "
        "Lower figures.window_s to see shorter windows."
    )


def select_figure_windows(windows: pd.DataFrame) -> dict[str, pd.DataFrame]:
    """Pick the windows the paper's Figs. 4–7 show, by the paper's criteria (section 3.2).

    * Fig. 4 — the leader's speed fluctuates strongly: the 2 windows with the largest
      leader speed std (distinct pairs).
    * Fig. 5 — the leader's speed is nearly constant: the 4 windows with the smallest leader
      speed std.
    * Fig. 6 — the leader fluctuates strongly yet τ̃ stays nearly constant: among windows in
      the top quartile of leader speed std, the 2 with the smallest τ̃ std.
    * Fig. 7 — ξ of three distinct pairs: for Figs. 4, 5 and 6 in turn, the first window (by
      that figure's criterion) whose pair is not already in Fig. 7 — the figure's own first
      window unless an earlier panel shows that pair.

    Ties are broken by (dataset, run, follower, t_start_s), so the choice is deterministic.
    """
    keys = ["dataset", "run", "follower", "t_start_s"]
    w = windows.sort_values(keys, kind="stable")
    by_lead = w.sort_values("leader_speed_std_mps", ascending=False, kind="stable")
    fig4 = _distinct_pairs(by_lead, 2)
    by_steady = w.sort_values("leader_speed_std_mps", kind="stable")
    fig5 = _distinct_pairs(by_steady, 4)
    q75 = w["leader_speed_std_mps"].quantile(0.75)
    strong = w[w["leader_speed_std_mps"] >= q75]
    by_tau = strong.sort_values("tau_tilde_std_s", kind="stable")
    fig6 = _distinct_pairs(by_tau, 2)
    fig7 = _first_unseen_pairs([by_lead, by_steady, by_tau])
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
    return pd.concat(parts, ignore_index=True) if parts else pd.DataFrame(columns=SERIES_COLUMNS)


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


# --- assembling the stochastic model's tables and figure panels --------------------------

TABLE3_UNITS = {
    "vmax_mps": "km/h",
    "a_mps2": "m/s²",
    "tau_s": "s",
    "sigma_tilde_s": "s",
    "s0_m": "m",
    "tau_tilde_max_s": "s",
}


def table3_frames(
    paper: Mapping[str, float], ours: pd.DataFrame
) -> tuple[pd.DataFrame, pd.DataFrame, str]:
    """Table 3: the paper's row above ours, as stored (SI) and as shown (the paper's units).

    Returns ``(table, shown, notes)``: ``table`` has ``set`` and the parameters in SI units
    plus our calibration bookkeeping; ``shown`` is indexed by set with v_max in km/h and a
    last ``unit`` row; ``notes`` gives eq. 27 per calibrated set.
    """
    cols = list(TABLE3_UNITS)
    table = pd.concat(
        [pd.DataFrame([{"set": "paper (Hefei 25-car)", **paper}]), ours], ignore_index=True
    )
    shown = table.set_index("set")[cols].copy()
    shown["vmax_mps"] = shown["vmax_mps"] * 3.6  # the paper prints km/h
    shown = shown.astype(object)  # numbers above, a text unit row
    shown.loc["unit"] = [TABLE3_UNITS[c] for c in cols]
    shown = shown.rename(columns={"vmax_mps": "v_max_kmh"})
    notes = "; ".join(
        f"{r.set}: eq. 27 = {r.objective:.4f} on {r.n_runs_data} run(s) of {r.n_vehicles} cars"
        for r in ours.itertuples()
    )
    return table, shown, notes


def platoon_panels(
    std_profile: pd.DataFrame,
    length: pd.DataFrame,
    example: pd.DataFrame,
    label: str,
    max_runs: int = 4,
) -> list[dict[str, Any]]:
    """Fig. 10 panels, one per run: std profile, platoon length, simulated trajectories.

    Inputs are :func:`platoon_calibration_experiment`'s ``std_profile``, ``length_series``
    and ``example``; the panel keys are those of :func:`wavetime.plots.fig10_platoon`. A set
    of more than ``max_runs`` runs (the figure's limit) shows its first ``max_runs`` runs in
    sorted order; the parquet beside the figure keeps every run.
    """
    panels = []
    for i, (run, s) in enumerate(std_profile.groupby("run", sort=True)):
        if i >= max_runs:
            break
        ln = length[length["run"] == run]
        panels.append(
            {
                "label": f"{label} {run}",
                "vehicle": s["vehicle"].to_numpy(),
                "std_emp_mps": s["speed_std_emp_mps"].to_numpy(),
                "std_sim_mps": s["speed_std_sim_mps"].to_numpy(),
                "time_s": ln["time_s"].to_numpy(),
                "length_emp_m": ln["platoon_length_emp_m"].to_numpy(),
                "length_sim_m": ln["platoon_length_sim_mean_m"].to_numpy(),
                "traj": example[example["run"] == run] if "run" in example else example,
            }
        )
    return panels


BAND_COLUMNS = (
    "time_s",
    "spacing_obs_m",
    "spacing_sim_mean_m",
    "spacing_q05_m",
    "spacing_q95_m",
    "speed_obs_mps",
    "speed_sim_mean_mps",
    "speed_q05_mps",
    "speed_q95_mps",
)


def trajectory_panels(band: pd.DataFrame) -> list[dict[str, Any]]:
    """Fig. 13 panels from :func:`trajectory_band_frames` (keys of
    :func:`wavetime.plots.fig13_trajectory`), labelled with the pair and its ARMPSE."""
    panels = []
    for _, g in band.groupby("panel", sort=True):
        r = g.iloc[0]
        d: dict[str, Any] = {c: g[c].to_numpy() for c in BAND_COLUMNS}
        d["label"] = (
            f"{r['dataset']} {r['run']}, follower {r['follower']}, ARMPSE {r['armpse']:.4f}"
        )
        panels.append(d)
    return panels


def ssa_start_position(
    x_leader0_m: float, x_follower0_m: float, l_veh_m: float, s_jam_m: float
) -> float:
    """The simulated SSA follower's start: the recorded one, moved back if its net gap is
    below ``s_jam_m`` (the SSA's safety bound must hold at t = 0; a real follower may start
    closer, e.g. Hefei pair 102 starts 1.2 m behind)."""
    return min(float(x_follower0_m), float(x_leader0_m) - l_veh_m - s_jam_m)
