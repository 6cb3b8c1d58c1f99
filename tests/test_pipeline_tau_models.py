"""The τ̃ model comparison applied to runs and data sets (wavetime.pipeline.tau_models) and its
figures: a synthetic OUF platoon through the per-run step, the data-set tables and the plots."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from wavetime.pipeline.tau_models import (
    STEP_COLUMNS,
    fits_from_frame,
    pooled_dataset,
    step_invariance_table,
    tau_models_dataset,
    tau_models_run,
    tau_models_steps_run,
    tau_series,
    variogram_dataset,
    which_process_display,
    which_process_table,
)
from wavetime.plots.tau_models import tau_steps_plot, tau_variogram_plot
from wavetime.results import TAU_MODELS_TABLE, columns
from wavetime.synthetic import synthetic_platoon
from wavetime.wave import wave_travel_time


@pytest.fixture(scope="module")
def run_tables():
    out = []
    for seed in (1, 2):
        truth = {"alpha": 0.5, "kappa": 0.08, "sigma": 0.03}
        gnss = {"position_noise_m": 0.005, "speed_noise_mps": 0.05}
        r = synthetic_platoon(
            n_followers=2, duration_s=200, seed=seed, run=f"r{seed}", **truth, **gnss
        )
        tr = r.trajectories
        parts = []
        for f in (2, 3):
            lead, fol = tr[tr.vehicle == f - 1], tr[tr.vehicle == f]
            t = fol.time_s.to_numpy()
            tau = wave_travel_time(t, lead.position_m.to_numpy(), fol.position_m.to_numpy(), 5.0)
            parts.append(
                pd.DataFrame({"time_s": t, "follower": f, "segment": 0, "tau_tilde_s": tau})
            )
        out.append((f"r{seed}", pd.concat(parts, ignore_index=True), tr))
    return out


def test_tau_models_run_rows_steps_and_selection(run_tables):
    run, wtt, canon = run_tables[0]
    fits = tau_models_run(wtt, canon, run=run, dt_s=0.1)
    steps = tau_models_steps_run(wtt, fits, run=run, dt_s=0.1, steps_s=(0.5, 1.0, 2.0))
    assert list(fits.columns) == columns(TAU_MODELS_TABLE)
    assert len(fits) == 2 * 6  # two followers, six members
    assert fits.groupby(["follower", "segment"])["selected"].sum().tolist() == [1, 1]
    assert list(steps.columns) == STEP_COLUMNS
    assert sorted(steps.step_s.unique()) == [0.5, 1.0, 2.0]
    assert len(steps) == 2 * 3 * 3
    assert steps.groupby(["follower", "step_s"])["selected"].sum().eq(1).all()
    # without the canonical table: no speed members
    plain = tau_models_run(wtt, None, run=run, dt_s=0.1)
    assert set(plain.model) == {"iou", "ou", "ouf"}
    # speeds follow τ̃'s grid
    (tau, v), _ = tau_series(wtt, canon).values()
    assert tau.shape == v.shape and np.all(v >= 0)


def test_dataset_tables_and_figures(run_tables):
    f_parts, s_parts, series = [], [], {}
    for run, wtt, canon in run_tables:
        f = tau_models_run(wtt, canon, run=run, dt_s=0.1)
        s = tau_models_steps_run(wtt, f, run=run, dt_s=0.1)
        f_parts.append(f)
        s_parts.append(s)
        for (fo, se), (tau, _) in tau_series(wtt).items():
            series[(run, fo, se)] = tau
    fits = pd.concat(f_parts, ignore_index=True)
    objs = fits_from_frame(fits)
    assert len(objs) == 4 and all(len(v) == 6 for v in objs.values())
    pooled = pooled_dataset(series, objs, dt_s=0.1, step_s=1.0, group="syn")
    assert list(pooled.model) == ["iou", "ou", "ouf"] and pooled.selected.sum() == 1
    which = which_process_table(fits, pooled, dataset="syn", n_boot=50, seed=3)
    ser = which[which.kind == "series"]
    assert ser.share.sum() == pytest.approx(1.0) and ser.n_won.sum() == 4
    won = ser[ser.n_won > 0]
    assert np.all(won.alpha_low <= won.alpha) or won.alpha.isna().all()
    steps = step_invariance_table(pd.concat(s_parts, ignore_index=True), dataset="syn")
    assert {"iou", "ouf"} <= set(steps.model)
    var = variogram_dataset(series, objs, dt_s=0.1, step_s=1.0, n_boot=20, seed=4, dataset="syn")
    assert set(var.curve) == {"empirical", "selected", "iou"}
    for fig in (tau_variogram_plot(var, "τ̃ semivariogram"), tau_steps_plot(steps, "steps")):
        assert fig.axes
    pool_rows = which[which.kind == "pooled"]
    assert pool_rows.rule.str.len().gt(0).all() and ser.rule.eq("").all()
    assert (pool_rows.lr_p.isna() | pool_rows.lr_p.between(0, 1)).all()
    shown = which_process_display(which)
    assert "syn: ouf (pooled)" in shown.index and "won" in shown.columns
    test_cells = shown.loc[[i for i in shown.index if i.endswith("(pooled)")], "kappa = 0 test"]
    cell_form = r"^(LR \S+, bootstrap p \S+( on \d+ of \d+ series)?|not run: AICc)$"
    assert test_cells.str.match(cell_form).all()
    every = tau_models_dataset(
        fits,
        pd.concat(s_parts),
        series,
        dataset="syn",
        dt_s=0.1,
        step_s=1.0,
        n_boot=20,
        variogram_boot=10,
        seed=5,
    )
    assert set(every) == {"which", "pooled", "variogram", "steps"}


def test_scorecard_row_for_the_papers_ou_claim():
    from pathlib import Path

    from wavetime import scorecard as sc

    paper = sc.load_paper_numbers(
        Path(__file__).resolve().parents[1] / "data/paper/paper_numbers.csv"
    )
    df = pd.DataFrame(
        {
            "dataset": ["a"] * 3 + ["b"] * 3,
            "model": ["iou", "ouf", "ouf+speed", "iou+speed", "ouf", "ou"],
            "selected": [False, True, False, True, False, True],
        }
    )
    card = sc.build_scorecard(paper, tau_models=df)
    row = card[(card.artefact == "Sec. 3.2") & (card.quantity == "xi_ou_process")].iloc[0]
    assert row.paper == 1.0 and row.ours == pytest.approx(1 / 3)
    assert "not supported" in row.why and "a: iou 0 of 1" in row.why and "b: iou 1 of 2" in row.why
    row2 = (
        sc.build_scorecard(paper)
        .set_index(["artefact", "quantity"])
        .loc[("Sec. 3.2", "xi_ou_process")]
    )
    assert np.isnan(row2.ours) and row2.why.startswith("not computed")


def test_kappa_test_cell_names_a_subsample():
    """The printed κ = 0 test says when it ran on a subsample of the group (over budget)."""
    from wavetime.pipeline.tau_models import _boundary_cell

    rule = "bootstrap (0 of 99 replicates >= LR); subsample of 1100 of 10089 series (over"
    row = {"kind": "pooled", "lr": 31.6, "lr_p": 0.01, "rule": rule + " budget): ouf kept"}
    assert _boundary_cell(row) == "LR 31.6, bootstrap p 0.01 on 1100 of 10089 series"
    assert _boundary_cell({**row, "rule": "bootstrap (0 of 99 replicates >= LR)"}) == (
        "LR 31.6, bootstrap p 0.01"
    )
    assert _boundary_cell({**row, "lr_p": float("nan")}) == "not run: AICc"
