"""Tests of the SSA-type comparison model (section 7, Fig. 14): wavetime.ssa."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from wavetime.errors import WavetimeInputError
from wavetime.ssa import (
    SSAParams,
    fit_speed_adaptation,
    fit_speed_adaptation_pairs,
    simulate_ssa_pair,
    ssa_wave_travel_time_analysis,
)
from wavetime.ssa.analysis import _longest_finite_run
from wavetime.ssa.fit import _follower_acceleration
from wavetime.stats import vasicek_mle

DT = 0.1
HEFEI = Path(__file__).resolve().parents[1] / "data" / "raw" / "hefei"
HEFEI_FILES = sorted(HEFEI.glob("dataVehicle*.txt"))


def _leader(duration_s: float, seed: int, *, wiggle: float = 0.5) -> tuple[np.ndarray, ...]:
    """A smooth, fluctuating leader (two sines plus a slow OU), on the DT grid."""
    rng = np.random.default_rng(seed)
    n = int(round(duration_s / DT)) + 1
    t = np.arange(n) * DT
    v = 10.0 + 3.0 * np.sin(2 * np.pi * t / 47.0) + 1.5 * np.sin(2 * np.pi * t / 13.0 + 1.0)
    phi = np.exp(-0.3 * DT)
    u = np.zeros(n)
    e = rng.standard_normal(n)
    for i in range(1, n):
        u[i] = u[i - 1] * phi + wiggle * np.sqrt(1 - phi * phi) * e[i]
    v = np.maximum(v + u, 0.0)
    x = 200.0 + np.concatenate([[0.0], np.cumsum(v[1:] * DT)])
    return t, x, v


def _loose(lam: float, lag: float, alpha: float, sigma: float) -> SSAParams:
    """Parameters whose bounds never bind for the test leader (pure SSA regime)."""
    return SSAParams(
        lambda_per_s=lam,
        lag_s=lag,
        zeta_alpha_per_s=alpha,
        zeta_sigma=sigma,
        vmax_mps=40.0,
        a_max_mps2=6.0,
        b_max_mps2=9.0,
        s_jam_m=2.0,
        time_gap_s=0.3,
    )


def _synthetic_pair(
    lam: float, lag: float, alpha: float, sigma: float, seed: int, duration_s: float = 600.0
) -> tuple[np.ndarray, ...]:
    t, x, v = _leader(duration_s, 100 + seed)
    sim = simulate_ssa_pair(
        x, v, _loose(lam, lag, alpha, sigma), dt_s=DT, seed=seed, x0_m=x[0] - 45.0, v0_mps=v[0]
    )
    assert np.all(sim["bound"][1:] == 0), "the test pair must stay in the pure SSA regime"
    return t, v, sim["speed_mps"]


def _read_hefei(path: Path) -> tuple[np.ndarray, ...]:
    d = np.loadtxt(path)
    t = (d[:, 0] - d[0, 0]) * DT
    return t, d[:, 1], d[:, 2], d[:, 3], d[:, 4]


# ------------------------------------------------------------------------------ estimation
@pytest.mark.parametrize("seed", [0, 1])
def test_lambda_and_lag_recovered_central_difference(seed):
    t, vl, vf = _synthetic_pair(0.4, 1.0, 1.0, 0.15, seed)
    fit = fit_speed_adaptation(t, vl, vf, smooth_s=0.0)
    assert fit.lambda_per_s == pytest.approx(0.4, rel=0.05)
    # the central difference is the acceleration half a step earlier: tau within one step
    assert abs(fit.lag_s - 1.0) <= DT + 1e-9
    assert fit.r2 > 0.9
    # a defined at samples 1..n-2, and the largest lag of the grid (30 steps) needs m >= 30
    assert fit.n_obs == (t.size - 2) - 30 + 1
    assert fit.zeta_valid


def test_forward_difference_recovers_all_parameters():
    """The forward difference inverts the simulator's update exactly: lag, lambda, OU."""
    alphas, sigmas = [], []
    for seed in range(3):
        t, vl, vf = _synthetic_pair(0.4, 1.0, 1.0, 0.15, seed)
        fit = fit_speed_adaptation(t, vl, vf, smooth_s=0.0, difference="forward")
        assert fit.lag_s == pytest.approx(1.0)
        assert fit.lambda_per_s == pytest.approx(0.4, rel=0.03)
        assert abs(fit.zeta_mu) < 0.03
        alphas.append(fit.zeta_alpha_per_s)
        sigmas.append(fit.zeta_sigma)
    assert np.mean(alphas) == pytest.approx(1.0, rel=0.2)
    assert np.mean(sigmas) == pytest.approx(0.15, rel=0.05)


def test_lag_choice_is_the_r2_maximiser_on_common_samples():
    t, vl, vf = _synthetic_pair(0.6, 2.0, 1.5, 0.1, 3)
    fit = fit_speed_adaptation(t, vl, vf, smooth_s=0.0, difference="forward")
    assert fit.lag_s == pytest.approx(2.0)
    j = int(np.argmax(fit.r2_by_lag))
    assert fit.lag_grid_s[j] == pytest.approx(fit.lag_s)
    assert fit.r2 == pytest.approx(fit.r2_by_lag[j])
    # a fixed lag is used as given (and fitted on its own, larger sample)
    fixed = fit_speed_adaptation(t, vl, vf, smooth_s=0.0, difference="forward", lag_s=0.5)
    assert fixed.lag_s == pytest.approx(0.5)
    assert fixed.n_obs == t.size - 1 - 5
    assert fixed.r2 < fit.r2


def test_regression_is_no_intercept_least_squares_by_hand():
    rng = np.random.default_rng(7)
    n = 400
    t = np.arange(n) * DT
    vl = 10 + np.cumsum(rng.normal(0, 0.05, n))
    vf = 10 + np.cumsum(rng.normal(0, 0.05, n))
    fit = fit_speed_adaptation(t, vl, vf, smooth_s=0.0, lag_s=0.3)
    a = (vf[2:] - vf[:-2]) / (2 * DT)  # a[m] for m = 1..n-2
    m = np.arange(3, n - 1)
    y, x = a[m - 1], (vl - vf)[m - 3]
    lam = (x @ y) / (x @ x)
    assert fit.lambda_per_s == pytest.approx(lam, rel=1e-12)
    r2 = 1 - np.sum((y - lam * x) ** 2) / np.sum((y - y.mean()) ** 2)
    assert fit.r2 == pytest.approx(r2, rel=1e-12)
    ou = vasicek_mle(y - lam * x, DT)
    assert fit.zeta_alpha_per_s == pytest.approx(ou.alpha, rel=1e-12)
    assert fit.zeta_sigma == pytest.approx(ou.sigma, rel=1e-12)


def test_smoothing_is_a_centred_odd_moving_average():
    rng = np.random.default_rng(3)
    v = rng.normal(10, 1, 50)
    a = _follower_acceleration(v, DT, 0.4)  # 4 samples -> 5-sample window
    vs = np.convolve(v, np.ones(5) / 5, mode="valid")  # centred at samples 2..47
    expect = (vs[2:] - vs[:-2]) / (2 * DT)  # at samples 3..46
    assert np.all(np.isnan(a[:3])) and np.all(np.isnan(a[-3:]))
    np.testing.assert_allclose(a[3:-3], expect, rtol=1e-12)


def test_pooled_fit_over_pairs():
    pairs = [_synthetic_pair(0.5, 1.2, 1.0, 0.12, s, duration_s=300.0) for s in (4, 5, 6)]
    pooled = fit_speed_adaptation_pairs(
        pairs, smooth_s=0.0, difference="forward", names=["a", "b", "c"]
    )
    assert pooled.lag_s == pytest.approx(1.2)
    assert pooled.lambda_per_s == pytest.approx(0.5, rel=0.05)
    assert pooled.n_pairs == 3 and pooled.n_valid_zeta == 3
    pp = pooled.per_pair
    assert list(pp["pair"]) == ["a", "b", "c"]
    assert pooled.n_obs == int(pp["n_obs"].sum())
    assert pooled.zeta_alpha_per_s == pytest.approx(np.median(pp["zeta_alpha_per_s"]))
    assert pooled.zeta_sigma == pytest.approx(np.median(pp["zeta_sigma"]))
    # a single pair pooled is the single-pair fit
    one = fit_speed_adaptation_pairs(pairs[:1], smooth_s=0.0, difference="forward")
    single = fit_speed_adaptation(*pairs[0], smooth_s=0.0, difference="forward")
    for key in ("lambda_per_s", "lag_s", "r2", "zeta_alpha_per_s", "zeta_sigma", "n_obs"):
        assert getattr(one, key) == pytest.approx(getattr(single, key), rel=1e-12)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"time_s": np.arange(10) * DT}, "equal lengths"),
        ({"time_s": np.r_[np.arange(100) * DT, 10.5, 10.6][:100] ** 1.0001}, "constant step"),
        ({"lag_s": 0.25}, "multiple of dt_s"),
        ({"lag_s": -0.1}, "multiple of dt_s"),
        ({"difference": "backward"}, "'central' or 'forward'"),
        ({"smooth_s": -1.0}, ">= 0"),
        ({"v_follower_mps": np.r_[np.full(50, 10.0), np.nan, np.full(49, 10.0)]}, "sample 50"),
        (
            {"v_leader_mps": np.full(100, 10.0), "v_follower_mps": np.full(100, 10.0)},
            "constant acceleration",
        ),
    ],
)
def test_fit_input_errors(kwargs, match):
    rng = np.random.default_rng(0)
    args = {
        "time_s": np.arange(100) * DT,
        "v_leader_mps": 10 + rng.normal(0, 0.1, 100),
        "v_follower_mps": 10 + rng.normal(0, 0.1, 100),
    }
    args.update(kwargs)
    opts = {k: args.pop(k) for k in ("lag_s", "difference", "smooth_s") if k in args}
    with pytest.raises(WavetimeInputError, match=match):
        fit_speed_adaptation(
            args["time_s"], args["v_leader_mps"], args["v_follower_mps"], source="pairX.txt", **opts
        )


def test_too_short_pair_is_named():
    t = np.arange(30) * DT
    with pytest.raises(WavetimeInputError, match="short.txt.*usable samples"):
        fit_speed_adaptation_pairs([(t, np.sin(t), np.cos(t))], names=["short.txt"])


# ------------------------------------------------------------------------------ simulation
def _stop_and_go_leader() -> tuple[np.ndarray, np.ndarray]:
    """Cruise at 15 m/s, brake at 6 m/s² to a full stop, wait, accelerate, repeat."""
    seg = []
    for _ in range(3):
        seg += [
            np.full(300, 15.0),
            np.linspace(15.0, 0.0, 26),
            np.zeros(80),
            np.linspace(0.0, 15.0, 100),
        ]
    v = np.concatenate(seg)
    x = 500.0 + np.concatenate([[0.0], np.cumsum(v[1:] * DT)])
    return x, v


def test_simulated_follower_never_overlaps_reverses_or_speeds():
    x, v = _stop_and_go_leader()
    p = SSAParams(
        lambda_per_s=0.3,
        lag_s=1.2,
        zeta_alpha_per_s=0.2,
        zeta_sigma=0.4,
        vmax_mps=16.0,
        a_max_mps2=2.0,
        b_max_mps2=3.0,
        s_jam_m=2.0,
        time_gap_s=0.8,
        time_gap_max_s=2.0,
    )
    seen: set[int] = set()
    for seed in range(5):
        sim = simulate_ssa_pair(x, v, p, dt_s=DT, seed=seed, x0_m=x[0] - 21.0, v0_mps=15.0)
        gap = x - sim["position_m"] - p.l_veh_m
        np.testing.assert_allclose(sim["gap_m"], gap)
        assert gap.min() >= p.s_jam_m - 1e-9
        assert np.all(sim["speed_mps"] >= 0.0)
        assert np.all(sim["speed_mps"] <= p.vmax_mps + 1e-12)
        assert np.all(np.diff(sim["position_m"]) >= 0.0)
        acc = sim["acceleration_mps2"][:-1]
        assert np.all(acc <= p.a_max_mps2 + 1e-9)
        assert np.isnan(sim["acceleration_mps2"][-1])
        np.testing.assert_allclose(np.diff(sim["speed_mps"]), acc * DT, atol=1e-12)
        np.testing.assert_allclose(np.diff(sim["position_m"]), sim["speed_mps"][1:] * DT)
        seen |= set(np.unique(sim["bound"][1:]).tolist())
    assert {4, 5} <= seen  # the 6 m/s² stops force the safety bound and standstills


def test_same_seed_identical_other_seed_different():
    t, x, v = _leader(120.0, 1)
    p = _loose(0.4, 1.0, 1.0, 0.15)
    a = simulate_ssa_pair(x, v, p, dt_s=DT, seed=11, x0_m=x[0] - 30, v0_mps=v[0])
    b = simulate_ssa_pair(x, v, p, dt_s=DT, seed=11, x0_m=x[0] - 30, v0_mps=v[0])
    c = simulate_ssa_pair(x, v, p, dt_s=DT, seed=12, x0_m=x[0] - 30, v0_mps=v[0])
    for key in a:
        np.testing.assert_array_equal(a[key], b[key])
    assert not np.array_equal(a["speed_mps"], c["speed_mps"])
    np.testing.assert_allclose(a["time_s"], t)


def test_pure_ssa_regime_is_the_printed_equation():
    """With no bound active a_m = lambda dv_{m-k} + zeta_m exactly; zeta is OU(alpha, 0, sigma)."""
    lam, lag, alpha, sigma = 0.4, 1.0, 1.0, 0.15
    t, x, v = _leader(600.0, 2)
    sim = simulate_ssa_pair(
        x, v, _loose(lam, lag, alpha, sigma), dt_s=DT, seed=2, x0_m=x[0] - 45, v0_mps=v[0]
    )
    assert np.all(sim["bound"][1:] == 0)
    k = 10
    dv = v - sim["speed_mps"]
    m = np.arange(t.size - 1)
    expect = lam * dv[np.maximum(m - k, 0)] + sim["zeta_mps2"][:-1]
    np.testing.assert_allclose(sim["acceleration_mps2"][:-1], expect, atol=1e-12)
    ou = vasicek_mle(sim["zeta_mps2"], DT)
    assert ou.alpha == pytest.approx(alpha, rel=0.3)
    assert ou.sigma == pytest.approx(sigma, rel=0.05)


def test_upper_spacing_bound_pulls_a_distant_follower_in():
    t, x, v = _leader(200.0, 3, wiggle=0.0)
    base = dict(
        lambda_per_s=0.4,
        lag_s=1.0,
        zeta_alpha_per_s=1.0,
        zeta_sigma=0.05,
        vmax_mps=25.0,
        a_max_mps2=1.5,
        b_max_mps2=3.0,
        s_jam_m=2.0,
        time_gap_s=0.5,
    )
    far = x[0] - 150.0
    free = simulate_ssa_pair(x, v, SSAParams(**base), dt_s=DT, seed=0, x0_m=far, v0_mps=v[0])
    band = simulate_ssa_pair(
        x, v, SSAParams(**base, time_gap_max_s=3.0), dt_s=DT, seed=0, x0_m=far, v0_mps=v[0]
    )
    assert 6 not in free["bound"]
    assert 6 in band["bound"]
    assert band["gap_m"][-1] < 0.5 * free["gap_m"][-1]
    assert band["gap_m"][-1] < 2.0 + 3.0 * band["speed_mps"][-1] + 10.0


def test_params_validation_and_from_fit():
    good = dict(
        lambda_per_s=0.3,
        lag_s=1.0,
        zeta_alpha_per_s=0.5,
        zeta_sigma=0.1,
        vmax_mps=20.0,
        a_max_mps2=2.0,
        b_max_mps2=3.0,
        s_jam_m=2.0,
        time_gap_s=0.5,
    )
    p = SSAParams(**good)
    assert p.l_veh_m == 5.0 and p.time_gap_max_s == np.inf
    with pytest.raises(dataclasses.FrozenInstanceError):
        p.lambda_per_s = 1.0  # type: ignore[misc] - the test asserts the frozen dataclass refuses it
    with pytest.raises(WavetimeInputError, match="field 'lambda_per_s'"):
        SSAParams(**{**good, "lambda_per_s": -0.1})
    with pytest.raises(WavetimeInputError, match="field 'zeta_alpha_per_s'"):
        SSAParams(**{**good, "zeta_alpha_per_s": 0.0})
    with pytest.raises(WavetimeInputError, match="time_gap_max_s"):
        SSAParams(**good, time_gap_max_s=0.4)
    fit = {
        "lambda_per_s": 0.28,
        "lag_s": 1.2000000000000002,
        "zeta_alpha_per_s": 0.09,
        "zeta_sigma": 0.15,
        "zeta_mu": -0.01,
    }
    q = SSAParams.from_fit(
        fit,
        **{k: good[k] for k in ("vmax_mps", "a_max_mps2", "b_max_mps2", "s_jam_m", "time_gap_s")},
    )
    assert (q.lambda_per_s, q.zeta_sigma) == (0.28, 0.15)
    with pytest.raises(WavetimeInputError, match="no keys"):
        SSAParams.from_fit({"lambda_per_s": 0.3}, **good)


def test_simulation_input_errors():
    x, v = _stop_and_go_leader()
    p = _loose(0.4, 1.05, 1.0, 0.1)
    with pytest.raises(WavetimeInputError, match="params.lag_s"):
        simulate_ssa_pair(x, v, p, dt_s=DT, seed=0, x0_m=x[0] - 30, v0_mps=10.0)
    p = _loose(0.4, 1.0, 1.0, 0.1)
    with pytest.raises(WavetimeInputError, match="x0_m.*net gap"):
        simulate_ssa_pair(x, v, p, dt_s=DT, seed=0, x0_m=x[0] - 6.0, v0_mps=10.0)
    with pytest.raises(WavetimeInputError, match="v0_mps"):
        simulate_ssa_pair(x, v, p, dt_s=DT, seed=0, x0_m=x[0] - 30, v0_mps=50.0)
    with pytest.raises(WavetimeInputError, match="equal lengths"):
        simulate_ssa_pair(x, v[:-1], p, dt_s=DT, seed=0, x0_m=x[0] - 30, v0_mps=10.0)


def test_longest_finite_run():
    x = np.array([np.nan, 1, 2, np.nan, 3, 4, 5, np.nan, 6])
    assert _longest_finite_run(x) == (4, 7)
    assert _longest_finite_run(np.full(3, np.nan)) == (0, 0)


# ------------------------------------------------------------------------- real Hefei data
@pytest.fixture(scope="module")
def hefei_pairs():
    if len(HEFEI_FILES) != 10:
        pytest.skip(f"expected the 10 Hefei pairs in {HEFEI}, found {len(HEFEI_FILES)}")
    return {p.stem: _read_hefei(p) for p in HEFEI_FILES}


@pytest.fixture(scope="module")
def hefei_fit(hefei_pairs):
    pairs = [(t, vl, vf) for t, _, _, vl, vf in hefei_pairs.values()]
    return fit_speed_adaptation_pairs(pairs, names=list(hefei_pairs))


def test_hefei_lambda_positive_and_plausible(hefei_pairs, hefei_fit):
    # measured (smooth_s = 0.5 s, central difference, grid 0..3 s): pooled lambda = 0.280 1/s,
    # tau = 1.2 s, R² = 0.49; zeta: alpha = 0.086 1/s, mu = -0.012, sigma = 0.15 (medians)
    assert 0.1 < hefei_fit.lambda_per_s < 1.0
    assert 0.5 <= hefei_fit.lag_s <= 2.0
    assert hefei_fit.r2 > 0.3
    assert hefei_fit.n_valid_zeta == 10
    assert 0.0 < hefei_fit.zeta_alpha_per_s < 1.0
    assert 0.05 < hefei_fit.zeta_sigma < 0.5
    for name, (t, _, _, vl, vf) in hefei_pairs.items():
        one = fit_speed_adaptation(t, vl, vf, source=name)
        assert 0.05 < one.lambda_per_s < 1.5, name
        assert one.r2 > 0.3, name
        assert one.zeta_valid and one.zeta_alpha_per_s > 0, name


def test_ssa_xi_end_to_end(hefei_pairs, hefei_fit):
    """Fig. 14 pipeline: Hefei fit -> simulate behind a real leader -> w -> tau~, xi -> ADF, OU."""
    from wavetime.newell import calibrate_newell

    t, xl, xf, vl, vf = hefei_pairs["dataVehicle101"]
    params = SSAParams.from_fit(
        hefei_fit,
        vmax_mps=80 / 3.6,
        a_max_mps2=2.5,
        b_max_mps2=3.0,
        s_jam_m=2.0,
        time_gap_s=0.5,
        time_gap_max_s=3.0,
    )
    sim = simulate_ssa_pair(xl, vl, params, dt_s=DT, seed=0, x0_m=xf[0], v0_mps=vf[0])
    nw = calibrate_newell(t, xl, sim["position_m"], seed=1, n_starts=1)
    out = ssa_wave_travel_time_analysis(sim, xl, t, nw.w_mps, DT, {"regression": "c"})
    assert out["w_mps"] == nw.w_mps and out["newell"] is None
    assert out["n_obs"] > 2000
    assert out["adf"].status == "ok" and np.isfinite(out["adf_stat"])
    assert np.isfinite(out["p_value"])
    assert out["vasicek_valid"] and out["alpha_per_s"] > 0 and out["sigma"] > 0
    xi = out["xi"][out["xi_start"] : out["xi_stop"]]
    assert np.all(np.isfinite(xi)) and np.isnan(out["xi"][0])
    # w = None calibrates inside (same seed -> same w)
    again = ssa_wave_travel_time_analysis(
        sim, xl, t, None, DT, {"regression": "c"}, newell_kwargs={"seed": 1, "n_starts": 1}
    )
    assert again["w_mps"] == pytest.approx(nw.w_mps)
    assert again["alpha_per_s"] == pytest.approx(out["alpha_per_s"])
