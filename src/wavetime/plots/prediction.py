"""Issue 19's figure and table: real platoons against each model's bands; sigma_v(n)."""

from __future__ import annotations

import pandas as pd
from matplotlib.figure import Figure

from ._shared import (
    SPEED_LABEL,
    TIME_LABEL,
    _check_title,
    _color,
    _finish,
    _legend,
    _new_figure,
    _require_frame,
    _style,
)
from .tables import render_table

__all__ = ["prediction_plot", "prediction_table_plot"]

_BAND_COLUMNS = ("model", "follower", "time_s", "speed_obs_mps", "q05_mps", "q25_mps")
_SD_COLUMNS = ("run", "position", "sd_mps", "sd_low_mps", "sd_high_mps", "source")


def prediction_plot(bands: pd.DataFrame, speed_sd: pd.DataFrame, title: str) -> Figure:
    """Top: the example run's first and last follower, recorded speed against each model's
    5-95 % and 25-75 % bands (one column per model). Bottom: sigma_v(n) pooled over the runs,
    observed (bootstrap 5-95 % band) against each model's prediction, and the sqrt(n) of eq. 26
    through the first follower.

    Parameters
    ----------
    bands
        :func:`wavetime.pipeline.prediction.prediction_tables`'s ``bands``.
    speed_sd
        Its ``speed_sd_by_position``.
    title
        Figure title (names the data set).
    """
    who = "prediction_plot input"
    title = _check_title(title, who)
    sd = _require_frame(speed_sd, _SD_COLUMNS, who)
    models = [str(m) for m in pd.unique(sd.loc[sd["source"] != "observed", "source"])]
    fig = _new_figure(12.0, 8.0)
    n_col = max(len(models), 1)
    gs = fig.add_gridspec(3, n_col)
    if len(bands):
        b = _require_frame(bands, _BAND_COLUMNS, who)
        followers = sorted(int(f) for f in pd.unique(b["follower"]))
        picks = [followers[0], followers[-1]] if len(followers) > 1 else followers
        for i, f in enumerate(picks):
            for j, m in enumerate(models):
                ax = fig.add_subplot(gs[i, j])
                g = b[(b["model"] == m) & (b["follower"] == f)].sort_values("time_s")
                t = g["time_s"].to_numpy(float)
                ax.fill_between(
                    t, g["q05_mps"], g["q95_mps"], color=_color(j + 1), alpha=0.25, lw=0
                )
                ax.fill_between(t, g["q25_mps"], g["q75_mps"], color=_color(j + 1), alpha=0.5, lw=0)
                ax.plot(t, g["speed_obs_mps"], color="k", lw=0.8)
                _style(
                    ax,
                    TIME_LABEL if i == len(picks) - 1 else None,
                    SPEED_LABEL if j == 0 else None,
                    f"{m}, car {f}",
                )
    ax = fig.add_subplot(gs[2, :])
    pooled = sd[sd["run"] == "pooled"]
    obs = pooled[pooled["source"] == "observed"].sort_values("position")
    x = obs["position"].to_numpy(float)
    ax.fill_between(x, obs["sd_low_mps"], obs["sd_high_mps"], color="0.8", lw=0)
    ax.plot(x, obs["sd_mps"], "k-o", ms=4, label="observed (bootstrap 5-95 %)")
    for j, m in enumerate(models):
        g = pooled[pooled["source"] == m].sort_values("position")
        ax.plot(g["position"], g["sd_mps"], ls="--", marker="s", ms=3, color=_color(j + 1), label=m)
    if len(obs) > 1:
        first = float(obs["sd_mps"].iloc[1])
        n = x[1:] - 1.0
        ax.plot(x[1:], first * n**0.5, color="0.4", ls=":", label="√n (eq. 26) through car 2")
    _style(ax, "platoon position (1 = leader) (–)", "σ_v(n), speed sd (m/s)", "pooled over runs")
    _legend(ax, ncol=4)
    return _finish(fig, title)


def prediction_table_plot(summary: pd.DataFrame, title: str, notes: str | None = None) -> Figure:
    """Models x scores: ``median [low, high]`` (95 % bootstrap interval) and the rank."""
    who = "prediction_table_plot input"
    df = _require_frame(summary, ("model", "score", "median", "low", "high", "rank"), who)
    cells = df.assign(
        cell=[
            f"{m:.3g} [{lo:.3g}, {hi:.3g}] ({int(r)})"
            for m, lo, hi, r in zip(df["median"], df["low"], df["high"], df["rank"], strict=True)
        ]
    )
    table = cells.pivot(index="model", columns="score", values="cell")
    table = table.loc[list(pd.unique(df["model"])), list(pd.unique(df["score"]))]
    return render_table(table, title, notes=notes, index_header="model")
