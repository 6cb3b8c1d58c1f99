"""tau~ as a linear Gaussian process in the model (issue 19): exact transition, kernel law."""

from __future__ import annotations

import numpy as np
import pytest

from wavetime.model import (
    Leader,
    StochasticNewellParams,
    TauProcess,
    simulate_chain,
    simulate_platoon,
)
from wavetime.stats.integrated_ou import integrated_ou_transition

OUF = TauProcess("ouf", alpha=0.5, kappa=0.08, sigma=0.03)


def test_van_loan_matches_closed_form_iou_and_stationarity():
    # kappa = 0: the closed form of the robust fit (independent derivation)
    f, q = TauProcess("iou", alpha=0.4, sigma=0.02).transition(1.0)
    f_ref, _, q_ref = integrated_ou_transition(0.4, 0.0, 0.02, 1.0)
    np.testing.assert_allclose(f, f_ref, rtol=1e-12)
    np.testing.assert_allclose(q, q_ref, rtol=1e-10)
    # ouf.md: stationary P = diag(sigma^2/(2 a0 a1), sigma^2/(2 a1)) solves P = F P F' + Q
    f, q = OUF.transition(1.0)
    a1, a0 = 0.58, 0.04
    p = np.diag([0.03**2 / (2 * a0 * a1), 0.03**2 / (2 * a1)])
    np.testing.assert_allclose(f @ p @ f.T + q, p, atol=1e-15)
    assert OUF.tau_sd_s() == pytest.approx(np.sqrt(p[0, 0]))
    # complex roots (issue 17 reports the damping rate and the period): a0 = a1^2/4 + omega^2
    osc = TauProcess("ouf", alpha=0.05, kappa=0.05, sigma=0.02, period_s=45.0)
    a0, a1 = osc.car2()
    assert a0 == pytest.approx(0.0025 + (2 * np.pi / 45.0) ** 2) and a1 == pytest.approx(0.1)
    f, q = osc.transition(1.0)
    p = np.diag([0.02**2 / (2 * a0 * a1), 0.02**2 / (2 * a1)])
    np.testing.assert_allclose(f @ p @ f.T + q, p, atol=1e-15)
    # ou: scalar OU transition
    f, q = TauProcess("ou", kappa=0.2, sigma_tau=0.1).transition(2.0)
    assert f[0, 0] == pytest.approx(np.exp(-0.4))
    assert q[0, 0] == pytest.approx(0.01 * (1 - np.exp(-0.8)) / 0.4)


def _tau_series(process, n_runs=60, duration=600.0, seed=5):
    # wide bounds: tau~ of the kernel is the process itself (tau = 1 s steps)
    p = StochasticNewellParams(30.0, 1.0, 1.0, 0.0, 4.0, 60.0, l_veh_m=0.5)
    x = 10.0 * np.arange(0, duration + 1e-9, 0.1)
    sim = simulate_chain(x, [x[0] - 40.0], [10.0], p, n_runs=n_runs, seed=seed, process=process)
    return sim.tau_tilde_s[:, 0, ::10], sim  # at the model nodes


@pytest.mark.slow
def test_kernel_tau_follows_the_ouf_law_of_the_notes():
    tt, sim = _tau_series(OUF)
    y = tt[:, 100:] - tt[:, :1]  # the mean is the follower's tau~_0
    var = OUF.tau_sd_s() ** 2
    assert y.var() == pytest.approx(var, rel=0.15)
    # ouf.md: 1 - rho(h) = 0.22 / 0.47 / 0.76 at h = 5 / 10 / 20 s
    for h, ref in ((5, 0.22), (10, 0.47), (20, 0.76)):
        gam = 0.5 * np.mean((y[:, h:] - y[:, :-h]) ** 2)
        assert gam / var == pytest.approx(ref, abs=0.08)
    # deterministic and bounded
    again = _tau_series(OUF)[1]
    assert np.array_equal(sim.position_m, again.position_m)
    assert (sim.tau_tilde_s >= sim.params.tau_tilde_min_s).all()


def test_bounds_are_kept_and_default_platoon_is_unchanged():
    p = StochasticNewellParams.from_paper_table3()
    big = TauProcess("ouf", alpha=0.5, kappa=0.05, sigma=0.5)
    sim = simulate_platoon(11.0, 4, p, n_runs=10, seed=1, duration_s=200.0, tau_process=big)
    assert sim.tau_tilde_s.min() >= p.tau_tilde_min_s - 1e-12
    assert sim.tau_tilde_s.max() <= p.tau_tilde_max_s + 1e-12
    assert (sim.tau_tilde_s == p.tau_tilde_max_s).any()  # the bound is met and held
    gaps = sim.position_m[:, :-1] - sim.position_m[:, 1:]
    assert gaps.min() >= p.l_veh_m - 1e-9
    # the chain with the walk reproduces simulate_platoon exactly
    t = np.arange(0, 300.01, 0.1)
    v = 10 + 3 * np.sin(2 * np.pi * t / 60)
    x = np.concatenate([[0], np.cumsum(0.5 * (v[1:] + v[:-1]) * 0.1)])
    ref = simulate_platoon(Leader.recorded(t, x), 5, p, n_runs=8, seed=3)
    gap = ref.position_m[0, 0, 0] - ref.position_m[0, 1, 0]
    ch = simulate_chain(
        x,
        x[0] - gap * np.arange(1, 6),
        np.full(5, ref.speed_mps[0, 1, 0]),
        p,
        n_runs=8,
        seed=3,
        tau_tilde0_s=p.tau_tilde0_s,
    )
    assert np.array_equal(ref.position_m, ch.position_m)
    assert np.array_equal(ref.tau_tilde_s, ch.tau_tilde_s)


def test_bad_process_is_a_clear_error():
    from wavetime.errors import WavetimeInputError

    with pytest.raises(WavetimeInputError, match="kappa"):
        TauProcess("ouf", alpha=0.5, sigma=0.1)
    with pytest.raises(WavetimeInputError, match="kind"):
        TauProcess("car3")
