"""predict_dataset end to end on a small synthetic data set (issue 19): leave-one-run-out
parameters, issue 17's tau_models table, output columns, determinism."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from wavetime.model import StochasticNewellParams, TauProcess, simulate_chain
from wavetime.prediction import (
    FollowerScore,
    ModelParams,
    Platoon,
    PredictionSettings,
    SpeedSd,
    columns,
    frame,
    predict_dataset,
)

pytestmark = pytest.mark.slow  # three leave-one-run-out passes

RUNS = ["a", "b", "c"]
ALPHA = {"a": 0.4, "b": 0.5, "c": 0.6}  # per run, so leave-one-run-out medians are known


def _platoons() -> list[Platoon]:
    p = StochasticNewellParams(25.0, 1.5, 1.0, 0.0, 2.0, 3.0)
    t = np.arange(0, 150 + 1e-9, 0.1)
    v = 12.0 + 5.0 * np.sin(2 * np.pi * t / 40.0)
    xl = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * 0.1)])
    out = []
    for i, run in enumerate(RUNS):
        pr = TauProcess("ouf", alpha=ALPHA[run], kappa=0.1, sigma=0.04)
        sim = simulate_chain(
            xl, xl[0] - 21.0 * np.arange(1, 5), np.full(4, v[0]), p, n_runs=1, seed=i, process=pr
        )
        out.append(Platoon(run, sim.time_s, sim.position_m[0], sim.speed_mps[0], 0.1))
    return out


def _tables() -> tuple[pd.DataFrame, pd.DataFrame, pd.DataFrame]:
    keys = [(r, f) for r in RUNS for f in range(2, 6)]
    newell = pd.DataFrame(
        [(r, f, 1.0, 7.0, 7.0) for r, f in keys],
        columns=["run", "follower", "tau_s", "w_mps", "delta_m"],
    )
    robust = pd.DataFrame(
        [(r, f, 0, ALPHA[r], 0.03, True) for r, f in keys],
        columns=["run", "follower", "segment", "alpha", "sigma", "valid"],
    )
    rows = []
    for r, f in keys:
        for model, sel in (("iou", False), ("ou", False), ("ouf", True)):
            rows.append(
                dict(
                    run=r,
                    follower=f,
                    segment=0,
                    model=model,
                    alpha=ALPHA[r],
                    kappa=np.nan if model == "iou" else 0.1,
                    sigma=0.04,
                    sigma_tau=0.05 if model == "ou" else np.nan,
                    tau_sd_s=0.2,
                    noise_s=0.001,
                    step_s=1.0,
                    selected=sel,
                    valid=True,
                )
            )
    # an invalid row with an absurd rate must not enter the medians
    rows.append({**rows[-1], "alpha": 99.0, "selected": True, "valid": False})
    return newell, robust, pd.DataFrame(rows)


@pytest.fixture(scope="module")
def result():
    newell, robust, tau = _tables()
    s = PredictionSettings(n_runs=40, n_boot=50, seed=11)
    return predict_dataset(_platoons(), newell, robust, tau, s), s, (newell, robust, tau)


def test_loro_parameters_and_the_selected_tau_member(result):
    pred, _, _ = result
    par = frame(pred.params, ModelParams)
    tau = par[par["model"] == "tau_model"].set_index("run")
    assert list(tau.index) == RUNS
    assert (tau["process"] == "ouf").all()
    for run in RUNS:  # the median alpha of the *other* runs
        others = [ALPHA[r] for r in RUNS if r != run]
        assert tau.loc[run, "alpha"] == pytest.approx(np.median(others))
        assert tau.loc[run, "kappa"] == pytest.approx(0.1)
        assert "ouf selected for 8 of 8" in tau.loc[run, "note"]
    pf = par[par["model"] == "paper_fitted"].set_index("run")
    # eq. A11 per series, then the median over the other runs' series
    assert pf.loc["a", "sigma_tilde_s"] == pytest.approx(np.median(0.03 / np.sqrt([1.0, 1.2])))
    assert (par.loc[par["model"] == "paper", "tau_s"] == 1.1).all()


def test_outputs_have_the_issue_columns_and_are_deterministic(result):
    pred, s, tables = result
    sc = frame(pred.scores, FollowerScore)
    need = ["run", "follower", "model", "crps_position_m", "crps_speed_mps", "cover50", "cover90"]
    assert columns(FollowerScore)[:7] == need
    assert len(sc) == 3 * 4 * len(s.models)
    assert set(sc["follower"]) == {2, 3, 4, 5}
    sd = frame(pred.speed_sd, SpeedSd)
    assert {"observed", "tau_model", "newell"} <= set(sd["source"])
    assert set(sd.loc[sd["source"] == "observed", "run"]) == {"a", "b", "c", "pooled"}
    again = predict_dataset(_platoons(), *tables, s)
    pd.testing.assert_frame_equal(sc, frame(again.scores, FollowerScore))
    # the deterministic floor has no spread: its CRPS is its absolute error, coverage ~ 0
    newell = sc[sc["model"] == "newell"]
    assert (newell["cover90"] < 0.05).all()


def test_without_tau_models_falls_back_to_the_iou_fit():
    newell, robust, _ = _tables()
    s = PredictionSettings(n_runs=10, n_boot=20, seed=1, models=("tau_model",))
    pred = predict_dataset(_platoons()[:2], newell, robust, None, s)
    par = frame(pred.params, ModelParams)
    assert set(par["model"]) == {"tau_model"}
    assert set(par["process"]) == {"iou"}
    assert par["note"].str.contains("robust iou fit").all()


def test_pipeline_tables_figure_and_scorecard_row(tmp_path):
    from wavetime import scorecard as sc
    from wavetime.meta import save_png
    from wavetime.pipeline.prediction import prediction_tables
    from wavetime.plots.prediction import prediction_plot, prediction_table_plot

    canon = {}
    for p in _platoons():
        n, t = p.position_m.shape
        canon[p.run] = pd.DataFrame(
            {
                "run": p.run,
                "vehicle": np.repeat(np.arange(1, n + 1), t),
                "time_s": np.tile(p.time_s, n),
                "position_m": p.position_m.ravel(),
                "speed_mps": p.speed_mps.ravel(),
            }
        )
    newell, robust, tau = _tables()
    s = PredictionSettings(n_runs=20, n_boot=30, seed=2)
    seg = {"min_drop_mps": 3.0, "min_interval_s": 40.0, "onset_fraction": 0.8}
    out = prediction_tables(canon, newell, robust, tau, s, segments=seg)
    sd = out["speed_sd_by_position"]
    # the leader oscillates every 40 s: sigma_v per interval and pooled over the intervals
    assert (sd["run"] == "pooled intervals").any()
    assert sd["run"].str.match(r"a@\d+-\d+s").any()
    assert set(sd.loc[sd["run"] == "pooled intervals", "source"]) >= {"observed", "paper"}
    summary = out["summary"]
    assert set(summary["score"]) >= {"crps_position_m", "cover90", "sd_error_mps"}
    assert summary.groupby("score")["rank"].apply(lambda r: sorted(r) == list(range(1, 7))).all()
    save_png(prediction_plot(out["bands"], out["speed_sd_by_position"], "t"), tmp_path / "f.png")
    save_png(prediction_table_plot(summary, "t"), tmp_path / "t.png")
    assert (tmp_path / "f.png").stat().st_size > 0
    # the scorecard's Fig. 10 row from the stacked tables
    paper = sc.load_paper_numbers(
        Path(__file__).resolve().parents[1] / "data/paper/paper_numbers.csv"
    )
    card = sc.build_scorecard(
        paper,
        prediction_scores=out["platoon_scores"].assign(dataset="syn"),
        prediction_growth=out["growth"].assign(dataset="syn"),
    )
    row = card[card["quantity"] == "oscillation_growth"].iloc[0]
    sco = out["platoon_scores"]
    paper_rows = sco[sco["model"] == "paper"]
    expect = np.median(paper_rows["sd_error_mps"].abs() / paper_rows["sd_obs_mps"])
    assert row["ours"] == pytest.approx(expect)
    assert "on our data: syn: observed" in row["why"]
    empty = out["platoon_scores"].iloc[:0]
    assert prediction_tables({}, newell, robust, tau, s)["platoon_scores"].columns.equals(
        empty.columns
    )
