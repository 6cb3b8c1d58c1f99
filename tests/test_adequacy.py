"""Adequacy tests, the Δt diagnostic and the bootstrap median (known truths)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wavetime.stats.bootstrap import median_interval
from wavetime.stats.by_interval import naive_alpha, vasicek_by_interval
from wavetime.stats.integrated_ou import simulate_integrated_ou


def test_naive_alpha_formula():
    # notes: α = 0.5, Δ = 1 s: ρ₁ = 0.727, α̂ = 0.32
    assert naive_alpha(0.5, 1.0) == pytest.approx(-math.log(0.727), abs=0.01)
    # small Δ: ρ₁ ≈ 1 − 2αΔ/3 (series of the formula), so the naive α tends to 2α/3, not α
    assert naive_alpha(0.5, 0.001) == pytest.approx(0.5 * 2.0 / 3.0, rel=0.01)


def test_by_interval_follows_rho1():
    tau, _ = simulate_integrated_ou(0.5, 0.0, 0.012, 0.1, 400000, 3)
    tab = vasicek_by_interval(tau, 0.1, (0.5, 1.0, 2.0))
    assert list(tab.columns) == ["dt_s", "alpha", "mu", "sigma", "n_obs", "valid", "status"]
    for _, row in tab.iterrows():
        assert row["valid"]
        assert row["alpha"] == pytest.approx(naive_alpha(0.5, row["dt_s"]), rel=0.08)
    assert tab["alpha"].is_monotonic_decreasing


def test_median_interval_coverage():
    rng = np.random.default_rng(0)
    hits = 0
    for k in range(200):
        x = rng.exponential(1.0, 60)
        r = median_interval(x, 400, seed=k)
        hits += r.low <= math.log(2.0) <= r.high
    assert 0.88 <= hits / 200 <= 0.995
    assert median_interval(np.array([np.nan]), 10, 0).n == 0


def test_adequacy_ou_passes_random_walk_fails():
    from wavetime.stats.adequacy import ljung_box_vasicek, stationarity_agreement
    from wavetime.stats.vasicek import simulate_vasicek

    passes = [
        ljung_box_vasicek(simulate_vasicek(0.5, 0.0, 0.012, 0.1, 3000, s), 0.1).passes
        for s in range(10)
    ]
    assert sum(passes) >= 8
    # KPSS has size 5 %: most, not all, stationary OU series get the verdict
    verdicts = [
        stationarity_agreement(simulate_vasicek(0.5, 0.0, 0.012, 1.0, 3000, s)).verdict
        for s in range(10)
    ]
    assert verdicts.count("stationary") >= 7
    rw = np.cumsum(np.random.default_rng(2).standard_normal(3000))
    r = stationarity_agreement(rw)
    assert r.verdict == "unit root"
    assert not r.adf_rejects and r.kpss_rejects
