"""Robustness of Tables 1-2: the analysis steps rerun under a scaled w, other ADF lag rules and
position noise (tables in, tables out)."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from ._shared import _run_of
from .analysis import stationarity_run, wave_travel_time_run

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
    ref = dict(zip(base["parameter"], base["median"], strict=True))
    out["median_change_rel"] = [
        (m - ref.get(p, np.nan)) / abs(ref.get(p, np.nan)) if ref.get(p) else np.nan
        for m, p in zip(out["median"], out["parameter"], strict=True)
    ]
    return out
