"""Ensemble CRPS and coverage (issue 19) against properscoring; sigma_v(n) and its shape."""

from __future__ import annotations

import numpy as np
import pytest

from wavetime.model import StochasticNewellParams, simulate_platoon
from wavetime.prediction import (
    Platoon,
    band_cover,
    crps_ensemble,
    growth_exponent,
    growth_shape,
    observed_growth,
)


def test_crps_matches_properscoring():
    ps = pytest.importorskip("properscoring")
    rng = np.random.default_rng(0)
    ens = rng.normal(size=(200, 300)) * rng.uniform(0.5, 2.0, size=300)
    obs = rng.normal(size=300) * 1.5
    np.testing.assert_allclose(crps_ensemble(obs, ens), ps.crps_ensemble(obs, ens.T), rtol=1e-10)
    # a one-member ensemble scores its absolute error
    np.testing.assert_allclose(crps_ensemble(obs, ens[:1]), np.abs(obs - ens[0]), rtol=1e-12)


def test_band_cover_is_nominal_for_the_true_distribution():
    rng = np.random.default_rng(1)
    ens = rng.normal(size=(200, 20000))
    c50, c90 = band_cover(rng.normal(size=20000), ens)
    assert c50.mean() == pytest.approx(0.5, abs=0.02)
    assert c90.mean() == pytest.approx(0.9, abs=0.015)


def test_growth_shape_classifies_concave_linear_convex():
    n = np.arange(0, 11, dtype=float)
    rng = np.random.default_rng(2)
    for power, shape in ((0.5, "concave"), (1.0, "linear"), (1.6, "convex")):
        sd = np.r_[0.2, n[1:] ** power]
        boot = sd * np.exp(rng.normal(0, 0.02, size=(300, sd.size)))
        assert growth_exponent(sd) == pytest.approx(power)
        g = growth_shape("r", "observed", sd, boot)
        assert g.shape == shape and g.exponent_low < power < g.exponent_high
        assert g.sqrt_n_ratio == pytest.approx(np.sqrt(10))


@pytest.mark.slow
def test_observed_growth_finds_sqrt_n_in_the_papers_model():
    """Truth from the theorem (eq. 26): behind a constant-speed leader sigma_v grows as sqrt(n)."""
    p = StochasticNewellParams.from_paper_table3()
    sim = simulate_platoon(11.1111, 10, p, n_runs=6, seed=4, duration_s=700.0)
    keep = sim.time_s >= 100.0
    platoons = [
        Platoon(
            f"r{r}", sim.time_s[keep], sim.position_m[r][:, keep], sim.speed_mps[r][:, keep], 0.1
        )
        for r in range(6)
    ]
    rows, shapes = observed_growth(platoons, block_s=20.0, n_boot=200, rng=np.random.default_rng(3))
    pooled = shapes[-1]
    assert pooled.run == "pooled"
    assert pooled.exponent == pytest.approx(0.5, abs=0.12)
    assert pooled.shape == "concave"
    sd = {r.position: r for r in rows if r.run == "pooled"}
    theory = np.sqrt(10) * p.w_mps * p.sigma_tilde_s
    assert sd[11].sd_mps == pytest.approx(theory, rel=0.2)
    assert sd[11].sd_low_mps < sd[11].sd_mps < sd[11].sd_high_mps
