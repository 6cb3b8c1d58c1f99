"""Tests of the stochastic Newell calibrations (wavetime.calibration): eq. 27, 28-29, the GA."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from wavetime import calibration as C
from wavetime import model as M
from wavetime.errors import WavetimeInputError
from wavetime.ga import GAConfig
from wavetime.newell import rmspe

SMALL_GA = GAConfig(pop_size=20, generations=15, polish_evals=200)


def fixed_bounds(params: M.StochasticNewellParams, **free: tuple[float, float]) -> dict:
    """Bounds fixing every parameter at ``params`` except the ``free`` ones."""
    b = {n: (float(v), float(v)) for n, v in zip(C.PARAM_NAMES, params.as_array(), strict=True)}
    b.update(free)
    return b


def leader_profile(n: int = 1500, dt: float = 0.1) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """A recorded-like leader: cruise at 10 m/s, brake to 3 m/s, accelerate to 12 m/s, cruise."""
    t = np.arange(n) * dt
    v = np.interp(t, [0, 30, 45, 60, 90, 150], [10.0, 10.0, 3.0, 3.0, 12.0, 12.0])
    x = 500.0 + np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * dt)])
    return t, x, v


TRUE = M.StochasticNewellParams(15.0, 1.0, 1.2, 0.01, 2.5, 2.5)


def synthetic_pair(params: M.StochasticNewellParams, seed: int = 99) -> dict:
    """Targets of a follower the model itself generated behind ``leader_profile`` (one run)."""
    t, xl, vl = leader_profile()
    v0 = float(vl[0])
    x0 = float(xl[0] - (v0 * params.tau_s + params.l_veh_m + params.s0_m))  # equilibrium
    z = M.standard_normals(seed, (1, t.size - 1))
    x, v = M.simulate_followers_population(
        xl, params.as_array()[None, :], z, 0.1, x0, v0, tau_tilde0="tau", return_speed=True
    )
    return C.trajectory_targets(t, xl, vl, x[0, 0], v[0, 0])


# =========================================================================== eq. 27
def test_platoon_rmpse_hand_computed():
    emp = np.array([1.0, 2.0, 4.0])
    sim = np.array([5.0, 2.2, 3.0])  # the leader's entry (index 0) is not in the sum
    # rel = [0.1, -0.25]; sqrt(0.01 + 0.0625) / (2 * 2) + 0.5 * |90 - 100| / 100
    expected = math.sqrt(0.0725) / 4.0 + 0.05
    assert C.platoon_rmpse(sim, emp, 90.0, 100.0) == pytest.approx(expected, rel=1e-14)
    assert C.platoon_rmpse(sim, emp, 90.0, 100.0) == pytest.approx(0.11731456008918131, rel=1e-12)
    assert C.platoon_rmpse(emp * [9, 1, 1], emp, 100.0, 100.0) == 0.0
    # N = 2: one follower, 1/(2(N-1)) = 1/2
    assert C.platoon_rmpse([0.0, 3.0], [0.0, 2.0], 10.0, 10.0) == pytest.approx(0.25)
    assert C.platoon_rmpse([0.0, np.nan], [0.0, 2.0], 10.0, 10.0) == math.inf


@pytest.mark.parametrize(
    "sim, emp, ls, le, match",
    [
        ([1.0, 2.0], [1.0, 2.0, 3.0], 1.0, 1.0, "same length"),
        ([1.0], [1.0], 1.0, 1.0, "N >= 2"),
        ([1.0, 2.0, 3.0], [1.0, 0.0, 3.0], 1.0, 1.0, "vehicle 2"),
        ([1.0, 2.0], [1.0, 2.0], 1.0, 0.0, "emp_length"),
    ],
)
def test_platoon_rmpse_bad_input(sim, emp, ls, le, match):
    with pytest.raises(WavetimeInputError, match=match):
        C.platoon_rmpse(sim, emp, ls, le)


def canonical(run: str, t: np.ndarray, x: np.ndarray, v: np.ndarray) -> pd.DataFrame:
    n, T = x.shape
    return pd.DataFrame(
        {
            "run": pd.array([run] * (n * T), dtype="string"),
            "vehicle": np.repeat(np.arange(1, n + 1, dtype=np.int64), T),
            "time_s": np.tile(t, n),
            "position_m": x.reshape(-1),
            "speed_mps": v.reshape(-1),
        }
    )


def test_platoon_targets_known_values_and_window():
    t = np.arange(11) * 0.1
    v = np.array(
        [
            np.full(11, 10.0),
            np.where(np.arange(11) % 2 == 0, 9.0, 11.0),  # std 0.99... over 11 samples
            np.arange(11, dtype=float),
        ]
    )
    x = np.array([100.0 + 10 * t, 80.0 + 10 * t, 50.0 + 5 * t])
    tg = C.platoon_targets(canonical("r1", t, x, v))
    assert tg["run"] == "r1" and tg["n_vehicles"] == 3 and tg["dt_s"] == pytest.approx(0.1)
    np.testing.assert_allclose(tg["speed_std_mps"], [np.std(v[0]), np.std(v[1]), np.std(v[2])])
    np.testing.assert_allclose(tg["platoon_length_m"], 50.0 + 5 * t)  # x_1 - x_N
    assert tg["platoon_length_mean_m"] == pytest.approx(52.5)
    np.testing.assert_array_equal(tg["leader_position_m"], x[0])
    # window [0.2, 0.5] s: samples 2..5
    tw = C.platoon_targets(canonical("r1", t, x, v), window=(0.2, 0.5))
    assert tw["window_mask"].sum() == 4
    assert tw["speed_std_mps"][1] == pytest.approx(1.0)  # 9, 11, 9, 11
    assert tw["speed_std_mps"][2] == pytest.approx(np.std([2.0, 3, 4, 5]))
    assert tw["platoon_length_mean_m"] == pytest.approx(50.0 + 5 * 0.35)
    assert tw["platoon_length_m"].size == 11  # series kept whole


def test_platoon_targets_bad_input():
    t = np.arange(11) * 0.1
    v = np.vstack([np.full(11, 10.0), 10 + np.sin(t), 10 + np.cos(t)])
    x = np.array([100.0 + 10 * t, 80.0 + 10 * t, 50.0 + 10 * t])
    good = canonical("r1", t, x, v)
    with pytest.raises(WavetimeInputError, match="exactly one run"):
        C.platoon_targets(pd.concat([good, canonical("r2", t, x, v)]))
    with pytest.raises(WavetimeInputError, match="without holes"):
        C.platoon_targets(good[good["vehicle"] != 2])
    with pytest.raises(WavetimeInputError, match="column 'speed_mps'"):
        C.platoon_targets(good.drop(columns="speed_mps"))
    const = canonical("r1", t, x, np.vstack([v[0], v[1], np.full(11, 7.0)]))
    with pytest.raises(WavetimeInputError, match="vehicle 3, column 'speed_mps'"):
        C.platoon_targets(const)
    with pytest.raises(WavetimeInputError, match="window"):
        C.platoon_targets(good, window=(5.0, 6.0))
    shifted = good.copy()
    shifted.loc[shifted["vehicle"] == 3, "time_s"] += 0.05
    with pytest.raises(WavetimeInputError, match="vehicle 3, column 'time_s'"):
        C.platoon_targets(shifted)


@pytest.fixture(scope="module")
def synthetic_platoon():
    """Three 'empirical' runs of a 6-car platoon generated by the model (Table 3, leader 11 m/s)."""
    true = M.StochasticNewellParams.from_paper_table3()
    sim = M.simulate_platoon(M.Leader.constant(11.0, 300.0), 5, true, n_runs=3, seed=5)
    df = sim.to_frame("syn")
    runs = [C.platoon_targets(g, window=(30.0, 300.0)) for _, g in df.groupby("run", sort=True)]
    return true, runs


@pytest.mark.slow
def test_platoon_calibration_recovers_sigma_tilde(synthetic_platoon):
    true, runs = synthetic_platoon
    bounds = fixed_bounds(true, sigma_tilde_s=(0.0, 0.15))
    ga = GAConfig(pop_size=10, generations=8, polish_evals=30)
    r = C.calibrate_platoon(runs, bounds=bounds, n_runs=20, ga=ga, seed=3)
    # the std profile grows like sqrt(n) w sigma~ (eq. 23-26): informative about sigma~
    assert r.sigma_tilde_s == pytest.approx(0.055, rel=0.25)
    assert r.free_parameters == ["sigma_tilde_s"]
    for name in ("vmax_mps", "a_mps2", "tau_s", "s0_m", "tau_tilde_max_s"):
        assert getattr(r, name) == getattr(true, name)
    # markedly better than a wrong sigma~ on the same common random numbers
    for wrong in (0.01, 0.12):
        p = M.StochasticNewellParams(
            **{**{n: getattr(true, n) for n in C.PARAM_NAMES}, "sigma_tilde_s": wrong}
        )
        ev = C.evaluate_platoon(runs, p, n_runs=20, seed=3)
        assert ev["objective"] > 3 * r.objective
    # the fused GA kernel and the full trajectories of simulate_platoon agree
    assert r.objective_ga == pytest.approx(r.objective, rel=1e-9)
    # evaluate_platoon with the calibration's seed reproduces its objective exactly
    ev = C.evaluate_platoon(runs, r.params, n_runs=20, seed=3)
    assert ev["objective"] == r.objective
    assert ev["rmpse_per_run"] == r.rmpse_per_run
    # Fig. 10 data
    prof = r.std_profile
    assert list(prof.columns) == ["run", "vehicle", "speed_std_emp_mps", "speed_std_sim_mps"]
    assert len(prof) == 3 * 6
    assert (np.diff(prof[prof["run"] == "syn0000"]["speed_std_sim_mps"].to_numpy()) > 0).all()
    ls = r.length_series
    assert len(ls) == 3 * runs[0]["time_s"].size
    assert (ls["platoon_length_sim_q05_m"] <= ls["platoon_length_sim_mean_m"] + 1e-9).all()
    assert (ls["platoon_length_sim_mean_m"] <= ls["platoon_length_sim_q95_m"] + 1e-9).all()
    assert set(r.simulated_example["vehicle"]) == set(range(1, 7))


def test_platoon_calibration_deterministic_and_table3_evaluation(synthetic_platoon):
    true, runs = synthetic_platoon
    bounds = fixed_bounds(true, sigma_tilde_s=(0.0, 0.15), s0_m=(1.0, 3.0))
    ga = GAConfig(pop_size=6, generations=2, polish_evals=0)
    a = C.calibrate_platoon(runs[:1], bounds=bounds, n_runs=5, ga=ga, seed=11)
    b = C.calibrate_platoon(runs[:1], bounds=bounds, n_runs=5, ga=ga, seed=11)
    assert a.objective == b.objective
    np.testing.assert_array_equal(a.params.as_array(), b.params.as_array())
    np.testing.assert_array_equal(a.history, b.history)
    assert a.n_evals == 6 + 2 * 4
    # objective = mean of eq. 27 over runs, computed by hand from the profile/length outputs
    ev = C.evaluate_platoon(runs, true, n_runs=5, seed=11)
    vals = []
    for tg in runs:
        prof = ev["std_profile"][ev["std_profile"]["run"] == tg["run"]]
        ls = ev["length_series"][ev["length_series"]["run"] == tg["run"]]
        sim_len = ls.loc[ls["in_window"], "platoon_length_sim_mean_m"].mean()
        vals.append(
            C.platoon_rmpse(
                prof["speed_std_sim_mps"], tg["speed_std_mps"], sim_len, tg["platoon_length_mean_m"]
            )
        )
    assert ev["objective"] == pytest.approx(np.mean(vals), rel=1e-10)


def test_platoon_window_end_before_record_end(synthetic_platoon):
    true, runs = synthetic_platoon
    sim = M.simulate_platoon(M.Leader.constant(11.0, 300.0), 5, true, n_runs=1, seed=8)
    tg = C.platoon_targets(sim.to_frame("w"), window=(30.05, 200.0))
    assert tg["window_mask"].sum() == 1700  # samples 301..2000
    bounds = fixed_bounds(true, sigma_tilde_s=(0.0, 0.15))
    r = C.calibrate_platoon(
        [tg],
        bounds=bounds,
        n_runs=4,
        ga=GAConfig(pop_size=6, generations=2, polish_evals=0),
        seed=2,
    )
    # the GA scores a simulation cut at the window's end; the outputs use the full record
    assert r.objective_ga == pytest.approx(r.objective, rel=1e-9)
    assert len(r.length_series) == tg["time_s"].size


def test_platoon_infeasible_box_and_bad_arguments(synthetic_platoon):
    true, runs = synthetic_platoon
    # tau~min = L tau/(L + s0) = 5 * 1.1 / 7 = 0.786 s > tau~max everywhere in the box
    bounds = fixed_bounds(true, tau_tilde_max_s=(0.3, 0.6))
    with pytest.raises(WavetimeInputError, match="no feasible candidate"):
        C.calibrate_platoon(
            runs[:1],
            bounds=bounds,
            n_runs=2,
            ga=GAConfig(pop_size=4, generations=1, polish_evals=0),
            seed=1,
        )
    with pytest.raises(WavetimeInputError, match="dt_s"):
        C.calibrate_platoon(
            runs[:1], bounds=fixed_bounds(true, tau_s=(1.0, 1.2)), n_runs=2, seed=1, dt_s=0.2
        )
    with pytest.raises(WavetimeInputError, match="non-empty sequence"):
        C.calibrate_platoon([], n_runs=2, seed=1)
    with pytest.raises(WavetimeInputError, match="platoon_targets"):
        C.calibrate_platoon([{"run": "x"}], n_runs=2, seed=1)


# =========================================================================== bounds
@pytest.mark.parametrize(
    "edit, match",
    [
        (lambda b: b.pop("s0_m"), "no entry for 's0_m'"),
        (lambda b: b.update(foo=(0, 1)), "key 'foo'"),
        (lambda b: b.update(tau_s=(0.05, 2.0)), "tau_s"),
        (lambda b: b.update(a_mps2=(2.0, 1.0)), "a_mps2"),
        (lambda b: b.update(sigma_tilde_s=(-0.1, 0.1)), "sigma_tilde_s"),
        (lambda b: b.update(vmax_mps="fast"), "vmax_mps"),
    ],
)
def test_bounds_validation(edit, match):
    tg = synthetic_pair(TRUE)
    b = dict(C.DEFAULT_BOUNDS)
    edit(b)
    with pytest.raises(WavetimeInputError, match=match):
        C.calibrate_trajectory(tg, bounds=b, n_runs=2, seed=1)


def test_all_fixed_bounds_rejected():
    tg = synthetic_pair(TRUE)
    with pytest.raises(WavetimeInputError, match="at least one parameter"):
        C.calibrate_trajectory(tg, bounds=fixed_bounds(TRUE), n_runs=2, seed=1)


# =========================================================================== eq. 28-29
def test_trajectory_rmpse_hand_computed_and_consistent_with_eq6():
    d = np.array([10.0, 20.0, 40.0])
    sims = np.array([[9.0, 22.0, 40.0], [10.0, 20.0, 40.0], [11.0, 20.0, 36.0]])
    r = C.trajectory_rmpse_runs(d, sims)
    # run 0: e = [0.1, -0.1, 0] -> sqrt(0.02)/2; run 1: 0; run 2: e = [-0.1, 0, 0.1]
    np.testing.assert_allclose(r, [math.sqrt(0.02) / 2, 0.0, math.sqrt(0.02) / 2], rtol=1e-14)
    assert r[0] == pytest.approx(rmspe(d, sims[0]), rel=1e-14)  # 1/M outside the root, as eq. 6
    assert r.mean() == pytest.approx(math.sqrt(0.02) / 3, rel=1e-14)  # ARMPSE, eq. 29
    with pytest.raises(WavetimeInputError, match="spacing_obs_m"):
        C.trajectory_rmpse_runs(np.array([10.0, 0.0, 3.0]), sims)


def test_trajectory_targets_values_and_errors():
    t, xl, vl = leader_profile(50)
    xf = xl - 20.0
    tg = C.trajectory_targets(t + 7.0, xl, vl, xf, vl - 0.1)
    np.testing.assert_allclose(tg["time_s"], t)
    np.testing.assert_allclose(tg["spacing_m"], 20.0)
    assert tg["x0_m"] == xf[0] and tg["v0_mps"] == pytest.approx(vl[0] - 0.1)
    assert tg["dt_s"] == pytest.approx(0.1) and tg["n_samples"] == 50
    assert C.trajectory_targets(t, xl, vl, xf, vl - 20)["v0_mps"] == 0.0
    with pytest.raises(WavetimeInputError, match="sample 3"):
        bad = xf.copy()
        bad[3] = xl[3] + 1
        C.trajectory_targets(t, xl, vl, bad, vl)
    with pytest.raises(WavetimeInputError, match="time_s"):
        tt = t.copy()
        tt[10] += 0.05
        C.trajectory_targets(tt, xl, vl, xf, vl)
    with pytest.raises(WavetimeInputError, match="x_follower"):
        C.trajectory_targets(t, xl, vl, xf[:-1], vl)


def test_pair_trajectory_targets_from_canonical_with_window():
    t = np.arange(101) * 0.1
    v = np.vstack([10 + np.sin(t), 10 + np.cos(t), np.full(101, 10.0)])
    x = np.array([100.0 + 10 * t, 80.0 + 10 * t, 50.0 + 10 * t])
    df = canonical("r", t, x, v)
    tg = C.pair_trajectory_targets(df, 3, window=(2.0, 5.0))
    assert tg["run"] == "r" and tg["follower"] == 3 and tg["n_samples"] == 31
    assert tg["t_start_s"] == pytest.approx(2.0)
    np.testing.assert_allclose(tg["spacing_m"], 30.0)
    np.testing.assert_allclose(tg["leader_position_m"], x[1, 20:51])
    with pytest.raises(WavetimeInputError, match="no vehicle 4"):
        C.pair_trajectory_targets(df, 4)
    with pytest.raises(WavetimeInputError, match="window"):
        C.pair_trajectory_targets(df, 2, window=(5.0, 2.0))


def test_trajectory_calibration_recovers_tau_and_s0_from_model_data():
    tg = synthetic_pair(TRUE)
    r = C.calibrate_trajectory(tg, n_runs=10, ga=SMALL_GA, seed=4, tau_tilde0="tau")
    # the well-identified parameters: the delay tau and the jam gap s0 (L + s0 = w tau~0)
    assert r.tau_s == pytest.approx(TRUE.tau_s, abs=0.1)
    assert r.s0_m == pytest.approx(TRUE.s0_m, abs=0.5)
    assert (
        r.armpse
        < 0.2
        * C.calibrate_trajectory(
            tg,
            bounds=fixed_bounds(
                M.StochasticNewellParams(15.0, 1.0, 0.6, 0.01, 5.0, 2.5), vmax_mps=(14.0, 16.0)
            ),
            n_runs=10,
            ga=GAConfig(pop_size=4, generations=1, polish_evals=0),
            seed=4,
            tau_tilde0="tau",
        ).armpse
    )
    # eq. 29 of the fused kernel equals the mean of eq. 28 recomputed from the public model API
    assert r.rmpse_runs.shape == (10,)
    assert r.armpse == pytest.approx(r.rmpse_runs.mean(), rel=1e-12)
    assert r.tau_tilde0 == "tau" and r.n_runs == 10 and len(r.free_parameters) == 6


def test_trajectory_calibration_deterministic_follower_exact():
    exact = M.StochasticNewellParams(15.0, 1.0, 1.2, 0.0, 2.5, 2.5)
    tg = synthetic_pair(exact)
    bounds = fixed_bounds(exact, tau_s=(0.5, 2.0), s0_m=(0.5, 5.0))
    r = C.calibrate_trajectory(tg, bounds=bounds, n_runs=3, ga=SMALL_GA, seed=2, tau_tilde0="tau")
    assert r.tau_s == pytest.approx(1.2, abs=0.01)
    assert r.s0_m == pytest.approx(2.5, abs=0.05)
    assert r.armpse < 1e-4
    # with the default initial state tau~0 from the recorded spacing, tau is still recovered
    r2 = C.calibrate_trajectory(tg, bounds=bounds, n_runs=3, ga=SMALL_GA, seed=2)
    assert r2.tau_s == pytest.approx(1.2, abs=0.05)


def test_trajectory_calibration_common_random_numbers_deterministic():
    tg = synthetic_pair(TRUE)
    bounds = fixed_bounds(TRUE, tau_s=(0.5, 2.0), sigma_tilde_s=(0.0, 0.1))
    ga = GAConfig(pop_size=8, generations=3, polish_evals=20)
    a = C.calibrate_trajectory(tg, bounds=bounds, n_runs=5, ga=ga, seed=21)
    b = C.calibrate_trajectory(tg, bounds=bounds, n_runs=5, ga=ga, seed=21)
    assert a.armpse == b.armpse
    np.testing.assert_array_equal(a.params.as_array(), b.params.as_array())
    np.testing.assert_array_equal(a.rmpse_runs, b.rmpse_runs)
    np.testing.assert_array_equal(a.history, b.history)
    c = C.calibrate_trajectory(tg, bounds=bounds, n_runs=5, ga=ga, seed=22)
    assert not np.array_equal(c.rmpse_runs, a.rmpse_runs)


def test_trajectory_band_columns_and_consistency():
    tg = synthetic_pair(TRUE)
    band = C.simulate_trajectory_band(tg, TRUE, n_runs=30, seed=5, tau_tilde0="tau")
    assert list(band.columns) == [
        "time_s",
        "spacing_obs_m",
        "spacing_sim_mean_m",
        "spacing_q05_m",
        "spacing_q95_m",
        "speed_obs_mps",
        "speed_sim_mean_mps",
        "speed_q05_mps",
        "speed_q95_mps",
    ]
    assert len(band) == tg["n_samples"]
    np.testing.assert_array_equal(band["spacing_obs_m"], tg["spacing_m"])
    np.testing.assert_array_equal(band["speed_obs_mps"], tg["follower_speed_mps"])
    assert (band["spacing_q05_m"] <= band["spacing_sim_mean_m"] + 1e-9).all()
    assert (band["spacing_sim_mean_m"] <= band["spacing_q95_m"] + 1e-9).all()
    width = (band["spacing_q95_m"] - band["spacing_q05_m"]).to_numpy()
    assert width[0] == pytest.approx(0.0, abs=1e-9) and width[-1] > 0.05  # noise accumulates
    # the band's mean spacing is the mean of the simulations that the calibration scores
    z = M.standard_normals(5, (30, tg["n_samples"] - 1))
    x = M.simulate_followers_population(
        tg["leader_position_m"],
        TRUE.as_array()[None, :],
        z,
        0.1,
        tg["x0_m"],
        tg["v0_mps"],
        tau_tilde0="tau",
    )[0]
    np.testing.assert_allclose(
        band["spacing_sim_mean_m"], (tg["leader_position_m"] - x).mean(0), rtol=1e-12
    )
    # deterministic model: a zero-width band
    det = M.StochasticNewellParams(15.0, 1.0, 1.2, 0.0, 2.5, 2.5)
    b0 = C.simulate_trajectory_band(tg, det.as_array(), n_runs=4, seed=5, quantiles=(0.1, 0.9))
    assert "spacing_q10_m" in b0.columns and "speed_q90_mps" in b0.columns
    np.testing.assert_allclose(b0["spacing_q10_m"], b0["spacing_q90_m"], rtol=1e-12)
    with pytest.raises(WavetimeInputError, match="quantiles"):
        C.simulate_trajectory_band(tg, TRUE, n_runs=4, seed=5, quantiles=(0.9, 0.1))


def test_trajectory_infeasible_box_and_dt_mismatch():
    tg = synthetic_pair(TRUE)
    with pytest.raises(WavetimeInputError, match="no feasible candidate"):
        C.calibrate_trajectory(
            tg,
            bounds=fixed_bounds(TRUE, tau_tilde_max_s=(0.2, 0.5)),
            n_runs=2,
            ga=GAConfig(pop_size=4, generations=1, polish_evals=0),
            seed=1,
        )
    with pytest.raises(WavetimeInputError, match="dt_s"):
        C.calibrate_trajectory(tg, n_runs=2, seed=1, dt_s=0.04)
    with pytest.raises(WavetimeInputError, match="tau_tilde0"):
        C.calibrate_trajectory(tg, n_runs=2, seed=1, tau_tilde0="zero")


# =========================================================================== Fig. 12b
def test_armpse_statistics_known_values():
    s = C.armpse_statistics([4.0, 1.0, 3.0, 2.0])
    assert list(s.columns) == ["n", "mean", "median", "std", "min", "max", "q05", "q95"]
    row = s.iloc[0]
    assert row["n"] == 4 and row["mean"] == 2.5 and row["median"] == 2.5
    assert row["std"] == pytest.approx(math.sqrt(5 / 3), rel=1e-14)
    assert row["min"] == 1.0 and row["max"] == 4.0
    assert row["q05"] == pytest.approx(1.15) and row["q95"] == pytest.approx(3.85)
    assert math.isnan(C.armpse_statistics([0.3])["std"].iloc[0])
    with pytest.raises(WavetimeInputError, match="value 1"):
        C.armpse_statistics([0.1, np.nan])
    with pytest.raises(WavetimeInputError, match="no values"):
        C.armpse_statistics([])
