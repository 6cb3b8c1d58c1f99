"""Tests of Newell's model (eq. 1-3), the eq. 6 RMPSE and the calibration (wavetime.newell)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from wavetime.errors import WavetimeInputError
from wavetime.ga import GAConfig
from wavetime.newell import (
    calibrate_newell,
    default_vmax_mps,
    newell_rmspe_population,
    newell_trajectory,
    rmspe,
    rmspe_conventional,
    rmspe_landscape,
)
from wavetime.results import row

HEFEI_101 = Path(__file__).resolve().parents[1] / "data" / "raw" / "hefei" / "dataVehicle101.txt"


@pytest.fixture(scope="module")
def pair101():
    """Hefei pair 101: (time_s, leader position, follower position)."""
    a = np.loadtxt(HEFEI_101)
    return (a[:, 0] - a[0, 0]) * 0.1, a[:, 1], a[:, 2]


def smooth_leader(n=400, dt=0.1):
    t = np.arange(n) * dt
    v = 10.0 + 3.0 * np.sin(2 * np.pi * t / 15.0)  # 7..13 m/s
    x = 100.0 + np.concatenate([[0.0], np.cumsum(v[:-1] * dt)])
    return t, x


# ---------------------------------------------------------------------------- eq. 6
def test_rmspe_as_printed_hand_computed():
    d_obs = np.array([10.0, 20.0, 40.0])
    d_mod = np.array([9.0, 22.0, 40.0])
    # e = [0.1, -0.1, 0]; sum e^2 = 0.02; M = N - 1 = 2; (1/M) sqrt(0.02)
    assert rmspe(d_obs, d_mod) == pytest.approx(math.sqrt(0.02) / 2, rel=1e-14)
    assert rmspe(d_obs, d_mod) == pytest.approx(0.0707106781186548, rel=1e-12)
    assert rmspe_conventional(d_obs, d_mod) == pytest.approx(math.sqrt(0.02 / 3), rel=1e-14)
    assert rmspe(d_obs, d_obs) == 0.0


def test_rmspe_printed_shrinks_with_length_conventional_does_not():
    e = np.full(100, 0.01)
    d = np.full(100, 10.0)
    long = rmspe(np.tile(d, 4), np.tile(d * (1 - e), 4))
    short = rmspe(d, d * (1 - e))
    assert long < short / 1.9  # ~ 1/sqrt(N)
    assert rmspe_conventional(np.tile(d, 4), np.tile(d * (1 - e), 4)) == pytest.approx(
        rmspe_conventional(d, d * (1 - e)), rel=1e-12
    )


@pytest.mark.parametrize(
    "d_obs, d_mod, match",
    [
        (np.array([1.0, 0.0, 2.0]), np.array([1.0, 1.0, 2.0]), "sample 1"),
        (np.array([1.0]), np.array([1.0]), "at least 2"),
        (np.array([1.0, 2.0]), np.array([1.0, 2.0, 3.0]), "same length"),
        (np.array([1.0, np.nan]), np.array([1.0, 2.0]), "finite"),
    ],
)
def test_rmspe_bad_input(d_obs, d_mod, match):
    with pytest.raises(WavetimeInputError, match=match):
        rmspe(d_obs, d_mod)


# ---------------------------------------------------------------------------- eq. 1-3
def test_congested_branch_is_exactly_the_shifted_leader():
    t, xl = smooth_leader()
    xf = xl - 30.0
    tau, w = 1.2, 5.5  # 12 samples
    xn = newell_trajectory(t, xl, xf, tau, w, vmax_mps=1e3)  # free branch never binds
    k = 12
    np.testing.assert_array_equal(xn[:k], xf[:k])  # initial condition: the record
    np.testing.assert_array_equal(xn[k:], xl[:-k] - w * tau)  # x_{n-1}(t - tau) - w tau


def test_congested_branch_with_tau_between_samples_interpolates():
    t, xl = smooth_leader()
    xf = xl - 30.0
    tau, w = 1.234, 4.0
    xn = newell_trajectory(t, xl, xf, tau, w, vmax_mps=1e3)
    start = 13  # first t_i >= tau
    expected = np.interp(t[start:] - tau, t, xl) - w * tau
    np.testing.assert_allclose(xn[start:], expected, rtol=0, atol=1e-10)
    np.testing.assert_array_equal(xn[:start], xf[:start])


def test_free_branch_caps_speed_at_vmax():
    t, xl = smooth_leader()
    xl = xl + 1e4  # leader far ahead: the follower drives freely
    xf = 8.0 * t  # recorded at 8 m/s
    vmax, tau = 15.0, 1.0
    xn = newell_trajectory(t, xl, xf, tau, 5.0, vmax)
    k = 10
    # eq. 1-2: the displacement over every tau is exactly v_max * tau ...
    np.testing.assert_allclose(xn[k:] - xn[:-k], vmax * tau, rtol=0, atol=1e-9)
    # (per sample it is a staircase: the initial 8 m/s block is shifted by v_max*tau, so the
    # follower drives at v_max on average, at 8 m/s within each block)
    v = np.diff(xn[k:]) / 0.1
    seam = (np.arange(v.size) % k) == k - 1
    np.testing.assert_allclose(v[~seam], 8.0, atol=1e-9)
    assert v[seam] == pytest.approx((vmax * tau - 8.0 * 0.9) / 0.1)


def test_min_selects_the_binding_branch():
    # leader stops dead: congested branch binds, follower stops delta behind the leader's stop
    t = np.arange(300) * 0.1
    xl = np.minimum(100.0 + 10.0 * t, 250.0)
    xf = xl - 20.0
    xn = newell_trajectory(t, xl, xf, 1.0, 6.0, vmax_mps=12.0)
    assert xn[-1] == pytest.approx(250.0 - 6.0, abs=1e-12)  # delta = w * tau behind the stop
    k = 10
    assert (xn[k:] - xn[:-k] <= 12.0 * 1.0 + 1e-9).all()  # never more than v_max * tau per tau
    free = np.isclose(xn[k:] - xn[:-k], 12.0, rtol=0, atol=1e-9)
    cong = np.isclose(xn[k:], xl[:-k] - 6.0, rtol=0, atol=1e-12)
    assert (free | cong).all() and free.any() and cong.any()  # both branches occur


@pytest.mark.parametrize("tau", [0.05, np.nan])
def test_tau_below_dt_raises(tau):
    t, xl = smooth_leader()
    with pytest.raises(WavetimeInputError, match="tau"):
        newell_trajectory(t, xl, xl - 20.0, tau, 5.0, 30.0)


def test_nonconstant_grid_raises_with_row():
    t, xl = smooth_leader(50)
    t = t.copy()
    t[20:] += 0.05
    with pytest.raises(WavetimeInputError, match="'time_s', sample 20 "):
        newell_trajectory(t, xl, xl - 20.0, 1.0, 5.0, 30.0)


# ---------------------------------------------------------------------------- population
def test_population_objective_matches_public_functions(pair101):
    t, xl, xf = pair101
    vmax = default_vmax_mps(t, xf)
    taus = np.array([0.1, 0.87, 1.2, 1.4284, 3.0])
    ws = np.array([9.0, 3.3, 5.5, 2.1853, 1.0])
    got = newell_rmspe_population(t, xl, xf, taus, ws, vmax, eval_start_s=3.0)
    i0 = 30  # t >= t0 + 3.0 s: the same samples for every candidate
    for g, tau, w in zip(got, taus, ws, strict=True):
        xn = newell_trajectory(t, xl, xf, tau, w, vmax)
        assert g == pytest.approx(rmspe((xl - xf)[i0:], (xl - xn)[i0:]), rel=1e-12)


def test_population_objective_edge_cases(pair101):
    t, xl, xf = pair101
    out = newell_rmspe_population(
        t, xl, xf, np.array([np.nan, 1.0]), np.array([2.0, np.inf]), 20.0, 3.0
    )
    assert np.isinf(out).all()
    with pytest.raises(WavetimeInputError, match="eval_start_s"):
        newell_rmspe_population(t, xl, xf, np.array([3.5]), np.array([2.0]), 20.0, 3.0)
    with pytest.raises(WavetimeInputError, match="candidate 0"):
        newell_rmspe_population(t, xl, xf, np.array([0.05]), np.array([2.0]), 20.0, 3.0)


def test_nonpositive_spacing_in_window_raises():
    t, xl = smooth_leader()
    xf = xl - 20.0
    xf[200] = xl[200] + 1.0
    with pytest.raises(WavetimeInputError, match="row 200"):
        newell_rmspe_population(t, xl, xf, np.array([1.0]), np.array([5.0]), 30.0, 3.0)


def test_default_vmax():
    t = np.arange(200) * 0.1
    assert default_vmax_mps(t, 10.0 * t) == pytest.approx(11.0, rel=1e-12)
    assert default_vmax_mps(t, np.zeros_like(t)) == 1.0


# ---------------------------------------------------------------------------- calibration
@pytest.fixture(scope="module")
def synthetic101(pair101):
    """A deterministic Newell follower (tau=1.2 s, w=5.5 m/s) of the real leader of pair 101."""
    t, xl, xf = pair101
    vmax = 25.0
    return t, xl, newell_trajectory(t, xl, xf, 1.2, 5.5, vmax), vmax


def test_tau_w_recovered_from_a_deterministic_newell_follower(synthetic101):
    t, xl, xn, vmax = synthetic101
    res = calibrate_newell(t, xl, xn, vmax_mps=vmax, seed=12)
    assert abs(res.tau_s - 1.2) < 0.05
    assert abs(res.w_mps - 5.5) < 0.2
    assert res.rmspe < 1e-6
    assert set(row(res)) >= {
        "tau_s",
        "w_mps",
        "rmspe",
        "tau_s_spread",
        "w_mps_spread",
        "rmspe_spread",
        "n_starts",
        "n_evals",
        "collapsed",
    }
    assert res.n_starts == 3 and not res.collapsed and res.vmax_mps == vmax
    # an exact Newell follower has one minimum: the three starts all find it
    assert res.tau_s_spread < 0.01 and res.w_mps_spread < 0.05
    assert res.rmspe_spread < 1e-6


def test_calibration_deterministic_and_spread_over_starts(pair101):
    t, xl, xf = pair101
    cfg = GAConfig(pop_size=10, generations=5, polish_evals=0)  # short: starts disagree
    a = calibrate_newell(t, xl, xf, ga=cfg, seed=3, n_starts=3)
    b = calibrate_newell(t, xl, xf, ga=cfg, seed=3, n_starts=3)
    assert a == b
    assert a.tau_s_spread > 0 and a.rmspe_spread > 0
    one = calibrate_newell(t, xl, xf, ga=cfg, seed=3, n_starts=1)
    assert one.tau_s_spread == 0.0 and one.n_evals * 3 == a.n_evals
    assert a.rmspe <= one.rmspe  # the first start is among the three


def test_calibration_real_pair_101_is_on_the_w_tau_valley(pair101):
    t, xl, xf = pair101
    res = calibrate_newell(t, xl, xf, seed=0)
    # an independent optimiser on the same eq. 6 objective: scipy's differential evolution
    # (tight tolerances, its own L-BFGS-B polish) over the same box and vmax, scored from
    # t0 + 3 s (the upper tau bound, as calibrate_newell does)
    from scipy.optimize import differential_evolution

    vmax = default_vmax_mps(t, xf)

    def eq6(p: np.ndarray) -> float:
        return float(newell_rmspe_population(t, xl, xf, [p[0]], [p[1]], vmax, 3.0)[0])

    de = differential_evolution(
        eq6, [(0.1, 3.0), (1.0, 10.0)], seed=1, tol=1e-10, atol=0, maxiter=300, popsize=30
    )
    assert res.rmspe <= de.fun * (1 + 1e-6)
    assert res.tau_s == pytest.approx(de.x[0], abs=0.01)
    assert res.w_mps == pytest.approx(de.x[1], abs=0.05)


def test_calibration_bad_bounds(pair101):
    t, xl, xf = pair101
    with pytest.raises(WavetimeInputError, match="dt"):
        calibrate_newell(t, xl, xf, tau_bounds_s=(0.05, 3.0), seed=0)
    with pytest.raises(WavetimeInputError, match="w_bounds_mps"):
        calibrate_newell(t, xl, xf, w_bounds_mps=(5.0, 1.0), seed=0)
    with pytest.raises(WavetimeInputError, match="n_starts"):
        calibrate_newell(t, xl, xf, seed=0, n_starts=0)


# ---------------------------------------------------------------------------- landscape
def test_landscape_shape_values_and_minimum(synthetic101):
    t, xl, xn, vmax = synthetic101
    taus = np.array([1.0, 1.1, 1.2, 1.3])
    ws = np.array([4.5, 5.5, 6.5])
    land = rmspe_landscape(t, xl, xn, taus, ws, vmax)
    assert land.shape == (4, 3)
    assert land[2, 1] == pytest.approx(0.0, abs=1e-12)
    assert np.unravel_index(np.argmin(land), land.shape) == (2, 1)
    direct = newell_rmspe_population(t, xl, xn, np.array([1.1]), np.array([6.5]), vmax, 1.3)
    assert land[1, 2] == direct[0]


# ---------------------------------------------------------------------------- compiled polish
def _prepared(pair, t_hi=3.0):
    from wavetime.newell import RmspeObjective

    t, xl, xf = pair[:3]
    return RmspeObjective(t, xl, xf, None, t_hi)


def _score_of(prep):
    return prep.population


@pytest.mark.parametrize("budget", [2, 3, 4, 5, 8, 13, 40, 200])
def test_compiled_polish_is_scipys_polish(pair101, synthetic101, budget):
    """The numba polish visits scipy's points: same x, f and count, bytes included.

    Starts inside, on and near the bounds (w on a bound is frequent on the Hefei pairs), with
    budgets that run out inside the initial simplex, a reflection or a shrink.
    """
    from wavetime import ga
    from wavetime.ga import nelder_mead_polish
    from wavetime.newell_kernels import POLISH_FTOL, POLISH_RESTART_FTOL, POLISH_XTOL

    assert (POLISH_XTOL, POLISH_FTOL, POLISH_RESTART_FTOL) == (
        ga.POLISH_XTOL,
        ga.POLISH_FTOL,
        ga.POLISH_RESTART_FTOL,
    )
    bounds = np.array([[0.1, 3.0], [3.0, 8.0]])
    rng = np.random.default_rng(budget)
    starts = [[1.0, 5.0], [3.0, 8.0], [0.1, 3.0], [0.1, 8.0], [2.9999, 7.9999], [1.4, 3.0]]
    starts += rng.uniform(bounds[:, 0], bounds[:, 1], (3, 2)).tolist()
    for pair in (pair101, synthetic101):
        prep = _prepared(pair)
        obj = _score_of(prep)
        for x0 in np.array(starts):
            f0 = float(obj(x0[None, :])[0])
            for step in (np.array([0.29, 0.5]), np.array([2.9e-4, 5e-4]), np.array([0.05, 0.3])):
                ref = nelder_mead_polish(obj, x0, f0, step, bounds, budget)
                got = prep.polish(x0, f0, step, bounds, budget)
                assert got[0].tobytes() == ref[0].tobytes()
                assert (got[1], got[2]) == (ref[1], ref[2])


def test_calibration_with_compiled_polish_equals_scipy_polish(pair101, synthetic101):
    """Whole GA runs (GA + polish): the compiled polish changes no byte of the result."""
    from wavetime.ga import genetic_algorithm

    bounds = np.array([[0.1, 3.0], [3.0, 8.0]])
    for pair in (pair101, synthetic101):
        prep = _prepared(pair)
        obj = _score_of(prep)
        for seed in range(6):
            ref = genetic_algorithm(obj, bounds, GAConfig(), seed)
            got = genetic_algorithm(obj, bounds, GAConfig(), seed, polish=prep.polish)
            assert got.x.tobytes() == ref.x.tobytes()
            assert (got.fun, got.n_evals, got.n_polish_evals) == (
                ref.fun,
                ref.n_evals,
                ref.n_polish_evals,
            )


def test_rmspe_objective_is_the_public_functions(pair101):
    """One validation, then the same values as the public, validating functions."""
    from wavetime.newell import RmspeObjective, spacing_errors

    t, xl, xf = pair101
    vmax = default_vmax_mps(t, xf)
    obj = RmspeObjective(t, xl, xf, None, 3.0)
    assert obj.vmax == vmax
    tau = np.array([0.1, 0.55, 1.234, 3.0])
    w = np.array([3.0, 5.5, 7.9, 8.0])
    ref = newell_rmspe_population(t, xl, xf, tau, w, vmax, 3.0)
    assert obj.score(tau, w).tobytes() == ref.tobytes()
    assert obj.population(np.column_stack([tau, w])).tobytes() == ref.tobytes()
    assert (
        obj.trajectory(1.234, 5.5).tobytes()
        == newell_trajectory(t, xl, xf, 1.234, 5.5, vmax).tobytes()
    )
    e = spacing_errors(t, xl, xf, 1.234, 5.5, vmax, 3.0)
    assert obj.errors(1.234, 5.5).tobytes() == e.tobytes()
    with pytest.raises(WavetimeInputError, match="candidate 1 of 'tau_s'"):
        obj.check_tau(np.array([1.0, 3.5]))
    with pytest.raises(WavetimeInputError, match="tau_s"):
        obj.trajectory(0.05, 5.0)


def test_calibration_pairs_are_pairs_of():
    """calibrate_run's numpy pairs are pairs_of's: same followers, leader times and positions,
    whatever the row order of the table (a missing predecessor makes no pair)."""
    import pandas as pd

    from wavetime.pipeline.analysis import _pair_arrays, pairs_of

    rng = np.random.default_rng(3)
    parts = []
    for v, n in ((4, 5), (1, 7), (2, 7), (3, 6), (7, 4)):
        t = 0.1 * np.arange(n) + v
        parts.append(
            pd.DataFrame({"run": "r", "vehicle": v, "time_s": t, "position_m": rng.random(n)})
        )
    canon = pd.concat(parts, ignore_index=True)
    for table in (canon, canon.sort_values(["vehicle", "time_s"], kind="stable")):
        ref = [
            (f, a["time_s"].to_numpy(), a["position_m"].to_numpy(), b["position_m"].to_numpy())
            for f, a, b in pairs_of(table)
        ]
        got = list(_pair_arrays(table))
        assert [g[0] for g in got] == [r[0] for r in ref] == [2, 3, 4]
        assert list(_pair_arrays(table.iloc[:0])) == list(pairs_of(table.iloc[:0])) == []
        for g, r in zip(got, ref, strict=True):
            for a, b in zip(g[1:], r[1:], strict=True):
                assert a.tobytes() == b.tobytes()
