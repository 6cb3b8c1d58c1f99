"""wavetime.io: readers on the shipped data, known-answer synthetic cases, NGSIM, round trips."""

from __future__ import annotations

import gzip

import numpy as np
import pandas as pd
import pytest

from wavetime import io as wio
from wavetime.errors import WavetimeInputError

VICOLUNGO_HUMAN = ("JRC-VC_280219_part2.csv.gz", "JRC-VC_280219_part3.csv.gz")


def _assert_canonical(df: pd.DataFrame, n_vehicles: int, dt: float = 0.1) -> None:
    """Shape, dtypes, sort order and the shared constant time grid of a canonical table."""
    assert tuple(df.columns) == wio.CANONICAL_COLUMNS
    assert df["vehicle"].dtype == np.int64
    assert all(df[c].dtype == np.float64 for c in ("time_s", "position_m", "speed_mps"))
    assert sorted(df["vehicle"].unique()) == list(range(1, n_vehicles + 1))
    assert df["run"].nunique() == 1
    assert df.equals(df.sort_values(["vehicle", "time_s"]).reset_index(drop=True))
    grids = [g["time_s"].to_numpy() for _, g in df.groupby("vehicle")]
    for g in grids:
        np.testing.assert_array_equal(g, grids[0])
    assert grids[0][0] == 0.0
    np.testing.assert_allclose(np.diff(grids[0]), dt, atol=1e-9)


def _wide(df: pd.DataFrame, col: str = "position_m") -> np.ndarray:
    return df.pivot(index="time_s", columns="vehicle", values=col).to_numpy().T


# ----------------------------------------------------------------------------- Hefei pairs
def test_read_pairs_on_every_shipped_hefei_file(raw_dir):
    files = sorted((raw_dir / "hefei").glob("dataVehicle*.txt"))
    assert len(files) == 10
    for f in files:
        raw = np.loadtxt(f)
        df = wio.read_pairs(f)
        _assert_canonical(df, 2)
        assert df["run"].iloc[0] == f.stem
        assert len(df) == 2 * len(raw)
        x = _wide(df)
        # vehicle 1 is the leader (col 2), vehicle 2 the follower (col 3): d_n = x_{n-1} - x_n
        np.testing.assert_array_equal(x[0] - x[1], raw[:, 1] - raw[:, 2])
        np.testing.assert_array_equal(_wide(df, "speed_mps")[1], raw[:, 4])
        assert (x[0] > x[1]).all()
        assert (np.diff(x, axis=1) >= -1e-9).all()  # positions never go backwards
        np.testing.assert_allclose(df["time_s"].iloc[-1], (raw[-1, 0] - raw[0, 0]) * 0.1, atol=1e-9)
        assert df.attrs["filled_samples"] == 0


# ----------------------------------------------------------------------------- OpenACC, shipped
@pytest.fixture(scope="module")
def vicolungo(raw_dir):
    folder = raw_dir / "openacc" / "Vicolungo"
    part2 = folder / VICOLUNGO_HUMAN[0]
    part3 = folder / VICOLUNGO_HUMAN[1]
    return {
        "part2": (part2, wio.read_openacc(part2)),
        # part3 has GNSS/Doppler level shifts in every car at 180-196 s; keep them as recorded
        # (both checks relaxed: the GNSS one of the reader and position against speed)
        "part3": (
            part3,
            wio.read_openacc(part3, wio.ReaderLimits(max_step_error_m=80.0), max_jump_m=80.0),
        ),
    }


def test_read_openacc_vicolungo_human_runs(vicolungo):
    for key, n_rows in (("part2", 3744), ("part3", 3383)):
        path, df = vicolungo[key]
        _assert_canonical(df, 5)
        assert df["run"].iloc[0] == path.name.removesuffix(".csv.gz")
        assert len(df) == 5 * n_rows  # no row trimmed, nothing missing
        x = _wide(df)
        assert (np.diff(x, axis=1) >= 0).all()  # isotonic: never backwards
        assert (x[:-1] > x[1:]).all()  # leader = 1, each follower behind its leader
        assert x[0, 0] == pytest.approx(0.0, abs=0.5)  # arc length 0 = the leader's start
        assert df.attrs["position_method"] == "path"
        assert df.attrs["source_vehicles"] == [1, 2, 3, 4, 5]


def test_ivs_check_shows_the_path_method_tracks_ivs_on_vicolungo(vicolungo):
    # measured: std 0.08-0.12 m (part2), 0.06-0.18 m (part3); the speed method: 7-34 m
    for key, max_std in (("part2", 0.15), ("part3", 0.25)):
        path, df = vicolungo[key]
        ivs = wio.openacc_ivs_check(path, df)
        assert ivs["ivs_column"].tolist() == ["IVS1", "IVS2", "IVS3", "IVS4"]
        assert (ivs["n_samples"] == len(df) // 5).all()
        # antenna-to-antenna minus bumper-to-bumper: about a car length, not more
        assert ivs["median_offset_m"].between(3.0, 5.5).all()
        assert (ivs["std_dev_m"] < max_std).all(), ivs
        assert (ivs["max_abs_dev_m"] < 3.5).all(), ivs


def test_vicolungo_part3_default_reports_the_position_jump(raw_dir):
    path = raw_dir / "openacc" / "Vicolungo" / VICOLUNGO_HUMAN[1]
    with pytest.raises(WavetimeInputError) as exc:
        wio.read_openacc(path)
    msg = str(exc.value)
    assert str(path) in msg and "lines 1864-1874" in msg and "E2, N2, Speed2" in msg
    assert "position jump" in msg and "max_jump_m = 10" in msg


def test_speed_method_drifts_where_the_path_method_does_not(vicolungo):
    # human run: the integrated Doppler speeds drift so far that vehicle 3 "overtakes" 2 ...
    path, by_path = vicolungo["part2"]
    with pytest.raises(WavetimeInputError, match=r"vehicles 2 -> 3.*follower \(vehicle 3\)"):
        wio.read_openacc(path, position_method="speed")
    # ... and, with that check relaxed, its spacing misses IVS by metres, not centimetres
    by_speed = wio.read_openacc(path, wio.ReaderLimits(spacing_tol_m=1e3), position_method="speed")
    ivs_path = wio.openacc_ivs_check(path, by_path)
    ivs_speed = wio.openacc_ivs_check(path, by_speed)
    assert (ivs_speed["std_dev_m"] > 5.0).all()
    assert (ivs_speed["std_dev_m"] > 30 * ivs_path["std_dev_m"]).all()
    np.testing.assert_allclose(by_speed.query("vehicle == 1")["position_m"].iloc[0], 0.0)


def test_read_openacc_zalazone_needs_degrees_declared(raw_dir):
    path = raw_dir / "openacc" / "ZalaZone" / "dynamic_part12.csv.gz"
    with pytest.raises(
        WavetimeInputError, match=r"line 7, column 'Lon1'.*look like degrees.*latlon_unit='deg'"
    ):
        wio.read_openacc(path)
    df = wio.read_openacc(path, latlon_unit="deg")
    _assert_canonical(df, 11)
    # leading rows without E5/N5 (rows 0-25 of the file) are trimmed
    assert len(df) == 11 * (1299 - 26)
    x = _wide(df)
    assert (np.diff(x, axis=1) >= 0).all() and (x[:-1] > x[1:]).all()
    # the dynamic platform is a closed loop: positions keep growing past one lap
    assert x[0, -1] > 1000.0


def test_openacc_metadata(raw_dir):
    meta = wio.openacc_metadata(raw_dir / "openacc" / "Vicolungo" / VICOLUNGO_HUMAN[0])
    assert meta["date"] == "2019-02-28"
    assert meta["vehicle_order"] == [
        "Mitsubishi(SpaceStar)",
        "Ford(S-Max)",
        "Peugeot(3008GTLine)",
        "KIA(Niro)",
        "Mini(Cooper)",
    ]
    assert (
        meta["number_of_vehicles"] == 5 and meta["acc"] == 0 and meta["distance_setting"] == "min"
    )
    assert meta["drivers"] == {i: "Human" for i in range(1, 6)}
    assert meta["vehicles_present"] == [1, 2, 3, 4, 5] and meta["n_rows"] == 3744
    assert meta["duration_s"] == pytest.approx(374.3, abs=1e-6)
    zala = wio.openacc_metadata(raw_dir / "openacc" / "ZalaZone" / "dynamic_part5.csv.gz")
    assert zala["acc"] == 1 and zala["distance_setting"] == "S" and zala["number_of_vehicles"] == 10
    assert zala["drivers"] == {i: None for i in range(1, 11)}  # no Driver columns in ZalaZone


def test_read_trajectories_dispatches(raw_dir):
    f = raw_dir / "hefei" / "dataVehicle101.txt"
    pd.testing.assert_frame_equal(wio.read_trajectories(f, "pairs"), wio.read_pairs(f))


# ------------------------------------------------------------ OpenACC, synthetic known answers
def test_path_and_speed_methods_on_a_straight_road(tmp_path, openacc_text, write_openacc):
    path = write_openacc(tmp_path / "straight.csv.gz", openacc_text(), gz=True)
    t = np.round(np.arange(401) * 0.1, 9)
    truth = np.stack([15.0 * t - 20.0 * k for k in range(3)])
    for method in ("path", "speed"):
        df = wio.read_openacc(path, position_method=method)
        _assert_canonical(df, 3)
        assert df["run"].iloc[0] == "straight"
        np.testing.assert_allclose(_wide(df), truth, atol=1e-6)
        ivs = wio.openacc_ivs_check(path, df)
        np.testing.assert_allclose(ivs["median_offset_m"], 4.0, atol=1e-6)
        np.testing.assert_allclose(ivs["std_dev_m"], 0.0, atol=1e-6)


def test_path_method_measures_arc_length_on_a_closed_track(tmp_path, openacc_text, write_openacc):
    """Circle of radius 100 m, 1.4 laps: the path spacing is the arc (20 m), not the chord."""
    radius, spacing, speed = 100.0, 20.0, 15.0
    chord = 2 * radius * np.sin(spacing / (2 * radius))

    def on_circle(cols):
        t = cols["Time"] - cols["Time"][0]
        for i in (1, 2, 3):
            phi = (speed * t - spacing * (i - 1)) / radius
            cols[f"E{i}"] = radius * np.cos(phi)
            cols[f"N{i}"] = radius * np.sin(phi)
        for i in (1, 2):
            cols[f"IVS{i}"] = np.full_like(t, chord - 4.0)

    path = write_openacc(tmp_path / "circle.csv", openacc_text(duration_s=60.0, edit=on_circle))
    x = _wide(wio.read_openacc(path))
    np.testing.assert_allclose(x[0] - x[1], spacing, atol=0.02)
    np.testing.assert_allclose(x[1] - x[2], spacing, atol=0.02)
    np.testing.assert_allclose(x[0, -1], speed * 60.0, rtol=1e-3)  # 900 m > one lap (628 m)
    x_speed = _wide(wio.read_openacc(path, position_method="speed"))
    np.testing.assert_allclose(
        x_speed[0] - x_speed[1], chord, atol=1e-3
    )  # offset = straight-line distance


def test_path_method_is_monotone_under_jitter_without_ratchet(
    tmp_path, openacc_text, write_openacc
):
    """Stop-and-go with 0.1 m GNSS noise: positions never go back and do not creep at standstill."""
    rng = np.random.default_rng(7)

    def stop_and_go(cols):
        t = cols["Time"] - cols["Time"][0]
        v = np.where((t > 15) & (t < 25), 0.0, 10.0)
        s = np.r_[0.0, np.cumsum(0.5 * (v[1:] + v[:-1]) * 0.1)]
        for i in (1, 2, 3):
            si = s - 20.0 * (i - 1)
            cols[f"Speed{i}"] = v
            cols[f"E{i}"] = si * np.cos(0.5) + rng.normal(0, 0.1, t.size)
            cols[f"N{i}"] = si * np.sin(0.5) + rng.normal(0, 0.1, t.size)

    path = write_openacc(tmp_path / "jitter.csv", openacc_text(edit=stop_and_go))
    df = wio.read_openacc(path)
    x = _wide(df)
    t = np.round(np.arange(401) * 0.1, 9)
    assert (np.diff(x, axis=1) >= 0).all()
    stopped = (t > 16) & (t < 24)
    assert np.ptp(x[:, stopped], axis=1).max() < 0.1  # no creeping while stopped
    np.testing.assert_allclose(x[:-1] - x[1:], 20.0, atol=0.3)
    truth = np.where(t <= 15, 10 * t, np.where(t < 25, 150.0, 150.0 + 10 * (t - 25)))
    # fix noise lengthens the polyline by about sigma^2 / vertex step: < 1 % here
    assert np.abs(x[0] - truth).max() < 0.01 * truth[-1]


def test_position_gap_bridged_by_speed_and_vehicle_block_renumbered(
    tmp_path, openacc_text, write_openacc
):
    def hole(cols):
        cols["E2"][100:130] = np.nan  # 3 s without a fix, Speed present
        cols["N2"][100:130] = np.nan

    path = write_openacc(tmp_path / "hole.csv", openacc_text(n_vehicles=4, edit=hole))
    t = np.round(np.arange(401) * 0.1, 9)
    x = _wide(wio.read_openacc(path))
    np.testing.assert_allclose(x[1], 15.0 * t - 20.0, atol=1e-6)
    df = wio.read_openacc(path, vehicles=[2, 3, 4])
    _assert_canonical(df, 3)
    assert df.attrs["source_vehicles"] == [2, 3, 4]
    ivs = wio.openacc_ivs_check(path, df)
    assert ivs["ivs_column"].tolist() == ["IVS2", "IVS3"]
    np.testing.assert_allclose(ivs["median_offset_m"], 4.0, atol=1e-6)


def test_openacc_zalazone_column_order_bom_and_speed_gap(tmp_path, openacc_text, write_openacc):
    def speed_gap(cols):
        cols["Speed3"][50:54] = np.nan  # 4 missing samples -> a 0.5 s step, filled

    text = openacc_text(zalazone_order=True, degrees=True, edit=speed_gap, with_drivers=False)
    path = tmp_path / "dynamic_part1.csv"
    path.write_bytes(b"\xef\xbb\xbf" + text.replace("\n", "\r\n").encode())
    df = wio.read_openacc(path, latlon_unit="deg")
    _assert_canonical(df, 3)
    assert df.attrs["filled_samples"] == 4
    np.testing.assert_allclose(_wide(df, "speed_mps"), 15.0)
    assert wio.openacc_metadata(path)["drivers"] == {1: None, 2: None, 3: None}


# ----------------------------------------------------------------------------- tidy
def test_tidy_round_trip(tmp_path, platoon_rows):
    df = pd.DataFrame(platoon_rows(), columns=list(wio.CANONICAL_COLUMNS))
    f = tmp_path / "mine.csv"
    df.to_csv(f, index=False, float_format="%.17g")
    back = wio.read_tidy(f)
    _assert_canonical(back, 3)
    pd.testing.assert_frame_equal(back, df.astype({"run": str}), check_dtype=False)
    again = tmp_path / "again.csv"
    back.to_csv(again, index=False, float_format="%.17g")
    pd.testing.assert_frame_equal(wio.read_tidy(again), back)


def test_tidy_time_origin_and_interleaved_rows(tmp_path, platoon_rows, write_tidy):
    rows = [(r, v, t + 3600.0, x, s) for r, v, t, x, s in platoon_rows(n_vehicles=2)]
    rows.sort(key=lambda r: (r[2], r[1]))  # time-major, as a logger would write it
    df = wio.read_tidy(write_tidy(tmp_path / "late.csv", rows))
    _assert_canonical(df, 2)
    assert df["time_s"].max() == pytest.approx(40.0)


# ----------------------------------------------------------------------------- NGSIM
CLASSIC = (
    "Vehicle_ID,Frame_ID,Total_Frames,Global_Time,Local_X,Local_Y,Global_X,Global_Y,v_Length,"
    "v_Width,v_Class,v_Vel,v_Acc,Lane_ID,Preceding,Following,Space_Hdwy,Time_Hdwy"
)
DOT = (
    "Vehicle_ID,Frame_ID,Total_Frames,Global_Time,Local_X,Local_Y,Global_X,Global_Y,v_length,v_Width,v_Class,v_Vel,v_Acc,"
    "Lane_ID,O_Zone,D_Zone,Int_ID,Section_ID,Direction,Movement,Preceding,Following,Space_Headway,Time_Headway,Location"
)


def _ngsim_rows(dot: bool = False) -> list[list]:
    rows = []
    for vid, lane, y0 in ((7, 1, 100.0), (9, 5, 250.0)):
        for k in range(4):
            frame = 1200 + k
            row = [
                vid,
                frame,
                4,
                1118846980200 + 100 * k,
                6.0,
                y0 + 50.0 * k * 0.1,
                6042842.0,
                2133050.0,
                14.5,
                6.0,
                2,
                50.0,
                0.0,
                lane,
            ]
            row += (
                ([0, 0, 0, 0, 2, 1] if dot else []) + [0, 0, 0.0, 0.0] + (["us-101"] if dot else [])
            )
            rows.append(row)
    return rows


@pytest.mark.parametrize("layout", ["classic", "dot", "headerless"])
def test_read_ngsim_converts_feet_exactly(tmp_path, layout):
    dot = layout == "dot"
    body = [",".join(map(str, r)) for r in _ngsim_rows(dot)]
    if layout == "headerless":
        text = "\n".join(" ".join(line.split(",")) for line in body) + "\n"
    else:
        text = (DOT if dot else CLASSIC) + "\n" + "\n".join(body) + "\n"
    f = tmp_path / "trajectories-0750am-0805am.txt"
    f.write_text(text)
    df = wio.read_ngsim(f)
    assert tuple(df.columns) == wio.NGSIM_COLUMNS
    assert (
        df["vehicle_id"].tolist() == [7] * 4 + [9] * 4 and df["lane"].tolist() == [1] * 4 + [5] * 4
    )
    np.testing.assert_array_equal(df["time_s"], [0.0, 0.1, 0.2, 0.3] * 2)
    # 1 ft = 0.3048 m exactly
    assert df["position_m"].iloc[0] == 100.0 * 0.3048 and df["position_m"].iloc[4] == 250.0 * 0.3048
    np.testing.assert_allclose(
        df["position_m"].iloc[:4], (100.0 + 5.0 * np.arange(4)) * 0.3048, rtol=0, atol=1e-12
    )
    assert (df["speed_mps"] == 50.0 * 0.3048).all()
    lane5 = wio.read_ngsim(f, lanes=[5])
    assert lane5["vehicle_id"].unique().tolist() == [9]


def test_read_ngsim_drops_exact_duplicate_rows(tmp_path):
    rows = _ngsim_rows()
    body = [",".join(map(str, r)) for r in rows + rows[:2]]
    f = tmp_path / "dup.csv.gz"
    f.write_bytes(gzip.compress((CLASSIC + "\n" + "\n".join(body) + "\n").encode()))
    assert len(wio.read_ngsim(f)) == 8
