"""Does the stochastic model predict real platoons? Probabilistic validation (issue 19).

The stochastic model (sections 5-7) is checked in simulation only; this subpackage asks whether the
stochastic Newell model, with parameters estimated from a data set, predicts what that data
set's platoons do - driven by the real leader, parameters from the other runs
(leave-one-run-out), scored by proper scores:

* :mod:`~wavetime.prediction.growth` - sigma_v(n), the speed standard deviation by platoon
  position, per run and pooled, bootstrap bands, growth shape against the sqrt(n) of eq. 26;
* :mod:`~wavetime.prediction.estimate` - the six models (the paper's Table 3; the same with
  the data's iou fit; with tau~ following issue 17's selected process; Laval, Toth & Zhou
  2014, estimated and as published; deterministic Newell) and their leave-one-run-out
  parameters;
* :mod:`~wavetime.prediction.scores` - ensemble CRPS and band coverage;
* :mod:`~wavetime.prediction.predict` - the driver, :func:`predict_dataset`;
* :mod:`~wavetime.prediction.tables` - the per-data-set table (medians, bootstrap intervals).

Result rows are frozen dataclasses; table columns come from their fields
(:mod:`~wavetime.prediction._results`).
"""

from __future__ import annotations

from ._results import (
    FollowerScore,
    GrowthShape,
    ModelParams,
    ModelSummary,
    SpeedSd,
    columns,
    frame,
    units,
)
from .estimate import ModelSpec, estimate_models
from .growth import (
    block_bootstrap_sd,
    growth_exponent,
    growth_exponents,
    growth_shape,
    observed_growth,
    pooled_sd,
    speed_sd,
)
from .platoons import Platoon
from .predict import BAND_QUANTILES, Prediction, predict_dataset, score_simulation, simulate_model
from .scores import band_cover, crps_ensemble, score_series
from .settings import MODEL_NAMES, PredictionSettings
from .tables import summarise_scores

__all__ = [
    "BAND_QUANTILES",
    "MODEL_NAMES",
    "FollowerScore",
    "GrowthShape",
    "ModelParams",
    "ModelSpec",
    "ModelSummary",
    "Platoon",
    "Prediction",
    "PredictionSettings",
    "SpeedSd",
    "band_cover",
    "block_bootstrap_sd",
    "columns",
    "crps_ensemble",
    "estimate_models",
    "frame",
    "growth_exponent",
    "growth_exponents",
    "growth_shape",
    "observed_growth",
    "pooled_sd",
    "predict_dataset",
    "score_series",
    "score_simulation",
    "simulate_model",
    "speed_sd",
    "summarise_scores",
    "units",
]
