"""The settings of each step: exactly what its outputs depend on (a rule's ``params``).

Each step of the analysis takes one frozen dataclass, built from :class:`Settings` by the
function named after the step; the rule passes :func:`~wavetime.workflow.settings.to_params`
of it as its ``params`` (so a change of any other setting leaves the step's outputs alone)
and its script rebuilds it with :func:`~wavetime.workflow.settings.from_params`. The dict
is also the outputs' ``config_hash``.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field, fields
from typing import Any

from .settings import GA, Adf, ModelBounds, PredictionOptions, Segments, Settings, to_params

__all__ = [
    "BATCH_STEPS",
    "STEP_PRIORITY",
    "AdequacyStep",
    "AdfVasicekStep",
    "BatchStep",
    "NewellStep",
    "OuByIntervalStep",
    "OuRobustStep",
    "PredictionStep",
    "TauModelsDatasetStep",
    "TauModelsStep",
    "TauModelsStepsStep",
    "TrajectoryCalibrationStep",
    "WaveTravelTimeStep",
    "adequacy_step",
    "adf_vasicek_step",
    "batch_step_settings",
    "newell_step",
    "ou_by_interval_step",
    "ou_robust_step",
    "prediction_datasets",
    "prediction_step",
    "tau_models_dataset_step",
    "tau_models_step",
    "tau_models_steps_step",
    "trajectory_calibration_step",
    "wave_travel_time_step",
]


@dataclass(frozen=True)
class NewellStep:
    """Step 2, Newell's (τ, w) by GA per pair (eq. 1-3, 6) and how well eq. 6 identifies w.

    ``seed`` is the config's (each pair's GA seed derives from it, the data set, the run and
    the follower)."""

    tau_bounds_s: tuple[float, float]
    w_bounds_mps: tuple[float, float]
    vmax_mps: float | None
    n_starts: int
    ga: GA
    seed: int
    pool_w: bool = False
    w_profile_points: int = 41

    def calibration(self) -> dict[str, Any]:
        """The GA part alone (what the SSA comparison's Newell fit also uses)."""
        out = to_params(self)
        del out["pool_w"], out["w_profile_points"]
        return out


def newell_step(s: Settings) -> NewellStep:
    n = s.newell
    return NewellStep(
        tau_bounds_s=n.tau_bounds_s,
        w_bounds_mps=n.w_bounds_mps,
        vmax_mps=n.vmax_mps,
        n_starts=n.n_starts,
        ga=n.ga,
        seed=s.seed,
        pool_w=n.pool_w,
        w_profile_points=n.w_profile_points,
    )


@dataclass(frozen=True)
class WaveTravelTimeStep:
    """Step 3, τ̃ and ξ per pair (eq. 4-5), cut into oscillation intervals (section 4) if
    the data set's ``segments`` is ``oscillation`` (``segment_params``: the ``segments``
    section then, else empty)."""

    dt_s: float
    segments: str = "none"
    segment_params: dict[str, float] = field(default_factory=dict)


def wave_travel_time_step(s: Settings, dataset: str) -> WaveTravelTimeStep:
    seg = s.segment_params(dataset)
    return WaveTravelTimeStep(
        dt_s=s.dt_s,
        segments=s.datasets[dataset].segments,
        segment_params=to_params(seg) if seg is not None else {},
    )


@dataclass(frozen=True)
class AdfVasicekStep:
    """Steps 4-5, the ADF test (eq. 7-10) and the Vasicek MLE (eq. 11-16) of each ξ series."""

    dt_s: float
    adf: Adf


def adf_vasicek_step(s: Settings) -> AdfVasicekStep:
    return AdfVasicekStep(dt_s=s.dt_s, adf=s.adf)


@dataclass(frozen=True)
class OuRobustStep:
    """Step 5, the processing-robust OU fit of each τ̃ series (integrated OU + measurement
    error, :func:`wavetime.stats.integrated_ou_mle`), at the pair's w and at the ends of its w
    interval (τ̃ re-extracted there with the same segments)."""

    dt_s: float
    step_s: float
    min_obs: int
    smoothing_s: float | str
    segments: str = "none"
    segment_params: dict[str, float] = field(default_factory=dict)


def ou_robust_step(s: Settings, dataset: str) -> OuRobustStep:
    wave = wave_travel_time_step(s, dataset)
    r = s.ou_robust
    return OuRobustStep(
        dt_s=s.dt_s,
        step_s=r.step_s,
        min_obs=r.min_obs,
        smoothing_s=r.smoothing_s,
        segments=wave.segments,
        segment_params=wave.segment_params,
    )


@dataclass(frozen=True)
class OuByIntervalStep:
    """The Δt diagnostic: the paper's eq. 14-16 of each series at each interval."""

    dt_s: float
    intervals_s: tuple[float, ...]


def ou_by_interval_step(s: Settings) -> OuByIntervalStep:
    return OuByIntervalStep(dt_s=s.dt_s, intervals_s=s.ou_robust.intervals_s)


@dataclass(frozen=True)
class AdequacyStep:
    """The adequacy of the Vasicek model: Ljung-Box on its residuals, the ADF verdict's
    agreement (``regression`` of the ADF test)."""

    dt_s: float
    ljung_box_lags: int
    regression: str


def adequacy_step(s: Settings) -> AdequacyStep:
    return AdequacyStep(
        dt_s=s.dt_s, ljung_box_lags=s.ou_robust.ljung_box_lags, regression=s.adf.regression
    )


@dataclass(frozen=True)
class BatchStep:
    """A per-run step of the analysis run per batch of runs (one rule per data set and
    batch, ``{step}_{dataset}_{k}``, writing ``batches/{step}/{k}.parquet``).

    ``reads`` names the per-run tables the step reads, in the order its function takes
    them: ``canonical`` and the batch tables of earlier steps; ``settings`` builds its
    settings from :class:`Settings` and the data set (``None``: the step takes none)."""

    reads: tuple[str, ...]
    settings: Callable[[Settings, str], Any]


#: the per-run steps 2-5, in order (the science of each: :data:`wavetime.pipeline.batch.RUN_STEPS`)
@dataclass(frozen=True)
class TauModelsStep:
    """Issue 17, which process τ̃ follows: every member of :mod:`wavetime.tau_models` fitted to
    each τ̃ series (with the follower's speed if ``speed``) and one selected."""

    dt_s: float
    step_s: float
    smoothing_s: float | str
    min_obs: int
    speed: bool


def tau_models_step(s: Settings) -> TauModelsStep:
    t = s.tau_models
    return TauModelsStep(
        dt_s=s.dt_s,
        step_s=t.step_s,
        smoothing_s=t.smoothing_s,
        min_obs=t.min_obs,
        speed=t.speed,
    )


@dataclass(frozen=True)
class TauModelsStepsStep:
    """Issue 17, step invariance: the plain members at each of ``steps_s`` (the smoothing
    span adopted by ``tau_models`` held)."""

    dt_s: float
    steps_s: tuple[float, ...]
    min_obs: int


def tau_models_steps_step(s: Settings) -> TauModelsStepsStep:
    t = s.tau_models
    return TauModelsStepsStep(dt_s=s.dt_s, steps_s=t.steps_s, min_obs=t.min_obs)


@dataclass(frozen=True)
class TauModelsDatasetStep:
    """Issue 17, the data-set tables: pooled fits, which process (bootstrap of the medians),
    semivariograms (parametric bootstrap; ``seed`` the config's)."""

    dt_s: float
    step_s: float
    n_boot: int
    variogram_boot: int
    seed: int
    pooled_boot: int
    pooled_boot_max_work: int


def tau_models_dataset_step(s: Settings) -> TauModelsDatasetStep:
    t = s.tau_models
    return TauModelsDatasetStep(
        dt_s=s.dt_s,
        step_s=t.step_s,
        n_boot=t.n_boot,
        variogram_boot=t.variogram_boot,
        seed=s.seed,
        pooled_boot=t.pooled_boot,
        pooled_boot_max_work=t.pooled_boot_max_work,
    )


#: Snakemake ``priority`` of each step's jobs (rules ``{step}_<dataset>_<k>``, batch.smk): on
#: few cores the ready job with the longest chain of work still ahead of it runs first
#: (critical path first), so that the long steps of the last batch do not run alone at the
#: end while a core idles. The chains, from the job CPU per NGSIM pair of
#: ``bench_scaling.py --ngsim`` (ms): newell 14 → wave_travel_time 6 → tau_models 31 →
#: tau_models_steps 15, beside ou_robust 16, adf_vasicek 10, adequacy and ou_by_interval (a
#: few each). Only the order in which ready jobs start changes: what runs, and every output,
#: is the same (benchmarks/README.md has the wall time before and after).
STEP_PRIORITY: dict[str, int] = {
    "newell": 6,
    "wave_travel_time": 5,
    "tau_models": 4,
    "ou_robust": 3,
    "tau_models_steps": 2,
    "adf_vasicek": 1,
    "adequacy": 1,
    "ou_by_interval": 1,
}

BATCH_STEPS: dict[str, BatchStep] = {
    "newell": BatchStep(("canonical",), lambda s, d: newell_step(s)),
    "wave_travel_time": BatchStep(("canonical", "newell"), wave_travel_time_step),
    "adf_vasicek": BatchStep(("wave_travel_time",), lambda s, d: adf_vasicek_step(s)),
    "ou_robust": BatchStep(("wave_travel_time", "canonical", "newell"), ou_robust_step),
    "ou_by_interval": BatchStep(("wave_travel_time",), lambda s, d: ou_by_interval_step(s)),
    "adequacy": BatchStep(("wave_travel_time",), lambda s, d: adequacy_step(s)),
    "tau_models": BatchStep(
        ("wave_travel_time", "canonical", "newell"), lambda s, d: tau_models_step(s)
    ),
    "tau_models_steps": BatchStep(
        ("wave_travel_time", "tau_models"), lambda s, d: tau_models_steps_step(s)
    ),
}


def batch_step_settings(s: Settings, step: str, dataset: str) -> Any:
    """The settings of one batch step for one data set."""
    return BATCH_STEPS[step].settings(s, dataset)


@dataclass(frozen=True)
class TrajectoryCalibrationStep:
    """Figs. 12-13, the stochastic trajectory calibration of one run's pairs (eq. 28-29);
    which data sets are calibrated is the rule's inputs, not a setting of the step."""

    n_runs: int
    bounds: ModelBounds
    ga: GA


def trajectory_calibration_step(s: Settings) -> TrajectoryCalibrationStep:
    t = s.trajectory_calibration
    return TrajectoryCalibrationStep(n_runs=t.n_runs, bounds=t.bounds, ga=t.ga)


@dataclass(frozen=True, kw_only=True)
class PredictionStep(PredictionOptions):
    """Issue 19's prediction of one platoon data set: the ``prediction`` section less its
    ``datasets`` (:class:`PredictionOptions`), the config's seed and ``dt_s``,
    ``model.l_veh_m``, and the data set's oscillation-interval settings (``segments`` for a
    ``segments: oscillation`` data set, else None). The script builds
    :class:`wavetime.prediction.PredictionSettings` from it."""

    seed: int
    dt_s: float
    l_veh_m: float
    segments: Segments | None = None


def prediction_datasets(s: Settings) -> list[str]:
    """The platoon data sets of ``prediction.datasets`` that the config reads."""
    return [d for d in s.prediction.datasets if d in s.datasets]


def prediction_step(s: Settings, dataset: str) -> PredictionStep:
    options = {f.name: getattr(s.prediction, f.name) for f in fields(PredictionOptions)}
    return PredictionStep(
        **options,
        seed=s.seed,
        dt_s=s.dt_s,
        l_veh_m=s.model.l_veh_m,
        segments=s.segment_params(dataset),
    )
