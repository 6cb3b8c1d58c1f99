"""Track files cut into K-vehicle platoon runs (``datasets.X.reader.platoon_vehicles``, issue 19).

A synthetic NGSIM section (``wavetime.synthetic_ngsim``, no cut-ins: every lane is one
Newell chain) goes through the workflow's own listing (``discover_runs`` with its sidecar
cache) and ingest (``split_file``) with the reader settings the rules pass. The expected
platoons are computed here from the generator's truth alone: three consecutive vehicles of a
lane's chain, over the frames where all three are recorded. The runs must be those, their
vehicles 1..3 the chain in order, their positions and speeds the file's rows; the prediction
step's ``Platoon`` and observed sigma_v(n) must run on them.
"""

from __future__ import annotations

import copy
import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from wavetime.errors import WavetimeInputError
from wavetime.meta import read_metadata
from wavetime.pipeline.batch import file_runs, split_file
from wavetime.prediction import Platoon, SpeedSd, frame
from wavetime.prediction.growth import observed_growth
from wavetime.synthetic_ngsim import synthetic_ngsim, write_ngsim
from wavetime.workflow import Settings, to_params
from wavetime.workflow.config import check_reader_settings, validate_config
from wavetime.workflow.discovery import discover_runs, pieces_dir

REPO = Path(__file__).resolve().parents[1]
SCHEMA = REPO / "config/schema/config.schema.yaml"
FT = 0.3048
K = 3
MIN_S = 10.0


@pytest.fixture(scope="module")
def syn():
    return synthetic_ngsim(n_per_lane=7, lanes=(1, 2), n_cutins=0, section_m=300.0, seed=5)


def _config(folder: Path, results: Path, **reader) -> dict:
    cfg = yaml.safe_load((REPO / "config/config.yaml").read_text())
    cfg["results_dir"] = str(results)
    ds = {"format": "ngsim", "path": str(folder), "pattern": "*.csv"}
    cfg["datasets"] = {"ng": ds | {"reader": {"min_duration_s": MIN_S, **reader}}}
    return cfg


def _expected_platoons(syn) -> dict[str, tuple[int, ...]]:
    """``{run: (v1, v2, v3)}`` from the truth: consecutive vehicles of a lane's chain, over
    the frames where all three are recorded, kept if ``(n - 1) * 0.1 s >= MIN_S``."""
    frames = syn.rows.groupby("Vehicle_ID")["Frame_ID"].agg(["min", "max"])
    chain = syn.vehicles.sort_values(["lane", "n"])
    out = {}
    for _, lane in chain.groupby("lane"):
        ids = lane["vehicle_id"].astype(int).tolist()
        for i in range(len(ids) - K + 1):
            vs = tuple(ids[i : i + K])
            lo = max(int(frames.loc[v, "min"]) for v in vs)
            hi = min(int(frames.loc[v, "max"]) for v in vs)
            if (hi - lo) * 0.1 >= MIN_S - 1e-9:
                out[f"section_p{'-'.join(map(str, vs))}_t{lo}"] = vs
    return out


@pytest.fixture(scope="module")
def ingested(syn, tmp_path_factory):
    """The section listed and ingested as the workflow does, with ``platoon_vehicles: 3``."""
    tmp = tmp_path_factory.mktemp("track_platoons")
    folder = tmp / "data"
    folder.mkdir()
    raw = write_ngsim(syn, folder / "section.csv")
    cfg = _config(folder, tmp / "results", platoon_vehicles=K)
    validate_config(cfg, SCHEMA)
    check_reader_settings(cfg)
    runs = sorted(discover_runs(cfg, tmp, list_runs=file_runs)["ng"])
    reader = to_params(Settings.from_config(cfg).read_settings("ng", "section"))
    outs = [str(tmp / "canonical" / f"{r}.parquet") for r in runs]
    (tmp / "canonical").mkdir()
    bundle = str(tmp / "bundle.parquet")
    split_file(raw, runs, outs, reader, {bundle: runs})
    tables = {r: pd.read_parquet(o) for r, o in zip(runs, outs, strict=True)}
    return cfg, tmp, raw, reader, tables, outs


def test_runs_are_the_truths_platoons_vehicles_in_order_positions_from_the_file(syn, ingested):
    cfg, tmp, raw, reader, tables, outs = ingested
    expected = _expected_platoons(syn)
    assert len(expected) >= 6 and sorted(tables) == sorted(expected)
    rows = syn.rows.set_index(["Vehicle_ID", "Frame_ID"]).sort_index()
    for run, df in tables.items():
        first = int(run.rsplit("_t", 1)[1])
        assert sorted(df["vehicle"].unique()) == [1, 2, 3]
        for j, vid in enumerate(expected[run], start=1):
            g = df.loc[df["vehicle"] == j].sort_values("time_s")
            frame = first + np.rint(g["time_s"].to_numpy() / 0.1).astype(int)
            truth = rows.loc[[(vid, f) for f in frame]]
            np.testing.assert_allclose(g["position_m"], truth["Local_Y"] * FT, atol=1e-9)
            np.testing.assert_allclose(g["speed_mps"], truth["v_Vel"] * FT, atol=1e-9)
        # each follower behind the vehicle ahead of it in the chain (vehicle order)
        wide = df.pivot(index="time_s", columns="vehicle", values="position_m")
        assert (wide[1] > wide[2]).all() and (wide[2] > wide[3]).all()
    # the key is in the ingest's params (config_hash) and the listing's cache key
    assert reader["options"] == {"platoon_vehicles": K}
    assert read_metadata(outs[0])["config_hash"] == read_metadata(outs[-1])["config_hash"]
    side = json.loads((pieces_dir(cfg, tmp, "ng") / "section.csv.json").read_text())
    assert side["options"] == {"platoon_vehicles": K} and sorted(side["runs"]) == sorted(tables)


def test_without_the_key_the_same_file_gives_its_pairs_and_lists_again(syn, ingested, tmp_path):
    cfg, tmp, *_ = ingested
    pairs_cfg = copy.deepcopy(cfg)
    del pairs_cfg["datasets"]["ng"]["reader"]["platoon_vehicles"]
    s = Settings.from_config(pairs_cfg)
    assert to_params(s.read_settings("ng", "section"))["options"] == {}  # today's params
    runs = discover_runs(pairs_cfg, tmp, list_runs=file_runs)["ng"]  # same sidecar folder
    assert runs and all("_f" in r and "_l" in r and "_p" not in r for r in runs)
    side = json.loads((pieces_dir(cfg, tmp, "ng") / "section.csv.json").read_text())
    assert "options" not in side  # the pairs' sidecar key as before the key existed
    again = discover_runs(cfg, tmp, list_runs=file_runs)["ng"]
    assert sorted(again) == sorted(_expected_platoons(syn))


def test_prediction_platoon_and_observed_growth_run_on_the_pieces(syn, ingested):
    *_, tables, _ = ingested
    platoons = [Platoon.from_canonical(df, 0.1, run) for run, df in sorted(tables.items())]
    assert {p.n_vehicles for p in platoons} == {K}
    rows, shapes = observed_growth(platoons, block_s=10.0, n_boot=50, rng=np.random.default_rng(1))
    sd = frame(rows, SpeedSd)
    assert {"run", "position", "sd_mps", "source"} <= set(sd.columns)
    assert set(sd["run"]) == {*tables, "pooled"} and set(sd["position"]) == {1, 2, 3}
    # independently: the population sd over time of each vehicle's recorded speed (ft/s * FT)
    expected = _expected_platoons(syn)
    run = sorted(tables)[0]
    first = int(run.rsplit("_t", 1)[1])
    n = len(tables[run]) // K
    for j, vid in enumerate(expected[run], start=1):
        v = syn.rows.loc[syn.rows["Vehicle_ID"] == vid].set_index("Frame_ID")["v_Vel"] * FT
        want = float(np.std(v.loc[first : first + n - 1].to_numpy()))
        got = sd.loc[(sd["run"] == run) & (sd["position"] == j), "sd_mps"].item()
        assert got == pytest.approx(want, rel=1e-9)
    assert len(shapes) == len(tables) + 1


@pytest.mark.parametrize("value", [2, "x", 0, True])
def test_a_bad_platoon_vehicles_is_refused_naming_the_key(tmp_path, value):
    cfg = _config(tmp_path, tmp_path / "results", platoon_vehicles=value)
    with pytest.raises(WavetimeInputError, match=r"datasets\.ng\.reader\.platoon_vehicles"):
        validate_config(cfg, SCHEMA)


def test_platoon_vehicles_on_a_run_file_format_is_refused(tmp_path):
    cfg = _config(tmp_path, tmp_path / "results", platoon_vehicles=K)
    cfg["datasets"]["ng"]["format"] = "tidy"
    validate_config(cfg, SCHEMA)  # the schema allows it; the format check does not
    with pytest.raises(WavetimeInputError, match=r"datasets\.ng\.reader\.platoon_vehicles.*tidy"):
        check_reader_settings(cfg)


def test_a_highd_file_gives_its_platoon_pieces_through_the_same_listing(tmp_path):
    from test_highd import _newell_recording, _write

    df, dirs, widths, cutter = _newell_recording()
    cols = ["frame", "id", "x", "width", "xVelocity", "precedingId", "followingId", "laneId"]
    f = _write(tmp_path, df[cols], dirs, widths)
    limits = {"dt_s": 0.1, "min_duration_s": 20.0}
    runs, summary = file_runs(f, "highd", limits, {"platoon_vehicles": K})
    assert summary["kept"] == len(runs) >= 4
    for run in runs:
        vs = [int(v) for v in run.split("_p", 1)[1].split("_t")[0].split("-")]
        if cutter not in vs:  # a lane's Newell chain: ids numbered along it, leader first
            assert vs == [vs[0], vs[0] + 1, vs[0] + 2], run
    pairs, _ = file_runs(f, "highd", limits, {})
    assert all("_f" in r for r in pairs) and len(pairs) > len(runs)
