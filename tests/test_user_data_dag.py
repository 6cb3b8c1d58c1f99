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
from conftest import UNASSERTED_SMALL, _openacc_text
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
    """The default target completes and says why it left out the stationary piece and why
    no run serves eq. 27. The steps it reads nothing of (sensitivity, Figs. 9, 11-13) run at
    their smallest (tests/conftest.py: UNASSERTED_SMALL; the smoke run makes them at the
    smoke sizes)."""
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
    # no suitable platoon window: eq. 27's targets start at 90 s, after every piece ends
    cfg = _config(
        work,
        {"ngsim": ds},
        tables={"table1": ["ngsim"], "table2": []},
        platoon_calibration={"window_start_s": 90.0},
        **UNASSERTED_SMALL,
    )
    proc = _run(work, "--configfile", "config/smoke.yaml", cfg)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out[-4000:]
    assert "1 stationary piece(s) left out (leader hardly moves)" in out
    assert "no run usable for eq. 27" in out  # the platoon calibration says why
    res = work / RESULTS
    for art in ("fig04", "fig07", "fig10", "fig14"):
        assert (res / "figures" / f"{art}.png").stat().st_size > 0
    assert (res / "tables" / "table3.png").stat().st_size > 0


def _readme_exports_block() -> tuple[str, str]:
    """The README's YAML block of files as they come, and its command."""
    import re

    text = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    section = text.split("## Your own data", 1)[1].split("\n## ", 1)[0]
    blocks = [b for b in re.findall(r"```yaml\n(.*?)```", section, re.S) if "peachtree:" in b]
    command = re.search(r"`(snakemake -c2 --configfile exports\.yaml)`", section)
    assert blocks and command, "the README's example of exports moved"
    return blocks[0], command.group(1)


def _gnss_drive(path: Path, seed: int, n_cars: int = 3, duration_s: float = 150.0) -> None:
    """A GNSS platoon drive as a receiver logs it: Time, Speed<i>, Lat<i>, Lon<i> (degrees),
    10 Hz, a curving road, 2 cm GNSS noise, car 2 without a fix for 8 s."""
    rng = np.random.default_rng(seed)
    t = np.round(np.arange(int(duration_s * 10) + 1) * 0.1, 1)
    lat0, lon0, r = np.radians(45.0), np.radians(8.0), 6_371_008.8
    cols = {"Time": 1000.0 + t}
    for i in range(1, n_cars + 1):
        ti = t - 1.5 * (i - 1)  # each car 1.5 s behind the one ahead (Newell)
        v = 12.0 + 3.0 * np.sin(2 * np.pi * ti / 40.0)
        s = 12.0 * ti - 3.0 * 40.0 / (2 * np.pi) * (np.cos(2 * np.pi * ti / 40.0) - 1) - 5.0 * i
        heading = 0.3 + s / 2000.0
        e, n = (
            np.cumsum(np.r_[0, np.diff(s) * np.cos(heading[1:])]),
            np.cumsum(np.r_[0, np.diff(s) * np.sin(heading[1:])]),
        )
        e, n = e + s[0] * np.cos(heading[0]), n + s[0] * np.sin(heading[0])
        lat = np.degrees(lat0 + (n + rng.normal(0, 0.02, t.size)) / r)
        lon = np.degrees(lon0 + (e + rng.normal(0, 0.02, t.size)) / (r * np.cos(lat0)))
        if i == 2:
            lat[600:680] = np.nan  # 8 s without a fix
            lon[600:680] = np.nan
        cols[f"Speed{i}"], cols[f"Lat{i}"], cols[f"Lon{i}"] = v, lat, lon
    pd.DataFrame(cols).to_csv(path, index=False, float_format="%.9f", na_rep="")


def test_the_readme_exports_example_runs_the_default_target_first_time(tmp_path):
    """The README's exports example, its YAML block exactly as printed, on the smoke settings,
    and the steps the test reads nothing of (sensitivity, Figs. 9, 11-13) at their smallest
    (a third config file, ``small.yaml``: tests/conftest.py UNASSERTED_SMALL; the smoke run
    makes them at the smoke sizes)."""
    block, command = _readme_exports_block()
    work = make_workdir(tmp_path / "wd")
    (work / "exports.yaml").write_text(block)  # exactly as printed
    cfg = yaml.safe_load(block)
    downloads = work / cfg["datasets"]["peachtree"]["path"]
    drives = work / cfg["datasets"]["drives"]["path"]
    downloads.mkdir()
    drives.mkdir()
    rows = pd.read_csv(
        write_ngsim(
            synthetic_ngsim(n_per_lane=4, n_cutins=1, seed=2), tmp_path / "s.csv", layout="dot"
        )
    )
    both = [
        rows.assign(Location="peachtree"),
        rows.assign(Location="peachtree", Global_Time=rows.Global_Time + HOURS_3_MS),
    ]
    _write(pd.concat(both, ignore_index=True), downloads / "NGSIM_Vehicle_Trajectories.csv")
    for k in (1, 2):
        _gnss_drive(drives / f"drive{k}.csv", seed=k)
    # the README's command on the smoke settings (a small GA) and small.yaml: the test's changes
    (work / "small.yaml").write_text(yaml.safe_dump(UNASSERTED_SMALL))
    args = command.split()[2:]  # _run gives -c2
    args = ["--configfile", "config/smoke.yaml", *args[1:], "small.yaml"]
    proc = _run(work, *args)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out[-4000:]
    assert "NGSIM_Vehicle_Trajectories.csv split into 2 periods/locations" in out
    assert "drives: 4 run(s) read, 4 kept, 0 excluded" in out  # each drive cut at its dropout
    res = work / RESULTS
    for art in ("tables/table1", "tables/table2", "tables/table3", "figures/fig10"):
        assert (res / f"{art}.png").stat().st_size > 0, art
