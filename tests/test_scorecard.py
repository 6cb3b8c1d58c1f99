"""wavetime.scorecard: the paper's numbers file, the scorecard on synthetic results, the summary."""

from __future__ import annotations

import math
import os
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from wavetime import scorecard as sc
from wavetime.errors import WavetimeInputError
from wavetime.meta import write_parquet
from wavetime.scorecard import why
from wavetime.stats import simulate_vasicek, vasicek_mle

ROOT = Path(__file__).resolve().parents[1]
PAPER_CSV = ROOT / "data" / "paper" / "paper_numbers.csv"
# The paper's markdown is not in the repo: it lives in the shared directory next to the checkout
# (CI checks out ../shared beside the repo); WAVETIME_SHARED points elsewhere.
SHARED = Path(os.environ.get("WAVETIME_SHARED") or ROOT.parent / "shared")
PAPER_MD = SHARED / "paper" / "tian_et_al_wave_travel_time.md"


@pytest.fixture(scope="module")
def paper() -> pd.DataFrame:
    return sc.load_paper_numbers(PAPER_CSV)


def value(df: pd.DataFrame, artefact: str, quantity: str, statistic: str, column: str = "paper"):
    sel = df[
        (df["artefact"] == artefact) & (df["quantity"] == quantity) & (df["statistic"] == statistic)
    ]
    assert len(sel) == 1, (artefact, quantity, statistic)
    return sel.iloc[0][column]


def table(values: dict[str, tuple[float, ...]]) -> pd.DataFrame:
    rows = [
        {
            "parameter": p,
            **dict(zip(("sample_size", "median", "mean", "std", "mean_abs_t"), v, strict=True)),
        }
        for p, v in values.items()
    ]
    return pd.DataFrame(rows)


T1 = table(
    {
        "alpha": (10, 0.2, 0.3, 0.1, 8.0),
        "mu": (10, 0.002, 0.001, 0.004, 0.5),
        "sigma": (10, 0.03, 0.042, 0.01, 60.0),
    }
)
META1 = {"mean_reverting": {"k": 9, "n": 10, "share": 0.9, "text": "9 of 10, 90.00 %"}}


# ------------------------------------------------------------------ the paper numbers file
def test_paper_numbers_have_every_artefact_with_finite_values(paper):
    assert list(paper.columns) == list(sc.PAPER_COLUMNS)
    for art, n_expected in (
        ("Table 1", 18),
        ("Table 2", 18),
        ("Table 3", 6),
        ("Fig. 13", 12),
        ("Fig. 11", 6),
        ("Fig. 14", 3),
        ("Fig. 9", 2),
        ("Fig. 12", 2),
        ("Fig. 10", 1),
    ):
        assert (paper["artefact"] == art).sum() == n_expected, art
    for art in ("Table 1", "Table 2"):
        for q in ("alpha", "mu", "sigma"):
            for s in ("sample_size", "median", "mean", "std", "mean_abs_t"):
                assert math.isfinite(value(paper, art, q, s))
    qualitative = paper["note"].str.startswith("qualitative")
    assert np.isfinite(paper.loc[~qualitative, "paper"]).all()
    assert paper.loc[qualitative, "paper"].isna().all()
    assert set(paper.loc[qualitative, "artefact"]) == {"Fig. 9", "Fig. 10", "Fig. 12"}
    assert paper["page_ref"].str.contains(r"md lines? \d+").all()


def test_paper_numbers_spot_values(paper):
    assert value(paper, "Table 1", "alpha", "median") == 0.265
    assert value(paper, "Table 1", "sigma", "mean_abs_t") == 859.3
    assert value(paper, "Table 2", "sigma", "mean_abs_t") == 632.1
    assert value(paper, "Table 2", "alpha", "sample_size") == 160
    assert (
        value(paper, "Table 3", "v_max", "value") == 80
        and value(paper, "Table 3", "v_max", "value", "unit") == "km/h"
    )
    assert value(paper, "Table 3", "a", "value") == 0.5
    assert value(paper, "Fig. 11", "a", "input") == 1.0
    assert value(paper, "Fig. 13", "a", "panel_b") == 3.73
    assert value(paper, "Fig. 14", "alpha", "value") == 0.71
    assert value(paper, "Fig. 14", "sigma", "value") == 0.022


def test_mean_reverting_shares_agree_with_their_counts(paper):
    for art in ("Table 1", "Table 2"):
        k, n = value(paper, art, "mean_reverting", "k"), value(paper, art, "mean_reverting", "n")
        assert round(100 * k / n, 2) == value(paper, art, "mean_reverting", "share")
        assert value(paper, art, "alpha", "sample_size") == n


@pytest.mark.skipif(
    not PAPER_MD.is_file(),
    reason=f"the paper's markdown is not at {PAPER_MD} (set WAVETIME_SHARED to the shared dir)",
)
def test_page_refs_point_at_the_line_that_prints_the_number(paper):
    lines = PAPER_MD.read_text().splitlines()
    for r in paper.itertuples(index=False):
        if not math.isfinite(r.paper):
            continue
        refs = [int(x) for x in re.findall(r"\d+", r.page_ref.split("md line")[1])]
        span = range(refs[0], refs[-1] + 1)
        text = " ".join(lines[i - 1] for i in span)
        if (r.statistic == "share" and r.paper == 100) or r.unit == "1 = yes":
            continue  # "all the 160" / "follows the mean reversion process": no number printed
        number = f"{r.paper:g}"
        assert re.search(rf"(?<![\d.]){re.escape(number)}(?:\.0)?(?![\d])", text), (
            r.artefact,
            r.quantity,
            r.statistic,
            span,
        )


@pytest.mark.parametrize(
    "edit, message",
    [
        (lambda t: t.replace("artefact,quantity", "artefact,what", 1), "header"),
        (
            lambda t: t.replace("Table 1,alpha,median,0.265", "Table 1,alpha,median,zero", 1),
            "row 2 (line 3), column 'paper'",
        ),
        (
            lambda t: t.replace("Table 1,alpha,median,0.265", "Table 1,alpha,median,", 1),
            "blank only when",
        ),
        (
            lambda t: t.replace("Table 1,alpha,median,0.265", "Table 1,alpha,median,inf", 1),
            "a finite number",
        ),
        (lambda t: t.replace("Table 1,alpha,mean,", "Table 1,alpha,median,", 1), "a second row"),
        (
            lambda t: t.replace("Table 1,alpha,median,0.265,1/s", "Table 1,alpha,median,0.265,", 1),
            "column 'unit'",
        ),
    ],
)
def test_bad_paper_numbers_file_is_named(tmp_path, edit, message):
    bad = tmp_path / "paper.csv"
    bad.write_text(edit(PAPER_CSV.read_text()))
    with pytest.raises(WavetimeInputError, match=re.escape(message)) as err:
        sc.load_paper_numbers(bad)
    assert str(bad) in str(err.value)


def test_missing_paper_numbers_file(tmp_path):
    with pytest.raises(WavetimeInputError, match="no such file"):
        sc.load_paper_numbers(tmp_path / "nope.csv")


# ------------------------------------------------------------------ build_scorecard
def test_tables_1_2_ours_and_relative_difference(paper):
    card = sc.build_scorecard(
        paper,
        table1=T1,
        table1_meta=META1,
        table2=T1,
        table2_meta=None,
        datasets={"Table 1": "hefei (10 pairs)", "*": "somewhere"},
    )
    assert list(card.columns) == list(sc.SCORECARD_COLUMNS)
    # every paper number once, in order, then the 18 Table 1-2 (median, mean, std of alpha, mu,
    # sigma) comparisons with the robust estimator
    assert len(card) == len(paper) + 18
    assert (
        card[["artefact", "quantity", "statistic"]].to_numpy()[: len(paper)]
        == paper[["artefact", "quantity", "statistic"]].to_numpy()
    ).all()
    extra = card.iloc[len(paper) :]
    assert extra["statistic"].str.endswith(sc.ROBUST_SUFFIX).all()
    assert (
        extra["why"].str.startswith("not computed: table1 has no robust-estimator rows").sum() == 9
    )
    assert value(card, "Table 1", "alpha", "mean", "ours") == 0.3
    assert value(card, "Table 1", "alpha", "mean", "relative_difference") == pytest.approx(
        (0.3 - 0.432) / 0.432
    )
    assert value(card, "Table 1", "mu", "median", "relative_difference") == pytest.approx(
        (0.002 - 0.001) / 0.001
    )
    assert value(card, "Table 1", "sigma", "sample_size", "ours") == 10
    assert value(card, "Table 1", "mean_reverting", "share", "ours") == pytest.approx(90.0)
    assert value(
        card, "Table 1", "mean_reverting", "share", "relative_difference"
    ) == pytest.approx((90 - 99.04) / 99.04)
    assert value(card, "Table 1", "mean_reverting", "k", "ours") == 9
    assert value(card, "Table 1", "alpha", "mean", "dataset") == "hefei (10 pairs)"
    assert "hefei (10 pairs)" in value(card, "Table 1", "alpha", "mean", "why")
    assert value(card, "Table 2", "alpha", "mean", "dataset") == "somewhere"
    # table2 given, its metadata not: the ADF rows say so, the others are computed
    why = value(card, "Table 2", "mean_reverting", "share", "why")
    assert why.startswith("not computed") and "table2_meta" in why
    assert value(card, "Table 2", "sigma", "std", "ours") == 0.01


def test_t_statistic_why_gives_the_series_length_the_paper_implies(paper):
    card = sc.build_scorecard(paper, table1=T1, table1_meta=META1)
    why_sigma = value(card, "Table 1", "sigma", "mean_abs_t", "why")
    assert "sqrt(2M)" in why_sigma and "3.7e+05" in why_sigma  # 859.3^2 / 2
    assert "1.8e+03" in why_sigma  # ours: 60^2 / 2
    why_alpha = value(card, "Table 1", "alpha", "mean_abs_t", "why")
    assert "2.5e+05" in why_alpha  # 2 * 73.6^2 / (0.432 * 0.1)
    card2 = sc.build_scorecard(paper, table2=T1, table2_meta=META1)
    assert "2.0e+05" in value(card2, "Table 2", "sigma", "mean_abs_t", "why")  # 632.1^2 / 2


def test_t_statistic_approximations_in_the_why_texts_hold():
    """t_sigma ~ sqrt(2M), t_alpha ~ sqrt(alpha M dt / 2) for the observed-information t of
    vasicek_mle."""
    m, alpha, dt = 4000, 0.4, 0.1
    fits = [
        vasicek_mle(simulate_vasicek(alpha, 0.0, 0.03, dt, m + 1, seed=s), dt) for s in range(20)
    ]
    t_sigma = np.mean([abs(f.t_sigma) for f in fits])
    t_alpha = np.mean([abs(f.t_alpha) for f in fits])
    assert t_sigma == pytest.approx(math.sqrt(2 * m), rel=0.05)
    assert t_alpha == pytest.approx(math.sqrt(alpha * m * dt / 2), rel=0.10)


def test_table3_in_paper_units_and_median_of_several_sets(paper):
    one = pd.DataFrame(
        [
            {
                "vmax_mps": 20.0,
                "a_mps2": 0.6,
                "tau_s": 1.0,
                "sigma_tilde_s": 0.05,
                "s0_m": 2.5,
                "tau_tilde_max_s": 2.0,
                "rmpse": 0.1,
            }
        ]
    )
    card = sc.build_scorecard(paper, table3=one, datasets={"Table 3": "hefei"})
    assert value(card, "Table 3", "v_max", "value", "ours") == pytest.approx(72.0)
    assert value(card, "Table 3", "v_max", "value", "relative_difference") == pytest.approx(-0.1)
    assert value(card, "Table 3", "a", "value", "relative_difference") == pytest.approx(0.2)
    assert "median" not in value(card, "Table 3", "a", "value", "why")
    three = pd.concat([one, one.assign(a_mps2=0.9), one.assign(a_mps2=0.3)], ignore_index=True)
    card = sc.build_scorecard(paper, table3=three)
    assert value(card, "Table 3", "a", "value", "ours") == pytest.approx(0.6)
    assert "median of 3 calibrated sets" in value(card, "Table 3", "a", "value", "why")


def test_table3_rule_output_drops_the_paper_row_and_picks_a_set(paper):
    cols = {
        "vmax_mps": 20.0,
        "a_mps2": 0.6,
        "tau_s": 1.0,
        "sigma_tilde_s": 0.05,
        "s0_m": 2.5,
        "tau_tilde_max_s": 2.0,
    }
    t3 = pd.DataFrame(
        [
            {"set": "paper (Hefei 25-car)", **cols, "a_mps2": 0.5},
            {"set": "vicolungo", **cols},
            {"set": "zalazone", **cols, "a_mps2": 2.0},
        ]
    )
    card = sc.build_scorecard(paper, table3=t3)
    assert value(card, "Table 3", "a", "value", "ours") == pytest.approx(0.6)
    assert "set 'vicolungo', the first of 2 sets" in value(card, "Table 3", "a", "value", "why")
    card = sc.build_scorecard(paper, table3=t3, table3_set="zalazone")
    assert value(card, "Table 3", "a", "value", "ours") == pytest.approx(2.0)
    card = sc.build_scorecard(paper, table3=t3, table3_set="nowhere")
    assert value(card, "Table 3", "a", "value", "why").startswith(
        "not computed: table3 has no set 'nowhere'"
    )
    card = sc.build_scorecard(paper, table3=t3.head(1))
    assert (
        value(card, "Table 3", "a", "value", "why")
        == "not computed: table3 has only the paper's row"
    )


def test_fig13_parameters_looked_up_in_the_fig12_calibration_table(paper):
    calib = pd.DataFrame(
        {
            "dataset": ["hefei", "hefei", "vicolungo"],
            "run": ["r1", "r2", "r3"],
            "follower": [2, 2, 3],
            "armpse": [0.01, 0.02, 0.03],
            "vmax_mps": [10.0, 12.0, 14.0],
            "a_mps2": [1.0, 2.0, 3.0],
            "tau_s": [0.7, 0.8, 0.9],
            "sigma_tilde_s": [0.01, 0.02, 0.03],
            "s0_m": [2.0, 2.1, 2.2],
            "tau_tilde_max_s": [1.5, 1.6, 1.7],
        }
    )
    band = pd.DataFrame(
        {
            "panel": [0, 0, 1, 1],
            "dataset": ["hefei", "hefei", "vicolungo", "vicolungo"],
            "run": ["r1", "r1", "r3", "r3"],
            "follower": [2, 2, 3, 3],
            "time_s": [0, 0.1, 0, 0.1],
        }
    )
    card = sc.build_scorecard(paper, fig12=calib, fig13=band)
    assert value(card, "Fig. 13", "a", "panel_a", "ours") == 1.0
    assert value(card, "Fig. 13", "v_max", "panel_b", "ours") == pytest.approx(14.0 * 3.6)
    assert value(card, "Fig. 12", "armpse", "sample_size", "ours") == 3
    card = sc.build_scorecard(paper, fig13=band)
    assert value(card, "Fig. 13", "a", "panel_a", "why").startswith(
        "not computed: fig13 has no parameter columns"
    )


def test_interval_summary_leader_minimum_per_segment():
    t = np.round(np.arange(0, 100.01, 0.1), 10)
    v1 = np.where(
        t < 50, 10.0 - 0.2 * np.abs(t - 25), 10.0 - 0.1 * np.abs(t - 75)
    )  # min 5.0 at 25, 7.5 at 75
    v1[250] = 0.0  # the leader stops at t = 25 s
    canon = pd.concat(
        [
            pd.DataFrame(
                {
                    "run": "r",
                    "vehicle": k,
                    "time_s": t,
                    "position_m": 0.0,
                    "speed_mps": v1 + (k - 1),
                }
            )
            for k in (1, 2)
        ],
        ignore_index=True,
    )
    wtt = pd.DataFrame({"time_s": t, "follower": 2, "segment": np.where(t < 50, 0, 1)})
    out = sc.interval_summary(canon, wtt)
    assert list(out.columns) == ["run", "segment", "t_start_s", "t_end_s", "leader_min_speed_mps"]
    assert out["leader_min_speed_mps"].tolist() == pytest.approx([0.0, 7.5])
    assert out["t_start_s"].tolist() == pytest.approx([0.0, 50.0])
    paper = sc.load_paper_numbers(PAPER_CSV)
    card = sc.build_scorecard(paper, intervals=out)
    assert value(card, "Sec. 4", "oscillation_intervals", "leader_stopped", "ours") == 1
    assert value(card, "Sec. 4", "oscillation_intervals", "leader_slowed", "ours") == 1
    with pytest.raises(WavetimeInputError, match="vehicle 1"):
        sc.interval_summary(canon[canon["vehicle"] == 2], wtt)


def test_fig09_relative_error_at_car_25(paper):
    car = np.arange(31)
    theory = 0.1 * np.sqrt(car)
    sim = theory.copy()
    sim[25] *= 1.02
    sim[7] *= 0.9
    f9 = pd.DataFrame({"car": car, "std_sim_mps": sim, "std_theory_mps": theory})
    card = sc.build_scorecard(paper, fig09=f9)
    assert value(card, "Fig. 9", "speed_std_car25", "relative_error", "ours") == pytest.approx(0.02)
    assert math.isnan(
        value(card, "Fig. 9", "speed_std_car25", "relative_error", "relative_difference")
    )
    assert value(card, "Fig. 9", "speed_std", "max_abs_relative_error", "ours") == pytest.approx(
        0.1
    )
    assert "car 7" in value(card, "Fig. 9", "speed_std", "max_abs_relative_error", "why")
    short = f9[f9["car"] <= 10].rename(
        columns={"car": "n", "std_sim_mps": "sim_std_mps", "std_theory_mps": "theory_std_mps"}
    )
    card = sc.build_scorecard(paper, fig09=short)
    assert value(card, "Fig. 9", "speed_std_car25", "relative_error", "ours") == pytest.approx(0.0)
    assert "no car 25" in value(card, "Fig. 9", "speed_std_car25", "relative_error", "why")


def test_figs_4_to_6_12_13_14_and_intervals(paper):
    f4 = pd.DataFrame(
        {
            "panel": [0, 0, 1, 1],
            "time_s": [0, 0.1, 0, 0.1],
            "leader_speed_std_mps": [2.0, 2.0, 2.5, 2.5],
            "tau_tilde_std_s": [0.6, 0.6, 0.4, 0.4],
        }
    )
    f12 = pd.DataFrame({"armpse": [0.01, 0.03, 0.02, np.nan]})
    f13 = pd.DataFrame(
        {
            "panel": ["a", "b"],
            "vmax_mps": [10.0, 11.0],
            "a_mps2": [1.5, 3.0],
            "tau_s": [0.7, 0.8],
            "sigma_tilde_s": [0.01, 0.02],
            "s0_m": [2.5, 2.0],
            "tau_tilde_max_s": [1.8, 1.6],
        }
    )
    iv = pd.DataFrame({"leader_min_speed_mps": [0.0, 0.2, 2.8, 3.0, 0.99]})
    card = sc.build_scorecard(
        paper,
        fig04=f4,
        fig12=f12,
        fig13=f13,
        intervals=iv,
        ssa={"alpha_per_s": 0.5, "sigma": 0.022, "mean_reverting": False},
    )
    assert value(card, "Fig. 4", "leader_speed_std", "panel_b", "ours") == 2.5
    assert value(
        card, "Fig. 4", "tau_tilde_std", "panel_a", "relative_difference"
    ) == pytest.approx((0.6 - 0.59) / 0.59)
    assert "largest leader speed std" in value(card, "Fig. 4", "tau_tilde_std", "panel_a", "why")
    assert value(card, "Fig. 12", "armpse", "sample_size", "ours") == 3
    assert value(card, "Fig. 12", "armpse", "median", "ours") == pytest.approx(0.02)
    assert value(card, "Fig. 13", "v_max", "panel_b", "ours") == pytest.approx(39.6)
    assert value(card, "Fig. 13", "a", "panel_a", "relative_difference") == pytest.approx(
        (1.5 - 1.51) / 1.51
    )
    assert value(card, "Fig. 14", "alpha", "value", "relative_difference") == pytest.approx(
        (0.5 - 0.71) / 0.71
    )
    assert value(card, "Fig. 14", "sigma", "value", "relative_difference") == pytest.approx(0.0)
    assert value(card, "Fig. 14", "mean_reverting", "adf", "ours") == 0.0
    assert value(card, "Fig. 14", "alpha", "value", "why").startswith("reconstructed SSA")
    assert value(card, "Sec. 4", "oscillation_intervals", "count", "ours") == 5
    assert value(card, "Sec. 4", "oscillation_intervals", "leader_stopped", "ours") == 3
    assert value(card, "Sec. 4", "oscillation_intervals", "leader_slowed", "ours") == 2
    # a figure with fewer panels than the paper: the missing panel is not computed
    why = value(card, "Fig. 5", "leader_speed_std", "panel_a", "why")
    assert why == "not computed: no fig05 input"
    card = sc.build_scorecard(paper, fig05=f4)
    assert value(card, "Fig. 5", "leader_speed_std", "panel_c", "why").startswith(
        "not computed: fig05 has 2 panels"
    )


def test_missing_inputs_say_not_computed_and_never_raise(paper):
    card = sc.build_scorecard(paper)
    fig11 = card["artefact"] == "Fig. 11"
    assert card.loc[fig11, "why"].str.startswith("not comparable").all()
    assert "0.5" in value(card, "Fig. 11", "a", "input", "why")
    rest = card[~fig11]
    assert rest["ours"].isna().all() and rest["relative_difference"].isna().all()
    assert rest["why"].str.startswith("not computed: no ").all()
    assert value(card, "Table 3", "tau", "value", "why") == "not computed: no table3 input"
    assert value(card, "Fig. 14", "sigma", "value", "why") == "not computed: no ssa input"
    nan_table = T1.assign(mean=np.nan)
    card = sc.build_scorecard(paper, table1=nan_table)
    assert value(card, "Table 1", "alpha", "mean", "why").startswith(
        "not computed: table1 alpha mean is nan"
    )


def test_relative_difference_nan_where_paper_is_zero(paper):
    zero = paper.copy()
    zero.loc[
        (zero["artefact"] == "Table 1")
        & (zero["quantity"] == "mu")
        & (zero["statistic"] == "median"),
        "paper",
    ] = 0.0
    card = sc.build_scorecard(zero, table1=T1)
    assert value(card, "Table 1", "mu", "median", "ours") == 0.002
    assert math.isnan(value(card, "Table 1", "mu", "median", "relative_difference"))


def test_malformed_inputs_raise(paper):
    with pytest.raises(WavetimeInputError, match="mean_abs_t"):
        sc.build_scorecard(paper, table1=T1.drop(columns="mean_abs_t"))
    with pytest.raises(WavetimeInputError, match="argument 'fig09'"):
        sc.build_scorecard(paper, fig09=pd.DataFrame({"car": [1], "std_sim_mps": [0.1]}))
    with pytest.raises(WavetimeInputError, match="argument 'table3'"):
        sc.build_scorecard(paper, table3=pd.DataFrame({"vmax_mps": [20.0]}))
    with pytest.raises(WavetimeInputError, match="argument 'ssa'"):
        sc.build_scorecard(paper, ssa=[0.7, 0.02])


def test_why_lookup_most_specific_key_wins():
    assert why._why_template("Fig. 11", "a", "input") == sc.WHY[("Fig. 11", "a", "*")]
    assert why._why_template("Fig. 11", "tau", "input") == sc.WHY[("Fig. 11", "*", "*")]
    assert (
        why._why_template("Table 2", "sigma", "mean_abs_t")
        == sc.WHY[("Table 2", "sigma", "mean_abs_t")]
    )
    assert why._why_template("Nowhere", "x", "y") == ""


# ------------------------------------------------------------------ reading, summary, html
def test_read_scorecard_inputs_from_files(tmp_path, paper):
    write_parquet(
        T1,
        tmp_path / "table1.parquet",
        params={"x": 1},
        extra={"mean_reverting": META1["mean_reverting"]},
    )
    write_parquet(
        pd.DataFrame([{"alpha_per_s": 0.7, "sigma": 0.02, "mean_reverting": True, "w_mps": 5.0}]),
        tmp_path / "ssa.parquet",
    )
    kw = sc.read_scorecard_inputs(
        {
            "table1": tmp_path / "table1.parquet",
            "table2": tmp_path / "absent.parquet",
            "table3": None,
            "ssa": tmp_path / "ssa.parquet",
        }
    )
    assert kw["table1_meta"]["mean_reverting"]["k"] == 9
    assert kw["table2"] is None and kw["table2_meta"] is None and kw["table3"] is None
    assert kw["ssa"]["alpha_per_s"] == 0.7
    card = sc.build_scorecard(paper, **kw)
    assert value(card, "Table 1", "mean_reverting", "share", "ours") == pytest.approx(90.0)
    assert value(card, "Fig. 14", "mean_reverting", "adf", "ours") == 1.0
    with pytest.raises(WavetimeInputError, match="key 'tabel1'"):
        sc.read_scorecard_inputs({"tabel1": tmp_path / "table1.parquet"})


def test_summary_and_html(paper):
    card = sc.build_scorecard(paper, table1=T1, table1_meta=META1)
    text = sc.scorecard_summary(card)
    n = len(paper)
    assert text.startswith(f"**Paper vs ours.** {n} numbers from the paper: 18 computed")
    assert "6 not comparable" in text and "4 qualitative" in text
    rd = card["relative_difference"].abs().dropna()  # no robust rows: T1 has none
    assert f"{int((rd <= 0.1).sum())} agree within 10 %" in text
    assert "Tables 1-2 also set 18 of the paper's numbers beside our" in text
    row = [ln for ln in text.splitlines() if ln.startswith("| Table 1 |")][0]
    assert row == f"| Table 1 | 18 | 18 | {int((rd <= 0.1).sum())} | {rd.median():.3g} |"
    assert "| Table 3 | 6 | 0 | 0 | – |" in text
    html = sc.scorecard_html(card, title="Scorecard <test>")
    assert html.count("<tr") == n + 18 + 1
    assert "Scorecard &lt;test&gt;" in html and "-30.6 %" in html  # (0.3 - 0.432) / 0.432


def test_tables_1_2_robust_rows_read_the_robust_estimator(paper):
    """With both estimators in the table (the paper_table rule's output), the paper's rows keep
    reading the paper estimator and the '(robust fit)' rows read the robust one."""
    both = pd.concat(
        [
            T1.assign(estimator="paper: eq. 14-16 on xi at dt = 0.1 s"),
            T1.assign(median=T1["median"] * 10, estimator="robust: integrated OU"),
        ],
        ignore_index=True,
    )
    card = sc.build_scorecard(paper, table1=both, table1_meta=META1)
    assert value(card, "Table 1", "alpha", "median", "ours") == 0.2
    assert value(card, "Table 1", "alpha", "median" + sc.ROBUST_SUFFIX, "ours") == 2.0
    assert value(card, "Table 1", "sigma", "mean" + sc.ROBUST_SUFFIX, "ours") == 0.042
    assert "processing-robust" in value(card, "Table 1", "alpha", "median (robust fit)", "why")
