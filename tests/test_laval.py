"""Laval, Toth & Zhou (2014): the published implementation and an independent derivation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from wavetime.model import LavalParams, StochasticNewellParams, estimate_laval, simulate_chain

U, BETA, ST, TAU = 25.0, 0.07, 0.11, 1.0


def test_step_displacement_matches_autopysta():
    """autopysta's newell_random_acceleration (PyPI), one free step from speed v0, dt = tau."""
    ap = pytest.importorskip("autopysta")
    ap.Clock.set_dt(TAU)
    # u, w, kj with tau = 1 / (kj w) = 1 s; the model keeps a raw pointer to its params (and
    # the trajectory to its point): both must stay referenced while it runs
    params = ap.p_newell_random_acceleration(U, 5.0, 0.2, ST, BETA)
    model = ap.newell_random_acceleration(params)
    ap.RandomGenerator.init(12345)
    ours = LavalParams(U, BETA, ST)
    keep = []
    for v0 in (5.0, 15.0, 25.0):
        start = ap.Point(0.0, 100.0, v0, 0.0, 1)
        traj = ap.Trajectory(start)
        keep += [start, traj]
        xi = np.array([model.new_point(None, traj).X() - 100.0 for _ in range(20000)])
        mean = float(ours.displacement_mean(v0, TAU))
        sd = ours.displacement_sd(TAU)
        assert xi.mean() == pytest.approx(mean, abs=4 * sd / math.sqrt(xi.size) + 1e-4)
        assert xi.std() == pytest.approx(sd, rel=0.03)


def _free_platoon(n_runs=400, n_steps=80, v0=10.0, seed=3):
    # a leader far ahead and fast: the follower stays on its free branch
    p = StochasticNewellParams(40.0, 1.0, TAU, 0.0, 2.0, 3.0)
    x = 1000.0 + 40.0 * np.arange(0, n_steps * TAU + 1e-9, 0.1)
    lv = LavalParams(U, BETA, ST)
    sim = simulate_chain(x, [0.0], [v0], p, n_runs=n_runs, seed=seed, laval=lv)
    return sim, lv


@pytest.mark.slow
def test_free_flow_speed_mean_and_variance_follow_the_ar1_derivation():
    """Independent derivation: with v_k the step speed, eq. 5a makes v an AR(1),
    v_{k+1} - u = c (v_k - u) + eta_k / tau with c = (1 - e^{-beta tau})/(beta tau) and
    sd(eta) the eq. 5b sd, so E v_k = u + (v0 - u) c^k and
    Var v_k = (sd/tau)^2 (1 - c^{2k}) / (1 - c^2)."""
    sim, lv = _free_platoon()
    c = (1 - math.exp(-BETA * TAU)) / (BETA * TAU)
    s2 = (lv.displacement_sd(TAU) / TAU) ** 2
    for k in (5, 20, 60):
        v = sim.speed_mps[:, 1, round(k * TAU / 0.1)]
        var = s2 * (1 - c ** (2 * k)) / (1 - c**2)
        assert v.mean() == pytest.approx(U + (10.0 - U) * c**k, abs=4 * math.sqrt(var / v.size))
        assert v.var() == pytest.approx(var, rel=0.15)


def test_estimate_laval_recovers_beta_and_sigma_tilde():
    sim, _ = _free_platoon(n_runs=60, n_steps=200, seed=8)
    x = sim.position_m[:, 1, ::10]  # nodes, tau = 1 s
    xi = (x[:, 2:] - x[:, 1:-1]).ravel()
    v = (x[:, 1:-1] - x[:, :-2]).ravel() / TAU
    fit = estimate_laval(xi, v, TAU, U)
    assert fit.status == "ok"
    assert fit.params.beta_per_s == pytest.approx(BETA, rel=0.2)
    assert fit.params.sigma_tilde == pytest.approx(ST, rel=0.1)
    few = estimate_laval(xi[:10], v[:10], TAU, U)
    assert few.status.startswith("published") and few.params.beta_per_s == BETA
