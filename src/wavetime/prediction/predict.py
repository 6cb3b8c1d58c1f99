"""Prediction driven by the real leader, leave-one-run-out, and its scores (issue 19).

For every run of a platoon data set, each model (:mod:`~wavetime.prediction.estimate`, its
parameters from the *other* runs) simulates the run's followers ``R`` times behind the run's
recorded leader from their recorded initial state (:func:`wavetime.model.simulate_chain`); each
follower's ensemble is scored against what it did (:mod:`~wavetime.prediction.scores`) and the
ensemble's sigma_v(n) (mean over the ``R`` runs of each run's speed sd) is set against the
observed one. A data set of one run has no other run to estimate from: it is scored with
its own fits (in-sample), which the ``note`` of its parameter rows says.

Seeds: the normals of (run, model) are ``standard_normals(derive_seed(seed, "prediction",
run, model), ...)``; the bootstrap draws ``default_rng(derive_seed(seed, "prediction-boot"))``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..meta import derive_seed
from ..model import PlatoonSimulation, simulate_chain
from ..wave import oscillation_intervals
from ._results import FollowerScore, GrowthShape, ModelParams, SpeedSd
from .estimate import ModelSpec, estimate_models
from .growth import growth_shape, interval_slices, observed_growth, pooled_sd, speed_sd
from .platoons import Platoon
from .scores import score_series
from .settings import PredictionSettings

#: Run label of sigma_v(n) pooled over the oscillation intervals of all runs.
POOLED_INTERVALS = "pooled intervals"

#: Quantiles of the figure's bands (``q05 .. q95`` columns of :attr:`Prediction.bands`).
BAND_QUANTILES = (0.05, 0.25, 0.5, 0.75, 0.95)


def simulate_model(
    platoon: Platoon, spec: ModelSpec, n_runs: int, seed: int, threads: int | None = None
) -> PlatoonSimulation:
    """``R`` runs of ``spec``'s followers behind ``platoon``'s recorded leader."""
    return simulate_chain(
        platoon.position_m[0],
        platoon.position_m[1:, 0],
        np.maximum(platoon.speed_mps[1:, 0], 0.0),
        spec.params,
        n_runs=n_runs,
        seed=seed,
        dt_s=platoon.dt_s,
        process=spec.process,
        laval=spec.laval,
        threads=threads,
    )


def score_simulation(
    platoon: Platoon, model: str, sim: PlatoonSimulation, score_step_s: float = 0.0
) -> tuple[list[FollowerScore], np.ndarray, np.ndarray]:
    """Per-follower scores of ``sim``, its sigma_v per simulated run ``(R, V)`` and their mean
    by position ``(V,)`` (the predicted sigma_v).

    CRPS and coverage are time means over the samples every ``score_step_s`` (0: every
    sample); sigma_v uses every sample.
    """
    sd_obs = speed_sd(platoon.speed_mps)
    per_run = sim.speed_mps.std(axis=2)
    per_run[:, 0] = sd_obs[0]  # the leader is the recorded one
    sd_pred = per_run.mean(axis=0)
    k = max(1, round(score_step_s / platoon.dt_s)) if score_step_s > 0 else 1
    rows = []
    for i in range(1, platoon.n_vehicles):
        cx, p50, p90 = score_series(platoon.position_m[i, ::k], sim.position_m[:, i, ::k])
        cv, s50, s90 = score_series(platoon.speed_mps[i, ::k], sim.speed_mps[:, i, ::k])
        rows.append(
            FollowerScore(
                platoon.run,
                i + 1,
                model,
                cx,
                cv,
                p50,
                p90,
                s50,
                s90,
                float(sd_pred[i]),
                float(sd_obs[i]),
                float(sd_pred[i] - sd_obs[i]),
                int(platoon.time_s[::k].size),
            )
        )
    return rows, per_run, sd_pred


@dataclass(frozen=True)
class Prediction:
    """Everything the prediction step writes for one data set.

    Attributes
    ----------
    scores
        ``platoon_scores`` rows (:class:`FollowerScore`).
    speed_sd
        ``speed_sd_by_position`` rows: observed (per run and pooled, bootstrap bands) and each
        model's predicted sigma_v (per run, bands 5-95 % over the ``R`` simulated runs; pooled,
        bands by resampling the held-out runs as for the observed).
    growth
        Growth shape of every curve (:class:`GrowthShape`).
    params
        The parameters each model ran with for each held-out run.
    bands
        The figure's example run: per model, follower and 0.5 s sample the speed quantiles of
        :data:`BAND_QUANTILES` and the observed speed.
    """

    scores: list[FollowerScore]
    speed_sd: list[SpeedSd]
    growth: list[GrowthShape]
    params: list[ModelParams]
    bands: pd.DataFrame


def _band_frame(platoon: Platoon, model: str, sim: PlatoonSimulation) -> pd.DataFrame:
    step = max(1, round(0.5 / platoon.dt_s))
    v = sim.speed_mps[:, 1:, ::step]
    q = np.quantile(v, BAND_QUANTILES, axis=0)  # (Q, N, T')
    n_f, n_t = v.shape[1], v.shape[2]
    out = {
        "run": platoon.run,
        "model": model,
        "follower": np.repeat(np.arange(2, n_f + 2), n_t),
        "time_s": np.tile(platoon.time_s[::step], n_f),
        "speed_obs_mps": platoon.speed_mps[1:, ::step].ravel(),
    }
    for qq, arr in zip(BAND_QUANTILES, q, strict=True):
        out[f"q{round(qq * 100):02d}_mps"] = arr.ravel()
    return pd.DataFrame(out)


def _model_sd_rows(run: str, model: str, per_run: np.ndarray, sd: np.ndarray) -> list[SpeedSd]:
    lo, hi = np.quantile(per_run, [0.05, 0.95], axis=0)
    return [
        SpeedSd(run, i + 1, float(sd[i]), float(lo[i]), float(hi[i]), model) for i in range(sd.size)
    ]


def predict_dataset(
    platoons: Sequence[Platoon],
    newell: pd.DataFrame,
    robust: pd.DataFrame,
    tau_models: pd.DataFrame | None,
    settings: PredictionSettings,
    *,
    band_run: str | None = None,
    segments: Mapping[str, float] | None = None,
    threads: int | None = None,
) -> Prediction:
    """Leave-one-run-out prediction and scores of every run of one data set.

    Parameters
    ----------
    platoons
        The data set's runs (:meth:`Platoon.from_canonical`).
    newell, robust, tau_models
        The data set's ``newell.parquet``, ``ou_robust.parquet``, ``tau_models.parquet``
        (None when absent).
    settings
        :class:`PredictionSettings`.
    band_run
        Run whose ensemble bands go to :attr:`Prediction.bands` (default: the first).
    segments
        For a data set cut into oscillation intervals (paper section 4): the keyword arguments
        of :func:`wavetime.wave.oscillation_intervals` (config ``segments``); sigma_v(n) is then
        also reported per interval of the leader's speed and pooled over the intervals.
    threads
        numba threads.
    """
    rng = np.random.default_rng(derive_seed(settings.seed, "prediction-boot"))
    sd_rows, shapes = observed_growth(
        platoons, block_s=settings.block_s, n_boot=settings.n_boot, rng=rng
    )
    cuts = {p.run: _intervals(p, segments) for p in platoons}
    pieces = [s for p in platoons for s in interval_slices(p, cuts[p.run])]
    if pieces:
        piece_rows, piece_shapes = observed_growth(
            pieces,
            block_s=settings.block_s,
            n_boot=settings.n_boot,
            rng=rng,
            pooled_label=POOLED_INTERVALS,
        )
        sd_rows += piece_rows
        shapes += piece_shapes
    piece_curves: dict[str, list[np.ndarray]] = {}
    scores: list[FollowerScore] = []
    params: list[ModelParams] = []
    bands = []
    curves: dict[str, list[np.ndarray]] = {}
    band_run = band_run or (platoons[0].run if platoons else None)
    for k, held in enumerate(platoons):
        others = [p for j, p in enumerate(platoons) if j != k] or [held]
        in_sample = len(platoons) == 1
        runs = {p.run for p in others}

        def rows_of(df: pd.DataFrame | None, runs: set[str] = runs) -> pd.DataFrame | None:
            return None if df is None else df[df["run"].astype(str).isin(runs)]

        specs = estimate_models(
            others,
            rows_of(newell),
            rows_of(robust),
            rows_of(tau_models),
            settings,
        )
        for spec in specs:
            seed = derive_seed(settings.seed, "prediction", held.run, spec.name)
            sim = simulate_model(held, spec, settings.n_runs, seed, threads)
            rows, per_run, sd = score_simulation(held, spec.name, sim, settings.score_step_s)
            scores += rows
            sd_rows += _model_sd_rows(held.run, spec.name, per_run, sd)
            curves.setdefault(spec.name, []).append(sd)
            shapes.append(growth_shape(held.run, spec.name, sd, per_run))
            for piece in interval_slices(held, cuts[held.run]):
                keep = np.isin(held.time_s, piece.time_s)
                pr = sim.speed_mps[:, :, keep].std(axis=2)
                pr[:, 0] = speed_sd(piece.speed_mps)[0]
                psd = pr.mean(axis=0)
                sd_rows += _model_sd_rows(piece.run, spec.name, pr, psd)
                shapes.append(growth_shape(piece.run, spec.name, psd, pr))
                piece_curves.setdefault(spec.name, []).append(psd)
            rec = spec.record(held.run)
            if in_sample:
                rec = ModelParams(**{**rec.__dict__, "note": rec.note + "; in-sample (one run)"})
            params.append(rec)
            if held.run == band_run:
                bands.append(_band_frame(held, spec.name, sim))
    for label, by_model in (("pooled", curves), (POOLED_INTERVALS, piece_curves)):
        _pooled_rows(label, by_model, settings.n_boot, rng, sd_rows, shapes)
    return Prediction(
        scores,
        sd_rows,
        shapes,
        params,
        pd.concat(bands, ignore_index=True) if bands else pd.DataFrame(),
    )


def _intervals(platoon: Platoon, segments: Mapping[str, float] | None) -> list[tuple[float, float]]:
    """The oscillation intervals of the leader's speed (none when the run is one interval)."""
    if not segments:
        return []
    cuts = oscillation_intervals(
        platoon.time_s, platoon.speed_mps[0], **segments, source=platoon.run
    )
    return cuts if len(cuts) > 1 else []


def _pooled_rows(
    label: str,
    by_model: Mapping[str, list[np.ndarray]],
    n_boot: int,
    rng: np.random.Generator,
    sd_rows: list[SpeedSd],
    shapes: list[GrowthShape],
) -> None:
    """Each model's sigma_v pooled over curves (runs or intervals), bands by resampling them."""
    for model, cs in by_model.items():
        sd = pooled_sd(cs)
        pick = rng.integers(0, len(cs), size=(n_boot, len(cs)))
        boot = np.array([pooled_sd([cs[i] for i in row], sd.size) for row in pick])
        lo, hi = np.nanquantile(boot, [0.05, 0.95], axis=0)
        sd_rows += [
            SpeedSd(label, i + 1, float(sd[i]), float(lo[i]), float(hi[i]), model)
            for i in range(sd.size)
        ]
        shapes.append(growth_shape(label, model, sd, boot))
