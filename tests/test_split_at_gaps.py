"""Faults cost only what they touch in run files (tidy, pairs, OpenACC): split_at_gaps,
a vehicle missing from a platoon file, GNSS-like speeds, stationary pairs, reason codes
and the file's own vehicle numbers in messages. Every input is written here."""

from __future__ import annotations

import numpy as np
import pytest

from wavetime import io as wio
from wavetime.errors import Reason, WavetimeInputError


def _tidy_platoon(platoon_rows, duration_s=100.0, n_vehicles=3):
    return [list(r) for r in platoon_rows(n_vehicles=n_vehicles, duration_s=duration_s)]


def test_a_long_gap_is_refused_or_cut_around_keeping_both_pieces(
    tmp_path, platoon_rows, write_tidy
):
    rows = _tidy_platoon(platoon_rows)
    n = 1001  # samples per vehicle (100 s)
    # vehicle 2 loses 40.1 .. 44.9 s (a 5 s step): longer than max_gap_s = 1 s
    gone = {n + k for k in range(401, 450)}
    p = write_tidy(tmp_path / "gap.csv", [r for i, r in enumerate(rows) if i not in gone])
    with pytest.raises(WavetimeInputError, match="a gap of 5 s") as exc:
        wio.read_tidy(p)
    assert exc.value.reason is Reason.GAP_TOO_LONG
    assert "split_at_gaps: true" in str(exc.value)
    df = wio.read_tidy(p, split_at_gaps=True)
    assert sorted(df["run"].unique()) == ["r1_t0", "r1_t450"]
    split = df.attrs["split"]
    assert split["n_gaps"] == 1 and split["pieces_s"] == [40.0, 55.0]
    assert split["kept_s"] == [[0.0, 40.0], [45.0, 100.0]]
    for run, t_first in (("r1_t0", 0.0), ("r1_t450", 45.0)):
        g = df[df["run"] == run]
        for v in (1, 2, 3):
            src = np.array([r[3] for r in rows if r[1] == v and t_first - 1e-9 <= r[2]])
            got = g.loc[g["vehicle"] == v, "position_m"].to_numpy()
            np.testing.assert_array_equal(got, src[: got.size])  # the file's own samples
    assert df.attrs["filled_samples"] == 0  # nothing invented inside the gap


def test_split_at_gaps_drops_short_pieces_and_counts_them(tmp_path, platoon_rows, write_tidy):
    rows = _tidy_platoon(platoon_rows)
    gone = {1001 + k for k in range(201, 250)}  # a gap at 20-25 s: the first piece is 20 s
    p = write_tidy(tmp_path / "gap.csv", [r for i, r in enumerate(rows) if i not in gone])
    df = wio.read_tidy(p, split_at_gaps=True)
    assert list(df["run"].unique()) == ["r1_t250"]
    line = wio.rejection_summary(
        {"mine": [{"run": "r1_t250", "rejected": None, "split": df.attrs["split"]}]}
    )[0]
    assert "1 piece(s) dropped as shorter than min_duration_s" in line


def test_gnss_like_small_negative_speeds_are_zeroed_below_the_tolerance_refused(
    tmp_path, platoon_rows, write_tidy
):
    rows = _tidy_platoon(platoon_rows, duration_s=40.0)
    rows[10][4] = -0.02
    rows[11][4] = -0.49
    df = wio.read_tidy(write_tidy(tmp_path / "gnss.csv", rows))
    assert df.attrs["zeroed_speeds"] == 2
    assert df["speed_mps"].iloc[10] == 0.0 and (df["speed_mps"] >= 0).all()
    rows[12][4] = -0.8
    with pytest.raises(WavetimeInputError, match="a negative speed -0.8 m/s") as exc:
        wio.read_tidy(write_tidy(tmp_path / "neg.csv", rows))
    assert exc.value.reason is Reason.NEGATIVE_SPEED


def test_a_stationary_pair_is_flagged_at_ingest(tmp_path, write_tidy):
    t = np.round(np.arange(341) * 0.1, 10)
    rows = [("q", 1, tk, 100.0 + 0.95 * tk / 34.0, 0.03) for tk in t]
    rows += [("q", 2, tk, 92.0, 0.0) for tk in t]
    df = wio.read_tidy(write_tidy(tmp_path / "queue.csv", rows))
    (pair,) = df.attrs["stationary_pairs"]
    assert (pair["leader"], pair["follower"]) == (1, 2)
    assert pair["leader_travel_m"] == pytest.approx(0.95)
    # the pipeline's read leaves the run out, under either policy, with its reason
    p = tmp_path / "queue.csv"
    for policy in ("stop", "exclude"):
        table, msg = wio.read_or_reject(p, "tidy", on_bad_input=policy)
        assert table.empty and msg is not None
        assert wio.rejection_reason(msg) == "stationary pair (leader hardly moves)"
        assert "moves 0.95 m" in msg and "stationary_speed_mps: 0 keeps it" in msg
    keep = wio.read_or_reject(p, "tidy", wio.ReaderLimits(stationary_speed_mps=0.0))
    assert keep[1] is None and len(keep[0]) == len(df)


def test_a_platoon_with_one_stationary_pair_is_kept_and_flagged(tmp_path, write_tidy):
    t = np.round(np.arange(341) * 0.1, 10)
    rows = [("q", 1, tk, 300.0 + 10.0 * tk, 10.0) for tk in t]
    rows += [("q", 2, tk, 100.0 + 0.02 * tk, 0.02) for tk in t]  # stopped far behind
    rows += [("q", 3, tk, 92.0, 0.0) for tk in t]
    table, msg = wio.read_or_reject(write_tidy(tmp_path / "p.csv", rows), "tidy")
    assert msg is None and table["vehicle"].nunique() == 3
    assert [(s["leader"], s["follower"]) for s in table.attrs["stationary_pairs"]] == [(2, 3)]


# ----------------------------------------------------------------------------- OpenACC
def test_a_vehicle_missing_from_a_platoon_file_keeps_the_pairs_ahead(
    tmp_path, openacc_text, write_openacc
):
    drop = tuple(f"{q}3" for q in ("Speed", "Lat", "Lon", "Alt", "E", "N"))
    p = write_openacc(tmp_path / "five.csv", openacc_text(n_vehicles=5, drop_columns=drop))
    msg = wio.read_or_reject(p, "openacc", on_bad_input="exclude")[1]
    assert msg is not None and wio.rejection_reason(msg) == "vehicle missing from the platoon"
    df = wio.read_openacc(p, split_at_gaps=True)
    assert df.attrs["source_vehicles"] == [1, 2]
    assert sorted(df["vehicle"].unique()) == [1, 2]


def test_a_gnss_dropout_cuts_the_run_around_it(tmp_path, openacc_text, write_openacc):
    def dropout(cols):
        for q in ("E4", "N4"):
            cols[q][400:480] = np.nan  # 8 s without a fix, > max_position_gap_s = 5 s

    p = write_openacc(
        tmp_path / "drop.csv", openacc_text(n_vehicles=5, duration_s=100.0, edit=dropout)
    )
    with pytest.raises(WavetimeInputError, match="without a usable position for vehicle 4") as e:
        wio.read_openacc(p)
    assert e.value.reason is Reason.GNSS_DROPOUT
    df = wio.read_openacc(p, split_at_gaps=True)
    runs = sorted(df["run"].unique())
    assert len(runs) == 2 and all(r.startswith("drop_t") for r in runs)
    assert df.groupby("run")["vehicle"].nunique().tolist() == [5, 5]
    assert df.attrs["split"]["n_gaps"] == 1


def test_messages_name_the_files_vehicle_numbers(tmp_path, openacc_text, write_openacc):
    def fast(cols):
        cols["Speed3"][50] = 99.0

    p = write_openacc(tmp_path / "sel.csv", openacc_text(n_vehicles=4, edit=fast))
    with pytest.raises(WavetimeInputError, match=r"vehicle 3, time_s") as exc:
        wio.read_openacc(p, vehicles=[2, 3])  # canonical vehicles 1, 2 = the file's 2, 3
    assert exc.value.reason is Reason.SPEED_TOO_HIGH


def test_reasons_are_codes_not_words_of_the_message(tmp_path, openacc_text, write_openacc):
    # a follower 300 m behind: the message mentions "speed" (position_method='speed'),
    # it is counted by its code
    p = write_openacc(tmp_path / "far.csv", openacc_text(spacing_m=300.0, duration_s=60.0))
    msg = wio.read_or_reject(p, "openacc", on_bad_input="exclude")[1]
    assert msg is not None and "speed" in msg.split("; expected ")[1]
    assert msg.endswith("[reason: gnss_geometry]")
    assert wio.rejection_reason(msg) == "GNSS positions off the platoon"
    assert wio.rejection_counts([msg, msg]) == {"GNSS positions off the platoon": 2}
    assert wio.rejection_reason("a message without a code") == "other bad input"


def test_a_gnss_latlon_file_without_east_north_reads_like_the_enu_one(
    tmp_path, openacc_text, write_openacc
):
    def dropout(cols):
        for q in ("Lat2", "Lon2", "E2", "N2"):
            cols[q][300:390] = np.nan  # 9 s without a fix

    full = openacc_text(n_vehicles=3, duration_s=100.0, edit=dropout)
    enu = wio.read_openacc(write_openacc(tmp_path / "enu.csv", full), split_at_gaps=True)
    no_en = openacc_text(
        n_vehicles=3,
        duration_s=100.0,
        edit=dropout,
        drop_columns=tuple(f"{q}{i}" for i in (1, 2, 3) for q in ("E", "N")),
    )
    for name, text in (("latlon.csv", no_en), ("latlon_deg.csv", None)):
        if text is None:  # the same file in degrees
            text = openacc_text(
                n_vehicles=3,
                duration_s=100.0,
                degrees=True,
                edit=dropout,
                drop_columns=tuple(f"{q}{i}" for i in (1, 2, 3) for q in ("E", "N")),
            )
            df = wio.read_openacc(
                write_openacc(tmp_path / name, text), split_at_gaps=True, latlon_unit="deg"
            )
        else:
            df = wio.read_openacc(write_openacc(tmp_path / name, text), split_at_gaps=True)
        assert sorted(df["run"].str.split("_t").str[-1]) == sorted(
            enu["run"].str.split("_t").str[-1]
        )
        for run in df["run"].unique():
            a = df[df["run"] == run].pivot(index="time_s", columns="vehicle", values="position_m")
            b_run = "enu_t" + run.split("_t")[-1]
            b = enu[enu["run"] == b_run].pivot(
                index="time_s", columns="vehicle", values="position_m"
            )
            spacing_a, spacing_b = a[1] - a[2], b[1] - b[2]
            np.testing.assert_allclose(spacing_a, spacing_b, atol=0.05)  # metres


def test_the_summary_names_files_that_yield_nothing_and_counts_short_pieces():
    files = [
        {"file": "p1.csv", "pieces": 6, "kept": 1, "dropped_short": 5, "stationary": 1},
        {"file": "p2.csv", "pieces": 3, "kept": 0, "dropped_short": 3},
        {"file": "bad.csv", "kept": 0, "rejected": 1},
        {"file": "x.csv", "kept": 4, "faults": {"non_numeric": 2, "frames_missing": 1}},
    ]
    recs = [{"run": f"r{i}", "rejected": None, "split": None} for i in range(5)]
    (line,) = wio.rejection_summary({"ngsim": recs}, {"ngsim": files})
    assert line.startswith("ngsim: 5 run(s) read, 5 kept, 0 excluded")
    assert "8 piece(s) dropped as shorter than min_duration_s" in line
    assert "1 stationary piece(s) left out (leader hardly moves)" in line
    assert "left out under exclude: 2 non-numeric cell, 1 frames missing inside" in line
    assert "1 file(s) yielded no run: p2.csv" in line  # the refused one is an excluded run
