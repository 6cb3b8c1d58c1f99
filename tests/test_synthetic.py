"""wavetime.synthetic: the generator checked against the independent τ̃ extraction (eq. 4-5)."""

from __future__ import annotations

import numpy as np
import pytest

from wavetime.errors import WavetimeInputError
from wavetime.io import read_tidy
from wavetime.synthetic import synthetic_pairs, synthetic_platoon, write_tidy_csv
from wavetime.wave import wave_travel_time


def _pos(df, v):
    return df.loc[df.vehicle == v, "position_m"].to_numpy()


def test_tau_matches_extraction_to_interpolation_accuracy():
    run = synthetic_platoon(n_followers=3, duration_s=120.0, seed=3)
    tr = run.trajectories
    t = tr.loc[tr.vehicle == 1, "time_s"].to_numpy()
    for v in (2, 3, 4):
        xl, xf = _pos(tr, v - 1), _pos(tr, v)
        tau = wave_travel_time(t, xl, xf, 5.0)
        true = run.truth.loc[run.truth.vehicle == v, "tau_tilde_s"].to_numpy()
        ok = np.isfinite(tau)
        assert ok.sum() > 0.95 * t.size
        # linear interpolation of the predecessor between dt samples errs by at most
        # max|Δ²x|/8 in position, i.e. that over (v + w) in τ̃ (v >= min leader speed)
        d2 = np.max(np.abs(np.diff(xl, 2)))
        vmin = tr.loc[tr.vehicle == v - 1, "speed_mps"].min()
        bound = 1.5 * d2 / 8.0 / (vmin + 5.0) + 1e-9
        assert np.max(np.abs(tau[ok] - true[ok])) <= bound
        # and the wrong w gives a clearly different τ̃ (the check can fail)
        assert np.nanmax(np.abs(wave_travel_time(t, xl, xf, 6.0) - true)) > 10 * bound


def test_truth_is_an_ou_with_the_requested_moments():
    run = synthetic_platoon(duration_s=2000.0, alpha=0.5, sigma=0.012, tau0_s=8.0, seed=5)
    xi = run.truth["xi"].to_numpy()
    # stationary std σ/√(2α) = 0.012; lag-1 s autocorrelation e^{-0.5}
    assert np.std(xi) == pytest.approx(0.012, rel=0.15)
    r = np.corrcoef(xi[:-10], xi[10:])[0, 1]
    assert r == pytest.approx(np.exp(-0.5), abs=0.06)
    tau = run.truth["tau_tilde_s"].to_numpy()
    # Δτ̃/dt is the mean of ξ over the step; it differs from the mean of the end values by
    # a Brownian-bridge term of std σ·sqrt(dt/12) = 1.1e-3
    d = np.diff(tau) / 0.1 - 0.5 * (xi[1:] + xi[:-1])
    assert np.sqrt(np.mean(d**2)) < 1.5e-3
    assert abs(np.mean(d)) < 1e-4


def test_determinism_noise_and_smoothing():
    a = synthetic_platoon(duration_s=60.0, seed=1, position_noise_m=0.005)
    b = synthetic_platoon(duration_s=60.0, seed=1, position_noise_m=0.005)
    c = synthetic_platoon(duration_s=60.0, seed=1)
    assert a.trajectories.equals(b.trajectories)
    res = _pos(a.trajectories, 2) - _pos(c.trajectories, 2)
    assert np.std(res) == pytest.approx(0.005, rel=0.1)
    s = synthetic_platoon(duration_s=60.0, seed=1, smooth_s=1.0)
    x, xs = _pos(c.trajectories, 1), _pos(s.trajectories, 1)
    # an 11-sample centred mean of the clean leader at sample 300
    assert xs[300] == pytest.approx(np.mean(x[295:306]), abs=1e-9)


def test_pairs_and_tidy_round_trip(tmp_path):
    runs = synthetic_pairs(2, seed=4, duration_s=60.0)
    assert [r.trajectories.run.iloc[0] for r in runs] == ["pair01", "pair02"]
    assert not np.allclose(_pos(runs[0].trajectories, 2), _pos(runs[1].trajectories, 2))
    p = write_tidy_csv(runs[0].trajectories, tmp_path / "pair01.csv")
    df = read_tidy(p)
    assert list(df.columns) == ["run", "vehicle", "time_s", "position_m", "speed_mps"]
    assert np.allclose(df.position_m.to_numpy(), runs[0].trajectories.position_m, atol=1e-6)


def test_bad_arguments():
    with pytest.raises(WavetimeInputError):
        synthetic_platoon(alpha=-1.0)
    with pytest.raises(WavetimeInputError):
        synthetic_platoon(v0_mps=2.0, amplitudes_mps=(3.0,), periods_s=(50.0,))
    with pytest.raises(WavetimeInputError):
        synthetic_platoon(tau0_s=0.1, sigma=0.05, duration_s=600.0)
