"""Issue 19's prediction step applied to one platoon data set: tables in, tables out.

:func:`prediction_tables` reads nothing: it takes the data set's canonical runs and fits,
runs :func:`wavetime.prediction.predict_dataset` and returns the tables the workflow writes:

* ``speed_sd_by_position`` - ``run, position, sd_mps, sd_low_mps, sd_high_mps, source``
  (observed per run and pooled; each model's predicted sigma_v per run and pooled);
* ``platoon_scores`` - ``run, follower, model, crps_position_m, crps_speed_mps, cover50,
  cover90, ...`` (:class:`wavetime.prediction.FollowerScore`);
* ``growth`` - the growth shape of every sigma_v curve;
* ``params`` - the parameters each model ran with for each held-out run;
* ``summary`` - models x scores: medians with bootstrap intervals and ranks (the table);
* ``bands`` - the figure's example run: each model's speed quantiles per follower.

Runs excluded at ingest (an empty canonical table) are left out; a data set without a usable
run gives empty tables with their columns.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
import pandas as pd

from ..meta import derive_seed
from ..prediction import (
    FollowerScore,
    GrowthShape,
    ModelParams,
    ModelSummary,
    Platoon,
    PredictionSettings,
    SpeedSd,
    frame,
    predict_dataset,
    summarise_scores,
)

__all__ = ["prediction_tables"]


def prediction_tables(
    canon: Mapping[str, pd.DataFrame],
    newell: pd.DataFrame,
    robust: pd.DataFrame,
    tau_models: pd.DataFrame | None,
    settings: PredictionSettings,
    *,
    segments: Mapping[str, float] | None = None,
    threads: int | None = None,
) -> dict[str, pd.DataFrame]:
    """The prediction tables of one data set (module docstring).

    Parameters
    ----------
    canon
        ``{path or run: canonical table}`` of the data set's runs (sorted by key).
    newell, robust, tau_models
        ``newell.parquet``, ``ou_robust.parquet`` and ``tau_models.parquet`` (None when the
        τ̃ model comparison is not part of the run).
    settings
        :class:`~wavetime.prediction.PredictionSettings`.
    segments
        The config ``segments`` section for a data set cut into oscillation intervals (None
        otherwise): sigma_v(n) is then reported per interval too.
    threads
        numba threads.
    """
    platoons = [
        Platoon.from_canonical(df, settings.dt_s, str(key))
        for key, df in sorted(canon.items())
        if len(df)
    ]
    if not platoons:
        empty = {
            "speed_sd_by_position": SpeedSd,
            "platoon_scores": FollowerScore,
            "growth": GrowthShape,
            "params": ModelParams,
            "summary": ModelSummary,
        }
        out = {k: frame([], cls) for k, cls in empty.items()}
        out["bands"] = pd.DataFrame()
        return out
    pred = predict_dataset(
        platoons, newell, robust, tau_models, settings, segments=segments, threads=threads
    )
    scores = frame(pred.scores, FollowerScore)
    rng = np.random.default_rng(derive_seed(settings.seed, "prediction-table"))
    return {
        "speed_sd_by_position": frame(pred.speed_sd, SpeedSd),
        "platoon_scores": scores,
        "growth": frame(pred.growth, GrowthShape),
        "params": frame(pred.params, ModelParams),
        "summary": frame(summarise_scores(scores, n_boot=settings.n_boot, rng=rng), ModelSummary),
        "bands": pred.bands,
    }
