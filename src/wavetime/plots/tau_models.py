"""Figures of the τ̃ model comparison (issue 17): the semivariogram of τ̃ against the fitted
models, and each member's rates against the model step."""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from ._shared import (
    _check_title,
    _color,
    _freeze_layout,
    _grid,
    _legend,
    _new_figure,
    _require_frame,
    _style,
    _suptitle,
)

__all__ = ["tau_steps_plot", "tau_variogram_plot"]

_CURVE_LABEL = {"selected": "selected member", "iou": "paper's model (iou)"}


def tau_variogram_plot(table: pd.DataFrame, title: str) -> Figure:
    """Per data set: the empirical semivariogram of τ̃ (median over series, interquartile band)
    with the selected member's and the paper's model's at the fitted parameters (median of the
    per-series curves, 95 % parametric-bootstrap band of that median), log-log.

    Parameters
    ----------
    table
        :func:`wavetime.pipeline.tau_models.variogram_dataset` rows of one or more data sets.
    title
        Figure title.
    """
    who = "tau_variogram_plot input"
    title = _check_title(title, who)
    df = _require_frame(
        table,
        (
            "dataset",
            "curve",
            "lag_s",
            "median_s2",
            "q25_s2",
            "q75_s2",
            "band_low_s2",
            "band_high_s2",
        ),
        who,
    )
    datasets = sorted(str(d) for d in pd.unique(df["dataset"]))
    nr, nc = _grid(max(len(datasets), 1), 3)
    fig = _new_figure(4.0 * nc, 3.4 * nr)
    axes = fig.subplots(nr, nc, squeeze=False).ravel()
    for i, ds in enumerate(datasets):
        ax = axes[i]
        d = df[df["dataset"] == ds]
        emp = d[d["curve"] == "empirical"].sort_values("lag_s")
        x = emp["lag_s"].to_numpy(float)
        ax.fill_between(
            x,
            emp["q25_s2"].to_numpy(float),
            emp["q75_s2"].to_numpy(float),
            color="0.8",
            lw=0,
            label="data: interquartile range",
        )
        ax.plot(x, emp["median_s2"].to_numpy(float), color="k", lw=1.6, label="data: median")
        for k, curve in enumerate(c for c in pd.unique(d["curve"]) if c != "empirical"):
            g = d[d["curve"] == curve].sort_values("lag_s")
            col = _color(k + 1)
            xs, band = g["lag_s"].to_numpy(float), g[["band_low_s2", "band_high_s2"]]
            ax.fill_between(xs, *band.to_numpy(float).T, color=col, alpha=0.2, lw=0)
            style = {"color": col, "lw": 1.3, "ls": ("--", ":", "-.")[k % 3]}
            label = _CURVE_LABEL.get(str(curve), str(curve))
            ax.plot(xs, g["median_s2"].to_numpy(float), label=label, **style)
        ax.set_xscale("log")
        ax.set_yscale("log")
        _style(ax, "lag h (s)", "semivariogram γ(h) (s²)", ds)
        if i == 0:
            _legend(ax)
    for ax in axes[len(datasets) :]:
        ax.set_visible(False)
    _suptitle(fig, title)
    return _freeze_layout(fig)


def tau_steps_plot(table: pd.DataFrame, title: str) -> Figure:
    """Each plain member's median α and κ (interquartile bars) against the model step, per
    data set: a model that describes the data gives rates that do not move with the step.

    Parameters
    ----------
    table
        :func:`wavetime.pipeline.tau_models.step_invariance_table` rows.
    title
        Figure title.
    """
    who = "tau_steps_plot input"
    title = _check_title(title, who)
    df = _require_frame(table, ("dataset", "model", "step_s", "alpha", "kappa"), who)
    fig = _new_figure(9.0, 3.8)
    axes = fig.subplots(1, 2, squeeze=False)[0]
    datasets = sorted(str(d) for d in pd.unique(df["dataset"]))
    markers = {"iou": "o", "ou": "s", "ouf": "^"}
    for j, par in enumerate(("alpha", "kappa")):
        ax = axes[j]
        for i, ds in enumerate(datasets):
            for m, mk in markers.items():
                g = df[(df["dataset"] == ds) & (df["model"] == m)].sort_values("step_s")
                v = g[par].to_numpy(float)
                if not np.any(np.isfinite(v) & (v > 0)):
                    continue
                lo = v - g[f"{par}_q25"].to_numpy(float)
                hi = g[f"{par}_q75"].to_numpy(float) - v
                ax.errorbar(
                    g["step_s"].to_numpy(float),
                    v,
                    yerr=np.vstack([lo, hi]),
                    color=_color(i),
                    marker=mk,
                    ms=4,
                    lw=1.0,
                    capsize=2,
                    label=f"{ds}: {m}",
                )
        ax.set_xscale("log")
        ax.set_yscale("log")
        sym = "α (ξ's rate)" if par == "alpha" else "κ (τ̃'s rate)"
        _style(ax, "model step (s)", f"{sym} (1/s)", None)
        _legend(ax)  # each panel: ou has a κ but no α
    _suptitle(fig, title)
    return _freeze_layout(fig)
