"""wavetime.wave_speed: the eq. 6 profile in w, its interval, the bound flag, one w per platoon."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from wavetime import io as wio
from wavetime.newell import calibrate_newell, newell_trajectory
from wavetime.wave_speed import (
    effective_sample_size,
    pooled_w,
    tau_at_w,
    w_identification,
    w_interval,
)

REPO = Path(__file__).resolve().parents[1]
TAU_B, W_B = (0.1, 3.0), (1.0, 10.0)


@pytest.fixture(scope="module")
def leader():
    canon = wio.read_pairs(REPO / "data/raw/hefei/dataVehicle101.txt")
    lead, fol = canon[canon.vehicle == 1], canon[canon.vehicle == 2]
    return lead.time_s.to_numpy(), lead.position_m.to_numpy(), fol.position_m.to_numpy()


def _ar1(n: int, phi: float, sd: float, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    z = rng.normal(0.0, sd * np.sqrt(1 - phi**2), n)
    e = np.empty(n)
    e[0] = rng.normal(0.0, sd)
    for i in range(1, n):
        e[i] = phi * e[i - 1] + z[i]
    return e


def test_effective_sample_size_of_ar1_and_white_noise():
    # AR(1): tau_int = (1 + phi)/(1 - phi) = 19 at phi = 0.9 (textbook)
    m_eff, tau = effective_sample_size(_ar1(200_000, 0.9, 1.0, 0))
    assert tau == pytest.approx(19.0, rel=0.1)
    assert m_eff == pytest.approx(200_000 / tau)
    _, tau_white = effective_sample_size(np.random.default_rng(1).normal(size=50_000))
    assert tau_white == pytest.approx(1.0, abs=0.1)


def test_interval_contains_an_optimum_between_grid_points():
    prof = {"w_mps": np.array([1.0, 2.0, 3.0]), "rmspe": np.array([2.0, 1.01, 2.0])}
    lo, hi = w_interval(prof, 1.0, m_eff=1000.0, w_hat=2.4)
    assert lo < 2.4 < hi and 2.0 < hi < 3.0


@pytest.mark.slow
def test_interval_covers_the_true_w_of_newell_followers_with_correlated_errors(leader):
    """Newell followers (tau = 1.2 s, w = 5.5 m/s) of a real leader, plus AR(1) position
    errors (phi = 0.95, 0.3 m: a driver's deviations lasting seconds). The profile interval with
    the autocorrelation-corrected sample size covers w in most of 20 replicates (nominal 95 %);
    without the correction (M_eff = M) it would be ~6x narrower and miss most of the time."""
    t, xl, xf = leader
    xn = newell_trajectory(t, xl, xf, 1.2, 5.5, 25.0)
    covered, naive_covered = 0, 0
    for s in range(20):
        x = xn + _ar1(t.size, 0.95, 0.3, s)
        fit = calibrate_newell(
            t, xl, x, tau_bounds_s=TAU_B, w_bounds_mps=W_B, vmax_mps=25.0, seed=s
        )
        ide = w_identification(t, xl, x, fit, tau_bounds_s=TAU_B, w_bounds_mps=W_B)
        assert ide.w_low_mps <= fit.w_mps <= ide.w_high_mps
        assert not ide.w_at_bound
        covered += ide.w_low_mps <= 5.5 <= ide.w_high_mps
        lo, hi = w_interval(ide.profile, fit.rmspe, float(t.size), w_hat=fit.w_mps)
        naive_covered += lo <= 5.5 <= hi
    assert covered >= 15
    assert naive_covered < covered


def test_a_weakly_identified_real_pair_has_a_wide_interval_and_a_bound_flag(leader):
    t, xl, xf = leader
    fit = calibrate_newell(t, xl, xf, tau_bounds_s=TAU_B, w_bounds_mps=(3.0, 8.0), seed=0)
    ide = w_identification(t, xl, xf, fit, tau_bounds_s=TAU_B, w_bounds_mps=(3.0, 8.0))
    # eq. 6 varies by a few % along the valley of this pair (docs/CHOICES.md: w weakly identified),
    # less than the 11 % its ~19 effective samples resolve
    prof = ide.profile["rmspe"]
    assert prof.max() / prof.min() < 1.05 and ide.m_eff < 40
    assert ide.w_at_bound == (fit.w_mps <= 3.005 or fit.w_mps >= 7.995)
    assert (ide.w_low_mps, ide.w_high_mps) == (3.0, 8.0)


def test_pooled_w_of_a_platoon_with_one_wave_speed(leader):
    t, xl, xf = leader
    profiles, m_effs, taus = [], [], (0.9, 1.2, 1.5)
    for k, tau in enumerate(taus):
        x = newell_trajectory(t, xl, xf, tau, 5.0, 25.0) + _ar1(t.size, 0.9, 0.2, 10 + k)
        fit = calibrate_newell(
            t, xl, x, tau_bounds_s=TAU_B, w_bounds_mps=W_B, vmax_mps=25.0, seed=k
        )
        ide = w_identification(t, xl, x, fit, tau_bounds_s=TAU_B, w_bounds_mps=W_B)
        profiles.append(ide.profile)
        m_effs.append(ide.m_eff)
        # at the true w, the re-minimised tau is the generating one
        tau_hat, _ = tau_at_w(t, xl, x, 5.0, tau_bounds_s=TAU_B, vmax_mps=25.0)
        assert tau_hat == pytest.approx(tau, abs=0.03)
    assert pooled_w(profiles, m_effs) == pytest.approx(5.0, abs=0.25)


def test_pooled_w_weights_pairs_by_their_information():
    w = np.linspace(1.0, 9.0, 81)
    sharp = {"w_mps": w, "rmspe": 1.0 + (w - 3.0) ** 2}
    flat = {"w_mps": w, "rmspe": 1.0 + 0.01 * (w - 7.0) ** 2}
    assert pooled_w([sharp, flat], [100.0, 100.0]) == pytest.approx(3.0, abs=0.1)
    assert pooled_w([sharp, flat], [1.0, 1e6]) == pytest.approx(7.0, abs=0.3)


def test_spacing_errors_are_the_terms_of_the_calibrated_eq6(leader):
    """sqrt(sum e^2)/(N - 1) of newell.spacing_errors equals the calibration's eq. 6 value on
    the same window (the profile's M_eff is computed from these terms)."""
    from wavetime.newell import default_vmax_mps, newell_rmspe_population, spacing_errors

    t, xl, xf = leader
    vmax = default_vmax_mps(t, xf)
    e = spacing_errors(t, xl, xf, 1.3, 4.0, vmax, 3.0)
    assert e.size == t.size - 30  # t >= t0 + 3 s
    ref = newell_rmspe_population(t, xl, xf, np.array([1.3]), np.array([4.0]), vmax, 3.0)[0]
    assert np.sqrt(e @ e) / (e.size - 1) == pytest.approx(ref, rel=1e-12)
