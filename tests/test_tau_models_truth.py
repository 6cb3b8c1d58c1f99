"""Fast truth checks of the τ̃ model comparison's processing model (issue 17, item 6): exact
OUF / paper's-model paths (wavetime.tau_models.simulate_member, known parameters) observed
through a moving average or white error, fitted by compare_series."""

from __future__ import annotations

import numpy as np
import pytest

from wavetime.tau_models import compare_series
from wavetime.tau_models.compare import screen_step

OUF = {"alpha": 0.5, "kappa": 0.08, "sigma": 0.03}
_A0, _A1 = OUF["alpha"] * OUF["kappa"], OUF["alpha"] + OUF["kappa"]


def _ouf_paths(n_series: int, seed: int, smooth_points: int) -> np.ndarray:
    """τ̃ = 2 s + an exact OUF path on a 0.1 s grid, 400 s, averaged over ``smooth_points``."""
    from wavetime.tau_models import simulate_member

    rng = np.random.default_rng(seed)
    n = 4001 + smooth_points - 1
    y, _ = simulate_member("ouf", (_A0, _A1), OUF["sigma"], 0.1, n, rng, n_series=n_series)
    kern = np.ones(smooth_points) / smooth_points
    return 2.0 + np.array([np.convolve(p, kern, mode="valid") for p in y])


def test_screen_step_is_the_finest_half_step_on_the_data_grid():
    assert screen_step(0.1, 1.0) == pytest.approx(0.5)
    assert screen_step(0.1, 2.0) == pytest.approx(1.0)
    assert screen_step(0.1, 0.3) == pytest.approx(0.1)
    assert screen_step(0.1, 0.1) == pytest.approx(0.1)  # no finer step: the model step


def test_a_1s_average_at_a_1s_step_is_detected_and_modelled_exactly():
    """A 1 s average (11 points of 0.1 s) at the 1 s model step: invisible at 1 s (the signed
    error mimics it; σ was 10 % low, its intervals covered 61 %), found at the 0.5 s screen
    step for every series, and then the auto fit is the known-span fit: σ unbiased and
    covered. Without the average (white error instead) no span is adopted."""
    paths = _ouf_paths(6, 20261221, 11)
    auto = [compare_series(p, 0.1, smoothing_s="auto") for p in paths]
    known = [compare_series(p, 0.1, smoothing_s=1.0) for p in paths]
    assert all(f.smoothing_s == pytest.approx(1.0) for fits in auto for f in fits)
    ouf = [next(f for f in fits if f.model == "ouf") for fits in auto]
    ouf_known = [next(f for f in fits if f.model == "ouf") for fits in known]
    for a, k in zip(ouf, ouf_known, strict=True):
        assert a.sigma == pytest.approx(k.sigma, rel=1e-2)
        assert a.loglik == pytest.approx(k.loglik, abs=0.05)
    assert abs(np.median([f.sigma for f in ouf]) / OUF["sigma"] - 1) < 0.1
    assert np.mean([f.sigma_low <= OUF["sigma"] <= f.sigma_high for f in ouf]) >= 5 / 6

    rng = np.random.default_rng(7)
    noisy = _ouf_paths(4, 20261222, 1) + 0.002 * rng.standard_normal((4, 4001))
    assert all(
        f.smoothing_s == 0.0 for p in noisy for f in compare_series(p, 0.1, smoothing_s="auto")
    )


def test_a_wrong_w_rescales_sigma_as_w_scale_sd_says():
    """τ̃ from the definition x_n(t) = x_{n−1}(t − τ̃) − w τ̃ (paper's model, w = 5 m/s)
    extracted at ŵ = 3.5 and 6.5 m/s: log σ̂ moves, on the median of 6 followers, by the
    first-order scale log((v̄ + w)/(v̄ + ŵ)) that :func:`w_scale_sd` turns into σ's interval
    (ratio of the moves measured 0.72 – 1.18 over seeds 3 – 8; per series 0 – 1.9, since the
    part of τ̃ that tracks the leader's speed moves σ̂ too)."""
    from wavetime.synthetic import synthetic_platoon
    from wavetime.tau_models import w_scale_sd
    from wavetime.wave import wave_travel_time

    run = synthetic_platoon(
        n_followers=6, duration_s=300.0, seed=3, alpha=0.5, sigma=0.012, tau0_s=2.0, w_mps=5.0
    )
    tr = run.trajectories
    ratios = []
    for f in range(2, 8):
        lead, fol = tr[tr.vehicle == f - 1], tr[tr.vehicle == f]
        v = float(fol.speed_mps.mean())
        sig = {}
        for w_hat in (3.5, 6.5):
            tau = wave_travel_time(
                fol.time_s.to_numpy(), lead.position_m.to_numpy(), fol.position_m.to_numpy(), w_hat
            )
            fits = compare_series(tau, 0.1, smoothing_s=0.0)
            sig[w_hat] = next(x for x in fits if x.model == "iou").sigma
        ratios.append(np.log(sig[3.5] / sig[6.5]) / np.log((v + 6.5) / (v + 3.5)))
        assert w_scale_sd(3.5, 6.5, v) == pytest.approx(np.log((v + 6.5) / (v + 3.5)) / 3.919928)
    assert 0.6 <= float(np.median(ratios)) <= 1.5, ratios
    assert w_scale_sd(3.5, float("nan"), 10.0) == 0.0


def test_sigma_interval_adds_the_w_scale_in_quadrature_rates_untouched():
    paths = _ouf_paths(1, 11, 1)
    cond = {f.model: f for f in compare_series(paths[0], 0.1, smoothing_s=0.0)}
    wide = {f.model: f for f in compare_series(paths[0], 0.1, smoothing_s=0.0, scale_sd=0.1)}
    z = 1.959963984540054
    for m in ("iou", "ou", "ouf"):
        a, b = cond[m], wide[m]
        s = "sigma_tau" if m == "ou" else "sigma"
        for name in ("loglik", "alpha", "alpha_low", "kappa_high", s, "selected", "valid"):
            assert getattr(a, name) == getattr(b, name) or np.isnan(getattr(a, name))
        half = np.log(getattr(a, s + "_high") / getattr(a, s)) / z
        half_w = np.log(getattr(b, s + "_high") / getattr(b, s)) / z
        assert half_w == pytest.approx(np.hypot(half, 0.1), rel=1e-9)
        assert np.log(getattr(b, s) / getattr(b, s + "_low")) / z == pytest.approx(half_w)
