"""NGSIM files as leader-follower pair sources: read_ngsim_tracks + pairs_from_tracks.

The files are written by the tests (wavetime.synthetic_ngsim: Newell's rule, tau = 1.2 s,
w = 5 m/s, in feet, with cut-ins and lane changes out). The expected pieces are computed
here, independently of the package, from the file's own Preceding column with plain loops.
"""

from __future__ import annotations

import csv
from collections import defaultdict

import numpy as np
import pandas as pd
import pytest

from wavetime import io as wio
from wavetime.errors import WavetimeInputError
from wavetime.newell import calibrate_newell
from wavetime.synthetic_ngsim import synthetic_ngsim, write_ngsim

FT = 0.3048
MIN_S = 30.0


@pytest.fixture(scope="module")
def syn():
    s = synthetic_ngsim(n_per_lane=14, n_cutins=4, seed=3)
    assert s.params["n_cutins"] >= 3  # the file really has cut-ins
    return s


@pytest.fixture(scope="module")
def classic(syn, tmp_path_factory):
    return write_ngsim(syn, tmp_path_factory.mktemp("ngsim") / "us101_syn.csv")


def _raw_rows(path):
    """(vehicle, frame) -> (lane, preceding, local_y_ft) with the csv module only."""
    out = {}
    with open(path, newline="") as fh:
        for r in csv.DictReader(fh):
            out[int(r["Vehicle_ID"]), int(r["Frame_ID"])] = (
                int(r["Lane_ID"]),
                int(r["Preceding"]),
                float(r["Local_Y"]),
            )
    return out


def _stretches(raw):
    """The file's own Preceding stretches: (follower, leader, lane, first frame, n frames)."""
    by_vehicle = defaultdict(list)
    for (v, f), rec in raw.items():
        by_vehicle[v].append((f, *rec))
    out = []
    for v, recs in by_vehicle.items():
        recs.sort()
        cur = None  # [leader, lane, first, last]
        for f, lane, lead, _ in recs:
            ok = lead != 0 and (lead, f) in raw and raw[lead, f][0] == lane
            if ok and cur and cur[0] == lead and cur[1] == lane and cur[3] == f - 1:
                cur[3] = f
                continue
            if cur:
                out.append((v, cur[0], cur[1], cur[2], cur[3] - cur[2] + 1))
            cur = [lead, lane, f, f] if ok else None
        if cur:
            out.append((v, cur[0], cur[1], cur[2], cur[3] - cur[2] + 1))
    return sorted(out)


def _pieces_tuples(pieces):
    return sorted(
        zip(
            pieces["follower_id"].astype(int),
            pieces["leader_id"].astype(int),
            pieces["lane"].astype(int),
            pieces["start_frame"].astype(int),
            pieces["n_samples"].astype(int),
            strict=True,
        )
    )


def test_tracks_same_in_the_three_layouts(syn, classic, tmp_path):
    a = wio.read_ngsim_tracks(classic)
    assert tuple(a.columns[:7]) == wio.TRACK_COLUMNS and a.attrs["dt_s"] == 0.1
    for layout in ("dot", "headerless"):
        f = write_ngsim(syn, tmp_path / f"t_{layout}.txt", layout=layout)
        b = wio.read_ngsim_tracks(f)
        pd.testing.assert_frame_equal(
            a.drop(columns=wio.LINE_COLUMN), b.drop(columns=wio.LINE_COLUMN)
        )
    # feet -> metres exactly, leader = Preceding, sorted by vehicle then frame
    rows = syn.rows.sort_values(["Vehicle_ID", "Frame_ID"])
    np.testing.assert_array_equal(a["position_m"], rows["Local_Y"].to_numpy() * FT)
    np.testing.assert_array_equal(a["speed_mps"], rows["v_Vel"].to_numpy() * FT)
    np.testing.assert_array_equal(a["leader_id"], rows["Preceding"])
    # the source line of row i is i + 2 (header on line 1, rows written in this order)
    np.testing.assert_array_equal(a[wio.LINE_COLUMN], np.arange(len(a)) + 2)


def test_read_ngsim_unchanged_and_consistent(classic):
    old = wio.read_ngsim(classic)
    new = wio.read_ngsim_tracks(classic)
    pd.testing.assert_frame_equal(old, new.loc[:, list(wio.NGSIM_COLUMNS)])
    assert tuple(old.columns) == wio.NGSIM_COLUMNS


def test_pieces_are_the_files_own_preceding_stretches(classic):
    res = wio.pairs_from_tracks(wio.read_ngsim_tracks(classic), min_duration_s=MIN_S)
    expected = _stretches(_raw_rows(classic))
    assert _pieces_tuples(res.pieces) == expected
    n_short = sum(1 for *_, n in expected if (n - 1) * 0.1 < MIN_S - 1e-9)
    assert n_short > 0 and res.summary["dropped_short"] == n_short
    assert res.summary["kept"] == len(expected) - n_short == res.table["run"].nunique()
    assert [r for r, _ in res.runs()] == list(res.pieces.loc[res.pieces.kept, "run"])
    # cut-ins and lane changes out both occurred and were cut at
    assert res.summary["ended_by_leader_change"] > 0 and res.summary["ended_by_lane_change"] > 0
    assert res.summary["samples_kept"] == 2 * int(
        res.pieces.loc[res.pieces.kept, "n_samples"].sum()
    )


def test_pieces_are_canonical_runs(classic):
    tracks = wio.read_ngsim_tracks(classic)
    res = wio.pairs_from_tracks(tracks, min_duration_s=MIN_S)
    raw = _raw_rows(classic)
    kept = res.pieces.loc[res.pieces.kept]
    for p in kept.itertuples():
        assert p.run == f"us101_syn_f{p.follower_id}_l{p.leader_id}_t{p.start_frame}"
    for run in kept["run"].iloc[::7]:
        g = res.run_table(run)
        pd.testing.assert_frame_equal(
            g.astype({"run": object}),
            res.table.loc[res.table["run"] == run].reset_index(drop=True).astype({"run": object}),
        )
        # exactly what the house validator returns (values, dtypes, order)
        pd.testing.assert_frame_equal(wio.validate_canonical(g, "piece"), g)
        # values are the file's: the leader's and follower's Local_Y at the piece's frames
        p = kept.loc[kept["run"] == run].iloc[0]
        frames = p.start_frame + np.arange(p.n_samples)
        for vehicle, vid in ((1, p.leader_id), (2, p.follower_id)):
            y = [raw[int(vid), int(f)][2] * FT for f in frames]
            np.testing.assert_array_equal(g.loc[g.vehicle == vehicle, "position_m"], y)


def test_run_tables_are_gathered_without_the_whole_table(classic):
    """run_table / runs gather one piece from the track arrays (the ingest's memory bound,
    benchmarks/bench_ngsim.py); the whole table is built only when asked for, and its
    ``table_start, table_rows`` then locate each piece's rows."""
    res = wio.pairs_from_tracks(wio.read_ngsim_tracks(classic), min_duration_s=MIN_S)
    gathered = dict(res.runs())
    assert "table" not in res.__dict__  # not built by run_table / runs
    dropped = res.pieces.loc[~res.pieces.kept, "run"].iloc[0]
    with pytest.raises(KeyError, match="no kept piece"):
        res.run_table(dropped)
    for p in res.pieces.loc[res.pieces.kept].itertuples():
        rows = res.table.iloc[p.table_start : p.table_start + p.table_rows]
        pd.testing.assert_frame_equal(
            rows.reset_index(drop=True).astype({"run": object}),
            gathered[p.run].astype({"run": object}),
        )
    assert sum(map(len, gathered.values())) == len(res.table) == res.summary["samples_kept"]


def test_newell_calibration_recovers_tau_and_w(syn, classic):
    res = wio.pairs_from_tracks(wio.read_ngsim_tracks(classic), min_duration_s=MIN_S)
    kept = res.pieces.loc[res.pieces.kept]
    chosen = []
    for lead, fol in syn.newell_pairs():
        hit = kept.loc[(kept.leader_id == lead) & (kept.follower_id == fol), "run"]
        chosen += list(hit)
    assert len(chosen) >= 3
    for run in chosen[:3]:
        g = res.table.loc[res.table["run"] == run]
        xl = g.loc[g.vehicle == 1, "position_m"].to_numpy()
        xf = g.loc[g.vehicle == 2, "position_m"].to_numpy()
        t = g.loc[g.vehicle == 1, "time_s"].to_numpy()
        fit = calibrate_newell(t, xl, xf, w_bounds_mps=(1.0, 10.0), seed=7, n_starts=1)
        assert fit.tau_s == pytest.approx(1.2, abs=0.02)
        assert fit.w_mps == pytest.approx(5.0, abs=0.1)


def test_platoons_are_intersections_of_pair_stretches(classic):
    tracks = wio.read_ngsim_tracks(classic)
    plat = wio.platoons_from_tracks(tracks, n_vehicles=3, min_duration_s=MIN_S)
    st = _stretches(_raw_rows(classic))
    as_follower = defaultdict(list)
    for f, lead, lane, s, n in st:
        as_follower[f].append((lead, lane, s, s + n - 1))
    expected = []
    for f3, lead2, lane, s2, n2 in st:
        for lead1, lane1, s1, e1 in as_follower[lead2]:
            lo, hi = max(s1, s2), min(e1, s2 + n2 - 1)
            if lane1 == lane and lo <= hi:
                expected.append((f"{lead1}-{lead2}-{f3}", lo, hi - lo + 1))
    got = sorted(
        zip(plat.pieces.vehicles, plat.pieces.start_frame, plat.pieces.n_samples, strict=True)
    )
    assert got == sorted(expected) and len(got) > 10
    assert set(plat.table["vehicle"]) == {1, 2, 3}
    run = plat.pieces.loc[plat.pieces.kept, "run"].iloc[0]
    wio.validate_canonical(plat.table.loc[plat.table.run == run], "platoon")


def _table(rows):
    df = pd.DataFrame(
        rows, columns=["vehicle_id", "lane", "frame", "position_m", "speed_mps", "leader_id"]
    )
    df["time_s"] = df["frame"] * 0.1
    df.attrs.update(dt_s=0.1, source="hand.csv")
    return df


def _straight(vid, lane, frames, x0, leader):
    return [(vid, lane, f, x0 + f, 10.0, leader) for f in frames]


def test_cut_reasons_and_min_duration():
    # follower 2 behind 1; a 5-frame gap in 2's record; then 1 moves to lane 2 while 2's
    # Preceding still says 1 (leader_other_lane); follower 3 behind 2 changes lane itself
    rows = _straight(1, 1, range(0, 300), 100.0, 0) + _straight(1, 2, range(300, 400), 100, 0)
    rows += _straight(2, 1, [*range(0, 100), *range(105, 400)], 80.0, 1)
    rows += _straight(3, 1, range(0, 200), 60.0, 2) + _straight(3, 2, range(200, 260), 60.0, 0)
    res = wio.pairs_from_tracks(_table(rows), min_duration_s=10.0)
    p = res.pieces.set_index(["follower_id", "start_frame"])
    assert p.loc[(2, 0), "ended_by"] == "gap" and p.loc[(2, 0), "n_samples"] == 100
    assert p.loc[(2, 105), "ended_by"] == "leader_other_lane"
    assert p.loc[(2, 105), "n_samples"] == 195
    # 3's leader 2 has no samples in frames 100-104
    assert p.loc[(3, 0), "ended_by"] == "leader_missing" and p.loc[(3, 0), "n_samples"] == 100
    assert p.loc[(3, 105), "ended_by"] == "lane_change" and p.loc[(3, 105), "n_samples"] == 95
    assert res.summary["pieces"] == 4
    # durations (n - 1) * 0.1 s: 9.9, 19.4, 9.9, 9.4 s
    assert res.summary["kept"] == 1 and res.summary["dropped_short"] == 3
    assert res.pieces.loc[res.pieces.kept, "run"].tolist() == ["hand_f2_l1_t105"]
    loose = wio.pairs_from_tracks(_table(rows), min_duration_s=9.9)
    assert loose.summary["kept"] == 3 and loose.summary["dropped_short"] == 1
    assert loose.summary["ended_by_leader_missing"] == 1 and loose.summary["ended_by_gap"] == 1


def test_follower_ahead_of_leader_names_the_line(classic, tmp_path):
    text = classic.read_text().splitlines()
    tracks = wio.read_ngsim_tracks(classic)
    res = wio.pairs_from_tracks(tracks, min_duration_s=MIN_S)
    p = res.pieces.loc[res.pieces.kept].iloc[0]
    row = tracks.loc[(tracks.vehicle_id == p.follower_id) & (tracks.frame == p.start_frame + 5)]
    line = int(row[wio.LINE_COLUMN].iloc[0])
    cells = text[line - 1].split(",")
    cells[5] = "99999.0"  # Local_Y far ahead
    text[line - 1] = ",".join(cells)
    bad = tmp_path / "bad.csv"
    bad.write_text("\n".join(text) + "\n")
    with pytest.raises(
        WavetimeInputError, match=rf"bad.csv: line {line} \(vehicle {p.follower_id}"
    ):
        wio.pairs_from_tracks(wio.read_ngsim_tracks(bad), min_duration_s=MIN_S)


@pytest.mark.parametrize(
    ("value", "found"),
    [
        ("1.5", "found 1.5; expected an integer vehicle id"),
        ("-2", "found -2"),
        ("x", "non-numeric"),
    ],
)
def test_bad_preceding_is_a_one_line_error(classic, tmp_path, value, found):
    text = classic.read_text().splitlines()
    cells = text[3].split(",")
    cells[14] = value
    text[3] = ",".join(cells)
    bad = tmp_path / "bad.csv"
    bad.write_text("\n".join(text) + "\n")
    with pytest.raises(WavetimeInputError, match=rf"line 4.*Preceding.*{found}"):
        wio.read_ngsim_tracks(bad)


def test_missing_preceding_column(classic, tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text(classic.read_text().replace("Preceding", "Precedin", 1))
    with pytest.raises(WavetimeInputError, match="closest header column 'Precedin'"):
        wio.read_ngsim_tracks(bad)


@pytest.mark.slow
def test_default_section_three_lanes_about_500_pairs(tmp_path):
    """The issue's done-when file: 3 lanes, ~500 pairs of >= 30 s, with cut-ins."""
    syn = synthetic_ngsim()
    f = write_ngsim(syn, tmp_path / "us101_default.csv")
    res = wio.pairs_from_tracks(wio.read_ngsim_tracks(f), min_duration_s=MIN_S)
    expected = _stretches(_raw_rows(f))
    assert _pieces_tuples(res.pieces) == expected
    long_ = [s for s in expected if (s[-1] - 1) * 0.1 >= MIN_S - 1e-9]
    assert res.summary["kept"] == len(long_) and 450 <= len(long_) <= 550
    assert sorted(set(res.pieces["lane"])) == [1, 2, 3] and syn.params["n_cutins"] >= 15
