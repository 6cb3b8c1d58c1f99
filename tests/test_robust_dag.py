"""End to end through the DAG (issue 8): synthetic platoons built from the paper's own
definitions, with known α, σ, go through ingest → Newell GA (the pipeline's own w) → τ̃ → the
robust OU fit; the robust medians must sit within 15 % of the truth and the 95 % intervals must
cover the true α for at least 80 % of the series, in four variants: clean, 5 mm white position
noise, positions smoothed by a 1 s centred moving average, and a slower process (α = 0.25).

The generator (``wavetime.synthetic``) is checked independently in tests/test_synthetic.py:
its τ̃ is what ``wavetime.wave.wave_travel_time`` extracts from its positions with the true w.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest
from test_workflow import make_workdir, run_datasets

from wavetime.synthetic import synthetic_platoon, write_tidy_csv

pytestmark = [pytest.mark.integration, pytest.mark.slow]

SIGMA = 0.012
VARIANTS = {
    # name: (alpha, position noise m, smoothing s)
    "clean": (0.5, 0.0, 0.0),
    "noise5mm": (0.5, 0.005, 0.0),
    "smooth1s": (0.5, 0.0, 1.0),
    "slow": (0.25, 0.0, 0.0),
}
N_RUNS, N_FOLLOWERS = 4, 5  # 20 series per variant


@pytest.fixture(scope="module")
def robust_results(tmp_path_factory):
    work = make_workdir(tmp_path_factory.mktemp("robust_dag"))
    datasets = {}
    for v, (alpha, noise, smooth) in VARIANTS.items():
        folder = work / "data" / "synthetic" / v
        folder.mkdir(parents=True)
        for r in range(N_RUNS):
            sim = synthetic_platoon(
                n_followers=N_FOLLOWERS,
                duration_s=300.0,
                alpha=alpha,
                sigma=SIGMA,
                tau0_s=2.0,
                w_mps=5.0,
                position_noise_m=noise,
                smooth_s=smooth,
                seed=np.random.SeedSequence([20261215, r, len(v)]),
                run=f"{v}_{r}",
            )
            write_tidy_csv(sim.trajectories, folder / f"{v}_{r}.csv")
        datasets[v] = {
            "format": "tidy",
            "path": f"data/synthetic/{v}",
            "pattern": "*.csv",
            "segments": "none",
        }
    targets = [f"results-smoke/{v}/ou_robust.parquet" for v in VARIANTS]
    run_datasets(work, datasets, targets, timeout=1500)
    return {v: pd.read_parquet(work / t) for v, t in zip(VARIANTS, targets, strict=True)}


@pytest.mark.parametrize("variant", list(VARIANTS))
def test_robust_alpha_sigma_recovered_through_the_dag(robust_results, variant):
    alpha = VARIANTS[variant][0]
    df = robust_results[variant]
    assert len(df) == N_RUNS * N_FOLLOWERS
    ok = df[df["valid"]]
    assert len(ok) >= 0.9 * len(df), df["status"].value_counts()
    assert np.median(ok["alpha"]) == pytest.approx(alpha, rel=0.15)
    assert np.median(ok["sigma"]) == pytest.approx(SIGMA, rel=0.15)
    covered = (ok["alpha_low"] <= alpha) & (alpha <= ok["alpha_high"])
    assert covered.mean() >= 0.8, covered.mean()
