"""highD reader: 25 Hz tracks + tracksMeta resampled to 0.1 s, then leader-follower pieces.

Files in the real highD layout are written here: an analytic quadratic trajectory (the
resampling error bound a h^2 / 8), and a small two-direction recording built from Newell's
rule (tau = 1.2 s = 30 frames, w = 5 m/s) with a cut-in.
"""

from __future__ import annotations

from collections import defaultdict

import numpy as np
import pandas as pd
import pytest

from wavetime import io as wio
from wavetime.errors import WavetimeInputError
from wavetime.newell import calibrate_newell

FPS = 25.0
H = 1.0 / FPS
TRACK_HEADER = [
    "frame",
    "id",
    "x",
    "y",
    "width",
    "height",
    "xVelocity",
    "yVelocity",
    "xAcceleration",
    "yAcceleration",
    "frontSightDistance",
    "backSightDistance",
    "dhw",
    "thw",
    "ttc",
    "precedingXVelocity",
    "precedingId",
    "followingId",
    "leftPrecedingId",
    "leftAlongsideId",
    "leftFollowingId",
    "rightPrecedingId",
    "rightAlongsideId",
    "rightFollowingId",
    "laneId",
]
META_HEADER = [
    "id",
    "width",
    "height",
    "initialFrame",
    "finalFrame",
    "numFrames",
    "class",
    "drivingDirection",
    "traveledDistance",
    "minXVelocity",
    "maxXVelocity",
    "meanXVelocity",
    "minDHW",
    "minTHW",
    "minTTC",
    "numLaneChanges",
]


def _write(tmp_path, rows: pd.DataFrame, directions: dict[int, int], widths: dict[int, float]):
    """Write ``{01}_tracks.csv`` and ``01_tracksMeta.csv`` (all columns, real order)."""
    t = pd.DataFrame(0.0, index=rows.index, columns=TRACK_HEADER)
    for c in rows.columns:
        t[c] = rows[c]
    t["height"] = 1.9
    for c in ("frame", "id", "precedingId", "laneId", "followingId"):
        t[c] = t[c].astype(int)
    f = tmp_path / "01_tracks.csv"
    t.to_csv(f, index=False)
    meta = []
    for vid, g in rows.groupby("id"):
        m = dict.fromkeys(META_HEADER, 0)
        m.update(
            id=vid,
            width=widths[vid],
            height=1.9,
            initialFrame=int(g.frame.min()),
            finalFrame=int(g.frame.max()),
            numFrames=len(g),
            drivingDirection=directions[vid],
        )
        m["class"] = "Car"
        meta.append(m)
    pd.DataFrame(meta, columns=META_HEADER).to_csv(tmp_path / "01_tracksMeta.csv", index=False)
    return f


def _x_file(front, width, direction):
    """highD's x (bounding box's upper-left corner) of a front-bumper position."""
    return -front if direction == 1 else front - width


@pytest.mark.parametrize("direction", [1, 2])
def test_resampling_error_bound_on_a_quadratic(tmp_path, direction):
    a, v0, x0, width = 2.0, 10.0, 5.0, 4.6
    frames = np.arange(1, 252)  # 10 s at 25 Hz
    t = frames * H
    front = x0 + v0 * t + 0.5 * a * t**2
    sign = -1.0 if direction == 1 else 1.0
    rows = pd.DataFrame(
        {
            "frame": frames,
            "id": 3,
            "x": _x_file(front, width, direction),
            "width": width,
            "xVelocity": sign * (v0 + a * t),
            "precedingId": 0,
            "laneId": 2 if direction == 1 else 5,
        }
    )
    f = _write(tmp_path, rows, {3: direction}, {3: width})
    out = wio.read_highd(f)
    k = out["frame"].to_numpy()
    tk = k * 0.1
    # the grid inside the record [0.04 s, 10.04 s]: k = 1 .. 100
    np.testing.assert_array_equal(k, np.arange(1, 101))
    np.testing.assert_allclose(out["time_s"], (k - 1) * 0.1, atol=1e-12)
    err = out["position_m"].to_numpy() - (x0 + v0 * tk + 0.5 * a * tk**2)
    bound = a * H**2 / 8
    assert np.all(np.abs(err) <= bound + 1e-9)
    # even k: t = k/10 s is frame 2.5 k exactly (no error); odd k: half-way, error = a h^2 / 8
    np.testing.assert_allclose(err[k % 2 == 0], 0.0, atol=1e-9)
    np.testing.assert_allclose(err[k % 2 == 1], bound, rtol=1e-6)
    # a speed linear in time is interpolated exactly; positive along the driving direction
    np.testing.assert_allclose(out["speed_mps"], v0 + a * tk, atol=1e-9)
    assert out.attrs["dt_s"] == 0.1


@pytest.mark.parametrize(("change", "leader_at_k5"), [(12, 2), (13, 1)])
def test_leader_at_the_nearest_frame_ties_to_the_earlier(tmp_path, change, leader_at_k5):
    # grid point k = 5 (t = 0.5 s) is half-way between frames 12 and 13
    frames = np.arange(0, 40)
    rows = []
    for vid, x0 in ((1, 100.0), (2, 120.0), (9, 50.0)):
        lead = np.where(frames < change, 1, 2) if vid == 9 else np.zeros(frames.size, int)
        rows.append(
            pd.DataFrame(
                {
                    "frame": frames,
                    "id": vid,
                    "x": x0 + 10 * frames * H,
                    "width": 4.0,
                    "xVelocity": 10.0,
                    "precedingId": lead,
                    "laneId": 5,
                }
            )
        )
    f = _write(
        tmp_path,
        pd.concat(rows, ignore_index=True),
        dict.fromkeys((1, 2, 9), 2),
        dict.fromkeys((1, 2, 9), 4.0),
    )
    out = wio.read_highd(f)
    g = out.loc[out.vehicle_id == 9].set_index("frame")
    assert g.loc[4, "leader_id"] == 1 and g.loc[6, "leader_id"] == 2
    assert g.loc[5, "leader_id"] == leader_at_k5
    # the source line is the nearest frame's: row (vehicle 9, frame f) is on line 2 + 80 + f
    assert g.loc[5, wio.LINE_COLUMN] == 2 + 80 + 12


# ----------------------------------------------------------------------------- Newell file
TAU, W = 1.2, 5.0
LANES = {2: 1, 3: 1, 5: 2, 6: 2}  # laneId -> drivingDirection


def _newell_recording(n_per_lane=5, road_m=420.0):
    """Fronts along travel; each lane a Newell chain; vehicle 'c' cuts in from lane 6 to 5."""
    rng = np.random.default_rng(11)
    frames = np.arange(1, 2200)
    t = frames * H
    recs = []
    vid = 0
    widths, dirs = {}, {}
    for j, (lane, direction) in enumerate(LANES.items()):
        vbar, amp, per, ph = 14.0 + j, 3.0, 40.0, 0.7 * j
        kk = 2 * np.pi / per

        def head(s, vbar=vbar, amp=amp, kk=kk, ph=ph):
            return vbar * s - amp / kk * (np.cos(kk * s + ph) - np.cos(ph))

        def head_v(s, vbar=vbar, amp=amp, kk=kk, ph=ph):
            return vbar + amp * np.sin(kk * s + ph)

        for n in range(n_per_lane):
            vid += 1
            x = head(t - n * TAU) - n * W * TAU
            v = head_v(t - n * TAU)
            inside = (x >= 0) & (x <= road_m)
            widths[vid] = float(np.round(rng.uniform(3.8, 5.2), 2))
            dirs[vid] = direction
            recs.append(
                pd.DataFrame(
                    {
                        "frame": frames[inside],
                        "id": vid,
                        "front": x[inside],
                        "v": v[inside],
                        "laneId": lane,
                    }
                )
            )
    df = pd.concat(recs, ignore_index=True)
    # cut-in: lane 6's third vehicle moves to lane 5 from frame 700 (ids only, positions unchanged,
    # so it is not a Newell follower afterwards and lane 5's order is by position)
    cutter = 2 * n_per_lane + 3 + n_per_lane
    df.loc[(df.id == cutter) & (df.frame >= 700), "laneId"] = 5
    # precedingId: the next vehicle ahead (along travel) in the same lane at that frame
    df = df.sort_values(["frame", "laneId", "front"]).reset_index(drop=True)
    same = (df.frame.shift(-1) == df.frame) & (df.laneId.shift(-1) == df.laneId)
    df["precedingId"] = np.where(same, df.id.shift(-1).fillna(0), 0).astype(int)
    df["followingId"] = np.where(
        (df.frame.shift(1) == df.frame) & (df.laneId.shift(1) == df.laneId),
        df.id.shift(1).fillna(0),
        0,
    ).astype(int)
    df = df.sort_values(["id", "frame"]).reset_index(drop=True)
    w_ = df.id.map(widths)
    d_ = df.id.map(dirs)
    df["x"] = np.where(d_ == 1, -df.front, df.front - w_)
    df["width"] = w_
    df["xVelocity"] = np.where(d_ == 1, -df.v, df.v)
    return df, dirs, widths, cutter


def _expected_grid_pieces(df):
    """Pieces on the 0.1-s grid, by brute force over grid points (plain loops)."""
    rec = {(int(r.id), int(r.frame)): (int(r.laneId), int(r.precedingId)) for r in df.itertuples()}
    span = df.groupby("id").frame.agg(["min", "max"])
    out = []
    for vid, (f0, f1) in span.iterrows():
        cur = None
        for k in range(int(np.ceil(f0 / 2.5)), int(np.floor(f1 / 2.5)) + 1):
            fe = 2.5 * k
            near = int(np.floor(fe)) if fe - np.floor(fe) <= 0.5 else int(np.ceil(fe))
            lane, lead = rec[vid, near]
            ok = lead != 0 and (lead, near) in rec and rec[lead, near][0] == lane
            ok = ok and span.loc[lead, "min"] <= fe <= span.loc[lead, "max"]
            if ok and cur and cur[0] == lead and cur[1] == lane and cur[3] == k - 1:
                cur[3] = k
                continue
            if cur:
                out.append((vid, cur[0], cur[1], cur[2], cur[3] - cur[2] + 1))
            cur = [lead, lane, k, k] if ok else None
        if cur:
            out.append((vid, cur[0], cur[1], cur[2], cur[3] - cur[2] + 1))
    return sorted(out)


def test_newell_recording_pieces_and_calibration(tmp_path):
    df, dirs, widths, cutter = _newell_recording()
    cols = ["frame", "id", "x", "width", "xVelocity", "precedingId", "followingId", "laneId"]
    f = _write(tmp_path, df[cols], dirs, widths)
    tracks = wio.read_highd(f)
    res = wio.pairs_from_tracks(tracks, min_duration_s=20.0)
    got = sorted(
        zip(
            res.pieces.follower_id,
            res.pieces.leader_id,
            res.pieces.lane,
            res.pieces.start_frame,
            res.pieces.n_samples,
            strict=True,
        )
    )
    assert got == _expected_grid_pieces(df)
    assert res.summary["ended_by_leader_change"] >= 1 and res.summary["ended_by_lane_change"] == 1
    assert res.pieces.run.str.startswith("01_tracks_f").all()
    # positions increase along travel in both directions; pieces are canonical
    for run in res.pieces.loc[res.pieces.kept, "run"]:
        g = res.table.loc[res.table.run == run]
        wio.validate_canonical(g, "piece", wio.ReaderLimits(min_duration_s=20.0))
    # an untouched Newell pair in each direction recovers tau and w (front bumpers: the
    # widths differ, so a wrong reference point would bias w by (width_f - width_l) / tau)
    by_lane = defaultdict(list)
    for p in res.pieces.loc[res.pieces.kept].itertuples():
        if cutter not in (p.leader_id, p.follower_id) and p.follower_id == p.leader_id + 1:
            by_lane[LANES[p.lane]].append(p.run)
    for direction in (1, 2):
        run = by_lane[direction][0]
        g = res.table.loc[res.table.run == run]
        t = g.loc[g.vehicle == 1, "time_s"].to_numpy()
        fit = calibrate_newell(
            t,
            g.loc[g.vehicle == 1, "position_m"].to_numpy(),
            g.loc[g.vehicle == 2, "position_m"].to_numpy(),
            seed=3,
            n_starts=1,
        )
        assert fit.tau_s == pytest.approx(TAU, abs=0.02)
        assert fit.w_mps == pytest.approx(W, abs=0.1)


def test_highd_bad_input(tmp_path):
    df, dirs, widths, _ = _newell_recording(n_per_lane=2)
    cols = ["frame", "id", "x", "width", "xVelocity", "precedingId", "followingId", "laneId"]
    f = _write(tmp_path, df[cols], dirs, widths)
    meta = tmp_path / "01_tracksMeta.csv"
    text = meta.read_text().splitlines()
    # a vehicle missing from the meta file
    (tmp_path / "short_tracksMeta.csv").write_text("\n".join(text[:-1]) + "\n")
    with pytest.raises(WavetimeInputError, match=r"01_tracks.csv: line \d+.*absent from"):
        wio.read_highd(f, tmp_path / "short_tracksMeta.csv")
    # a wrong driving direction: the speed along travel comes out negative
    cells = text[1].split(",")
    cells[META_HEADER.index("drivingDirection")] = str(3 - int(cells[7]))
    (tmp_path / "flip_tracksMeta.csv").write_text(
        "\n".join([text[0], ",".join(cells), *text[2:]]) + "\n"
    )
    with pytest.raises(WavetimeInputError, match=r"line 2, column 'xVelocity'.*along the driving"):
        wio.read_highd(f, tmp_path / "flip_tracksMeta.csv")
    # a misspelt column
    bad = tmp_path / "02_tracks.csv"
    bad.write_text(f.read_text().replace("precedingId", "precedingID", 1))
    with pytest.raises(WavetimeInputError, match="closest header column 'precedingID'"):
        wio.read_highd(bad, meta)
