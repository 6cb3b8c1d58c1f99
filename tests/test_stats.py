"""Known-answer tests of wavetime.stats (ADF, Vasicek MLE eq. 7-16, Tables 1-2)."""

from __future__ import annotations

import itertools

import numpy as np
import pandas as pd
import pytest
from scipy import optimize
from scipy.stats import norm

from wavetime.stats import (
    adf_test,
    exclusion_summary,
    mean_reverting_share,
    simulate_vasicek,
    summary_table,
    vasicek_hessian,
    vasicek_loglik,
    vasicek_mle,
)

DT = 0.1
TRUE = (0.3, 0.001, 0.03)


def _numeric_mle(x: np.ndarray, start: np.ndarray, include_initial: bool = False) -> np.ndarray:
    """Maximise the log-likelihood numerically in (log α, μ, log σ)."""

    def nll(p: np.ndarray) -> float:
        return -vasicek_loglik((np.exp(p[0]), p[1], np.exp(p[2])), x, DT, include_initial)

    p0 = np.array([np.log(start[0]), start[1], np.log(start[2])])
    res = optimize.minimize(
        nll,
        p0,
        method="Nelder-Mead",
        options={"xatol": 1e-12, "fatol": 1e-12, "maxiter": 20000, "maxfev": 40000},
    )
    res = optimize.minimize(
        nll, res.x, method="Nelder-Mead", options={"xatol": 1e-13, "fatol": 1e-13, "maxiter": 20000}
    )
    return np.array([np.exp(res.x[0]), res.x[1], np.exp(res.x[2])])


def test_closed_form_equals_numerical_maximum_of_conditional_likelihood() -> None:
    x = simulate_vasicek(0.8, 0.05, 0.04, DT, 4000, seed=11)
    fit = vasicek_mle(x, DT)
    assert fit.valid and fit.status == "ok"
    est = np.array([fit.alpha, fit.mu, fit.sigma])
    num = _numeric_mle(x, est * np.array([1.4, 0.7, 1.2]))
    np.testing.assert_allclose(num, est, rtol=1e-6)
    assert fit.loglik == pytest.approx(vasicek_loglik(est, x, DT), rel=1e-12)


def test_eta1_equals_printed_eq15_and_estimators_eq14_16() -> None:
    x = simulate_vasicek(0.5, -0.02, 0.05, DT, 3000, seed=2)
    fit = vasicek_mle(x, DT)
    x0, x1 = x[:-1], x[1:]
    m = x0.size
    eta1 = (np.sum(x0 * x1) - np.sum(x1) * np.sum(x0) / m) / (np.sum(x0**2) - np.sum(x0) ** 2 / m)
    mu = np.mean(x1 - eta1 * x0) / (1 - eta1)
    eta2 = np.mean((x1 - eta1 * x0 - mu * (1 - eta1)) ** 2)
    alpha = -np.log(eta1) / DT
    assert fit.eta1 == pytest.approx(eta1, rel=1e-10)
    assert fit.eta2 == pytest.approx(eta2, rel=1e-10)
    assert fit.mu == pytest.approx(mu, rel=1e-9)
    assert fit.alpha == pytest.approx(alpha, rel=1e-9)
    assert fit.sigma == pytest.approx(np.sqrt(2 * alpha * eta2 / (1 - eta1**2)), rel=1e-9)
    assert fit.n_obs == 3000


def test_loglik_matches_gaussian_densities_of_eq11_12() -> None:
    x = simulate_vasicek(*TRUE, DT, 500, seed=4)
    a, mu, s = 0.4, 0.002, 0.025
    mean = x[:-1] * np.exp(-a * DT) + mu * (1 - np.exp(-a * DT))
    sd = np.sqrt(s**2 / (2 * a) * (1 - np.exp(-2 * a * DT)))
    cond = norm.logpdf(x[1:], mean, sd).sum()
    init = norm.logpdf(x[0], mu, s / np.sqrt(2 * a))
    assert vasicek_loglik((a, mu, s), x, DT) == pytest.approx(cond, rel=1e-12)
    assert vasicek_loglik((a, mu, s), x, DT, include_initial=True) == pytest.approx(
        cond + init, rel=1e-12
    )
    assert vasicek_loglik((-0.1, mu, s), x, DT) == -np.inf
    assert vasicek_loglik((a, mu, 0.0), x, DT) == -np.inf


def test_printed_eq13_without_jacobian_is_unbounded_in_sigma() -> None:
    """The documented inconsistency: Π φ(z) alone grows without bound as σ → ∞."""
    x = simulate_vasicek(*TRUE, DT, 500, seed=4)

    def literal(s: float) -> float:
        a, mu = TRUE[0], TRUE[1]
        z = (x[1:] - x[:-1] * np.exp(-a * DT) - mu * (1 - np.exp(-a * DT))) / np.sqrt(
            s**2 / (2 * a) * (1 - np.exp(-2 * a * DT))
        )
        return float(norm.logpdf(z).sum())

    vals = [literal(s) for s in (0.03, 0.3, 3.0, 30.0)]
    assert all(b > a for a, b in itertools.pairwise(vals))


def test_initial_term_moves_optimum_by_small_fraction_of_se() -> None:
    x = simulate_vasicek(*TRUE, DT, 8000, seed=8)
    fit = vasicek_mle(x, DT)
    est = np.array([fit.alpha, fit.mu, fit.sigma])
    se = np.array([fit.se_alpha, fit.se_mu, fit.se_sigma])
    full = _numeric_mle(x, est, include_initial=True)
    shift = np.abs(full - est) / se
    assert np.all(shift < 0.2)
    assert np.any(full != est)


def _fd_hessian(theta: np.ndarray, x: np.ndarray, h: np.ndarray) -> np.ndarray:
    def f(p: np.ndarray) -> float:
        return -vasicek_loglik(p, x, DT)

    out = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            ei, ej = np.eye(3)[i] * h[i], np.eye(3)[j] * h[j]
            out[i, j] = (
                f(theta + ei + ej) - f(theta + ei - ej) - f(theta - ei + ej) + f(theta - ei - ej)
            ) / (4 * h[i] * h[j])
    return out


@pytest.mark.parametrize("offset", [(1.0, 1.0, 1.0), (1.5, -3.0, 0.8)])
def test_analytic_hessian_matches_finite_differences(offset: tuple[float, float, float]) -> None:
    x = simulate_vasicek(0.6, 0.01, 0.04, DT, 2000, seed=5)
    fit = vasicek_mle(x, DT)
    theta = np.array([fit.alpha, fit.mu, fit.sigma]) * np.array(offset)
    se = np.array([fit.se_alpha, fit.se_mu, fit.se_sigma])
    ana = vasicek_hessian(theta, x, DT)
    num = _fd_hessian(theta, x, h=0.05 * se)
    scale = np.sqrt(np.outer(np.abs(np.diag(ana)), np.abs(np.diag(ana))))
    np.testing.assert_allclose(ana / scale, num / scale, atol=2e-4)


def _g(alpha: float, dt: float) -> float:
    """g(α) = (1 − e^{−2αΔ})/(2α), evaluated stably with expm1 (defined for α < 0 too)."""
    return float(-np.expm1(-2.0 * alpha * dt) / (2.0 * alpha))


@pytest.mark.parametrize("alpha", [1e-7, 1e-6, 1e-5, 1e-3, 0.49, 0.51, 3.0])
def test_variance_factor_derivatives_at_small_alpha(alpha: float) -> None:
    """g', g'' against central differences of the stable g (step 1e-3, g is analytic through
    α = 0), and their α → 0 limits −Δ², 4Δ³/3 (from g = Δ(1 − u/2 + u²/6 − …), u = 2αΔ).
    The naive closed form gave g'' = −0.0093 at α = 1e-5 (true 0.00133)."""
    from wavetime.stats.vasicek import _g_derivatives

    g1, g2 = _g_derivatives(alpha, DT)
    h = 7e-4
    fd1 = (_g(alpha + h, DT) - _g(alpha - h, DT)) / (2 * h)
    fd2 = (_g(alpha + h, DT) - 2 * _g(alpha, DT) + _g(alpha - h, DT)) / h**2
    assert g1 == pytest.approx(fd1, rel=1e-6)
    assert g2 == pytest.approx(fd2, rel=1e-5)
    if alpha < 1e-4:
        assert g1 == pytest.approx(-(DT**2), rel=1e-3)
        assert g2 == pytest.approx(4 * DT**3 / 3, rel=1e-3)


def _nll_through_zero(theta: np.ndarray, x: np.ndarray) -> float:
    """Conditional NLL of eq. 11-12 written independently, analytic through α = 0 (and for
    α < 0), so that central differences can straddle the unit root."""
    alpha, mu, sigma = theta
    b = np.exp(-alpha * DT)
    v = sigma**2 * _g(alpha, DT)
    r = x[1:] - mu * (1 - b) - b * x[:-1]
    return float(0.5 * r.size * np.log(2 * np.pi * v) + 0.5 * (r @ r) / v)


@pytest.mark.parametrize("alpha", [1e-7, 1e-6, 1e-5])
def test_analytic_hessian_at_small_alpha_matches_finite_differences(alpha: float) -> None:
    """Near the unit root the α-α curvature stays positive (it had the wrong sign at α = 1e-7)
    and every entry equals central differences (step 3e-4 in α) of an independent NLL."""
    x = simulate_vasicek(0.6, 0.01, 0.04, DT, 2000, seed=5)
    theta = np.array([alpha, 0.01, 0.04])
    h = np.array([3e-4, 1e-4, 1e-4])
    num = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            ei, ej = np.eye(3)[i] * h[i], np.eye(3)[j] * h[j]
            f = [
                _nll_through_zero(theta + si * ei + sj * ej, x)
                for si, sj in ((1, 1), (1, -1), (-1, 1), (-1, -1))
            ]
            num[i, j] = (f[0] - f[1] - f[2] + f[3]) / (4 * h[i] * h[j])
    ana = vasicek_hessian(theta, x, DT)
    assert ana[0, 0] > 0
    np.testing.assert_allclose(ana, num, rtol=2e-3, atol=1e-5 * np.abs(num).max())


def test_recovers_parameters_and_se_are_calibrated() -> None:
    """α=0.3, μ=0.001, σ=0.03, dt=0.1, n=50 000: each replicate within 3 SE, and over
    50 replicates the z-scores (estimate − truth)/SE have mean ≈ 0 and std ≈ 1."""
    z = []
    for rep in range(50):
        fit = vasicek_mle(simulate_vasicek(*TRUE, DT, 50_000, seed=1000 + rep), DT)
        assert fit.valid
        est = np.array([fit.alpha, fit.mu, fit.sigma])
        se = np.array([fit.se_alpha, fit.se_mu, fit.se_sigma])
        np.testing.assert_allclose(est / se, [fit.t_alpha, fit.t_mu, fit.t_sigma])
        z.append((est - np.array(TRUE)) / se)
    z = np.array(z)
    assert np.all(np.abs(z[0]) < 3.0)
    assert np.mean(np.abs(z) < 3.0) > 0.97
    assert np.all(np.abs(z.mean(axis=0)) < 0.5)
    sd = z.std(axis=0, ddof=1)
    assert np.all((sd > 0.7) & (sd < 1.35)), sd


def test_eta1_not_in_unit_interval_is_flagged() -> None:
    rng = np.random.default_rng(3)
    xi = np.diff(rng.standard_normal(3000))  # differenced noise: lag-1 correlation −1/2
    fit = vasicek_mle(xi, DT)
    assert not fit.valid and fit.eta1 < 0
    assert fit.status.startswith("eta1 outside (0,1): -0.")
    assert np.isnan([fit.alpha, fit.mu, fit.sigma, fit.t_alpha]).all()
    grow = 1.01 ** np.arange(200)
    fit = vasicek_mle(grow, DT)
    assert not fit.valid and fit.status == "eta1 outside (0,1): 1.01"


def test_constant_short_and_nonfinite_series_are_recorded_not_raised() -> None:
    const = np.r_[np.nan, np.full(500, 0.02)]
    a = adf_test(const, maxlag=20, autolag="AIC", alpha_level=0.05)
    v = vasicek_mle(const, DT)
    assert a.status == "constant series" and a.mean_reverting is False
    assert np.isnan(a.adf_stat) and a.used_lag == -1 and a.n_obs == 500
    assert v.status == "constant series" and v.valid is False
    short = simulate_vasicek(*TRUE, DT, 20, seed=1)
    assert adf_test(short).status == "too short: n < 50"
    assert vasicek_mle(short, DT).status == "too short: n < 50"
    holed = simulate_vasicek(*TRUE, DT, 500, seed=1)
    holed[100] = np.nan
    assert adf_test(holed).status == "non-finite: 1 interior values"
    assert vasicek_mle(holed, DT).status == "non-finite: 1 interior values"
    assert adf_test(np.full(10, np.nan)).status.startswith("too short")


def test_leading_nan_are_stripped() -> None:
    x = simulate_vasicek(*TRUE, DT, 800, seed=6)
    padded = np.r_[np.full(7, np.nan), x, np.nan]
    assert vasicek_mle(padded, DT) == vasicek_mle(x, DT)
    assert adf_test(padded) == adf_test(x)


def test_adf_white_noise_rejects_random_walk_does_not_and_arch_agrees() -> None:
    rng = np.random.default_rng(7)
    noise = rng.standard_normal(3000)
    walk = np.cumsum(rng.standard_normal(3000))
    wn = adf_test(noise, regression="c", maxlag=20, autolag="AIC", alpha_level=0.05)
    rw = adf_test(walk, regression="c", maxlag=20, autolag="AIC", alpha_level=0.05)
    assert wn.status == "ok" and wn.mean_reverting and wn.p_value < 1e-6
    assert rw.status == "ok" and not rw.mean_reverting and rw.p_value > 0.05
    ou = simulate_vasicek(*TRUE, DT, 3000, seed=9)
    for res in (wn, rw, adf_test(ou, maxlag=20, autolag=None), adf_test(ou, regression="ct")):
        assert res.adf_stat == pytest.approx(res.adf_stat_for_p_arch, rel=1e-8)
        assert res.p_value == pytest.approx(res.p_value_arch, rel=1e-5, abs=1e-12)
        assert res.crit_5pct < -2.5
    assert adf_test(ou, maxlag=20, autolag=None).used_lag == 20


def test_simulate_vasicek_exact_discretisation() -> None:
    x = simulate_vasicek(0.5, 0.2, 0.0, DT, 100, seed=0, x0=1.0)
    np.testing.assert_allclose(x, 0.2 + 0.8 * np.exp(-0.5 * DT * np.arange(100)), rtol=1e-13)
    a = simulate_vasicek(*TRUE, DT, 1000, seed=42)
    b = simulate_vasicek(*TRUE, DT, 1000, seed=42)
    np.testing.assert_array_equal(a, b)
    # one-step increments: exact conditional law, checked on many independent pairs
    rng_x0 = 0.05
    ends = np.array([simulate_vasicek(*TRUE, DT, 2, seed=s, x0=rng_x0)[1] for s in range(4000)])
    m = rng_x0 * np.exp(-TRUE[0] * DT) + TRUE[1] * (1 - np.exp(-TRUE[0] * DT))
    sd = np.sqrt(TRUE[2] ** 2 / (2 * TRUE[0]) * (1 - np.exp(-2 * TRUE[0] * DT)))
    assert abs(ends.mean() - m) < 4 * sd / np.sqrt(ends.size)
    assert abs(ends.std() / sd - 1) < 0.05


def _vasicek_rows() -> pd.DataFrame:
    return pd.DataFrame(
        {
            "alpha": [0.1, 0.2, 0.6, np.nan, 5.0],
            "mu": [0.001, -0.002, 0.004, np.nan, 9.0],
            "sigma": [0.03, 0.04, 0.05, np.nan, 9.0],
            "t_alpha": [10.0, -20.0, 30.0, np.nan, 1.0],
            "t_mu": [1.0, -2.0, 6.0, np.nan, 1.0],
            "t_sigma": [100.0, 200.0, 600.0, np.nan, 1.0],
            "valid": [True, True, True, False, False],
            "status": ["ok", "ok", "ok", "eta1 outside (0,1): -0.3", "eta1 outside (0,1): 1.2"],
        }
    )


def test_summary_table_layout_and_values() -> None:
    tab = summary_table(_vasicek_rows())
    assert list(tab.columns) == ["parameter", "sample_size", "median", "mean", "std", "mean_abs_t"]
    assert list(tab.parameter) == ["alpha", "mu", "sigma"]
    assert (tab.sample_size == 3).all()
    row = tab.set_index("parameter")
    assert row.loc["alpha", "median"] == pytest.approx(0.2)
    assert row.loc["alpha", "mean"] == pytest.approx(0.3)
    assert row.loc["alpha", "std"] == pytest.approx(np.std([0.1, 0.2, 0.6], ddof=1))
    assert row.loc["alpha", "mean_abs_t"] == pytest.approx(20.0)
    assert row.loc["mu", "mean_abs_t"] == pytest.approx(3.0)
    assert row.loc["sigma", "mean_abs_t"] == pytest.approx(300.0)


def test_summary_table_without_t_statistics() -> None:
    # a fit without t-statistics (the robust estimator): same statistics, mean_abs_t NaN
    from wavetime.errors import WavetimeInputError

    full = _vasicek_rows()
    no_t = full.drop(columns=["t_alpha", "t_mu", "t_sigma"])
    with pytest.raises(WavetimeInputError, match="missing"):
        summary_table(no_t)
    tab = summary_table(no_t, t_statistics=False)
    assert tab["mean_abs_t"].isna().all()
    cols = ["parameter", "sample_size", "median", "mean", "std"]
    pd.testing.assert_frame_equal(tab[cols], summary_table(full)[cols])
    assert tab.set_index("parameter").loc["alpha", "median"] == pytest.approx(0.2)


def test_mean_reverting_share_text_like_paper() -> None:
    df = pd.DataFrame({"mean_reverting": [True] * 618 + [False] * 6})
    out = mean_reverting_share(df)
    assert out["k"] == 618 and out["n"] == 624
    assert out["text"] == "618 of 624, 99.04 %"
    assert out["share"] == pytest.approx(618 / 624)
    assert mean_reverting_share(df.iloc[:0])["text"] == "0 of 0, n/a"


def test_exclusion_summary_counts_by_reason() -> None:
    adf = pd.DataFrame(
        {
            "status": ["ok", "ok", "ok", "constant series", "too short: n < 50"],
            "mean_reverting": [True, True, False, False, False],
        }
    )
    out = exclusion_summary(adf, _vasicek_rows())
    got = {(r.stage, r.reason): (r.n_series, r.excluded_from_table) for r in out.itertuples()}
    assert got == {
        ("adf", "mean-reverting"): (2, False),
        ("adf", "unit root not rejected"): (1, False),
        ("adf", "not tested: constant series"): (1, False),
        ("adf", "not tested: too short"): (1, False),
        ("vasicek", "valid"): (3, False),
        ("vasicek", "eta1 outside (0,1)"): (2, True),
    }


@pytest.mark.parametrize("regression", ["c", "ct", "n"])
def test_adf_arch_columns_are_archs_full_adf(regression) -> None:
    """adf_stat_for_p_arch / p_value_arch without arch's second regression are what arch's own
    ADF at the chosen lag returns (stat and p-value), on 40 series of several kinds."""
    from arch.unitroot import ADF

    rng = np.random.default_rng(11)
    for k in range(40):
        n = int(rng.integers(150, 3000))
        phi = [0.0, 0.5, 0.95, 0.995, 1.0][k % 5]
        e = rng.standard_normal(n)
        x = np.empty(n)
        x[0] = e[0]
        for i in range(1, n):
            x[i] = phi * x[i - 1] + e[i]
        x += 0.3 * k
        res = adf_test(x, regression=regression, maxlag=20, autolag="AIC")
        assert res.status == "ok"
        ref = ADF(x, lags=res.used_lag, trend=regression)
        assert res.adf_stat_for_p_arch == pytest.approx(float(ref.stat), rel=1e-9, abs=1e-12)
        assert res.p_value_arch == pytest.approx(float(ref.pvalue), rel=1e-9, abs=1e-15)
