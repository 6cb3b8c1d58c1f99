"""NGSIM exports as they come (wavetime.io.read_ngsim_tracks + pairs_from_tracks).

The files are written here in the data.transportation.gov column layout (the ``dot``
layout of wavetime.synthetic_ngsim: Newell platoons in feet, with ``Global_Time`` and
``Location``). Each real-export fault is injected into a clean file; the expected pieces
are the clean file's, computed by the package on the clean file, minus those the fault
touches (a piece touches a fault when its leader or follower is the faulty vehicle at a
frame of the piece).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from wavetime import io as wio
from wavetime.errors import Reason, WavetimeInputError
from wavetime.synthetic_ngsim import synthetic_ngsim, write_ngsim

MIN_S = 10.0
LIMITS = wio.ReaderLimits(min_duration_s=MIN_S)
HOURS_3_MS = 3 * 3600 * 1000  # the second period starts three hours later


@pytest.fixture(scope="module")
def rows(tmp_path_factory) -> pd.DataFrame:
    """The clean export's rows, as pandas reads them back (dot layout)."""
    syn = synthetic_ngsim(n_per_lane=6, lanes=(1, 2), n_cutins=0, section_m=300.0, seed=5)
    f = write_ngsim(syn, tmp_path_factory.mktemp("dot") / "clean.csv", layout="dot")
    return pd.read_csv(f)


def _write(df: pd.DataFrame, path: Path) -> Path:
    df.to_csv(path, index=False, lineterminator="\n")
    return path


def _pieces(path: Path, on_bad_input: str = "stop") -> wio.TrackPieces:
    tracks = wio.read_ngsim_tracks(path, limits=LIMITS, on_bad_input=on_bad_input)
    return wio.pairs_from_tracks(
        tracks, min_duration_s=MIN_S, limits=LIMITS, on_bad_input=on_bad_input
    )


def _kept(res: wio.TrackPieces) -> set[tuple[int, int, int, int]]:
    k = res.pieces.loc[res.pieces.kept]
    return set(
        zip(
            k.follower_id.astype(int),
            k.leader_id.astype(int),
            k.start_frame.astype(int),
            k.end_frame.astype(int),
            strict=True,
        )
    )


def test_an_export_of_two_locations_and_two_periods_is_split_into_them(rows, tmp_path):
    blocks = []
    for loc in ("Peachtree", "us-101"):
        for shift in (0, HOURS_3_MS):  # the same Vehicle_ID and Frame_ID in both periods
            b = rows.copy()
            b["Location"] = loc
            b["Global_Time"] = b["Global_Time"] + shift
            if loc == "Peachtree":
                b["Local_Y"] = b["Local_Y"] + 7.0  # other positions: the groups differ
            blocks.append(b)
    both = _write(pd.concat(blocks, ignore_index=True), tmp_path / "export.csv")
    tracks = wio.read_ngsim_tracks(both, limits=LIMITS)
    labels = [g["label"] for g in tracks.attrs["groups"]]
    assert labels == ["peachtree_p1", "peachtree_p2", "us-101_p1", "us-101_p2"]
    res = wio.pairs_from_tracks(tracks, min_duration_s=MIN_S, limits=LIMITS)
    one = _pieces(_write(rows, tmp_path / "one.csv"))
    n_one = int(one.summary["kept"])
    assert n_one >= 4
    for label in labels:  # each group: exactly the pieces of its rows read alone
        mine = res.pieces.loc[res.pieces.kept & (res.pieces.group == label)]
        assert len(mine) == n_one
        assert all(r.startswith(f"export_{label}_f") for r in mine.run)
        assert _kept(one) == set(
            zip(mine.follower_id, mine.leader_id, mine.start_frame, mine.end_frame, strict=True)
        )
    assert res.summary["kept"] == 4 * n_one
    assert [g["kept"] for g in res.summary["groups"]] == [n_one] * 4
    # the run tables are the group's own positions (Peachtree's are 7 ft further on)
    run = res.pieces.loc[res.pieces.kept & (res.pieces.group == "peachtree_p2"), "run"].iloc[0]
    other = run.replace("peachtree_p2", "us-101_p2")
    diff = res.run_table(run)["position_m"] - res.run_table(other)["position_m"]
    np.testing.assert_allclose(diff, 7.0 * 0.3048, atol=1e-9)
    # the summary line lists them
    line = wio.rejection_summary({}, {"ngsim": [{"file": "export.csv", **res.summary}]})[0]
    assert "export.csv split into 4 periods/locations" in line and "peachtree_p2" in line


def test_without_global_time_two_periods_are_a_conflict_with_a_hint(rows, tmp_path):
    b = pd.concat([rows, rows.assign(Local_Y=rows.Local_Y + 3.0)], ignore_index=True)
    f = _write(b.drop(columns=["Global_Time"]), tmp_path / "noclock.csv")
    with pytest.raises(WavetimeInputError, match="again, with other values") as exc:
        wio.read_ngsim_tracks(f)
    assert exc.value.reason is Reason.DUPLICATE_RECORD
    assert "Global_Time or Location column" in str(exc.value)


# ----------------------------------------------------------------------------- faults
def _row(df: pd.DataFrame, vehicle: int, frame: int) -> int:
    return int(np.flatnonzero((df.Vehicle_ID == vehicle) & (df.Frame_ID == frame))[0])


def _mid(df: pd.DataFrame, res: wio.TrackPieces) -> tuple[int, int]:
    """(follower, frame) in the middle of the longest kept piece."""
    k = res.pieces.loc[res.pieces.kept].sort_values("n_samples").iloc[-1]
    return int(k.follower_id), int(k.start_frame + k.n_samples // 2)


def _text_rows(path: Path) -> list[str]:
    return path.read_text().split("\n")[:-1]  # the file ends with a newline


def _fault(name: str, rows: pd.DataFrame, path: Path, clean: wio.TrackPieces):
    """Write the clean rows with fault ``name``; return (line, reason, touched (v, frame))."""
    v, f = _mid(rows, clean)
    i = _row(rows, v, f)
    text = _text_rows(_write(rows, path))
    line = i + 2  # header on line 1
    cells = text[line - 1].split(",")
    cols = list(rows.columns)
    touched = [(v, f)]
    if name == "truncated_last_line":
        last = text[-1].split(",")
        path.write_text("\n".join(text[:-1]) + "\n" + ",".join(last[:9]))
        lv, lf = int(last[0]), int(last[1])
        return len(text), Reason.TRUNCATED_LINE, [(lv, lf)]
    if name == "non_numeric_cell":
        cells[cols.index("Local_Y")] = "12.3.4"
        text[line - 1] = ",".join(cells)
        reason = Reason.NON_NUMERIC
    elif name == "negative_speed":
        cells[cols.index("v_Vel")] = "-20.0"
        text[line - 1] = ",".join(cells)
        reason = Reason.NEGATIVE_SPEED
    elif name == "preceding_absent":
        cells[cols.index("Preceding")] = "9999"
        text[line - 1] = ",".join(cells)
        reason = Reason.LEADER_ABSENT
    elif name == "conflicting_duplicate":
        cells[cols.index("Local_Y")] = str(float(cells[cols.index("Local_Y")]) + 3.0)
        text.append(",".join(cells))
        line = len(text)
        reason = Reason.DUPLICATE_RECORD
    elif name == "frames_missing":
        del text[line - 1 : line + 2]  # frames f, f+1, f+2 of vehicle v
        touched = [(v, f + d) for d in range(3)]
        reason = Reason.FRAMES_MISSING  # named on the line after the hole (now ``line``)
    elif name == "id_reused":
        mine = rows.loc[rows.Vehicle_ID == v].copy()
        later = int(rows.Frame_ID.max()) + 20 - int(mine.Frame_ID.min())
        mine["Frame_ID"] += later
        mine["Global_Time"] += 100 * later
        mine["Preceding"] = 0
        mine["Following"] = 0
        extra = mine.to_csv(index=False, header=False, lineterminator="\n").split("\n")[:-1]
        last_own = int(np.flatnonzero(rows.Vehicle_ID == v)[-1]) + 2
        text[last_own:last_own] = extra
        line = last_own + 1
        touched = [(v, int(fr)) for fr in mine.Frame_ID]
        reason = Reason.ID_REUSED
    else:
        raise AssertionError(name)
    path.write_text("\n".join(text) + "\n")
    return line, reason, touched


FAULTS = [
    "truncated_last_line",
    "non_numeric_cell",
    "conflicting_duplicate",
    "id_reused",
    "frames_missing",
    "preceding_absent",
    "negative_speed",
]


@pytest.mark.parametrize("name", FAULTS)
def test_each_export_fault_is_refused_under_stop_naming_file_and_line(name, rows, tmp_path):
    clean = _pieces(_write(rows, tmp_path / "clean.csv"))
    bad = tmp_path / "export.csv"
    line, reason, _ = _fault(name, rows, bad, clean)
    with pytest.raises(WavetimeInputError) as exc:
        _pieces(bad)
    msg = str(exc.value)
    assert msg.startswith(f"{bad}: line {line}"), msg
    assert "; expected " in msg and "\n" not in msg
    assert exc.value.reason is reason


@pytest.mark.parametrize("name", FAULTS)
def test_under_exclude_each_fault_costs_only_the_pieces_it_touches(name, rows, tmp_path):
    clean = _pieces(_write(rows, tmp_path / "clean.csv"))
    bad = tmp_path / "export.csv"
    _, reason, touched = _fault(name, rows, bad, clean)
    res = _pieces(bad, "exclude")
    assert res.summary["faults"].get(reason.value, 0) >= 1, res.summary

    as_leader = name != "preceding_absent"  # a bad Preceding is the follower's fault only

    def touches(piece, hits=touched):
        fol, lead, s, e = piece
        return any((v == fol or (as_leader and v == lead)) and s <= fr <= e for v, fr in hits)

    before, after = _kept(clean), _kept(res)
    untouched = {p for p in before if not touches(p)}
    assert untouched <= after  # the rest of the file goes on
    assert len(untouched) >= len(before) - 2
    assert not any(touches(p) for p in after)  # no kept piece spans the fault
    # the canonical tables of untouched pieces are the clean file's
    runs = dict(clean.runs())
    for run, table in res.runs():
        if run in runs:
            pd.testing.assert_frame_equal(table, runs[run])


def test_small_negative_speeds_are_zeroed_and_counted(rows, tmp_path):
    df = rows.copy()
    df.loc[df.index[5:8], "v_Vel"] = -0.05  # ft/s, standstill noise
    res = _pieces(_write(df, tmp_path / "noisy.csv"))
    assert res.summary["zeroed_speeds"] == 3
    tracks = wio.read_ngsim_tracks(tmp_path / "noisy.csv")
    assert (tracks["speed_mps"] >= 0).all() and tracks.attrs["zeroed_speeds"] == 3


def test_a_stationary_pair_is_flagged_and_counted():
    # leader 1 creeps 0.95 m in 34 s (a queue at a signal); 3 follows 2, which moves
    n = 341
    f = np.arange(n)
    rows = [(1, 1, k, 100.0 + 0.95 * k / (n - 1), 0.03, 0) for k in f]
    rows += [(2, 1, k, 92.0 + 0.0 * k, 0.0, 1) for k in f]
    rows += [(3, 2, k, 50.0 + 1.0 * k, 10.0, 0) for k in f]
    rows += [(4, 2, k, 30.0 + 1.0 * k, 10.0, 3) for k in f]
    df = pd.DataFrame(
        rows, columns=["vehicle_id", "lane", "frame", "position_m", "speed_mps", "leader_id"]
    )
    df["time_s"] = df["frame"] * 0.1
    df.attrs.update(dt_s=0.1, source="queue.csv")
    res = wio.pairs_from_tracks(df, min_duration_s=30.0)
    p = res.pieces.set_index("follower_id")
    assert bool(p.loc[2, "stationary"]) and not bool(p.loc[4, "stationary"])
    assert not bool(p.loc[2, "kept"]) and bool(p.loc[4, "kept"])  # left out, counted
    assert res.summary["stationary"] == 1 and res.summary["dropped_short"] == 0
    keep = wio.pairs_from_tracks(
        df, min_duration_s=30.0, limits=wio.ReaderLimits(stationary_speed_mps=0.0)
    )
    assert keep.summary["kept"] == 2
