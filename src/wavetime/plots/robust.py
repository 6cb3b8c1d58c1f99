"""The Δt diagnostic figure (docs/ALPHA.md, "What α measures"): α and σ of eq. 14-16 against Δt."""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from ._shared import (
    OKABE_ITO,
    _check_title,
    _color,
    _finish,
    _legend,
    _new_figure,
    _require_frame,
    _style,
)

_LABELS = {"alpha": ("α", "1/s"), "sigma": ("σ", "1/√s")}


def ou_by_interval_plot(summary: pd.DataFrame, title: str) -> Figure:
    """α(Δt) and σ(Δt) of the paper's Vasicek fit (eq. 14-16) per dataset: median over series
    with the interquartile band, and the robust fit's median as a marker at its Δt.

    A true OU process sampled directly has the same α at every Δt. Here ξ = Δτ̃/Δt is a time
    average of the OU, so even an exact integrated OU gives an α that falls with Δt
    (``wavetime.stats.naive_alpha``); data processing adds the short-lag content that makes α
    at 0.1 s measure the smoothing and the noise. The robust marker is the integrated-OU fit
    with measurement error, which accounts for both.

    Parameters
    ----------
    summary
        :func:`wavetime.pipeline.interval_summary` output.
    title
        Figure title.
    """
    who = "ou_by_interval_plot input"
    title = _check_title(title, who)
    df = _require_frame(
        summary, ("dataset", "estimator", "dt_s", "parameter", "median", "q25", "q75"), who
    )
    fig = _new_figure(9.0, 3.9)
    axes = fig.subplots(1, 2, squeeze=False)[0]
    datasets = sorted(str(d) for d in pd.unique(df["dataset"]))
    for k, par in enumerate(("alpha", "sigma")):
        ax = axes[k]
        for i, ds in enumerate(datasets):
            g = df[(df["dataset"] == ds) & (df["parameter"] == par)]
            naive = g[g["estimator"] != "robust"].sort_values("dt_s")
            col = _color(i)
            if len(naive):
                x = naive["dt_s"].to_numpy(dtype=float)
                ax.fill_between(
                    x,
                    naive["q25"].to_numpy(float),
                    naive["q75"].to_numpy(float),
                    color=col,
                    alpha=0.2,
                    lw=0,
                )
                ax.plot(
                    x,
                    naive["median"].to_numpy(float),
                    color=col,
                    marker="o",
                    ms=3.5,
                    lw=1.2,
                    label=f"{ds}: eq. 14-16 at Δt",
                )
            rob = g[g["estimator"] == "robust"]
            if len(rob):
                ax.errorbar(
                    rob["dt_s"].to_numpy(float),
                    rob["median"].to_numpy(float),
                    yerr=np.vstack(
                        [
                            rob["median"].to_numpy(float) - rob["q25"].to_numpy(float),
                            rob["q75"].to_numpy(float) - rob["median"].to_numpy(float),
                        ]
                    ),
                    color=col,
                    marker="*",
                    ms=10,
                    ls="none",
                    mec=OKABE_ITO["black"],
                    label=f"{ds}: robust (integrated OU)",
                )
        ax.set_xscale("log")
        ax.set_yscale("log")
        sym, unit = _LABELS[par]
        _style(
            ax, "sampling interval Δt (s)", f"{sym} ({unit})", f"({chr(97 + k)}) {sym} against Δt"
        )
    _legend(axes[0])
    return _finish(fig, title)
