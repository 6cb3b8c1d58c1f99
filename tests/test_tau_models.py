"""The τ̃ model family (wavetime.tau_models): exact discretisation, likelihood, fits, the
selection rule and its boundary test, pooled fits, variograms — checked against independent
derivations (ouf.md, integrated_ou.md, dense Gaussian likelihoods, statsmodels) and on
synthetic platoons built from the paper's definition of τ̃."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.linalg import toeplitz
from scipy.stats import multivariate_normal

from wavetime.stats.integrated_ou import integrated_ou_loglik, integrated_ou_transition
from wavetime.synthetic import synthetic_platoon
from wavetime.tau_models import (
    TAU_MODELS_TABLE,
    MemberFit,
    PooledFit,
    columns,
    compare_series,
    critical_value,
    fit_member,
    prepare_series,
    simulate_member,
    stationary_cov,
    to_frame,
    transition,
    units,
)
from wavetime.tau_models import _kernels as K
from wavetime.tau_models.likelihood import increment_loglik, statsmodels_loglik
from wavetime.tau_models.pooled_boot import pooled_compare
from wavetime.tau_models.variogram import (
    empirical_semivariogram,
    model_semivariogram,
    variogram_table,
)
from wavetime.wave import wave_travel_time

OUF = {"alpha": 0.5, "kappa": 0.08, "sigma": 0.03}
IOU = {"alpha": 0.5, "sigma": 0.012}


# --- the family: Van Loan, stationary law, structure functions (ouf.md) ---------------------


def test_van_loan_matches_closed_form_and_stationary_law():
    # iou: integrated_ou.md's closed form F, Q
    f, q = transition("iou", (0.5,), 0.012, 1.0)
    f_ref, _, q_ref = integrated_ou_transition(0.5, 0.0, 0.012, 1.0)
    np.testing.assert_allclose(f, f_ref, rtol=1e-12)
    np.testing.assert_allclose(q, q_ref, rtol=1e-9)
    # ouf: P = F P Fᵀ + Q for the stationary P of ouf.md (κ 0.08, α 0.5, σ 0.03, Δ 1 s)
    r = (0.5 * 0.08, 0.58)
    f, q = transition("ouf", r, 0.03, 1.0)
    p = stationary_cov("ouf", r, 0.03)
    assert p[0, 0] == pytest.approx(0.03**2 / (2 * 0.5 * 0.08 * 0.58))
    np.testing.assert_allclose(f @ p @ f.T + q, p, atol=1e-17)
    # ou: the AR(1) of an OU
    f, q = transition("ou", (0.1,), 0.02, 2.0)
    assert f[0, 0] == pytest.approx(math.exp(-0.2))
    assert q[0, 0] == pytest.approx(0.02**2 * (1 - math.exp(-0.4)) / 0.2)


def test_ouf_autocorrelation_matches_the_notes():
    # ouf.md: 1 − ρ = 0.017 / 0.22 / 0.47 / 0.76 / 0.89 at h = 1 / 5 / 10 / 20 / 30 s
    a0, a1 = 0.04, 0.58
    var = 1.0 / (2 * a0 * a1)
    got = [K.structure(2, a0, a1, h) / (2 * var) for h in (1, 5, 10, 20, 30)]
    np.testing.assert_allclose(got, [0.017, 0.22, 0.47, 0.76, 0.89], atol=0.006)
    # complex roots: D(τ) from the state-space autocovariance e^{Aτ} P
    a0, a1 = 0.02, 0.1
    p = stationary_cov("ouf", (a0, a1), 1.0)
    for h in (0.5, 3.0, 17.0):
        f, _ = transition("ouf", (a0, a1), 1.0, h)
        d_ref = 2 * (p[0, 0] - (f @ p)[0, 0])
        assert K.structure(2, a0, a1, h) == pytest.approx(d_ref, rel=1e-9)


# --- the likelihood ---------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("member", "r", "sig"),
    [
        ("iou", (0.5,), 0.012),
        ("ou", (0.1,), 0.02),
        ("ouf", (0.04, 0.58), 0.03),
        ("ouf", (0.02, 0.1), 0.03),
    ],
)
@pytest.mark.parametrize("m", [1, 11, 21])
def test_banded_likelihood_equals_dense_gaussian(member, r, sig, m):
    rng = np.random.default_rng(3)
    y, _ = simulate_member(member, r, sig, 1.0, 120, rng)
    y = y[0] + 2e-3 * rng.standard_normal(120)
    x = np.diff(y)
    kind = {"iou": 0, "ou": 1, "ouf": 2}[member]
    lam = 4e-6 / sig**2
    g = K.increment_gammas(kind, r[0], r[1] if kind == 2 else 0.0, lam, 1.0, 0.1, m, x.size)
    dense = multivariate_normal(np.zeros(x.size), toeplitz(g * sig**2)).logpdf(x)
    got = increment_loglik(member, r, sig, 4e-6, x, np.zeros((x.size, 0)), 1.0, (m, 0.1))
    assert got == pytest.approx(dense, abs=1e-7)


@pytest.mark.parametrize(
    ("member", "r", "sig"),
    [("iou", (0.5,), 0.012), ("ou", (0.1,), 0.02), ("ouf", (0.04, 0.58), 0.03)],
)
def test_likelihood_equals_statsmodels_state_space(member, r, sig):
    rng = np.random.default_rng(4)
    y, _ = simulate_member(member, r, sig, 1.0, 200, rng)
    y = y[0] + 3e-3 * rng.standard_normal(200)
    got = increment_loglik(member, r, sig, 9e-6, np.diff(y), np.zeros((199, 0)), 1.0)
    ref = statsmodels_loglik(member, r, sig, 3e-3, y, 1.0) + 0.5 * math.log(2 * math.pi)
    assert got == pytest.approx(ref, abs=1e-6)


def test_iou_likelihood_is_the_robust_fits_diffuse_likelihood():
    rng = np.random.default_rng(5)
    y, _ = simulate_member("iou", (0.5,), 0.012, 1.0, 150, rng, mu=0.002)
    y = y[0] + 1e-3 * rng.standard_normal(150)
    ref = integrated_ou_loglik(y, 1.0, 0.5, 0.002, 0.012, 1e-3)
    xmat = np.full((149, 1), 1.0)
    got = increment_loglik(
        "iou", (0.5,), 0.012, 1e-6, np.diff(y), xmat, 1.0, beta=np.array([0.002])
    )
    assert got == pytest.approx(ref, abs=1e-8)


# --- fits, validity, selection ---------------------------------------------------------------


def _series_of(member, r, sig, n, seed, noise=3e-4):
    rng = np.random.default_rng(seed)
    y, _ = simulate_member(member, r, sig, 1.0, n, rng)
    return y[0] + noise * rng.standard_normal(n)


def test_fit_is_a_local_maximum_and_rows_have_the_declared_columns():
    y = _series_of("ouf", (0.04, 0.58), 0.03, 400, 11)
    s, status = prepare_series(y, 1.0, 1.0)
    assert status == "ok"
    f = fit_member(s, "ouf")
    assert f.valid, f.status
    x = np.diff(s.y)
    nv = math.copysign(f.noise_s**2, f.noise_s)
    ll0 = increment_loglik("ouf", (f.a0, f.a1), f.sigma, nv, x, np.zeros((x.size, 0)), 1.0)
    assert ll0 == pytest.approx(f.loglik, abs=1e-6)
    for da0, da1 in ((1.05, 1), (0.95, 1), (1, 1.05), (1, 0.95)):
        r = (f.a0 * da0, f.a1 * da1)
        assert increment_loglik("ouf", r, f.sigma, nv, x, np.zeros((x.size, 0)), 1.0) < ll0
    frame = to_frame([f], TAU_MODELS_TABLE)
    assert list(frame.columns) == columns(TAU_MODELS_TABLE)
    need = ["run", "follower", "segment", "model", "alpha", "kappa", "sigma", "sigma_tau"]
    need += ["tau_sd_s", "noise_s", "step_s", "n_obs", "loglik", "n_params", "aicc", "bic"]
    need += ["selected", "valid", "status"]
    assert set(need) <= set(frame.columns)
    for c in ("alpha", "kappa", "sigma", "sigma_tau"):
        assert {f"{c}_low", f"{c}_high"} <= set(frame.columns)
    assert units(MemberFit)["alpha"] == "1/s"


def test_exactly_one_selected_and_unusable_series_are_flagged():
    y = _series_of("iou", (0.5,), 0.012, 300, 12)
    v = 10 + np.sin(np.arange(300) / 7.0)
    fits = compare_series(y, 1.0, speed_mps=v, labels={"run": "r", "follower": 2, "segment": 0})
    assert [f.model for f in fits] == ["iou", "ou", "ouf", "iou+speed", "ou+speed", "ouf+speed"]
    assert sum(f.selected for f in fits) == 1
    assert all(f.run == "r" and f.follower == 2 for f in fits)
    short = compare_series(y[:20], 1.0)
    assert sum(f.selected for f in short) == 1
    assert not any(f.valid for f in short) and short[0].status.startswith("too short")
    const = compare_series(np.full(100, 1.5), 1.0)
    assert {f.status for f in const} == {"constant series"}


def test_no_silently_absurd_rate_on_short_or_white_rate_series():
    # τ̃ an OU (no memory in ξ): iou's α and ouf's α run away -> flagged, not reported valid
    y = _series_of("ou", (0.1,), 0.02, 300, 13)
    fits = {f.model: f for f in compare_series(y, 1.0)}
    assert fits["ou"].valid and fits["ou"].selected
    for m in ("iou", "ouf"):
        f = fits[m]
        assert not f.valid or f.alpha * f.step_s <= 10, f
    # 40 s records (NGSIM pieces): every valid rate is inside the resolvable range
    for seed in range(5):
        y = _series_of("ouf", (0.04, 0.58), 0.03, 40, 20 + seed)
        for f in compare_series(y, 1.0):
            if f.valid:
                for r in (f.alpha, f.kappa):
                    if math.isfinite(r) and r > 0:
                        assert r * f.step_s <= 10 and r * 39 >= 0.1
                        assert f.model.startswith("iou") or r < 5


def test_speed_regressor_recovers_state_dependence():
    rng = np.random.default_rng(14)
    n = 400
    v = 12 + np.cumsum(rng.standard_normal(n)) * 0.3
    y = _series_of("ouf", (0.04, 0.58), 0.03, n, 15) + 0.02 * (v - v.mean())
    fits = {f.model: f for f in compare_series(y, 1.0, speed_mps=v)}
    f = fits["ouf+speed"]
    assert f.speed_coef_low < 0.02 < f.speed_coef_high
    assert fits["ouf+speed"].selected
    assert 0 < f.speed_share < 1


# --- the boundary test ------------------------------------------------------------------------


def test_critical_values_are_tabulated_with_their_generator():
    from wavetime.tau_models import _critical_table
    from wavetime.tau_models.critical import SEED

    tab = _critical_table.TABLE
    assert tab["seed"] == SEED and tab["reps"] >= 100
    c = [critical_value(n) for n in (30, 100, 300, 1000)]
    assert all(1.0 < v < 8.0 for v in c)


@pytest.mark.slow
@pytest.mark.parametrize(("alpha", "n"), [(0.5, 300), (0.25, 150)])
def test_boundary_test_has_its_size_on_the_papers_model(alpha, n):
    """Fresh simulations of the paper's model (not the table's seed): the 5 % test rejects
    κ = 0 in 5 % of series (binomial 99 % range for 200 series: 1.5 - 10 %)."""
    from wavetime.tau_models.critical import simulate_lr

    lr = simulate_lr(n, alpha, 200, np.random.default_rng(777))
    size = float(np.mean(lr > critical_value(n)))
    assert 0.015 <= size <= 0.10, size


# --- truth on synthetic platoons (x_n(t) = x_{n-1}(t - τ̃_n(t)) - w τ̃_n(t)) -------------------


def _platoon_series(truth, *, noise_m, smooth_s, n_runs, duration_s=400.0, seed0=0):
    """τ̃ (at the true w) and GNSS-like Doppler speeds of 2 followers per synthetic run."""
    kw = dict(OUF) if truth == "ouf" else dict(IOU)
    kw.update(position_noise_m=noise_m, smooth_s=smooth_s, speed_noise_mps=0.05, tau0_s=2.0)
    out = []
    for seed in range(seed0, seed0 + n_runs):
        run = synthetic_platoon(n_followers=2, duration_s=duration_s, seed=seed, **kw)
        tr = run.trajectories
        for f in (2, 3):
            lead, fol = tr[tr.vehicle == f - 1], tr[tr.vehicle == f]
            tau = wave_travel_time(
                fol.time_s.to_numpy(), lead.position_m.to_numpy(), fol.position_m.to_numpy(), 5.0
            )
            out.append((tau, fol.speed_mps.to_numpy()))
    return out


def _selected(fits):
    return next(f for f in fits if f.selected)


@pytest.mark.slow
@pytest.mark.parametrize(("noise_m", "smooth_s"), [(0.0, 0.0), (0.005, 0.0), (0.005, 1.0)])
def test_truth_ouf_platoons(noise_m, smooth_s):
    """τ̃ from an OUF (κ 0.08, α 0.5 1/s): ouf selected for >= 80 % of 20 series, rate medians
    within 25 %, σ within 20 %, 95 % intervals cover >= 80 %; speeds are Doppler-like."""
    data = _platoon_series("ouf", noise_m=noise_m, smooth_s=smooth_s, n_runs=10)
    res = [compare_series(tau, 0.1, speed_mps=v, smoothing_s="auto") for tau, v in data]
    share = np.mean([_selected(f).model.split("+")[0] == "ouf" for f in res])
    assert share >= 0.8, share
    if smooth_s > 0:
        # a 1 s average at a 1 s step is found at the 0.5 s screen step (compare.py); the
        # known span gives the same model
        auto = [next(f for f in fits if f.model == "ouf") for fits in res]
        assert np.mean([f.smoothing_s == pytest.approx(smooth_s) for f in auto]) >= 0.8
        assert abs(np.median([f.sigma for f in auto if f.valid]) / OUF["sigma"] - 1) <= 0.2
        res = [compare_series(tau, 0.1, speed_mps=v, smoothing_s=smooth_s) for tau, v in data]
        assert np.mean([_selected(f).model.split("+")[0] == "ouf" for f in res]) >= 0.8
    ouf = [next(f for f in fits if f.model == "ouf") for fits in res]
    ok = [f for f in ouf if f.valid and not math.isfinite(f.period_s)]
    assert len(ok) >= 16
    for name, tol in (("alpha", 0.25), ("kappa", 0.25), ("sigma", 0.20)):
        med = float(np.median([getattr(f, name) for f in ok]))
        assert abs(med / OUF[name] - 1) <= tol, (name, med)
        cover = np.mean(
            [getattr(f, name + "_low") <= OUF[name] <= getattr(f, name + "_high") for f in ok]
        )
        assert cover >= 0.8, (name, cover)


@pytest.mark.slow
@pytest.mark.parametrize(("noise_m", "smooth_s"), [(0.0, 0.0), (0.005, 0.0), (0.005, 1.0)])
def test_truth_paper_model_platoons(noise_m, smooth_s):
    """τ̃ from the paper's model (κ = 0, far from τ̃'s bounds): iou selected for >= 70 %."""
    data = _platoon_series("iou", noise_m=noise_m, smooth_s=smooth_s, n_runs=10, seed0=100)
    res = [compare_series(tau, 0.1, speed_mps=v, smoothing_s="auto") for tau, v in data]
    share = np.mean([_selected(f).model.split("+")[0] == "iou" for f in res])
    assert share >= 0.7, share
    iou = [next(f for f in fits if f.model == "iou") for fits in res]
    med = float(np.median([f.alpha for f in iou if f.valid]))
    assert abs(med / IOU["alpha"] - 1) <= 0.25, med


@pytest.mark.slow
def test_step_invariance_on_truth():
    """A model that describes the data gives rates that do not move with the step."""
    data = _platoon_series("ouf", noise_m=0.005, smooth_s=0.0, n_runs=6, seed0=200)
    med = {}
    for step in (0.5, 1.0, 2.0):
        fits = [
            next(
                f for f in compare_series(t, 0.1, step_s=step, smoothing_s=0.0) if f.model == "ouf"
            )
            for t, _ in data
        ]
        med[step] = (np.median([f.alpha for f in fits]), np.median([f.kappa for f in fits]))
    for step in (0.5, 2.0):
        for j in (0, 1):
            assert abs(med[step][j] / med[1.0][j] - 1) < 0.25, med


def test_doppler_speeds_are_nonnegative_and_independent_of_position_noise():
    slow = {"v0_mps": 1.5, "amplitudes_mps": (1.0,), "periods_s": (20.0,), **OUF}
    a, b = (
        synthetic_platoon(duration_s=60, seed=1, position_noise_m=e, speed_noise_mps=0.1, **slow)
        for e in (0.05, 0.0)
    )
    va, vb = a.trajectories.speed_mps.to_numpy(), b.trajectories.speed_mps.to_numpy()
    assert va.min() >= 0.0
    np.testing.assert_array_equal(va, vb)  # position noise does not enter the speeds
    assert a.truth.tau_tilde_s.std() > 0


# --- pooled fits and variograms --------------------------------------------------------------


@pytest.mark.slow
def test_pooled_fit_identifies_rates_from_short_series():
    """60 pieces of 60 s each (too short alone): the pooled ouf recovers α, κ within 25 %
    (with 20 pieces the κ interval is about ×3 wide: measured 0.07 - 0.11 over seeds)."""
    series = [
        prepare_series(_series_of("ouf", (0.04, 0.58), 0.03, 60, 40 + i), 1.0, 1.0)[0]
        for i in range(60)
    ]
    # the κ = 0 test by the bootstrap (20 replicates: p = 1/21 < 0.05 when none reaches LR)
    fits = {f.model: f for f in pooled_compare(series, group="g", reps=20, seed=1)}
    f = fits["ouf"]
    assert f.lr_p < 0.05 and f.rule.startswith("bootstrap"), f.rule
    assert f.valid, f.status
    assert fits["ouf"].selected
    assert abs(f.alpha / 0.5 - 1) < 0.25 and abs(f.kappa / 0.08 - 1) < 0.25, f
    assert f.alpha_low < 0.5 < f.alpha_high and f.kappa_low < 0.08 < f.kappa_high


def test_model_semivariogram_is_the_expected_empirical_one():
    """γ of the observed samples (noise, smoothing, drift) against the empirical mean over
    exact simulations of the same model: the same statistic (ouf.md's trap)."""
    rng = np.random.default_rng(50)
    for member, r, sig in (("ouf", (0.04, 0.58), 0.03), ("iou", (0.5,), 0.012)):
        y, _ = simulate_member(member, r, sig, 1.0, 200, rng, n_series=400)
        y = y + 2e-3 * rng.standard_normal(y.shape)
        emp = empirical_semivariogram(y, 60).mean(axis=0)
        base = MemberFit(model=member, step_s=1.0, noise_s=2e-3, smoothing_s=0.0, mu=0.0)
        if member == "ouf":
            base = base.replace(a0=r[0], a1=r[1], sigma=sig)
        else:
            base = base.replace(alpha=r[0], sigma=sig)
        mod = model_semivariogram(base, np.arange(1, 61) * 1.0, 0.1)
        np.testing.assert_allclose(emp, mod, rtol=0.12)
    # the population semivariogram of ouf.md (no noise): γ = Var y (1 − ρ)
    f = MemberFit(model="ouf", a0=0.04, a1=0.58, sigma=0.03, noise_s=0.0, step_s=1.0)
    var = 0.03**2 / (2 * 0.04 * 0.58)
    got = model_semivariogram(f, np.array([1.0, 10.0, 30.0]), 0.1) / var
    np.testing.assert_allclose(got, [0.017, 0.47, 0.89], atol=0.006)


def test_variogram_table_shapes_and_bands():
    ys = [_series_of("ouf", (0.04, 0.58), 0.03, n, 60 + n) for n in (120, 160, 200)]
    fits = [compare_series(y, 1.0, smoothing_s=0.0) for y in ys]
    tab = variogram_table(ys, fits, step_s=1.0, dt_s=1.0, n_boot=20, seed=1, dataset="d")
    assert set(tab["curve"]) == {"empirical", "selected", "iou"}
    emp = tab[tab.curve == "empirical"]
    assert emp.lag_s.max() == 100 and emp.n_series.iloc[-1] == 1 and emp.n_series.iloc[0] == 3
    sel = tab[tab.curve == "selected"]
    assert np.all(sel.band_low_s2 <= sel.band_high_s2)
    inside = np.mean(
        (emp.median_s2.to_numpy() >= sel.band_low_s2.to_numpy())
        & (emp.median_s2.to_numpy() <= sel.band_high_s2.to_numpy())
    )
    assert inside > 0.5


def test_auto_smoothing_detects_a_2s_average():
    """A 2 s moving average of the positions is found by smoothing_s="auto" (the robust fit's
    rule); ignored it would cost ouf's α 75 % (measured: 0.12 instead of 0.5)."""
    data = _platoon_series("ouf", noise_m=0.0, smooth_s=2.0, n_runs=2, duration_s=300.0)
    ouf = [next(f for f in compare_series(t, 0.1) if f.model == "ouf") for t, _ in data]
    assert all(f.smoothing_s == pytest.approx(2.0) for f in ouf)
    assert abs(np.median([f.alpha for f in ouf]) / OUF["alpha"] - 1) < 0.3


# --- the pooled boundary test: a parametric bootstrap of the pooled LR ------------------------


def _iou_group(n_series, n, seed, *, noise=3e-4, mu_sd=0.002):
    """A group from the paper's model (α 0.5, σ 0.012, κ = 0) with its own drift per series
    and 5 mm-like white error on τ̃, prepared at a 1 s step (no smoothing)."""
    from wavetime.tau_models.pooled_boot import null_group

    return null_group(np.random.default_rng(seed), n_series, n, noise_s=noise, mu_sd=mu_sd)


def test_pooled_loglik_is_the_sum_of_the_series_likelihoods():
    """The compiled summed likelihood at the pooled optimum = Σ of each series' exact
    likelihood (likelihood.increment_loglik, its own drift by GLS) at the shared parameters,
    with and without a moving average (paper's-model series for iou, OUF ones for ouf: at
    ouf's κ → 0 the likelihood is too ill-conditioned for a 1e-6 comparison)."""
    from wavetime.tau_models.fit import _design
    from wavetime.tau_models.pooled import pooled_fit

    rng = np.random.default_rng(11)
    kern = np.ones(11) / 11
    for model, r0, sig in (("iou", (0.5,), 0.012), ("ouf", (0.04, 0.58), 0.03)):
        fine = simulate_member(model, r0, sig, 0.1, 1200, rng, n_series=5)[0]
        group = [
            prepare_series(p[::10] + 3e-4 * rng.standard_normal(120), 1.0, 1.0)[0] for p in fine[:3]
        ]
        group += [
            prepare_series(np.convolve(p, kern, mode="same")[5:-5], 0.1, 1.0, None, 1.0)[0]
            for p in fine[3:]
        ]
        f = pooled_fit(group, model, intervals=False)
        noise_var = math.copysign(f.noise_s**2, f.noise_s)
        r = (f.alpha,) if model == "iou" else (f.alpha * f.kappa, f.alpha + f.kappa)
        if model == "ouf" and math.isfinite(f.period_s):  # complex roots: ζ ± iω
            r = (f.alpha**2 + (2 * math.pi / f.period_s) ** 2, 2 * f.alpha)
        total = sum(
            increment_loglik(
                model,
                r,
                f.sigma,
                noise_var,
                np.diff(s.y),
                _design(s, model, False),
                s.step_s,
                s.smooth,
            )
            for s in group
        )
        assert f.loglik == pytest.approx(total, abs=1e-6), model


def test_bootstrap_draws_are_the_fitted_pooled_iou():
    """The replicates have each series' length and smoothing, its profiled drift as the mean
    increment and the fitted model's increment autocovariances at lags 0 - 2 (the kernel's γ:
    an independent check of the path simulator + moving average + white error; a 1 s average
    moves γ(0) by 7 %, an error of 3 ms by 15 %; measured within 1.9 % at 1000 replicates)."""
    from wavetime.tau_models.pooled import drifts
    from wavetime.tau_models.pooled_boot import simulate_iou_group

    rng = np.random.default_rng(3)
    y = simulate_member("iou", (0.5,), 0.012, 0.1, 1500, rng, mu=0.004)[0][0]
    smooth = prepare_series(y, 0.1, 1.0, None, 1.0)[0]
    plain = _iou_group(1, 150, 8)[0]
    # a white error, and a negative error variance (no white error has it: exact increments)
    for noise in (3e-3, -1e-3):
        fit = PooledFit(model="iou", alpha=0.5, sigma=0.012, noise_s=noise, step_s=1.0)
        reps = simulate_iou_group([smooth, plain], fit, 1000, 4)
        mus = drifts([smooth, plain], fit)
        lam = math.copysign(noise**2, noise) / 0.012**2
        for i, s in enumerate((smooth, plain)):
            x = np.array([np.diff(r[i].y) for r in reps])
            assert reps[0][i].y.size == s.y.size and reps[0][i].smooth == s.smooth
            g = 0.012**2 * K.increment_gammas(0, 0.5, 0.0, lam, 1.0, 0.1, s.smooth[0], 3)
            xc = x - x.mean()
            got = [np.mean(xc[:, h:] * xc[:, : xc.shape[1] - h]) for h in range(3)]
            np.testing.assert_allclose(got, g, rtol=0.035, err_msg=f"{noise} {i}")
            # the mean increment of one replicate has sd ≈ (σ/α)/√T (ξ's long-run variance)
            sd = 0.012 / 0.5 / math.sqrt(s.duration_s * len(reps))
            assert abs(x.mean() - mus[i]) < 4 * sd, (x.mean(), mus[i], sd)


def test_pooled_rule_budget_and_determinism():
    """Same seed, same rows; ``reps = 0``, and a budget that not one series fits, fall back
    to AICc and say so; a group whose LR is far inside its null law stops early (p ≥ 0.05
    certain)."""
    group = _iou_group(4, 100, 21)
    a = pooled_compare(group, reps=20, seed=7)
    assert to_frame(a, PooledFit).equals(
        to_frame(pooled_compare(group, reps=20, seed=7), PooledFit)
    )
    assert sum(f.selected for f in a) == 1
    assert len({(f.lr, f.lr_p, f.lr_boot, f.rule) for f in a}) == 1  # the group's test
    t = a[0]
    # the statistic: ouf with iou's drifts nests iou at κ = 0, so LR >= 0 (to the optimiser)
    assert t.lr > -1e-3
    assert 0 < t.lr_boot <= 20 and t.rule.startswith("bootstrap")
    if t.lr_boot < 20:  # stopped at h = ⌈0.05·20⌉ = 1 exceedance: p = 1/l
        assert t.lr_p == pytest.approx(1 / t.lr_boot) and "stopped early" in t.rule
    else:
        assert t.lr_p == pytest.approx(1 / 21)  # no replicate reached LR
    over = pooled_compare(group, reps=20, seed=7, max_work=20 * 99)  # 99 < 100 samples
    off = pooled_compare(group, reps=0)
    for rows in (over, off):
        assert all(f.lr_boot == 0 and math.isnan(f.lr_p) for f in rows)
        assert all(f.rule.startswith("aicc") for f in rows)
        valid = [f for f in rows if f.valid]
        assert next(f for f in rows if f.selected) == min(valid, key=lambda f: f.aicc)
    assert "over budget" in over[0].rule and "pooled_boot = 0" in off[0].rule
    cut = pooled_compare(group, reps=40, seed=7, max_work=25 * 400)
    assert cut[0].lr_boot <= 25 and ("cut to 25" in cut[0].rule or "stopped" in cut[0].rule)


def test_pooled_test_over_budget_runs_on_a_blind_subsample():
    """Over the budget (fewer than 20 replicates of the whole group) the κ = 0 test is the
    same bootstrap on a subsample of the series: at most budget / B samples, the series
    chosen by the seed alone (the same indices for another group of the same lengths), its
    LR, p and replicates exactly those of ``boundary_test`` on that subsample; the pooled
    fits stay the whole group's."""
    from wavetime.pipeline.tau_models import _boundary_cell
    from wavetime.tau_models.pooled import pooled_fit
    from wavetime.tau_models.pooled_boot import boundary_test, subsample

    group, other = _iou_group(4, 100, 21), _iou_group(4, 100, 99)
    keep = subsample(group, 380, 7)
    assert len(keep) == 3 and keep == subsample(other, 380, 7)
    assert subsample(group, 380, 8) != keep or subsample(group, 380, 9) != keep  # the seed's
    rows = pooled_compare(group, reps=20, seed=7, max_work=19 * 400)  # 19 replicates: over
    part = [group[i] for i in keep]
    iou, ouf = (pooled_fit(part, m, intervals=False) for m in ("iou", "ouf"))
    direct = boundary_test(part, iou, ouf, reps=20, seed=7, max_work=19 * 400)
    assert math.isfinite(direct.p_value) and direct.reps > 0
    for f in rows:
        assert (f.lr, f.lr_p, f.lr_boot) == (direct.lr, direct.p_value, direct.reps)
        assert f.rule.startswith("bootstrap") and "subsample of 3 of 4 series" in f.rule
    # the printed table reads the rule this test produced
    r = rows[0]
    cell = _boundary_cell({"kind": "pooled", "lr": r.lr, "lr_p": r.lr_p, "rule": r.rule})
    assert cell.endswith(" on 3 of 4 series"), cell
    whole = {f.model: f for f in pooled_compare(group, reps=20, seed=7)}
    for f in rows:
        assert (f.alpha, f.kappa, f.loglik) == (
            whole[f.model].alpha,
            whole[f.model].kappa,
            whole[f.model].loglik,
        )


@pytest.mark.slow
def test_pooled_bootstrap_has_its_size_on_the_papers_model():
    """30 groups of the paper's model (κ = 0; 8 series of 300 s, α 0.5, σ 0.012, ξ's mean
    drawn per series with sd 0.002, 0.3 ms error ≈ 5 mm of position), fitted and tested as
    the pipeline does with B = 20, fresh seeds (not the documented ones). A test of the right
    size rejects with probability 1/21 (no replicate reaches LR): Binomial(30, 1/21) ≥ 6
    has probability 0.2 %. 30 groups (≈ 1 min CPU) cannot pin a 5 % rate (sd 4 %), so the
    p-values' uniformity is tested too, loosely: P(p ≤ 1/l) = 1/l, here p ≤ 0.5 and p ≤ 0.2
    within 3 binomial sd of 0.5 and 0.2. The plain-LR bootstrap fails this (measured 0.80 and 0.49
    over 100 groups); ``python -m wavetime.tau_models.pooled_boot 200 99`` measures the
    rejection rate at B = 99 (docs/TAU_MODELS.md)."""
    from wavetime.tau_models.pooled_boot import null_pvalues

    p = null_pvalues(30, reps=20, seed=777)
    assert np.sum(p < 0.05) <= 5, p
    assert 0.22 <= np.mean(p <= 0.5) <= 0.78, p
    assert np.mean(p <= 0.2) <= 0.42, p


@pytest.mark.slow
def test_pooled_bootstrap_selects_ouf_for_a_shared_kappa():
    """Groups of an OUF with one κ (0.08, α 0.5, σ 0.03; 8 series of 300 s, 0.3 ms error):
    the test rejects κ = 0 (no replicate reaches LR: p = 1/21 at B = 20) and pooled ``ouf``
    is selected, its κ within 50 %."""
    for seed in range(2):
        rng = np.random.default_rng(900 + seed)
        y, _ = simulate_member("ouf", (0.04, 0.58), 0.03, 1.0, 300, rng, n_series=8)
        group = [prepare_series(p + 3e-4 * rng.standard_normal(300), 1.0, 1.0)[0] for p in y]
        rows = {f.model: f for f in pooled_compare(group, reps=20, seed=seed)}
        assert rows["ouf"].selected, rows["ouf"].rule
        assert rows["ouf"].lr_p == pytest.approx(1 / 21) and rows["ouf"].lr_boot == 20
        assert abs(rows["ouf"].kappa / 0.08 - 1) < 0.5, rows["ouf"]


def test_pooled_boot_defaults_are_the_configs():
    """The library's κ = 0 test defaults are the config defaults (one value, two homes)."""
    from wavetime.tau_models import pooled_boot
    from wavetime.workflow.settings import TauModels

    assert (TauModels().pooled_boot, TauModels().pooled_boot_max_work) == (
        pooled_boot.REPS,
        pooled_boot.MAX_WORK,
    )
