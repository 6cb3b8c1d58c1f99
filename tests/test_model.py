"""Tests of wavetime.model: the stochastic Newell model (eq. 17-26), its simulations and kernels."""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd
import pytest
from scipy import stats

from wavetime import model as m
from wavetime.errors import WavetimeInputError

KMH = 1 / 3.6
T3 = m.StochasticNewellParams.from_paper_table3()


# --------------------------------------------------------------------------- helpers
def step_tau_reference(xl_tau, n_f, p, gap, v0, eps):
    """Direct implementation of eq. 17-20 with step tau (independent of the package kernels).

    ``xl_tau`` leader positions at t = k tau; followers start at the equilibrium ``gap`` with
    speed ``v0`` and tau~0 = tau; ``eps[n-1, k]`` is eps_n(k tau) of eq. 19.
    """
    kk = len(xl_tau) - 1
    x = np.zeros((n_f + 1, kk + 1))
    v = np.zeros((n_f + 1, kk + 1))
    tt = np.zeros((n_f, kk + 1))
    x[0] = xl_tau
    x[1:, 0] = xl_tau[0] - gap * np.arange(1, n_f + 1)
    v[1:, 0] = v0
    tt[:, 0] = p.tau_tilde0_s
    events = {"free": 0, "cong": 0, "clip_tt": 0, "no_reverse": 0}
    for k in range(kk):
        for n in range(1, n_f + 1):
            vfree = min(p.vmax_mps, v[n, k] + p.a_mps2 * (1 - v[n, k] / p.vmax_mps) * p.tau_s)
            xf = x[n, k] + vfree * p.tau_s
            xc = x[n - 1, k] - p.w_mps * tt[n - 1, k]
            events["free" if xf < xc else "cong"] += 1
            xn = min(xf, xc)
            if xn < x[n, k]:
                events["no_reverse"] += 1
                xn = x[n, k]
            x[n, k + 1] = xn
            v[n, k + 1] = (xn - x[n, k]) / p.tau_s
            t_new = tt[n - 1, k] + eps[n - 1, k]
            if not (p.tau_tilde_min_s <= t_new <= p.tau_tilde_max_s):
                events["clip_tt"] += 1
            tt[n - 1, k + 1] = min(max(t_new, p.tau_tilde_min_s), p.tau_tilde_max_s)
    return x, v, tt, events


def stop_and_go_positions(dt, duration, v_hi=12.0, period=60.0):
    """Recorded leader: speed oscillates between 0 (with stops) and v_hi."""
    t = np.arange(int(round(duration / dt)) + 1) * dt
    v = np.clip(v_hi * (0.35 + 0.9 * np.sin(2 * np.pi * t / period)), 0, None)
    x = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * dt)])
    return t, x, v


# --------------------------------------------------------------------------- parameters
def test_table3_params_and_derived_quantities():
    p = T3
    assert p.vmax_mps == pytest.approx(80 / 3.6)
    assert (p.a_mps2, p.tau_s, p.sigma_tilde_s, p.s0_m, p.tau_tilde_max_s, p.l_veh_m) == (
        0.5,
        1.1,
        0.055,
        2.0,
        2.5,
        5.0,
    )
    assert p.w_mps == pytest.approx(7.0 / 1.1)
    assert p.tau_tilde_min_s == pytest.approx(5.0 / (7.0 / 1.1))
    assert m.StochasticNewellParams.from_paper_fig11().a_mps2 == 1.0
    assert m.StochasticNewellParams.from_array(p.as_array()) == p


@pytest.mark.parametrize(
    "field,value",
    [
        ("tau_s", 0.0),
        ("vmax_mps", -1.0),
        ("sigma_tilde_s", -0.1),
        ("a_mps2", float("nan")),
        ("tau_tilde_max_s", 0.1),
    ],
)
def test_bad_params_raise_input_error(field, value):
    kw = dataclasses.asdict(T3)
    kw[field] = value
    with pytest.raises(WavetimeInputError, match=field):
        m.StochasticNewellParams(**kw)


def test_speed_std_theory_has_the_w_over_tau_factor():
    n = np.array([0, 1, 4, 24])
    got = m.speed_std_theory(n, T3)
    # sqrt(n) (w/tau) sigma_eps with sigma_eps = tau sigma~  (eq. 23-25, A11)
    expect = np.sqrt(n) * (T3.w_mps / T3.tau_s) * (T3.tau_s * T3.sigma_tilde_s)
    np.testing.assert_allclose(got, expect)
    assert got[2] == pytest.approx(2 * 7.0 / 1.1 * 0.055)
    with pytest.raises(WavetimeInputError):
        m.speed_std_theory([-1], T3)


# --------------------------------------------------------------------------- RNG
def test_snap_and_step_counts_treat_rounded_integers_as_integers():
    from wavetime.model._shared import _ceil_snapped, _n_steps, _snap

    # 0.7 / 0.1 = 6.999999999999999 and 0.3 / 0.1 = 2.9999999999999996 in floating point
    assert 0.7 / 0.1 != 7 and 0.3 / 0.1 != 3
    assert _snap(0.7 / 0.1) == 7.0 and _snap(0.3 / 0.1) == 3.0
    assert _snap(10.5) == 10.5 and _snap(3.0 + 1e-6) == 3.0 + 1e-6
    assert _ceil_snapped(0.3 / 0.1) == 3 and _ceil_snapped(3.0 + 1e-6) == 4
    # 600 s with tau = 1.1 s: 545.45... -> 546 steps; 11 s: exactly 10 steps, not 11
    assert _n_steps(600.0, 1.1) == 546 and _n_steps(11.0, 1.1) == 10
    assert m.tau_steps(600.0, 1.1, 0.1) == 546 and m.tau_steps(1.1, 1.1, 0.1) == 1


def test_standard_normals_are_standard_normal_and_stream_wise():
    n = 100_000
    z = m.standard_normals(11, (4, n))
    assert z.shape == (4, n) and z.dtype == np.float64
    flat = z.ravel()
    assert stats.kstest(flat, "norm").pvalue > 1e-3
    # mean and variance within ~5 standard errors: se(mean) = 1/sqrt(N), se(var) = sqrt(2/N)
    se = 1 / np.sqrt(flat.size)
    assert abs(flat.mean()) < 5 * se and abs(flat.var() - 1) < 5 * np.sqrt(2) * se
    assert abs(stats.kurtosis(flat)) < 5 * np.sqrt(24) * se
    # the tails are there: P(|Z| > 3.5) = 4.65e-4 -> ~186 of 4e5 (Poisson sd ~14)
    assert 120 < (np.abs(flat) > 3.5).sum() < 260
    # rows are independent streams: lag-0 correlation between rows within sampling error
    corr = np.corrcoef(z)[np.triu_indices(4, 1)]
    assert np.abs(corr).max() < 5 / np.sqrt(n)
    # deterministic in the seed, row r the same stream whatever the number of rows
    np.testing.assert_array_equal(m.standard_normals(11, (4, n)), z)
    np.testing.assert_array_equal(m.standard_normals(11, (2, n)), z[:2])
    assert not np.array_equal(m.standard_normals(12, (1, 100)), z[:1, :100])
    # higher dimensions: shape[0] streams of prod(shape[1:]) draws in C order
    np.testing.assert_array_equal(m.standard_normals(11, (4, 10, 10)).reshape(4, 100), z[:, :100])
    assert m.standard_normals(3, (0, 5)).shape == (0, 5)
    with pytest.raises(WavetimeInputError, match="seed"):
        m.standard_normals(-1, (2, 2))


# --------------------------------------------------------------------------- platoon
def test_no_noise_constant_leader_stays_in_equilibrium():
    p = dataclasses.replace(T3, sigma_tilde_s=0.0)
    v = 40 * KMH
    sim = m.simulate_platoon(v, 10, p, n_runs=2, seed=1, duration_s=1200.0)
    assert sim.position_m.shape == (2, 11, 12001)
    assert sim.tau_tilde_s.shape == (2, 10, 12001)
    np.testing.assert_allclose(sim.spacing_m(), v * p.tau_s + p.w_mps * p.tau_s, atol=1e-8)
    np.testing.assert_allclose(sim.speed_mps, v, atol=1e-8)
    np.testing.assert_array_equal(sim.tau_tilde_s, p.tau_s)


def test_no_noise_equilibrium_with_tau_not_a_multiple_of_dt():
    p = dataclasses.replace(T3, sigma_tilde_s=0.0, tau_s=1.15)
    v = 30 * KMH
    sim = m.simulate_platoon(v, 5, p, n_runs=1, seed=1, duration_s=300.0)
    np.testing.assert_allclose(sim.spacing_m(), v * 1.15 + p.w_mps * 1.15, atol=1e-8)
    np.testing.assert_allclose(sim.speed_mps, v, atol=1e-8)


def test_positions_are_continuous_in_tau():
    """tau need not be a multiple of dt; positions depend continuously (Lipschitz) on tau."""
    t, x, _ = stop_and_go_positions(0.1, 200.0)
    z = m.standard_normals(3, (3, 4, len(t) - 1))
    base = m.simulate_platoon(x, 4, T3, n_runs=3, seed=0, common_normals=z).position_m

    def gap(d):
        p = dataclasses.replace(T3, tau_s=1.1 + d)
        return np.abs(
            m.simulate_platoon(x, 4, p, n_runs=3, seed=0, common_normals=z).position_m - base
        ).max()

    g7, g8, g9 = gap(1e-7), gap(1e-8), gap(1e-9)
    assert g9 < 1e-4
    assert g8 / g7 == pytest.approx(0.1, rel=0.05) and g9 / g8 == pytest.approx(0.1, rel=0.05)
    assert gap(0.1) > 0.1


def test_reduces_to_eq_17_19_on_the_tau_grid():
    """The 0.1 s output on t = k tau equals a direct step-tau implementation (same normals),
    and in between it is the linear interpolation (constant speed within a step)."""
    dt, p = 0.1, dataclasses.replace(T3, sigma_tilde_s=0.15, tau_tilde_max_s=1.6)
    mm = 11  # tau / dt
    duration = 220.0
    n_f = 6
    t = np.arange(int(round(duration / dt)) + 1) * dt
    v_lead = np.clip(
        9.0 + 6.0 * np.sin(2 * np.pi * t / 40.0) + 2.0 * np.sin(2 * np.pi * t / 7.0), 0, None
    )
    leader = m.Leader.profile(t, v_lead)
    kk = m.tau_steps(duration, p.tau_s, dt)
    assert kk == 200
    z = m.standard_normals(5, (1, n_f, kk))
    sim = m.simulate_platoon(leader, n_f, p, n_runs=1, seed=0, common_normals=z)
    assert sim.n_tau_steps == kk
    eps = p.tau_s * p.sigma_tilde_s * z[0]  # eq. 19 with A11: std tau sigma~
    xl_tau = sim.position_m[0, 0, ::mm]
    v0 = v_lead[0]
    gap = v0 * p.tau_s + p.w_mps * p.tau_s
    x, v, tt, ev = step_tau_reference(xl_tau, n_f, p, gap, v0, eps)
    # every branch of eq. 18-19 was exercised, including both clips
    assert ev["free"] > 50 and ev["cong"] > 50 and ev["clip_tt"] > 20 and ev["no_reverse"] > 0
    np.testing.assert_allclose(sim.position_m[0, :, ::mm], x, rtol=0, atol=1e-9)
    np.testing.assert_allclose(sim.speed_mps[0, 1:, ::mm], v[1:], rtol=0, atol=1e-9)
    np.testing.assert_allclose(sim.tau_tilde_s[0, :, ::mm], tt, rtol=0, atol=1e-12)
    # between the nodes: linear in time, so the 0.1 s finite difference is the model's speed
    xi = np.stack([np.interp(t, t[::mm], x[n]) for n in range(n_f + 1)])
    np.testing.assert_allclose(sim.position_m[0, 1:], xi[1:], rtol=0, atol=1e-9)
    fd = np.diff(sim.position_m[0, 1:], axis=1) / dt
    np.testing.assert_allclose(fd, sim.speed_mps[0, 1:, 1:], rtol=0, atol=1e-8)


def test_equals_step_tau_model_exactly_when_dt_equals_tau_including_clipping():
    p = dataclasses.replace(T3, tau_s=1.0, sigma_tilde_s=0.3, tau_tilde_max_s=1.4)
    t, x_lead, _ = stop_and_go_positions(1.0, 400.0)
    n_f = 5
    z = m.standard_normals(9, (1, n_f, len(t) - 1))
    sim = m.simulate_platoon(x_lead, n_f, p, n_runs=1, seed=0, dt_s=1.0, common_normals=z)
    eps = p.sigma_tilde_s * p.tau_s * z[0]
    gap = sim.speed_mps[0, 0, 0] * p.tau_s + p.w_mps * p.tau_s
    x, v, tt, ev = step_tau_reference(x_lead, n_f, p, gap, sim.speed_mps[0, 0, 0], eps)
    assert ev["clip_tt"] > 50 and ev["no_reverse"] > 5 and ev["free"] > 20
    np.testing.assert_allclose(sim.position_m[0], x, rtol=0, atol=1e-9)
    np.testing.assert_allclose(sim.tau_tilde_s[0], tt, rtol=0, atol=1e-12)


def test_speed_std_grows_like_sqrt_n_as_the_theorem_says():
    # regime of the theorem: followers stay on the congested branch and tau~ stays inside
    # its bounds (strong a, short horizon), so eq. 23-25 hold exactly
    p = dataclasses.replace(
        T3, a_mps2=3.0, vmax_mps=40.0, sigma_tilde_s=0.02, s0_m=6.0, tau_tilde_max_s=5.0
    )
    n_f, runs = 30, 600
    sim = m.simulate_platoon(40 * KMH, n_f, p, n_runs=runs, seed=4, duration_s=40.0)
    assert (sim.tau_tilde_s <= p.tau_tilde_min_s).mean() < 1e-4
    sd = sim.speed_mps[:, :, 250::20].std(axis=0).mean(axis=1)  # over runs, then over 8 times
    theory = m.speed_std_theory(np.arange(n_f + 1), p)
    assert sd[0] < 1e-9
    ratio = sd[1:] / theory[1:]
    assert np.abs(ratio - 1).max() < 0.12
    assert abs(ratio.mean() - 1) < 0.04
    slope = np.polyfit(np.log(np.arange(1, n_f + 1)), np.log(sd[1:]), 1)[0]
    assert slope == pytest.approx(0.5, abs=0.05)


def test_table3_platoon_std_profile_is_concave_sqrt_n():
    """Fig. 9 setting (leader 40 km/h, Table 3): concave growth close to sqrt(n) w sigma~
    (measured 0.87 x theory at n = 1 to 1.06 x at n = 24: the acceleration cap of eq. 17 and
    the tau~ clipping, absent from the theorem's approximation, bind here)."""
    sim = m.simulate_platoon(40 * KMH, 24, T3, n_runs=150, seed=2, duration_s=300.0)
    sd = sim.speed_mps[:, :, 1000::100].std(axis=0).mean(axis=1)
    ratio = sd[1:] / m.speed_std_theory(np.arange(1, 25), T3)
    assert ratio.min() > 0.8 and ratio.max() < 1.15
    assert (np.diff(sd) > 0).all()
    beta = np.polyfit(np.log(np.arange(1, 25)), np.log(sd[1:]), 1)[0]
    assert 0.45 < beta < 0.65  # concave, close to the theorem's 0.5


def test_never_overlaps_nor_reverses_behind_a_stop_and_go_leader():
    t, x_lead, _ = stop_and_go_positions(0.1, 600.0)
    p = dataclasses.replace(T3, sigma_tilde_s=0.1)
    sim = m.simulate_platoon(m.Leader.recorded(t, x_lead), 12, p, n_runs=20, seed=8)
    assert sim.spacing_m().min() >= p.l_veh_m - 1e-9
    assert np.diff(sim.position_m, axis=2).min() >= -1e-9  # rounding of the interpolation
    assert sim.speed_mps.min() >= 0.0
    tt = sim.tau_tilde_s
    assert tt.min() >= p.tau_tilde_min_s and tt.max() <= p.tau_tilde_max_s
    assert (tt == p.tau_tilde_max_s).any()  # the upper bound was reached and held


def test_recorded_leader_that_stops_is_followed_to_a_standstill():
    dt = 0.1
    t = np.arange(0, 150.0 + dt / 2, dt)
    v = np.where(t < 40, 12.0, np.clip(12.0 - 1.5 * (t - 40), 0, None))
    x = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * dt)])
    # without noise every follower comes to rest at jam spacing w tau = L_veh + s0
    quiet = dataclasses.replace(T3, sigma_tilde_s=0.0)
    sim0 = m.simulate_platoon(m.Leader.recorded(t, x), 6, quiet, n_runs=1, seed=3)
    end = sim0.time_s > 120
    assert np.abs(sim0.speed_mps[:, :, end]).max() < 1e-9
    np.testing.assert_allclose(sim0.spacing_m()[0, :, -1], T3.l_veh_m + T3.s0_m, atol=1e-9)
    # with noise they stop too; the random tau~ only lets them creep (never back) within
    # the bounds of eq. 19: L_veh <= spacing <= w tau~_max
    sim = m.simulate_platoon(m.Leader.recorded(t, x), 6, T3, n_runs=10, seed=3)
    assert np.median(sim.speed_mps[:, 1:, end]) < 0.05
    gaps = sim.spacing_m()[:, :, end]
    assert gaps.min() >= T3.l_veh_m - 1e-9
    assert gaps.max() <= T3.w_mps * T3.tau_tilde_max_s + 1e-9
    assert np.diff(sim.position_m[:, :, end], axis=2).min() >= -1e-9
    # a plain array is the same recorded leader
    sim2 = m.simulate_platoon(x, 6, T3, n_runs=10, seed=3)
    np.testing.assert_array_equal(sim.position_m, sim2.position_m)


def test_standstill_leader_gives_jam_spacing_initially():
    x = np.concatenate([np.zeros(100), np.cumsum(np.full(200, 0.5))])
    sim = m.simulate_platoon(x, 4, T3, n_runs=1, seed=0)
    np.testing.assert_allclose(sim.spacing_m()[0, :, 0], T3.l_veh_m + T3.s0_m)
    sim_j = m.simulate_platoon(8.0, 3, T3, n_runs=1, seed=0, duration_s=5.0, initial="jam")
    np.testing.assert_allclose(sim_j.spacing_m()[0, :, 0], T3.l_veh_m + T3.s0_m)
    assert sim_j.speed_mps[0, 1:, 0].max() == 0.0


def test_seeds_threads_and_common_normals():
    kw = dict(n_runs=8, duration_s=60.0)
    a = m.simulate_platoon(11.0, 5, T3, seed=7, threads=1, **kw)
    b = m.simulate_platoon(11.0, 5, T3, seed=7, threads=2, **kw)
    c = m.simulate_platoon(11.0, 5, T3, seed=8, **kw)
    np.testing.assert_array_equal(a.position_m, b.position_m)
    np.testing.assert_array_equal(a.tau_tilde_s, b.tau_tilde_s)
    assert not np.allclose(a.position_m, c.position_m)
    # the seeded run is the common-normals run with the model's own stream per run
    z = m.standard_normals(7, (8, 5, a.n_tau_steps))
    d = m.simulate_platoon(11.0, 5, T3, seed=123, common_normals=z, **kw)
    np.testing.assert_array_equal(a.position_m, d.position_m)
    # runs are independent: different runs differ
    assert not np.allclose(a.position_m[0], a.position_m[1])


def test_leader_kinds_and_canonical_frame():
    prof = m.simulate_platoon(lambda t: 5.0 + 0.0 * t, 2, T3, n_runs=1, seed=0, duration_s=10.0)
    const = m.simulate_platoon(5.0, 2, T3, n_runs=1, seed=0, duration_s=10.0)
    np.testing.assert_allclose(prof.position_m, const.position_m, atol=1e-9)
    df = const.to_frame()
    assert list(df.columns) == ["run", "vehicle", "time_s", "position_m", "speed_mps"]
    assert len(df) == 3 * 101 and df["vehicle"].min() == 1
    lead = df[df.vehicle == 1]
    np.testing.assert_allclose(lead.position_m, 5.0 * lead.time_s)


@pytest.mark.parametrize(
    "kwargs,match",
    [
        (dict(leader=5.0, n_followers=2, duration_s=None), "duration_s"),
        (dict(leader=5.0, n_followers=0, duration_s=5.0), "n_followers"),
        (dict(leader=5.0, n_followers=2, duration_s=5.0, dt_s=2.0), "tau"),
        (dict(leader=np.zeros((3, 3)), n_followers=2), "leader"),
        (dict(leader=np.arange(20.0), n_followers=2, duration_s=50.0), "duration_s"),
        (
            dict(leader=5.0, n_followers=2, duration_s=5.0, common_normals=np.zeros((1, 2, 3))),
            "common_normals",
        ),
        (dict(leader=5.0, n_followers=2, duration_s=5.0, initial="random"), "initial"),
    ],
)
def test_simulate_platoon_input_errors(kwargs, match):
    kw = dict(n_runs=1, seed=0)
    kw.update(kwargs)
    leader = kw.pop("leader")
    n_f = kw.pop("n_followers")
    with pytest.raises(WavetimeInputError, match=match):
        m.simulate_platoon(leader, n_f, T3, **kw)


# --------------------------------------------------------------------------- population / ARMPSE
def _recorded_pair(seed=0, duration=120.0):
    t, x_lead, _ = stop_and_go_positions(0.1, duration, v_hi=10.0, period=45.0)
    x_lead = x_lead + 100.0
    truth = m.StochasticNewellParams(40 * KMH, 1.5, 0.8, 0.0, 2.5, 1.8)
    sim = m.simulate_platoon(x_lead, 1, truth, n_runs=1, seed=seed)
    return t, x_lead, sim.position_m[0, 1], truth


def test_population_matches_simulate_platoon_single_follower():
    t, x_lead, x_f, _ = _recorded_pair()
    p = dataclasses.replace(T3, tau_s=0.9)
    z = m.standard_normals(1, (4, 1, len(t) - 1))
    sim = m.simulate_platoon(x_lead, 1, p, n_runs=4, seed=0, common_normals=z)
    pa = np.stack([p.as_array(), dataclasses.replace(p, tau_s=1.23).as_array()])
    x0 = sim.position_m[0, 1, 0]
    v0 = sim.speed_mps[0, 1, 0]
    pos, spd = m.simulate_followers_population(
        x_lead, pa, z[:, 0, :], 0.1, x0, v0, tau_tilde0="tau", return_speed=True
    )
    assert pos.shape == (2, 4, len(t))
    np.testing.assert_allclose(pos[0], sim.position_m[:, 1, :], atol=1e-9)
    np.testing.assert_allclose(spd[0], sim.speed_mps[:, 1, :], atol=1e-9)
    # tau~0 from the initial spacing coincides with tau for an equilibrium start
    pos_s = m.simulate_followers_population(x_lead, pa, z[:, 0, :], 0.1, x0, v0)
    np.testing.assert_allclose(pos_s[0], pos[0], atol=1e-8)


def test_armpse_fused_equals_eq_28_29_on_the_materialised_runs():
    t, x_lead, x_f, truth = _recorded_pair()
    rng = np.random.default_rng(0)
    x_obs = x_f + rng.normal(0, 0.2, x_f.size).cumsum() * 0.01
    z = m.standard_normals(2, (5, len(t) - 1))
    pa = np.stack(
        [truth.as_array(), T3.as_array(), dataclasses.replace(truth, sigma_tilde_s=0.03).as_array()]
    )
    got = m.trajectory_armpse_population(x_lead, x_obs, pa, z, 0.1)
    pos = m.simulate_followers_population(x_lead, pa, z, 0.1, x_obs[0], (x_obs[1] - x_obs[0]) / 0.1)
    d = x_lead - x_obs
    d_sim = x_lead[None, None, :] - pos
    mm = len(t) - 1
    rmpse_r = np.sqrt((((d - d_sim) / d) ** 2).sum(axis=2)) / mm  # eq. 28 as printed
    np.testing.assert_allclose(got, rmpse_r.mean(axis=1), rtol=1e-12)  # eq. 29
    # with the window option only t >= 10 s enter
    got10 = m.trajectory_armpse_population(x_lead, x_obs, pa, z, 0.1, eval_from_s=10.0)
    i0 = 100
    r10 = np.sqrt((((d - d_sim) / d)[:, :, i0:] ** 2).sum(axis=2)) / (len(t) - i0 - 1)
    np.testing.assert_allclose(got10, r10.mean(axis=1), rtol=1e-12)


def test_armpse_is_zero_at_the_generating_noise_free_parameters():
    t, x_lead, x_f, truth = _recorded_pair()
    z = m.standard_normals(2, (3, len(t) - 1))
    wrong = dataclasses.replace(truth, tau_s=1.0)
    pa = np.stack(
        [truth.as_array(), wrong.as_array(), [np.nan, 1, 1, 0, 2, 2], [10, 1, 0.05, 0, 2, 2]]
    )  # invalid: NaN, tau < dt
    v0 = (x_f[1] - x_f[0]) / 0.1
    got = m.trajectory_armpse_population(x_lead, x_f, pa, z, 0.1, v0_mps=v0, threads=1)
    assert got[0] < 1e-12
    assert got[1] > 1e-4
    assert np.isinf(got[2:]).all()
    pos = m.simulate_followers_population(x_lead, pa, z, 0.1, x_f[0], v0)
    assert np.isnan(pos[2:]).all()


def test_platoon_statistics_population_matches_materialised_platoons():
    t, x_lead, _ = stop_and_go_positions(0.1, 150.0, v_hi=10.0)
    n_f, runs = 5, 6
    cands = [
        T3,
        dataclasses.replace(T3, tau_s=0.93, sigma_tilde_s=0.08),
        dataclasses.replace(T3, a_mps2=1.5, s0_m=3.0),
    ]
    kmax = m.tau_steps(150.0, 0.93, 0.1)
    z = m.standard_normals(4, (runs, n_f, kmax))
    sd, lp = m.platoon_statistics_population(
        x_lead, np.stack([c.as_array() for c in cands]), z, t_from_s=20.0
    )
    assert sd.shape == (3, n_f + 1) and lp.shape == (3,)
    for j, c in enumerate(cands):
        sim = m.simulate_platoon(x_lead, n_f, c, n_runs=runs, seed=0, common_normals=z)
        w = sim.time_s >= 20.0
        expect = sim.speed_mps[:, :, w].std(axis=2).mean(axis=0)
        np.testing.assert_allclose(sd[j], expect, rtol=1e-9, atol=1e-9)
        assert lp[j] == pytest.approx(sim.platoon_length_m()[:, w].mean(), rel=1e-12)
    bad = m.platoon_statistics_population(x_lead, [np.nan] * 6, z)
    assert np.isnan(bad[0]).all() and np.isnan(bad[1]).all()


def test_population_input_errors():
    x = np.arange(10.0) + 50
    with pytest.raises(WavetimeInputError, match="params_array"):
        m.trajectory_armpse_population(x, x - 10, np.ones((2, 5)), np.zeros((2, 9)), 0.1)
    with pytest.raises(WavetimeInputError, match="normals"):
        m.trajectory_armpse_population(x, x - 10, T3.as_array(), np.zeros((2, 0)), 0.1)
    with pytest.raises(WavetimeInputError, match="normals"):
        m.trajectory_armpse_population(
            np.arange(100.0) + 50, np.arange(100.0) + 40, T3.as_array(), np.zeros((2, 5)), 0.1
        )
    with pytest.raises(WavetimeInputError, match="spacing"):
        m.trajectory_armpse_population(x, x + 1, T3.as_array(), np.zeros((2, 9)), 0.1)


# --------------------------------------------------------------------------- bottleneck
FIG11 = m.StochasticNewellParams.from_paper_fig11()


def _per_vehicle_checks(b, p):
    df = b.to_frame()
    assert np.all(df.groupby("vehicle_id")["position_m"].diff().dropna() >= -1e-9)
    assert df.speed_mps.min() >= 0
    # spacing to the vehicle ahead at each output time (ids are in road order)
    by_t = df.sort_values(["time_s", "vehicle_id"])
    same_t = by_t.time_s.values[1:] == by_t.time_s.values[:-1]
    gaps = by_t.position_m.values[:-1] - by_t.position_m.values[1:]
    assert gaps[same_t].min() >= p.l_veh_m - 1e-9
    return df


@pytest.mark.slow
def test_bottleneck_without_rubbernecking_carries_free_flow():
    b = m.simulate_bottleneck(
        FIG11,
        p_rub=0.0,
        d_rub_mps2=2.25,
        h_rub_s=6.0,
        density_veh_per_km=20.0,
        duration_s=300.0,
        seed=1,
    )
    df = _per_vehicle_checks(b, FIG11)
    late = df[df.time_s > 60]
    assert late.speed_mps.min() > 0.99 * FIG11.vmax_mps
    assert not b.rubbernecked.any()
    assert b.n_exited > 100 and b.queue_final == 0
    # the feed keeps the initial density: ~ k L vehicles on the road
    n_on_road = late.groupby("time_s").size()
    assert n_on_road.between(11, 15).all()
    assert b.n_entered == pytest.approx(20.0 / 1000 * FIG11.vmax_mps * 300.0, abs=2)


def test_rubbernecking_brakes_at_d_rub_for_h_rub_once():
    d, h = 2.25, 6.0
    # a free driver brakes over <= 24.4 m (crossing step) + 91 m (6 s from 22.2 m/s at 2.25
    # m/s^2 in steps of 1.1 s): a 120 m zone lets every driver brake for the whole h_rub
    b = m.simulate_bottleneck(
        FIG11,
        p_rub=1.0,
        d_rub_mps2=d,
        h_rub_s=h,
        zone_length_m=120.0,
        density_veh_per_km=4.0,
        duration_s=400.0,
        seed=2,
        output_dt_s=0.1,
    )
    df = _per_vehicle_checks(b, FIG11)
    crossed = df.groupby("vehicle_id").position_m.agg(["min", "max"])
    crossed = crossed[(crossed["min"] < b.zone_start_m) & (crossed["max"] >= b.zone_start_m)].index
    assert len(crossed) > 10
    assert b.rubbernecked[crossed].all()
    # isolated vehicles (spacing 250 m) lose exactly d_rub * h_rub of speed
    done = df.groupby("vehicle_id").time_s.max() < 390  # left the road before the end
    crossed = [i for i in crossed if done[i]]
    vmin = df[df.vehicle_id.isin(crossed)].groupby("vehicle_id").speed_mps.min()
    np.testing.assert_allclose(vmin, FIG11.vmax_mps - d * h, atol=0.05)
    # flagged from the step of the crossing to the end of the braking: h <= span <= h + tau
    braking = df[df.rubbernecking].groupby("vehicle_id").time_s.agg(lambda s: s.max() - s.min())
    assert braking.between(h - 1e-9, h + FIG11.tau_s).all()
    none = m.simulate_bottleneck(
        FIG11, p_rub=0.0, d_rub_mps2=d, h_rub_s=h, density_veh_per_km=4.0, duration_s=100.0, seed=2
    )
    assert none.speed_mps.min() > 0.99 * FIG11.vmax_mps


def _isolated_rubberneckers(zone_length_m: float) -> tuple[m.BottleneckSimulation, pd.Series]:
    """Every driver rubbernecks (p = 1, Fig. 11c d_rub, h_rub), 250 m apart (nobody binds)."""
    b = m.simulate_bottleneck(
        FIG11,
        p_rub=1.0,
        d_rub_mps2=2.25,
        h_rub_s=6.0,
        zone_length_m=zone_length_m,
        density_veh_per_km=4.0,
        duration_s=300.0,
        seed=2,
        output_dt_s=0.1,
    )
    df = b.to_frame()
    gone = df.groupby("vehicle_id").time_s.max() < 290  # crossed the zone and left the road
    crossed = df.groupby("vehicle_id").position_m.min() < b.zone_start_m
    ids = gone.index[gone & crossed]
    loss = FIG11.vmax_mps - df[df.vehicle_id.isin(ids)].groupby("vehicle_id").speed_mps.min()
    return b, loss


def test_rubbernecking_ends_at_the_zone_end():
    d, tau = 2.25, FIG11.tau_s
    short, loss_short = _isolated_rubberneckers(30.0)
    mid, loss_mid = _isolated_rubberneckers(60.0)
    full, loss_full = _isolated_rubberneckers(120.0)
    assert len(loss_short) > 10 and short.zone_end_m == pytest.approx(short.zone_start_m + 30)
    # nobody is flagged as rubbernecking beyond the zone end
    for b in (short, mid, full):
        df = b.to_frame()
        assert df[df.rubbernecking].position_m.max() <= b.zone_end_m + 1e-9
    # 30 m zone: the crossing step ends <= 24.4 m (vmax tau) into the zone, so the driver
    # brakes for 1 step, at most 2 (after 2 braking steps >= 21.7 + 19.0 m are covered):
    # speed loss in [d tau, 2 d tau], far below d h_rub = 13.5 m/s
    np.testing.assert_array_less(d * tau - 1e-6, loss_short.to_numpy())
    np.testing.assert_array_less(loss_short.to_numpy(), 2 * d * tau + 1e-6)
    # 120 m holds the whole h_rub; a longer zone brakes longer
    np.testing.assert_allclose(loss_full, d * 6.0, atol=0.05)
    assert loss_short.mean() < loss_mid.mean() < loss_full.mean()
    span = {
        z: b.to_frame().query("rubbernecking").groupby("vehicle_id").time_s.agg(np.ptp).mean()
        for z, b in ((30, short), (60, mid), (120, full))
    }
    assert span[30] < span[60] < span[120]


def test_a_driver_that_crosses_the_whole_zone_in_one_step_does_not_rubberneck():
    # 5 m zone, a free driver covers 24.4 m per step: only a crossing step that ends inside
    # the zone (about 5/24.4 of the drivers) starts the braking, which then lasts one step
    b, loss = _isolated_rubberneckers(5.0)
    d_tau = 2.25 * FIG11.tau_s
    braked = loss > 1e-6
    assert 0 < braked.mean() < 0.5
    assert not b.rubbernecked[loss.index[~braked]].any()
    np.testing.assert_allclose(loss[braked], d_tau, atol=1e-6)


@pytest.mark.parametrize("p_rub,d_rub,h_rub", [(0.05, 2.25, 6.0), (0.5, 0.6, 2.0)])
def test_fig11_parameter_sets_run_deterministically(p_rub, d_rub, h_rub):
    kw = dict(
        p_rub=p_rub, d_rub_mps2=d_rub, h_rub_s=h_rub, density_veh_per_km=30.0, duration_s=600.0
    )
    a = m.simulate_bottleneck(FIG11, seed=5, **kw)
    b = m.simulate_bottleneck(FIG11, seed=5, **kw)
    c = m.simulate_bottleneck(FIG11, seed=6, **kw)
    np.testing.assert_array_equal(a.position_m, b.position_m)
    assert a.position_m.size != c.position_m.size or not np.array_equal(a.position_m, c.position_m)
    _per_vehicle_checks(a, FIG11)
    frac = a.rubbernecked.mean()
    assert abs(frac - p_rub) < 0.1
    # the bottleneck produces congestion upstream of the zone
    up = a.to_frame()
    up = up[(up.position_m < a.zone_start_m) & (up.time_s > 300)]
    assert up.speed_mps.quantile(0.25) < 0.7 * FIG11.vmax_mps


def test_bottleneck_inflow_none_drains_and_errors():
    b = m.simulate_bottleneck(
        FIG11,
        p_rub=0.0,
        d_rub_mps2=1.0,
        h_rub_s=1.0,
        density_veh_per_km=20.0,
        duration_s=60.0,
        seed=0,
        inflow="none",
    )
    assert b.n_entered == 0 and b.n_exited == b.rubbernecked.size
    assert b.time_s.max() < 40
    with pytest.raises(WavetimeInputError, match="density"):
        m.simulate_bottleneck(
            FIG11,
            p_rub=0.1,
            d_rub_mps2=1.0,
            h_rub_s=1.0,
            density_veh_per_km=200.0,
            duration_s=10.0,
            seed=0,
        )
    with pytest.raises(WavetimeInputError, match="inflow"):
        m.simulate_bottleneck(
            FIG11,
            p_rub=0.1,
            d_rub_mps2=1.0,
            h_rub_s=1.0,
            density_veh_per_km=20.0,
            duration_s=10.0,
            seed=0,
            inflow="x",
        )
    with pytest.raises(WavetimeInputError, match="p_rub"):
        m.simulate_bottleneck(
            FIG11,
            p_rub=1.5,
            d_rub_mps2=1.0,
            h_rub_s=1.0,
            density_veh_per_km=20.0,
            duration_s=10.0,
            seed=0,
        )


def test_paper_values_are_defined_once_and_agree_with_the_paper_and_the_config():
    """Table 3 / Fig. 11 live in wavetime.paper_values; the scorecard's transcription of the
    paper (data/paper/paper_numbers.csv, with md line references) and the shipped configs
    (a user may change those) must agree with it."""
    from pathlib import Path

    import pandas as pd
    import yaml

    from wavetime.paper_values import KMH, PAPER_FIG11, PAPER_TABLE3

    root = Path(__file__).resolve().parents[1]
    csv = pd.read_csv(root / "data/paper/paper_numbers.csv")
    t3 = csv[csv["artefact"] == "Table 3"].set_index("quantity")["paper"]
    from_csv = {
        "vmax_mps": t3["v_max"] * KMH,
        "a_mps2": t3["a"],
        "tau_s": t3["tau"],
        "sigma_tilde_s": t3["sigma_tilde"],
        "s0_m": t3["s0"],
        "tau_tilde_max_s": t3["tau_tilde_max"],
    }
    assert from_csv == pytest.approx(PAPER_TABLE3)
    assert m.StochasticNewellParams.from_paper_table3().as_array() == pytest.approx(
        [PAPER_TABLE3[k] for k in m.PARAM_NAMES]
    )
    for name in ("config.yaml", "smoke.yaml"):
        cfg = yaml.safe_load((root / "config" / name).read_text())
        assert cfg["model"]["paper_table3"] == pytest.approx(PAPER_TABLE3, rel=1e-5), name
        assert cfg["bottleneck"]["params"] == pytest.approx(PAPER_FIG11, rel=1e-5), name
