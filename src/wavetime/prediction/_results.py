"""Result types of :mod:`wavetime.prediction`; table columns come from their fields, here only.

Each output row is a frozen dataclass whose fields carry unit and meaning
(:func:`wavetime.results.col`), and a table's columns are :func:`wavetime.results.columns` of
its row type, its Parquet ``units`` :func:`wavetime.results.units`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Any

import pandas as pd

from ..results import col, columns, units

__all__ = [
    "FollowerScore",
    "GrowthShape",
    "ModelParams",
    "ModelSummary",
    "SpeedSd",
    "columns",
    "frame",
    "units",
]


def frame(rows: Iterable[Any], cls: type) -> pd.DataFrame:
    """A table of ``cls`` rows (the columns of ``cls`` even when there are no rows)."""
    recs = [dataclasses.asdict(r) for r in rows]
    return pd.DataFrame.from_records(recs, columns=columns(cls))


@dataclass(frozen=True)
class SpeedSd:
    """sigma_v(n): the speed standard deviation at one platoon position (one run or pooled)."""

    run: str = col(doc="run, '{run}@{start}-{end}s' (an interval), 'pooled', 'pooled intervals'")
    position: int = col(doc="platoon position (1 = the leader)")
    sd_mps: float = col("m/s", "standard deviation over time of the speed (ddof 0)")
    sd_low_mps: float = col("m/s", "bootstrap 5 % quantile (runs: block bootstrap in time)")
    sd_high_mps: float = col("m/s", "bootstrap 95 % quantile")
    source: str = col(doc="'observed' or the model name")


@dataclass(frozen=True)
class GrowthShape:
    """How sigma_v(n) grows along the followers: ``sd ~ c n^p`` with ``n`` = position - 1."""

    run: str = col(doc="run identifier or 'pooled'")
    source: str = col(doc="'observed' or the model name")
    exponent: float = col(doc="p of the log-log least-squares fit over followers n = 1..N")
    exponent_low: float = col(doc="5 % quantile of p: observed, bootstrap; a model, its runs")
    exponent_high: float = col(doc="95 % quantile of p (as exponent_low)")
    shape: str = col(doc="no growth (interval reaches 0), concave (< 1), convex (> 1), linear")
    growth_ratio: float = col(doc="sd at the last follower / sd at the first")
    sqrt_n_ratio: float = col(doc="the ratio eq. 26 gives, sqrt(N)")
    n_followers: int = col(doc="followers N")


@dataclass(frozen=True)
class FollowerScore:
    """Scores of one model's ensemble for one follower (issue 19)."""

    run: str = col(doc="run identifier")
    follower: int = col(doc="platoon position of the follower (2 = first follower)")
    model: str = col(doc="model name")
    crps_position_m: float = col("m", "time mean of the ensemble CRPS of the position")
    crps_speed_mps: float = col("m/s", "time mean of the ensemble CRPS of the speed")
    cover50: float = col(doc="share of samples whose position is in the central 50 % band")
    cover90: float = col(doc="share of samples whose position is in the central 90 % band")
    cover50_speed: float = col(doc="the same for the speed, 50 % band")
    cover90_speed: float = col(doc="the same for the speed, 90 % band")
    sd_pred_mps: float = col("m/s", "predicted sigma_v: mean over runs of the speed sd")
    sd_obs_mps: float = col("m/s", "observed sigma_v of this follower")
    sd_error_mps: float = col("m/s", "sd_pred_mps - sd_obs_mps")
    n_samples: int = col(doc="samples scored")


@dataclass(frozen=True)
class ModelSummary:
    """One model's scores over a data set: medians with bootstrap intervals."""

    model: str = col(doc="model name")
    score: str = col(doc="score column of platoon_scores")
    median: float = col(doc="median over the data set's followers")
    low: float = col(doc="bootstrap 2.5 % quantile of the median (followers resampled)")
    high: float = col(doc="bootstrap 97.5 % quantile")
    n_followers: int = col(doc="followers scored")
    rank: int = col(doc="rank of the model on this score (1 = best)")


@dataclass(frozen=True)
class ModelParams:
    """The parameters a model was run with for one held-out run (leave-one-run-out)."""

    run: str = col(doc="held-out run")
    model: str = col(doc="model name")
    tau_s: float = col("s", "model step tau")
    w_mps: float = col("m/s", "wave speed w")
    l_veh_m: float = col("m", "vehicle length (tau~_min = L/w)")
    tau_tilde_max_s: float = col("s", "upper bound of tau~")
    vmax_mps: float = col("m/s", "free-flow speed of eq. 17 (Laval: u)")
    a_mps2: float = col("m/s^2", "acceleration of eq. 20")
    sigma_tilde_s: float = col("s", "walk noise sigma~ (eq. 19, A11)")
    process: str = col(doc="tau~ law: walk, iou, ou, ouf, or laval / none")
    alpha: float = col("1/s", "rate of xi")
    kappa: float = col("1/s", "mean reversion of tau~")
    sigma: float = col("1/sqrt(s)", "xi noise (sigma_tau for ou)")
    beta_per_s: float = col("1/s", "Laval's beta")
    sigma_tilde_laval: float = col(doc="Laval's sigma~")
    note: str = col(doc="where the values came from")
