"""Known answers for the table-level steps the workflow scripts call (wavetime.pipeline):
identifiability ranges, figure-window criteria, sensitivity moves, table notes, Fig. 13 picks,
the sqrt(n) experiment and the SSA start rule."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from wavetime.pipeline import (
    identifiability_summary,
    landscape_grid,
    model_params,
    newell_calibration_kwargs,
    pick_trajectory_examples,
    select_figure_windows,
    sensitivity_summary,
    sqrt_n_experiment,
    ssa_start_position,
    table3_frames,
    table_notes,
)


def _landscape():
    taus = np.array([1.0, 1.5, 2.0])
    ws = np.array([3.0, 4.0, 5.0, 6.0])
    tt, ww = np.meshgrid(taus, ws, indexing="ij")
    z = 1.0 + (tt - 1.5) ** 2 + 0.001 * (ww - 4.0) ** 2  # w almost flat, tau sharp
    return (
        pd.DataFrame(
            {
                "run": "r",
                "follower": 2,
                "tau_s": tt.ravel(),
                "w_mps": ww.ravel(),
                "rmspe": z.ravel(),
            }
        ),
        taus,
        ws,
        z,
    )


def test_landscape_grid_round_trips_the_long_form():
    land, taus, ws, z = _landscape()
    g_t, g_w, g_z = landscape_grid(land.sample(frac=1.0, random_state=1), "r", 2)
    np.testing.assert_array_equal(g_t, taus)
    np.testing.assert_array_equal(g_w, ws)
    np.testing.assert_array_equal(g_z, z)


def test_identifiability_ranges_of_a_flat_w_valley():
    land, *_ = _landscape()
    s = identifiability_summary(land, rel_tol=0.05).iloc[0]
    assert (s["tau_s_best"], s["w_mps_best"], s["rmspe_min"]) == (1.5, 4.0, 1.0)
    assert s["tau_s_range"] == 0.0  # tau = 1.0, 2.0 cost 25 %: outside 5 %
    assert s["w_mps_range"] == 3.0  # every w within 5 %
    assert s["delta_m_range"] == pytest.approx(1.5 * 6.0 - 1.5 * 3.0)


def _windows():
    rows = []
    stds = {
        ("a", 1): (3.0, 0.50),
        ("a", 2): (2.5, 0.05),
        ("b", 1): (0.1, 0.30),
        ("b", 2): (0.2, 0.20),
        ("c", 1): (0.3, 0.10),
        ("c", 2): (0.4, 0.40),
        ("d", 1): (2.8, 0.60),
        ("d", 2): (1.0, 0.01),
    }
    for (run, follower), (lead_std, tau_std) in stds.items():
        rows.append(
            {
                "dataset": "x",
                "run": run,
                "follower": follower,
                "segment": 0,
                "t_start_s": 0.0,
                "t_end_s": 60.0,
                "leader_speed_std_mps": lead_std,
                "leader_speed_mean_mps": 10.0,
                "tau_tilde_std_s": tau_std,
                "tau_tilde_mean_s": 1.5,
            }
        )
    return pd.DataFrame(rows)


def test_figure_windows_follow_the_paper_criteria():
    picks = select_figure_windows(_windows())

    def key(df):
        return list(zip(df["run"], df["follower"], strict=True))

    assert key(picks["fig04"]) == [("a", 1), ("d", 1)]  # most fluctuating leaders
    assert key(picks["fig05"]) == [("b", 1), ("b", 2), ("c", 1), ("c", 2)]  # steadiest
    # top quartile of leader std = {3.0, 2.8}; steadiest tau~ among them first
    assert key(picks["fig06"]) == [("a", 1), ("d", 1)]
    # Fig. 7: the first window of Figs. 4, 5 and 6 in turn whose pair is not yet shown;
    # Fig. 6's first pair (a, 1) is Fig. 4's, so its next one, (d, 1), is taken
    assert key(picks["fig07"]) == [("a", 1), ("b", 1), ("d", 1)]


def test_fig07_three_distinct_pairs_even_when_the_figures_overlap():
    # all leaders equally fluctuating: Figs. 4 and 6 show the same two pairs, Fig. 5 all four
    w = _windows().head(4).assign(leader_speed_std_mps=1.0, tau_tilde_std_s=[0.1, 0.2, 0.3, 0.4])
    picks = select_figure_windows(w)

    def key(df):
        return list(zip(df["run"], df["follower"], strict=True))

    assert key(picks["fig04"]) == key(picks["fig06"]) == [("a", 1), ("a", 2)]
    # Fig. 4 -> (a, 1); Fig. 5 -> (a, 2), its first new pair; both of Fig. 6's pairs are shown
    # already, so the next by Fig. 6's criterion (smallest tau~ std in the top quartile): (b, 1)
    assert key(picks["fig07"]) == [("a", 1), ("a", 2), ("b", 1)]


def test_sensitivity_summary_medians_and_relative_moves():
    rows = []
    for kind, variant, scale, alphas in [
        ("w_scale", "w x 1", 1.0, [0.1, 0.2, 0.3]),
        ("w_scale", "w x 1.2", 1.2, [0.2, 0.4, 0.6]),
    ]:
        for i, a in enumerate(alphas):
            rows.append(
                {
                    "kind": kind,
                    "variant": variant,
                    "w_scale": scale,
                    "run": "r",
                    "follower": i + 2,
                    "segment": 0,
                    "alpha": a,
                    "mu": 0.001,
                    "sigma": 0.02,
                    "valid": True,
                    "mean_reverting": i < 2,
                }
            )
    s = sensitivity_summary(pd.DataFrame(rows))
    a = s[s["parameter"] == "alpha"].set_index("variant")
    assert a.loc["w x 1", "median"] == pytest.approx(0.2)
    assert a.loc["w x 1.2", "median"] == pytest.approx(0.4)
    assert a.loc["w x 1.2", "median_change_rel"] == pytest.approx(1.0)
    assert a.loc["w x 1", "share_mean_reverting"] == pytest.approx(2 / 3)
    assert (s[s["parameter"] == "sigma"]["median_change_rel"] == 0).all()


def test_table_notes_count_exclusions_and_rejected_runs():
    extra = {
        "mean_reverting": {"text": "9 of 10, 90.00 %"},
        "excluded": [
            {"excluded_from_table": False, "n_series": 9, "reason": "valid"},
            {"excluded_from_table": True, "n_series": 1, "reason": "eta1 outside (0,1)"},
        ],
        "rejected_runs": [  # as carried: each ends with the reader's reason code
            "a.csv: line 3: found a gap of 2 s (19 missing samples); expected y "
            "[reason: gap_too_long]",
            "b.csv: line 9: found a position jump of +40 m; expected z [reason: position_jump]",
            "c.csv: line 5: found a gap of 3 s (29 missing samples); expected y "
            "[reason: gap_too_long]",
        ],
    }
    # counts by reason, most frequent first, not one line per file
    assert table_notes(extra) == (
        "ADF: 9 of 10, 90.00 % series mean-reverting. 1 series excluded from the table: "
        "1 eta1 outside (0,1) 3 run(s) rejected on input (2 gap longer than max_gap_s, "
        "1 position jump; each message, naming its file, is in the ingest logs and the "
        "tables' metadata)."
    )
    extra["excluded"] = extra["excluded"][:1]
    extra["rejected_runs"] = []
    assert table_notes(extra).endswith("0 series excluded from the table.")


def test_pick_trajectory_examples_lowest_and_median():
    calib = pd.DataFrame(
        {"dataset": "h", "run": list("abcde"), "follower": 2, "armpse": [0.5, 0.1, 0.4, 0.2, 0.3]}
    )
    picks = pick_trajectory_examples(calib)
    assert list(picks["run"]) == ["b", "e"]  # minimum, then the median (0.3)


def test_sqrt_n_experiment_without_noise_is_flat_and_with_noise_grows():
    quiet = model_params(
        {
            "vmax_mps": 22.2,
            "a_mps2": 0.5,
            "tau_s": 1.0,
            "sigma_tilde_s": 0.0,
            "s0_m": 2.0,
            "tau_tilde_max_s": 2.5,
        }
    )
    df = sqrt_n_experiment(
        quiet,
        n_followers=4,
        leader_speed_mps=11.1,
        duration_s=100.0,
        warmup_s=20.0,
        n_runs=4,
        seed=1,
    )
    assert list(df["car"]) == [0, 1, 2, 3, 4]
    np.testing.assert_allclose(df["std_sim_mps"], 0.0, atol=1e-9)
    noisy = model_params(
        {
            "vmax_mps": 22.2,
            "a_mps2": 0.5,
            "tau_s": 1.0,
            "sigma_tilde_s": 0.05,
            "s0_m": 2.0,
            "tau_tilde_max_s": 2.5,
        }
    )
    df = sqrt_n_experiment(
        noisy,
        n_followers=6,
        leader_speed_mps=11.1,
        duration_s=300.0,
        warmup_s=50.0,
        n_runs=40,
        seed=1,
    )
    cars = df[df["car"] > 0]
    np.testing.assert_allclose(cars["std_theory_mps"], np.sqrt(cars["car"]) * 7.0 * 0.05)
    assert (np.diff(cars["std_sim_mps"]) > 0).all()
    assert cars["ratio"].between(0.7, 1.3).all()


def test_ssa_start_position_keeps_or_moves_back_the_follower():
    assert ssa_start_position(100.0, 80.0, 5.0, 2.0) == 80.0
    assert ssa_start_position(100.0, 98.8, 5.0, 2.0) == 93.0


def test_table3_frames_put_the_paper_first_in_its_units():
    paper = {
        "vmax_mps": 22.2222,
        "a_mps2": 0.5,
        "tau_s": 1.1,
        "sigma_tilde_s": 0.055,
        "s0_m": 2.0,
        "tau_tilde_max_s": 2.5,
    }
    ours = pd.DataFrame(
        [
            {
                "set": "v",
                **paper,
                "w_mps": 6.4,
                "objective": 0.01,
                "n_runs_data": 2,
                "n_vehicles": "5,5",
                "n_evals": 10,
            }
        ]
    )
    table, shown, notes = table3_frames(paper, ours)
    assert list(table["set"]) == ["paper (Hefei 25-car)", "v"]
    assert shown.loc["v", "v_max_kmh"] == pytest.approx(80.0, abs=1e-3)
    assert shown.loc["unit", "v_max_kmh"] == "km/h"
    assert notes == "v: eq. 27 = 0.0100 on 2 run(s) of 5,5 cars"


def test_newell_calibration_kwargs():
    kw = newell_calibration_kwargs(
        tau_bounds_s=[0.1, 3.0],
        w_bounds_mps=[3, 8],
        vmax_mps=None,
        n_starts=2,
        ga={"pop_size": 8, "generations": 3},
        seed=5,
    )
    assert kw["tau_bounds_s"] == (0.1, 3.0) and kw["w_bounds_mps"] == (3, 8)
    assert kw["ga"].pop_size == 8 and kw["seed"] == 5 and kw["n_starts"] == 2


def _moving_pair(duration_s: float) -> tuple[pd.DataFrame, pd.DataFrame]:
    """A canonical pair at 10 m/s and its tau~ table (1.2 s throughout), 0.1 s grid."""
    t = np.round(np.arange(int(round(duration_s * 10)) + 1) * 0.1, 9)
    canon = pd.DataFrame(
        {
            "run": "p",
            "vehicle": np.repeat([1, 2], t.size),
            "time_s": np.tile(t, 2),
            "position_m": np.r_[20.0 + 10.0 * t, 10.0 * t],
            "speed_mps": 10.0,
        }
    )
    wtt = pd.DataFrame({"follower": 2, "segment": 0, "time_s": t, "tau_tilde_s": 1.2, "xi": 0.0})
    return canon, wtt


def test_no_window_anywhere_gives_empty_picks_and_a_figure_that_says_why():
    """Pairs all shorter than figures.window_s (e.g. NGSIM pieces of 30-60 s), or excluded:
    the windows table keeps its columns, the picks are empty, and Figs. 4-7 are drawn with
    the reason instead of failing (without a note, no panel stays an error)."""
    from wavetime.errors import WavetimeInputError
    from wavetime.pipeline import figure_windows, no_window_note, window_series
    from wavetime.pipeline.figures import WINDOW_COLUMNS
    from wavetime.plots import fig07_xi, fig_tau_tilde_pairs

    canon, wtt = _moving_pair(30.0)
    keys = [("d", "p"), ("d", "x")]  # "x": a run excluded at ingest (empty tables)
    got = figure_windows(
        {keys[0]: canon, keys[1]: canon.iloc[:0]}, {keys[0]: wtt, keys[1]: wtt.iloc[:0]}, keys, 60.0
    )
    assert got.empty and list(got.columns) == WINDOW_COLUMNS
    picks = select_figure_windows(got)
    assert all(v.empty for v in picks.values())
    series = window_series(picks["fig04"], {}, {})
    assert series.empty and "tau_tilde_s" in series.columns
    note = no_window_note(["d", "d"], 60.0)
    assert "No window of 60 s" in note and "in d:" in note and "figures.window_s" in note
    for plot in (fig_tau_tilde_pairs, fig07_xi):
        fig = plot([], "Fig. 7 — x", note=note)
        assert "No window of 60 s" in " ".join(t.get_text() for t in fig.axes[0].texts)
        with pytest.raises(WavetimeInputError, match="0 panels"):
            plot([], "Fig. 7 — x")
    # a 70 s pair has one 60 s window
    canon, wtt = _moving_pair(70.0)
    assert len(figure_windows({keys[0]: canon}, {keys[0]: wtt}, keys[:1], 60.0)) == 1
