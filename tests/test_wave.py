"""Known-answer tests of wavetime.wave (eq. 4-5, Fig. 1, section 4 intervals)."""

from __future__ import annotations

import numpy as np
import pytest

from wavetime.errors import WavetimeInputError
from wavetime.wave import (
    oscillation_intervals,
    wave_travel_time,
    wave_travel_time_rate,
    wave_travel_time_table,
)

DT = 0.1
W = 5.0


def _leader_with_standstill(seed: int = 0) -> tuple[np.ndarray, np.ndarray]:
    """Piecewise linear leader: cruise, brake to a 3-minute standstill (with GPS jitter
    backwards smaller than w·dt), accelerate, cruise with random speed changes."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, 400.0 + DT / 2, DT)
    v = np.full(t.size, 12.0)
    v[(t >= 60) & (t < 70)] = np.linspace(12.0, 0.0, int(round(10 / DT)))
    stop = (t >= 70) & (t < 250)
    v[stop] = 0.0
    v[(t >= 250) & (t < 262)] = np.linspace(0.0, 12.0, int(round(12 / DT)))
    late = t >= 262
    v[late] = 12.0 + np.cumsum(rng.normal(0.0, 0.05, late.sum()))
    x = 100.0 + np.concatenate([[0.0], np.cumsum(v[:-1] * DT)])
    # standstill GPS jitter: steps of up to ±0.02 m, i.e. backwards but << w·dt = 0.5 m
    jitter = rng.uniform(-0.02, 0.02, stop.sum())
    x[stop] += np.cumsum(jitter) - np.cumsum(jitter).mean()
    assert np.all(np.diff(x) > -W * DT)
    return t, x


def _follower_from_tau(t: np.ndarray, x_leader: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """Follower satisfying x_{n-1}(t - τ̃) = x_n(t) + w τ̃ exactly on the interpolated leader;
    where t - τ̃ falls before the record, the leader is extended backwards at its first speed
    (so the true root lies before the record start)."""
    s = t - tau
    v0 = (x_leader[1] - x_leader[0]) / (t[1] - t[0])
    xl_s = np.where(s >= t[0], np.interp(s, t, x_leader), x_leader[0] + v0 * (s - t[0]))
    return xl_s - W * tau


def test_tau_tilde_recovered_exactly_with_standstill_and_undefined_head() -> None:
    t, xl = _leader_with_standstill()
    rng = np.random.default_rng(1)
    # a prescribed, wiggly τ̃(t) between 0.8 and 2.6 s, not on the grid
    tau = 1.7 + 0.6 * np.sin(t / 7.0) + 0.2 * np.sin(t / 1.3) + rng.uniform(-0.05, 0.05, t.size)
    xf = _follower_from_tau(t, xl, tau)
    got = wave_travel_time(t, xl, xf, W)
    undefined = t - tau < t[0]
    assert undefined.sum() > 5  # the head really is undefined
    assert np.array_equal(np.isnan(got), undefined)
    assert np.isnan(got[: undefined.sum()]).all()
    np.testing.assert_allclose(got[~undefined], tau[~undefined], rtol=0, atol=1e-9)
    # the standstill is covered by defined values
    stop = (t > 75) & (t < 245)
    assert np.isfinite(got[stop]).all()


def test_newell_follower_has_constant_tau_tilde() -> None:
    """A Newell follower x_n(t) = x_{n-1}(t - τ) - δ has τ̃ ≡ τ (eq. 5 with η = 1)."""
    t, xl = _leader_with_standstill(seed=3)
    tau0, delta = 1.3, 1.3 * W
    xf = np.interp(t - tau0, t, xl, left=np.nan) - delta
    head = np.isnan(xf)
    xf[head] = xl[0] - delta - 1.0  # far behind: root before the record
    got = wave_travel_time(t, xl, xf, W)
    np.testing.assert_allclose(got[~head], tau0, rtol=0, atol=1e-9)
    assert np.isnan(got[head]).all()


def test_nonuniform_time_grid_is_exact() -> None:
    rng = np.random.default_rng(5)
    t = np.cumsum(rng.uniform(0.05, 0.15, 2000))
    xl = np.cumsum(rng.uniform(0.0, 2.0, 2000))
    tau = rng.uniform(0.5, 2.0, t.size)
    xf = _follower_from_tau(t, xl, tau)
    got = wave_travel_time(t, xl, xf, W)
    ok = t - tau >= t[0]
    np.testing.assert_allclose(got[ok], tau[ok], rtol=0, atol=1e-9)
    assert np.isnan(got[~ok]).all()


def test_leader_backwards_faster_than_w_raises_naming_time() -> None:
    t = np.arange(0.0, 20.0, DT)
    xl = 10.0 * t + 50.0
    k = int(round(12.3 / DT))
    xl[k:] -= 10.0 * DT + W * DT + 0.01  # one step backwards by more than w·dt
    xf = xl - 30.0
    with pytest.raises(WavetimeInputError, match=r"t = 12\.3 s"):
        wave_travel_time(t, xl, xf, W, source="pair.txt")


def test_follower_ahead_of_leader_raises() -> None:
    t = np.arange(0.0, 10.0, DT)
    xl = 10.0 * t
    xf = xl - 20.0
    xf[40] = xl[40] + 0.1
    with pytest.raises(WavetimeInputError, match=r"t = 4 s"):
        wave_travel_time(t, xl, xf, W)


@pytest.mark.parametrize("bad", ["w", "nan", "length"])
def test_bad_input_raises(bad: str) -> None:
    t = np.arange(0.0, 10.0, DT)
    xl, xf = 10.0 * t, 10.0 * t - 20.0
    w = W
    if bad == "w":
        w = 0.0
    elif bad == "nan":
        xf = xf.copy()
        xf[3] = np.nan
    else:
        xf = xf[:-1]
    with pytest.raises(WavetimeInputError):
        wave_travel_time(t, xl, xf, w)


def test_rate_of_linear_tau_is_its_slope() -> None:
    tau = np.r_[np.nan, np.nan, 1.0 + 0.02 * np.arange(50)]
    xi = wave_travel_time_rate(tau, DT)
    assert np.isnan(xi[:3]).all()  # first two undefined + first defined sample
    np.testing.assert_allclose(xi[3:], 0.02 / DT, rtol=1e-12)
    tau[20] = np.nan
    xi = wave_travel_time_rate(tau, DT)
    assert np.isnan(xi[20]) and np.isnan(xi[21]) and np.isfinite(xi[22])


def _speed_profile(
    dips: list[tuple[float, float]], t_end: float, seed: int = 0, noise: float = 0.05
) -> tuple[np.ndarray, np.ndarray]:
    """Cruise at 11.1 m/s; each dip (start, v_low): 8 s linear braking, 6 s hold, 10 s
    acceleration back. Returns (t, v)."""
    t = np.arange(0.0, t_end + DT / 2, DT)
    v = np.full(t.size, 11.1)
    for t0, vlow in dips:
        brake = (t >= t0) & (t < t0 + 8)
        v[brake] = 11.1 - (11.1 - vlow) * (t[brake] - t0) / 8
        v[(t >= t0 + 8) & (t < t0 + 14)] = vlow
        acc = (t >= t0 + 14) & (t < t0 + 24)
        v[acc] = vlow + (11.1 - vlow) * (t[acc] - t0 - 14) / 10
    v += np.random.default_rng(seed).normal(0.0, noise, t.size)
    return t, v


def test_oscillation_intervals_boundaries_at_onsets() -> None:
    dips = [(40.0, 2.8), (160.0, 0.0), (300.0, 2.8)]
    t, v = _speed_profile(dips, 450.0)
    iv = oscillation_intervals(t, v, min_drop_mps=3.0, min_interval_s=40.0, onset_fraction=0.8)
    assert len(iv) == 3
    assert iv[0][0] == t[0] and iv[-1][1] == t[-1]
    assert all(iv[k][1] == iv[k + 1][0] for k in range(2))
    # onset: speed still >= v_low + 0.8 (11.1 - v_low), i.e. 20 % of the 8-s braking ramp in
    for (t0, _), (start, _) in zip(dips[1:], iv[1:], strict=True):
        assert abs(start - (t0 + 0.2 * 8)) < 0.5
    # each interval holds exactly one minimum
    for (a, b), (t0, _) in zip(iv, dips, strict=True):
        assert a <= t0 + 10 < b


def test_oscillation_intervals_none_close_and_unrecovered() -> None:
    t, v = _speed_profile([], 200.0)
    assert oscillation_intervals(t, v) == [(t[0], t[-1])]
    # two dips 30 s apart (< min_interval_s) are one oscillation
    t, v = _speed_profile([(50.0, 2.8), (80.0, 2.8), (200.0, 2.8)], 320.0)
    iv = oscillation_intervals(t, v, min_drop_mps=3.0, min_interval_s=40.0)
    assert len(iv) == 2 and 195.0 < iv[1][0] < 205.0
    # a deceleration at the very end, with no recovery, is no oscillation
    t, v = _speed_profile([(60.0, 2.8)], 200.0)
    v[t > 190] = np.linspace(11.1, 2.0, (t > 190).sum())
    assert len(oscillation_intervals(t, v, min_drop_mps=3.0, min_interval_s=40.0)) == 1


def test_table_segments_and_xi_within_segments() -> None:
    t, xl = _leader_with_standstill()
    tau = 1.5 + 0.3 * np.sin(t / 5.0)
    xf = _follower_from_tau(t, xl, tau)
    segs = [(0.0, 100.0), (100.0, 300.0), (300.0, float(t[-1]))]
    df = wave_travel_time_table(t, xl, xf, W, DT, follower=2, segments=segs)
    assert list(df.columns) == ["time_s", "follower", "segment", "tau_tilde_s", "xi"]
    assert df.dtypes.to_dict() == {
        "time_s": np.float64,
        "follower": np.int64,
        "segment": np.int64,
        "tau_tilde_s": np.float64,
        "xi": np.float64,
    }
    assert len(df) == t.size and (df["follower"] == 2).all()
    assert df.loc[df.time_s < 100.0 - 1e-9, "segment"].eq(0).all()
    assert df.loc[np.isclose(df.time_s, 100.0), "segment"].eq(1).all()
    assert df.segment.iloc[-1] == 2
    for _seg, g in df.groupby("segment"):
        first = g["tau_tilde_s"].first_valid_index()
        assert np.isnan(g.loc[:first, "xi"]).all()  # NaN up to the first defined sample
        expect = wave_travel_time_rate(g["tau_tilde_s"].to_numpy(), DT)
        np.testing.assert_array_equal(g["xi"].to_numpy(), expect)
    whole = wave_travel_time_table(t, xl, xf, W, DT, follower=2)
    assert (whole.segment == 0).all()
    np.testing.assert_array_equal(whole.tau_tilde_s, df.tau_tilde_s)
    # the only xi differences are the first samples of segments 1 and 2
    diff = ~np.isclose(whole.xi, df.xi, equal_nan=True)
    assert diff.sum() == 2


def test_table_rejects_grid_not_matching_dt() -> None:
    t = np.arange(0.0, 30.0, 0.2)
    xl = 10.0 * t
    with pytest.raises(WavetimeInputError, match="dt_s"):
        wave_travel_time_table(t, xl, xl - 20.0, W, DT, follower=2)


def test_table_drops_samples_outside_segments() -> None:
    t = np.arange(0.0, 60.0, DT)
    xl = 10.0 * t + 100.0
    df = wave_travel_time_table(t, xl, xl - 20.0, W, DT, follower=3, segments=[(10.0, 20.0)])
    assert df.time_s.min() == pytest.approx(10.0) and df.time_s.max() == pytest.approx(20.0)
    np.testing.assert_allclose(df.tau_tilde_s, 20.0 / (10.0 + W), atol=1e-9)
    # xi is recomputed inside the segment: undefined at its first sample, 0 after (constant tau~)
    assert np.isnan(df.xi.iloc[0])
    np.testing.assert_allclose(df.xi.iloc[1:], 0.0, atol=1e-9)
    assert list(df.columns) == ["time_s", "follower", "segment", "tau_tilde_s", "xi"]
