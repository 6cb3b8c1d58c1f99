"""wavetime.pipeline.robust and the w columns of calibrate_run, on synthetic platoons with known
parameters (wavetime.synthetic: the paper's own definitions of tau~ and xi)."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from wavetime.errors import WavetimeInputError
from wavetime.pipeline import (
    ROBUST_COLUMNS,
    adequacy_run,
    both_estimators_table,
    by_interval_run,
    calibrate_run,
    interval_summary,
    paper_table,
    robust_notes,
    robust_run,
    split_stationarity,
    stationarity_run,
    wave_travel_time_run,
)
from wavetime.synthetic import synthetic_platoon

NEWELL = dict(
    tau_bounds_s=(0.1, 3.0),
    w_bounds_mps=(3.0, 8.0),
    vmax_mps=None,
    n_starts=1,
    ga={"pop_size": 16, "generations": 12, "polish_evals": 100},
    seed=5,
    dataset="syn",
)


@pytest.fixture(scope="module")
def platoon():
    sim = synthetic_platoon(
        n_followers=4, duration_s=300.0, alpha=0.5, sigma=0.012, tau0_s=2.0, w_mps=5.0, seed=3
    )
    return sim.trajectories


@pytest.fixture(scope="module")
def analysed(platoon):
    newell = calibrate_run(platoon, **NEWELL)
    wtt = wave_travel_time_run(platoon, newell, dt_s=0.1, segments="none", segment_params={})
    return newell, wtt


def test_newell_columns_say_how_well_w_is_identified(analysed):
    newell, _ = analysed
    assert {"w_low_mps", "w_high_mps", "w_at_bound", "m_eff", "w_pair_mps", "w_pooled"} <= set(
        newell.columns
    )
    assert (newell["w_low_mps"] <= newell["w_mps"]).all()
    assert (newell["w_mps"] <= newell["w_high_mps"]).all()
    assert (newell["w_low_mps"] >= 3.0).all() and (newell["w_high_mps"] <= 8.0).all()
    at = (newell["w_mps"] <= 3.005) | (newell["w_mps"] >= 7.995)
    assert (newell["w_at_bound"] == at).all()
    assert not newell["w_pooled"].any()
    assert (newell["w_pair_mps"] == newell["w_mps"]).all()


def test_pooled_w_is_one_wave_speed_per_run(platoon, analysed):
    own, _ = analysed
    pooled = calibrate_run(platoon, **NEWELL, pool_w=True)
    assert pooled["w_pooled"].all()
    assert pooled["w_mps"].nunique() == 1
    w = float(pooled["w_mps"].iloc[0])
    # inside the range of the pairs' own w, and the pairs' own w are kept
    assert own["w_mps"].min() - 1e-9 <= w <= own["w_mps"].max() + 1e-9
    np.testing.assert_array_equal(pooled["w_pair_mps"], own["w_mps"])
    # tau re-minimised at the pooled w never beats the pair's own optimum of eq. 6
    assert (pooled["rmspe"] >= own["rmspe"] * (1 - 1e-6)).all()
    np.testing.assert_allclose(pooled["delta_m"], pooled["tau_s"] * pooled["w_mps"])


def test_robust_run_recovers_alpha_and_reports_the_w_spread(platoon, analysed):
    newell, wtt = analysed
    rob = robust_run(
        wtt,
        platoon,
        newell,
        run="synthetic",
        dt_s=0.1,
        step_s=1.0,
        min_obs=30,
    )
    assert list(rob.columns) == ROBUST_COLUMNS
    assert len(rob) == 4 and rob["valid"].all()
    assert np.median(rob["alpha"]) == pytest.approx(0.5, rel=0.3)
    assert ((rob["alpha_low"] <= rob["alpha"]) & (rob["alpha"] <= rob["alpha_high"])).all()
    # a pair whose w interval is a point gives the same fit at both ends
    same = rob["w_low_mps"] == rob["w_high_mps"]
    np.testing.assert_allclose(
        rob.loc[same, "alpha_at_w_low"], rob.loc[same, "alpha_at_w_high"], rtol=1e-12
    )
    assert rob["alpha_at_w_low"].notna().all() and rob["alpha_at_w_high"].notna().all()


def test_by_interval_and_adequacy_rows(platoon, analysed):
    _, wtt = analysed
    bi = by_interval_run(wtt, run="synthetic", dt_s=0.1, intervals_s=(0.1, 1.0, 2.0))
    assert len(bi) == 4 * 3
    assert sorted(bi["dt_s"].unique()) == [0.1, 1.0, 2.0]
    # the time-averaging trap: the naive alpha falls below the truth at dt = 1 s
    med = bi[bi["valid"]].groupby("dt_s")["alpha"].median()
    assert med[1.0] < 0.5
    ad = adequacy_run(wtt, run="synthetic", dt_s=0.1, lags=10)
    assert len(ad) == 4
    assert set(ad["verdict"]) <= {"stationary", "unit root", "conflict", "not tested"}


def _fake_inputs():
    rng = np.random.default_rng(0)
    n = 30
    vas = pd.DataFrame(
        {
            "alpha": rng.uniform(0.01, 0.05, n),
            "mu": rng.normal(0, 0.01, n),
            "sigma": rng.uniform(0.01, 0.02, n),
            "t_alpha": 2.0,
            "t_mu": 0.5,
            "t_sigma": 70.0,
            "valid": True,
        }
    )
    adf = pd.DataFrame(
        {"mean_reverting": [True] * n, "adf_status": "ok", "vasicek_status": "ok", "valid": True}
    )
    rob = pd.DataFrame(
        {
            "alpha": rng.uniform(0.3, 0.7, n),
            "mu": 0.0,
            "sigma": rng.uniform(0.01, 0.014, n),
            "valid": [True] * (n - 2) + [False] * 2,
            "status": ["ok"] * (n - 2) + ["too short: n < 30"] * 2,
            "dt_s": 1.0,
            "alpha_at_w_low": 0.4,
            "alpha_at_w_high": 0.6,
        }
    )
    ad = pd.DataFrame(
        {"ljung_box_passes": [True] * 20 + [False] * 10, "verdict": ["stationary"] * n}
    )
    newell = pd.DataFrame({"w_at_bound": [True] * 3 + [False] * (n - 3)})
    return vas, adf, rob, ad, newell


def test_both_estimators_table_keeps_the_paper_rows(monkeypatch):
    vas, adf, rob, ad, newell = _fake_inputs()
    import wavetime.pipeline.robust as robust

    # the paper's rows come from paper_table (checked on real fits below): a stand-in here
    expected = pd.DataFrame(
        {
            "parameter": ["alpha", "mu", "sigma"],
            "sample_size": [30, 30, 30],
            "median": [np.median(vas[c]) for c in ("alpha", "mu", "sigma")],
            "mean": [0.0, 0.0, 0.0],
            "std": [0.0, 0.0, 0.0],
            "mean_abs_t": [2.0, 0.5, 70.0],
        }
    )
    monkeypatch.setattr(robust, "paper_table", lambda v, a: (expected.copy(), {"excluded": []}))
    table, extra = both_estimators_table(vas, adf, rob, ad, newell, n_boot=500, seed=1)
    paper_rows = table[table["estimator"].str.startswith("paper")]
    pd.testing.assert_frame_equal(
        paper_rows[expected.columns].reset_index(drop=True), expected, check_dtype=False
    )
    robust_rows = table[table["estimator"].str.startswith("robust")].set_index("parameter")
    ok = rob[rob["valid"]]
    assert robust_rows.loc["alpha", "sample_size"] == len(ok)
    assert robust_rows.loc["alpha", "median"] == pytest.approx(np.median(ok["alpha"]))
    assert (table["median_low"] <= table["median"]).all()
    assert (table["median"] <= table["median_high"]).all()
    assert extra["w_at_bound"] == {"n_pairs": 30, "n_at_bound": 3}
    assert extra["adequacy"]["ljung_box_pass"] == 20
    notes = robust_notes(extra)
    assert "28 of 30 series valid" in notes
    assert "WARNING: w on a calibration bound for 3 of 30 pairs" in notes
    assert "Ljung-Box passes 20 of 30" in notes


def test_paper_estimator_rows_equal_the_paper_table_on_real_stationarity(analysed):
    _, wtt = analysed
    stats = stationarity_run(
        wtt, run="synthetic", dt_s=0.1, adf={"regression": "c", "maxlag": 10, "autolag": "AIC"}
    )
    adf, vas = split_stationarity(stats)
    expected, _ = paper_table(vas, adf)
    _, _, rob, ad, newell = _fake_inputs()
    table, _ = both_estimators_table(vas, adf, rob, ad, newell, n_boot=200, seed=2)
    got = table[table["estimator"].str.startswith("paper")][expected.columns]
    pd.testing.assert_frame_equal(got.reset_index(drop=True), expected, check_dtype=False)


def test_interval_summary_medians_and_robust_rows():
    bi = pd.DataFrame(
        {
            "dt_s": [0.1, 0.1, 1.0, 1.0],
            "alpha": [1.0, 3.0, 0.2, 0.4],
            "sigma": [0.1, 0.3, 0.02, 0.04],
            "valid": True,
        }
    )
    rob = pd.DataFrame({"alpha": [0.5, 0.7], "sigma": [0.01, 0.03], "valid": True, "dt_s": 1.0})
    s = interval_summary({"a": bi}, {"a": rob})
    row = s[(s["estimator"] != "robust") & (s["dt_s"] == 0.1) & (s["parameter"] == "alpha")]
    assert float(row["median"].iloc[0]) == 2.0 and int(row["n_series"].iloc[0]) == 2
    r = s[(s["estimator"] == "robust") & (s["parameter"] == "alpha")]
    assert float(r["median"].iloc[0]) == pytest.approx(0.6)


def test_table_display_labels_one_row_per_estimator_and_parameter():
    from wavetime.pipeline import table_display

    table = pd.DataFrame(
        {
            "estimator": ["paper: x"] * 2 + ["robust: y"] * 2,
            "parameter": ["alpha", "sigma"] * 2,
            "median": [1.0, 2.0, 3.0, 4.0],
        }
    )
    shown = table_display(table)
    assert list(shown.index) == ["paper alpha", "paper sigma", "robust alpha", "robust sigma"]
    assert list(shown.columns) == ["median"] and list(shown["median"]) == [1.0, 2.0, 3.0, 4.0]


@pytest.mark.parametrize("segments", ["none", "oscillation"])
def test_tau_at_w_ends_is_the_re_extraction(platoon, analysed, segments):
    # robust_run reads the series at w_low / w_high off tau~ at that w on the rows each
    # series has at w: the same arrays as cutting tau~ at that w again
    from wavetime.pipeline.robust import _tau_at_w_ends, _tau_series

    newell, _ = analysed
    seg = {"min_drop_mps": 0.3, "min_interval_s": 40.0, "onset_fraction": 0.8}
    kw = {"dt_s": 0.1, "segments": segments, "segment_params": seg}
    wtt = wave_travel_time_run(platoon, newell, **kw)
    w_of = {
        c: dict(zip(newell["follower"].astype(int), newell[c].astype(float), strict=True))
        for c in ("w_low_mps", "w_high_mps")
    }
    got = _tau_at_w_ends(wtt, platoon, w_of)
    for end in ("w_low_mps", "w_high_mps"):
        moved = newell.assign(w_mps=newell[end].astype(float))
        want = _tau_series(wave_travel_time_run(platoon, moved, **kw))
        assert list(got[end]) == list(want)
        for key, tau in want.items():
            np.testing.assert_array_equal(got[end][key], tau)
    n_series = len(want)
    assert n_series == 4 if segments == "none" else n_series > 4
    with pytest.raises(WavetimeInputError, match="times not in the canonical table"):
        _tau_at_w_ends(wtt.assign(time_s=wtt["time_s"] + 0.05), platoon, w_of)
