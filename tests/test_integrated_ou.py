"""wavetime.stats.integrated_ou: transition vs simulation, likelihood vs statsmodels, recovery."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from wavetime.errors import WavetimeInputError
from wavetime.newell import calibrate_newell
from wavetime.stats.integrated_ou import (
    integrated_ou_loglik,
    integrated_ou_mle,
    integrated_ou_transition,
    simulate_integrated_ou,
    statsmodels_loglik,
)
from wavetime.synthetic import synthetic_pairs
from wavetime.wave import wave_travel_time

ALPHA, SIGMA = 0.5, 0.012


def test_transition_matches_fine_grid_simulation():
    # independent of the formulas: OU by exact AR(1) at h = 0.002 s, τ̃ by the trapezoid rule
    rng = np.random.default_rng(0)
    n_paths, h, big_d = 20000, 0.002, 1.0
    steps = int(round(big_d / h))
    e = math.exp(-ALPHA * h)
    sd = SIGMA * math.sqrt((1 - e * e) / (2 * ALPHA))
    xi = np.zeros(n_paths)  # ξ(0) = μ = 0, τ̃(0) = 0: the state after the step is η
    tau = np.zeros(n_paths)
    for _ in range(steps):
        new = e * xi + sd * rng.standard_normal(n_paths)
        tau += 0.5 * (xi + new) * h
        xi = new
    _, _, q = integrated_ou_transition(ALPHA, 0.0, SIGMA, big_d)
    emp = np.cov(np.vstack([tau, xi]))
    assert emp[0, 0] == pytest.approx(q[0, 0], rel=0.03)
    assert emp[1, 1] == pytest.approx(q[1, 1], rel=0.03)
    assert emp[0, 1] == pytest.approx(q[0, 1], rel=0.04)
    f, c, _ = integrated_ou_transition(ALPHA, 0.01, SIGMA, big_d)
    # mean of τ̃ after Δ from ξ0 = 0 with μ = 0.01: μΔ − μ(1−E)/α
    assert c[0] == pytest.approx(0.01 * (1 - (1 - math.exp(-0.5)) / 0.5))
    assert f[0, 1] == pytest.approx((1 - math.exp(-0.5)) / 0.5)


@pytest.mark.parametrize("pars", [(0.5, 0.002, 0.012, 3e-4), (0.3, -0.01, 0.02, 1e-3)])
def test_loglik_equals_statsmodels(pars):
    tau, _ = simulate_integrated_ou(0.5, 0.0, 0.012, 1.0, 200, 7, tau0_s=2.0)
    y = tau + 3e-4 * np.random.default_rng(1).standard_normal(tau.size)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        ref = statsmodels_loglik(y, 1.0, *pars)
    assert integrated_ou_loglik(y, 1.0, *pars) - ref == pytest.approx(
        0.5 * math.log(2 * math.pi), abs=1e-4
    )


def test_smoothed_increment_covariance_matches_simulation():
    # independent of the formulas: a long simulated τ̃ (σ = 1), 11-point moving average on the
    # 0.1 s grid, increments every 1 s, empirical autocovariances
    from wavetime.stats.integrated_ou import _smoothed_gammas

    tau, _ = simulate_integrated_ou(ALPHA, 0.0, 1.0, 0.1, 400000, 3)
    c = np.concatenate(([0.0], np.cumsum(tau)))
    u = np.diff(((c[11:] - c[:-11]) / 11)[::10])
    u = u - u.mean()
    emp = np.array([np.mean(u[: u.size - j] * u[j:]) for j in range(4)])
    g = _smoothed_gammas(ALPHA, 0.0, 1.0, 0.1, 11, 2)
    np.testing.assert_allclose(g, emp, rtol=0.03)
    e = math.exp(-ALPHA)
    assert g[3] / g[2] == pytest.approx(e, rel=1e-9)  # support 1 s = Δ: geometric from lag 2
    # long-run variance of the increments is that of τ̃, Δσ²/α², whatever the smoothing
    assert g[0] + 2 * g[1] + 2 * g[2] / (1 - e) == pytest.approx(1.0 / ALPHA**2, rel=1e-9)
    # without smoothing the same covariances are those of the white-error model, and the
    # banded likelihood equals the Kalman filter (itself checked against statsmodels)
    from wavetime.stats.integrated_ou import _band_sums, _kalman_sums

    y, _ = simulate_integrated_ou(ALPHA, 0.0, SIGMA, 1.0, 300, 7, tau0_s=2.0)
    y = y + 3e-4 * np.random.default_rng(1).standard_normal(y.size)
    lam = (3e-4 / SIGMA) ** 2
    g1 = _smoothed_gammas(ALPHA, lam, 1.0, 0.1, 1, 2)
    np.testing.assert_allclose(_band_sums(y, ALPHA, g1, 1.0), _kalman_sums(y, ALPHA, lam, 1.0))


def test_mle_on_exact_series_and_level_invariance():
    tau, _ = simulate_integrated_ou(ALPHA, 0.003, SIGMA, 0.1, 20000, 11, tau0_s=2.0)
    r = integrated_ou_mle(tau, 0.1)
    assert r.valid, r.status
    assert abs(r.noise_s) < 1e-3  # no measurement error in the data
    assert r.alpha == pytest.approx(ALPHA, rel=0.25)
    assert r.sigma == pytest.approx(SIGMA, rel=0.15)
    assert r.alpha_low < r.alpha < r.alpha_high
    assert r.dt_s == 1.0 and r.n_obs == 2000
    r2 = integrated_ou_mle(tau + 5.0, 0.1)
    assert r2.alpha == pytest.approx(r.alpha, rel=1e-6)


def test_statuses_and_errors():
    assert integrated_ou_mle(np.ones(500), 0.1).status == "constant series"
    assert integrated_ou_mle(np.arange(50.0), 0.1).status.startswith("too short")
    bad = np.linspace(0, 1, 1000)
    bad[500] = np.nan
    assert integrated_ou_mle(bad, 0.1).status.startswith("non-finite")
    with pytest.raises(WavetimeInputError):
        integrated_ou_mle(np.zeros(100), 0.1, step_s=0.25)
    with pytest.raises(WavetimeInputError):
        integrated_ou_mle(np.zeros((10, 10)), 0.1)


# --------------------------------------------------------------------------- end to end
VARIANTS = {
    "clean": ({}, ALPHA),
    "noise5mm": ({"position_noise_m": 0.005}, ALPHA),
    "slow": ({}, 0.25),
}


def _fits(kw, alpha, calibrate=False, **fit_kw):
    runs = synthetic_pairs(
        20, seed=11, duration_s=300.0, alpha=alpha, sigma=SIGMA, tau0_s=2.5, **kw
    )
    out = []
    for r in runs:
        tr = r.trajectories
        t = tr.loc[tr.vehicle == 1, "time_s"].to_numpy()
        xl = tr.loc[tr.vehicle == 1, "position_m"].to_numpy()
        xf = tr.loc[tr.vehicle == 2, "position_m"].to_numpy()
        w = 5.0
        if calibrate:
            w = calibrate_newell(t, xl, xf, seed=1, n_starts=1).w_mps
        out.append(integrated_ou_mle(wave_travel_time(t, xl, xf, w), 0.1, **fit_kw))
    return out


@pytest.fixture(scope="module")
def fits():
    return {name: (_fits(kw, a), a) for name, (kw, a) in VARIANTS.items()}


def _check(res, alpha):
    # the bar is 15 %; 10 % keeps a margin (a median of 20 has a sampling error of
    # a few %)
    ok = [r for r in res if r.valid]
    assert len(ok) >= 17
    a = np.median([r.alpha for r in ok])
    s = np.median([r.sigma for r in ok])
    assert a == pytest.approx(alpha, rel=0.10)
    assert s == pytest.approx(SIGMA, rel=0.10)
    assert np.mean([r.alpha_low <= alpha <= r.alpha_high for r in ok]) >= 0.8
    assert np.mean([r.sigma_low <= SIGMA <= r.sigma_high for r in ok]) >= 0.7


@pytest.mark.parametrize("name", list(VARIANTS))
def test_recovery(fits, name):
    res, alpha = fits[name]
    # default smoothing_s="auto": unsmoothed data keep the white-error model (measured gains
    # <= 1.6 log-likelihood units against the 3 needed)
    assert all(r.smoothing_points == 1 and r.smoothing_gain < 3.0 for r in res)
    _check(res, alpha)


def test_recovery_smoothed_2s_unknown_span():
    # 2 s smoothing ignored: α̂ −54 %; "auto" finds it in every pair (gains 19-35) and uses it
    res = _fits({"smooth_s": 2.0}, ALPHA)
    assert all(r.smoothing_s == pytest.approx(2.0) for r in res)
    _check(res, ALPHA)
    with pytest.raises(WavetimeInputError):
        integrated_ou_mle(np.zeros(100), 0.1, smoothing_s="yes")


def test_recovery_with_calibrated_w():
    _check(_fits({"position_noise_m": 0.005}, ALPHA, calibrate=True), ALPHA)


def test_recovery_smoothed_1s():
    # unknown 1 s smoothing is not detectable at Δ = 1 s ("auto" keeps the white-error
    # model) and costs α̂ −9 %, σ̂ −7.5 %, σ coverage 70 % (module docstring)
    res = _fits({"smooth_s": 1.0}, ALPHA)
    assert all(r.smoothing_points == 1 for r in res)
    _check(res, ALPHA)


@pytest.mark.parametrize("span", [1.0, 2.0])
def test_recovery_smoothed_known_span(span):
    # the moving average in the model (smoothing_s): measured α̂ +3.5 % / +6.9 %
    res = _fits({"smooth_s": span}, ALPHA, smoothing_s=span)
    assert all(r.smoothing_points == 2 * round(span / 0.2) + 1 for r in res)
    _check(res, ALPHA)


def test_estimate_is_a_local_maximum():
    # the optimiser must not stop at its coarse-grid start (it did with L-BFGS-B: α̂ = 0.451
    # for 9 of 20 clean pairs): a small move of log α from α̂ lowers the μ-profiled likelihood
    from wavetime.stats.integrated_ou import _loglik_mu_profiled

    runs = synthetic_pairs(8, seed=11, duration_s=300.0, alpha=ALPHA, sigma=SIGMA, tau0_s=2.5)
    for run in runs:
        tr = run.trajectories
        t = tr.loc[tr.vehicle == 1, "time_s"].to_numpy()
        xl = tr.loc[tr.vehicle == 1, "position_m"].to_numpy()
        xf = tr.loc[tr.vehicle == 2, "position_m"].to_numpy()
        tau = wave_travel_time(t, xl, xf, 5.0)
        r = integrated_ou_mle(tau, 0.1)
        assert r.valid, r.status
        y = np.ascontiguousarray(tau[np.isfinite(tau)][::10])
        la, ls = math.log(r.alpha), math.log(r.sigma)
        ll0 = _loglik_mu_profiled(y, la, ls, r.noise_var_s2, 1.0)
        assert ll0 == pytest.approx(r.loglik, abs=1e-6)
        for da in (-0.02, 0.02):
            assert _loglik_mu_profiled(y, la + da, ls, r.noise_var_s2, 1.0) < ll0


def _scipy_maximise(y, d, smooth, signed_noise, start=None, maxfev=4000):
    # the optimiser as it was before it was compiled: grid, then scipy's Nelder-Mead on
    # the Python likelihood (_profiled); the reference of test_compiled_nelder_mead
    from scipy.optimize import minimize

    from wavetime.stats.integrated_ou import _LOG_ALPHA_BOUNDS, _P_BOUNDS, _profiled

    lam0 = 1e-4 * d**3

    def negll(p):
        lam = lam0 * math.sinh(p[1]) if signed_noise else 0.0
        ll = _profiled(y, math.exp(p[0]), lam, d, smooth)[0]
        return -ll if math.isfinite(ll) else 1e300

    if start is None:
        la_grid = np.linspace(_LOG_ALPHA_BOUNDS[0] + 0.5, _LOG_ALPHA_BOUNDS[1] - 0.5, 15)
    else:
        la_grid = np.array([float(start[0])])
    p_grid = np.array([-4.0, -1.0, 0.0, 1.0, 4.0, 8.0]) if signed_noise else np.array([0.0])
    best = min((negll(np.array([a, b])), a, b) for a in la_grid for b in p_grid)
    bounds = [_LOG_ALPHA_BOUNDS, _P_BOUNDS] if signed_noise else [_LOG_ALPHA_BOUNDS]
    x0 = np.array([best[1], best[2]] if signed_noise else [best[1]])
    hi = np.array([b[1] for b in bounds])
    step = np.where(x0 + 0.3 <= hi, 0.3, -0.3)
    simplex = np.vstack([x0] + [x0 + step[i] * row for i, row in enumerate(np.eye(x0.size))])
    opts = {"initial_simplex": simplex, "xatol": 1e-6, "fatol": 1e-9, "maxfev": maxfev}
    return minimize(negll, x0, method="Nelder-Mead", bounds=bounds, options=opts)


def _nm_cases():
    # short NGSIM-like pieces (30-60 s) and a long one, unsmoothed and smoothed, with the
    # model's moving average (m > 1) and without, signed error variance or none
    cases = []
    for seed, (dur, smooth_s) in enumerate([(30, 0.0), (45, 2.0), (60, 1.0), (120, 0.0)]):
        run = synthetic_pairs(
            1, seed=seed, duration_s=float(dur), alpha=ALPHA, sigma=SIGMA, tau0_s=2.5,
            position_noise_m=0.005, smooth_s=smooth_s,
        )[0]  # fmt: skip
        tr = run.trajectories
        t = tr.loc[tr.vehicle == 1, "time_s"].to_numpy()
        xl = tr.loc[tr.vehicle == 1, "position_m"].to_numpy()
        xf = tr.loc[tr.vehicle == 2, "position_m"].to_numpy()
        tau = wave_travel_time(t, xl, xf, 5.0)
        cases.append(np.ascontiguousarray(tau[np.isfinite(tau)][::10]))
    return cases


@pytest.fixture(scope="module")
def nm_cases():
    return _nm_cases()


@pytest.mark.parametrize("maxfev", [4000, 5, 8, 12, 30])
def test_compiled_nelder_mead_equals_scipy(nm_cases, maxfev):
    # _grid_nelder_mead is scipy's Nelder-Mead compiled: same x, fun and nfev, bit for bit,
    # including when maxfev stops it in the middle of an iteration
    from wavetime.stats.integrated_ou import (
        _LOG_ALPHA_BOUNDS,
        _P_BOUNDS,
        _grid_nelder_mead,
    )

    n_checked = 0
    cases = nm_cases if maxfev == 4000 else nm_cases[:2]  # the stops: short series do
    for y in cases:
        for smooth in [(1, 0.1), (11, 0.1), (21, 0.1)]:
            for signed in (True, False):
                for start in (None, np.array([math.log(0.7), 0.0])):
                    ref = _scipy_maximise(y, 1.0, smooth, signed, start, maxfev)
                    bounds = [_LOG_ALPHA_BOUNDS, _P_BOUNDS] if signed else [_LOG_ALPHA_BOUNDS]
                    la = (
                        np.linspace(_LOG_ALPHA_BOUNDS[0] + 0.5, _LOG_ALPHA_BOUNDS[1] - 0.5, 15)
                        if start is None
                        else start[:1].copy()
                    )
                    pg = np.array([-4.0, -1.0, 0.0, 1.0, 4.0, 8.0]) if signed else np.zeros(1)
                    x, fun, nfev, hit = _grid_nelder_mead(
                        y, 1.0, smooth[0], smooth[1], signed, 1e-4, la, pg,
                        np.array([b[0] for b in bounds]), np.array([b[1] for b in bounds]),
                        1e-6, 1e-9, maxfev,
                    )  # fmt: skip
                    assert np.array_equal(x, ref.x), (x, ref.x)
                    assert fun == ref.fun and nfev == ref.nfev
                    assert hit == (not ref.success)
                    n_checked += 1
    assert n_checked == len(cases) * 3 * 2 * 2
