"""A user's real-world files through the DAG, first time (issue 18).

Every input is written here: NGSIM exports in the data.transportation.gov layout
(wavetime.synthetic_ngsim's ``dot`` layout) with each real-export fault, an export of two
locations and two recording periods, an OpenACC-layout GNSS platoon with one vehicle's
dropout, and the default target on an NGSIM export with a stationary pair (a queue at a
signal) and no window the platoon calibration can use. The expected runs are the
package's own pieces of each file (tests/test_ngsim_exports.py checks those against the
files); here the DAG must make exactly them, stop with the reader's one line, or finish
with notes.
"""

from __future__ import annotations

import subprocess
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from conftest import _openacc_text
from test_ngsim_exports import FAULTS, HOURS_3_MS, _fault, _pieces, _write
from test_workflow import _snakemake, make_workdir

from wavetime import io as wio
from wavetime.meta import read_metadata
from wavetime.synthetic_ngsim import synthetic_ngsim, write_ngsim

pytestmark = [pytest.mark.integration, pytest.mark.slow]

RESULTS = "results-smoke"
MIN_S = 10.0


def _rows(tmp: Path) -> pd.DataFrame:
    syn = synthetic_ngsim(n_per_lane=6, lanes=(1, 2), n_cutins=0, section_m=300.0, seed=5)
    return pd.read_csv(write_ngsim(syn, tmp / "syn.csv", layout="dot"))


def _config(work: Path, datasets: dict, name: str = "my.yaml", **extra) -> str:
    cfg = {"datasets": {"hefei": None, "vicolungo": None, **datasets}, **extra}
    (work / name).write_text(yaml.safe_dump(cfg))
    return name


def _run(work: Path, *args: str) -> subprocess.CompletedProcess[str]:
    cmd = [*_snakemake(), "-c2", *args, "--replace-workflow-config"]
    return subprocess.run(cmd, cwd=work, capture_output=True, text=True, timeout=2400)


def _canonical(work: Path, ds: str, runs) -> list[str]:
    return [f"{RESULTS}/{ds}/canonical/{r}.parquet" for r in sorted(runs)]


def test_every_export_fault_under_stop_and_exclude_and_an_export_of_four_groups(tmp_path):
    work = make_workdir(tmp_path / "wd")
    folder = work / "data" / "ngsim"
    folder.mkdir(parents=True)
    rows = _rows(tmp_path)
    clean = _pieces(_write(rows, tmp_path / "clean.csv"))
    faults = {}
    for name in FAULTS:
        line, reason, _ = _fault(name, rows, folder / f"{name}.csv", clean)
        faults[name] = (line, reason)
    blocks = []
    for loc in ("Peachtree", "us-101"):
        for shift in (0, HOURS_3_MS):
            blocks.append(rows.assign(Location=loc, Global_Time=rows.Global_Time + shift))
    _write(pd.concat(blocks, ignore_index=True), folder / "export.csv")
    limits = wio.ReaderLimits(min_duration_s=MIN_S)
    expected = {}
    for f in sorted(folder.glob("*.csv")):
        tracks = wio.read_ngsim_tracks(f, limits=limits, on_bad_input="exclude")
        res = wio.pairs_from_tracks(tracks, limits=limits, on_bad_input="exclude")
        expected[f.stem] = list(res.pieces.loc[res.pieces.kept, "run"])
    ds = {"format": "ngsim", "path": "data/ngsim", "pattern": "*.csv"}
    reader = {"min_duration_s": MIN_S}
    # under stop: each faulty file's ingest stops with the reader's line; nothing is left
    stop = _config(work, {"ngsim": ds | {"reader": reader}}, "stop.yaml")
    targets = [t for n in FAULTS for t in _canonical(work, "ngsim", expected[n])]
    proc = _run(work, "--keep-going", *targets, "--configfile", "config/smoke.yaml", stop)
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0
    for name, (line, _) in faults.items():
        assert f"wavetime: error: data/ngsim/{name}.csv: line {line}" in out, name
        for t in _canonical(work, "ngsim", expected[name]):
            assert not (work / t).exists(), t
    # under exclude: every file goes on, the faults cost only what they touch
    excl = _config(work, {"ngsim": ds | {"reader": reader | {"on_bad_input": "exclude"}}})
    every = [t for runs in expected.values() for t in _canonical(work, "ngsim", runs)]
    proc = _run(work, *every, "--configfile", "config/smoke.yaml", excl)
    assert proc.returncode == 0, (proc.stdout + proc.stderr)[-4000:]
    for name, (_, reason) in faults.items():
        runs = expected[name]
        assert len(runs) >= len(expected["export"]) // 4 - 2, name
        meta = read_metadata(work / _canonical(work, "ngsim", runs[:1])[0])
        assert meta["pairing"]["faults"].get(reason.value, 0) >= 1, (name, meta["pairing"])
    groups = {r.split("_f")[0] for r in expected["export"]}
    assert groups == {
        f"export_{g}" for g in ("peachtree_p1", "peachtree_p2", "us-101_p1", "us-101_p2")
    }


def test_a_gnss_platoon_with_one_vehicles_dropout_is_cut_not_refused(tmp_path):
    work = make_workdir(tmp_path / "wd")
    folder = work / "data" / "acc"
    folder.mkdir(parents=True)

    def dropout(cols):
        for q in ("E3", "N3", "Lat3", "Lon3"):
            cols[q][500:590] = np.nan  # 9 s without a fix in car 3 of 5

    (folder / "drive1.csv").write_text(
        _openacc_text(n_vehicles=5, duration_s=120.0, edit=dropout), encoding="utf-8"
    )
    df = wio.read_openacc(folder / "drive1.csv", split_at_gaps=True)
    runs = sorted(df["run"].unique())
    assert len(runs) == 2
    ds = {"format": "openacc", "path": "data/acc", "pattern": "*.csv"}
    ds |= {"reader": {"split_at_gaps": True}}
    cfg = _config(work, {"acc": ds}, tables={"table1": [], "table2": ["acc"]})
    proc = _run(work, *_canonical(work, "acc", runs), "--configfile", "config/smoke.yaml", cfg)
    assert proc.returncode == 0, (proc.stdout + proc.stderr)[-4000:]
    for run in runs:
        got = pd.read_parquet(work / RESULTS / "acc" / "canonical" / f"{run}.parquet")
        pd.testing.assert_frame_equal(got, df[df.run == run].reset_index(drop=True))


def test_default_target_on_an_ngsim_export_with_a_stationary_pair_finishes_with_notes(
    tmp_path,
):
    work = make_workdir(tmp_path / "wd")
    folder = work / "data" / "ngsim"
    folder.mkdir(parents=True)
    syn = synthetic_ngsim(n_per_lane=4, n_cutins=1, seed=2)
    rows = pd.read_csv(write_ngsim(syn, tmp_path / "s.csv", layout="dot"))
    # a queue at a signal in lane 7: vehicle 901 creeps 0.95 m in 34 s, 902 stands behind it
    f0 = int(rows.Frame_ID.min())
    k = np.arange(341)
    queue = []
    for vid, lead, y0, creep in ((901, 0, 200.0, 0.95 / 0.3048), (902, 901, 170.0, 0.0)):
        q = rows.iloc[: k.size].copy()
        q["Vehicle_ID"], q["Frame_ID"] = vid, f0 + k
        q["Global_Time"] = rows.Global_Time.min() + 100 * k
        q["Lane_ID"], q["Preceding"], q["Following"] = 7, lead, 0
        q["Local_Y"] = y0 + creep * k / k[-1]
        q["v_Vel"] = creep / 34.0
        queue.append(q)
    _write(pd.concat([rows, *queue], ignore_index=True), folder / "peachtree.csv")
    ds = {"format": "ngsim", "path": "data/ngsim", "pattern": "*.csv"}
    cfg = _config(work, {"ngsim": ds}, tables={"table1": ["ngsim"], "table2": []})
    proc = _run(work, "--configfile", "config/smoke.yaml", cfg)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out[-4000:]
    assert "1 stationary piece(s) left out (leader hardly moves)" in out
    assert "no run usable for eq. 27" in out  # the platoon calibration says why
    res = work / RESULTS
    for art in ("fig04", "fig07", "fig10", "fig14"):
        assert (res / "figures" / f"{art}.png").stat().st_size > 0
    assert (res / "tables" / "table3.png").stat().st_size > 0
