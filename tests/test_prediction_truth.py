"""Truth first (issue 19): on platoons simulated from each model with known parameters, the
scores rank the generating model first and its bands cover the truth at their nominal rate."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from wavetime.model import LavalParams, StochasticNewellParams, TauProcess, simulate_chain
from wavetime.prediction import FollowerScore, ModelSpec, Platoon, frame, score_simulation

pytestmark = pytest.mark.slow  # ~40 platoons x 5 models x R = 200

DT, DURATION, N_F = 0.1, 240.0, 4


def _params(sigma_tilde: float = 0.0) -> StochasticNewellParams:
    return StochasticNewellParams(20.0, 1.5, 1.0, sigma_tilde, 2.0, 3.0)


SPECS = [
    ModelSpec("walk", _params(0.03)),
    ModelSpec("ouf", _params(), TauProcess("ouf", alpha=0.5, kappa=0.1, sigma=0.05)),
    ModelSpec("iou", _params(), TauProcess("iou", alpha=0.3, sigma=0.02)),
    ModelSpec("laval", _params(), laval=LavalParams(20.0)),
    ModelSpec("newell", _params()),
]


def _leader() -> np.ndarray:
    t = np.arange(0, DURATION + 1e-9, DT)
    v = np.clip(12.0 + 6.0 * np.sin(2 * np.pi * t / 50.0), 0.0, None)
    return np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * DT)])


def _truth(spec: ModelSpec, seed: int) -> Platoon:
    xl = _leader()
    v0 = (xl[1] - xl[0]) / DT
    gap = v0 * spec.params.tau_s + spec.params.w_mps * spec.params.tau_s
    sim = simulate_chain(
        xl,
        xl[0] - gap * np.arange(1, N_F + 1),
        np.full(N_F, v0),
        spec.params,
        n_runs=1,
        seed=seed,
        process=spec.process,
        laval=spec.laval,
    )
    return Platoon(f"{spec.name}{seed}", sim.time_s, sim.position_m[0], sim.speed_mps[0], DT)


@pytest.fixture(scope="module")
def scores() -> pd.DataFrame:
    from wavetime.prediction import simulate_model

    rows: list[FollowerScore] = []
    for truth in SPECS:
        for seed in range(12):
            platoon = _truth(truth, 1000 + seed)
            for cand in SPECS:
                sim = simulate_model(platoon, cand, 200, seed=7 + seed)
                got, _, _ = score_simulation(platoon, cand.name, sim, score_step_s=1.0)
                rows += [FollowerScore(**{**r.__dict__, "run": truth.name}) for r in got]
    return frame(rows, FollowerScore)


@pytest.mark.parametrize("truth", [s.name for s in SPECS])
def test_generating_model_ranks_first(scores, truth):
    mine = scores[scores["run"] == truth]
    for score in ("crps_position_m", "crps_speed_mps"):
        means = mine.groupby("model")[score].mean()
        assert means.idxmin() == truth, (score, means.round(4).to_dict())


@pytest.mark.parametrize("truth", [s.name for s in SPECS if s.name != "newell"])
def test_generating_model_covers_at_nominal_rate(scores, truth):
    mine = scores[(scores["run"] == truth) & (scores["model"] == truth)]
    assert mine["cover50"].mean() == pytest.approx(0.5, abs=0.10)
    assert mine["cover90"].mean() == pytest.approx(0.9, abs=0.10)
