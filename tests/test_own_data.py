"""Own data, first time (issue 9): short configs, real pair and GPS layouts, nothing silent.

The fast tests build their inputs in tmp_path. The ``integration`` tests run Snakemake: the
README's "Your own data" example exactly as printed, and six real data sets the repository
does not ship, read from ``../shared/data`` (``WAVETIME_SHARED``), each with a config of at
most 12 lines through the ``tables`` target (skipped, with the reason, when absent).
"""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml

from wavetime import io as wio
from wavetime.errors import WavetimeInputError
from wavetime.meta import read_metadata
from wavetime.workflow import Settings
from wavetime.workflow.config import (
    check_reader_settings,
    drop_null_entries,
    resolve_dataset_defaults,
)

REPO = Path(__file__).resolve().parents[1]
SHARED = Path(os.environ.get("WAVETIME_SHARED", REPO.parent / "shared")) / "data"
HEADER = "run,vehicle,time_s,position_m,speed_mps"


def _platoon(duration_s: float = 40.0, spacing_m: float = 20.0) -> tuple[np.ndarray, ...]:
    t = np.round(np.arange(int(round(duration_s * 10)) + 1) * 0.1, 10)
    v = 15.0 + 2.0 * np.sin(0.2 * t)
    x = 15.0 * t + 10.0 * (1.0 - np.cos(0.2 * t))  # the integral of v: no jump anywhere
    return t, x, x - spacing_m, v


def _tidy(path: Path, x1, x2, t, v, v2=None, run: str = "r") -> Path:
    v2 = v if v2 is None else v2
    rows = [f"{run},1,{a:.10g},{b:.10g},{c:.10g}" for a, b, c in zip(t, x1, v, strict=True)]
    rows += [f"{run},2,{a:.10g},{b:.10g},{c:.10g}" for a, b, c in zip(t, x2, v2, strict=True)]
    path.write_text(HEADER + "\n" + "\n".join(rows) + "\n", encoding="utf-8")
    return path


def _bad_tidy_files(folder: Path) -> dict[str, tuple[Path, int]]:
    """The two bad tidy files of the issue, with the line of the bad sample.

    Vehicle 1 is on lines 2-402, vehicle 2 on 403-803; sample k of vehicle n is on line
    ``2 + k + 401 (n - 1)``.
    """
    folder.mkdir(parents=True, exist_ok=True)
    t, x1, x2, v = _platoon()
    lead = x1.copy()
    lead[200:] += 40.0  # the leader jumps 40 m forward in one step (sample 200)
    foll = x2.copy()
    foll[250:] -= 12.0  # the follower jumps 12 m back in one step (sample 250)
    return {
        "leader_jump": (_tidy(folder / "leader_jump.csv", lead, x2, t, v), 2 + 200),
        "follower_back": (_tidy(folder / "follower_back.csv", x1, foll, t, v), 2 + 250 + 401),
    }


# ----------------------------------------------------------------- position against speed
def test_two_bad_tidy_files_are_refused_naming_file_and_line(tmp_path):
    files = _bad_tidy_files(tmp_path)
    path, line = files["leader_jump"]
    with pytest.raises(WavetimeInputError) as exc:
        wio.read_tidy(path)
    msg = str(exc.value)
    # one line: file, line, vehicle, the size of the jump, and what was expected
    assert msg.startswith(f"{path}: line {line} (vehicle 1, time_s 20)"), msg
    # 40 m plus the 1.35 m the speeds give for that step
    assert "a position jump of +41.3 m" in msg and "the recorded speeds give +1.35 m" in msg
    assert "max_step_error_m = 5 m" in msg
    assert "\n" not in msg
    path, line = files["follower_back"]
    with pytest.raises(WavetimeInputError) as exc:
        wio.read_tidy(path)
    msg = str(exc.value)
    assert msg.startswith(f"{path}: line {line} (vehicle 2, time_s 25)"), msg
    # v(25 s) = 15 + 2 sin(5) = 13.08 m/s, so the step is 1.31 - 12 = -10.69 m
    assert "a backward move of 10.7 m" in msg and "max_backward_m = 0.1 m" in msg


def test_exclude_leaves_the_run_out_with_its_message(tmp_path):
    path, line = _bad_tidy_files(tmp_path)["leader_jump"]
    df, msg = wio.read_or_reject(path, "tidy", on_bad_input="exclude")
    assert df.empty and msg is not None and msg.startswith(f"{path}: line {line}")
    assert wio.rejection_reason(msg) == "position jump"


def test_split_at_jumps_keeps_the_longest_piece(tmp_path):
    path, _ = _bad_tidy_files(tmp_path)["leader_jump"]
    df = wio.read_tidy(path, wio.ReaderLimits(min_duration_s=15.0), split_at_jumps=True)
    # cut between samples 199 and 200: pieces of 19.9 s and 20 s, the second one kept
    assert df.attrs["split"]["pieces_s"] == [19.9, 20.0]
    assert df.attrs["split"]["kept_s"] == [20.0, 40.0]
    lead = df[df["vehicle"] == 1]
    assert len(lead) == 201 and lead["time_s"].iloc[0] == 0.0
    assert np.diff(lead["position_m"].to_numpy()).max() < 2.0  # the jump is gone


def test_keep_pieces_all_makes_each_piece_a_run_that_calibrates_to_the_truth(tmp_path):
    """A Newell pair (synthetic_platoon: w = 5 m/s, tau~ near 1.2 s; GPS-like noise and
    smoothing) with a 0.5 s GNSS glitch on the leader (+30 m): split there, both long
    pieces are kept as their own runs, each on its own 0-based grid, each calibrating to the
    generating tau and w; the 0.5 s glitch piece is dropped and counted."""
    from wavetime.newell import calibrate_newell
    from wavetime.synthetic import synthetic_platoon, write_tidy_csv

    syn = synthetic_platoon(
        duration_s=120.0,
        tau0_s=1.2,
        sigma=0.002,
        amplitudes_mps=(4.0, 2.0),  # enough speed change in 60 s to identify w
        periods_s=(40.0, 13.0),
        position_noise_m=0.03,
        smooth_s=0.5,
        seed=4,
    )
    traj = syn.trajectories.copy()
    lead = traj.index[traj["vehicle"] == 1]
    traj.loc[lead[600:605], "position_m"] += 30.0  # samples 600-604
    path = write_tidy_csv(traj, tmp_path / "glitch.csv")
    limits = wio.ReaderLimits(min_duration_s=30.0)
    with pytest.raises(WavetimeInputError, match="a position jump"):
        wio.read_tidy(path, limits)
    df = wio.read_tidy(path, limits, split_at_jumps=True, keep_pieces="all")
    run = traj["run"].iloc[0]
    assert list(df["run"].unique()) == [f"{run}_t0", f"{run}_t605"]
    split = df.attrs["split"]
    assert split["pieces_s"] == [59.9, 0.4, 59.5] and split["n_jumps"] == 2
    assert split["kept_s"] == [[0.0, 59.9], [60.5, 120.0]]
    clean = syn.trajectories
    for (name, g), first in zip(df.groupby("run", sort=False), (0, 605), strict=True):
        piece = wio.validate_canonical(g, "piece", limits)  # each piece is a canonical run
        pd.testing.assert_frame_equal(piece, g.reset_index(drop=True))
        t = piece.loc[piece.vehicle == 1, "time_s"].to_numpy()
        assert t[0] == 0.0
        xl = piece.loc[piece.vehicle == 1, "position_m"].to_numpy()
        xf = piece.loc[piece.vehicle == 2, "position_m"].to_numpy()
        # the samples are the file's, unglitched, from sample `first` on
        window = slice(first, first + t.size)
        for veh, x in ((1, xl), (2, xf)):
            want = clean.loc[clean.vehicle == veh, "position_m"].to_numpy()[window]
            np.testing.assert_allclose(x, want, rtol=0, atol=1e-6)
        fit = calibrate_newell(t, xl, xf, w_bounds_mps=(1.0, 10.0), seed=3, n_starts=1)
        assert fit.tau_s == pytest.approx(1.2, abs=0.06), name
        assert fit.w_mps == pytest.approx(5.0, abs=0.25), name
    # the default keeps the longest piece only, under the file's run name
    longest = wio.read_tidy(path, limits, split_at_jumps=True)
    assert list(longest["run"].unique()) == [run]
    assert longest.attrs["split"]["kept_s"] == [0.0, 59.9]
    pd.testing.assert_frame_equal(
        longest.drop(columns="run"),
        df[df.run == f"{run}_t0"].drop(columns="run").reset_index(drop=True),
    )


def test_keep_pieces_all_on_the_ngsim_pair_layout(tmp_path):
    t, x1, x2, v = _platoon(duration_s=60.0)
    lead = x1.copy()
    lead[150:] += 25.0  # a new, farther leader from sample 150 on (15 s)
    ids = np.where(np.arange(len(t)) < 150, 11, 12)
    path = _ngsim_pair(tmp_path / "Vehicle_77.txt", ids, lead, x2, v)
    df = wio.read_pairs(path, wio.ReaderLimits(min_duration_s=10.0), keep_pieces="all")
    assert list(df["run"].unique()) == ["Vehicle_77_t0", "Vehicle_77_t150"]
    for name, spacing_m, n in (("Vehicle_77_t0", 20.0, 150), ("Vehicle_77_t150", 45.0, 451)):
        g = df[df.run == name]
        gap = g[g.vehicle == 1].position_m.to_numpy() - g[g.vehicle == 2].position_m.to_numpy()
        assert gap.size == n and np.allclose(gap, spacing_m)
    # at the default min_duration_s (30 s) only the 45 s piece is long enough
    only = wio.read_pairs(path, keep_pieces="all")
    assert list(only["run"].unique()) == ["Vehicle_77_t150"]
    with pytest.raises(WavetimeInputError, match="'longest' or 'all'"):
        wio.read_pairs(path, keep_pieces="some")


def test_a_jump_explained_by_the_speeds_passes(tmp_path):
    # 30 m/s for 40 s: 3 m per step, exactly what the speeds give
    t = np.round(np.arange(401) * 0.1, 10)
    v = np.full_like(t, 30.0)
    x = 30.0 * t
    df = wio.read_tidy(_tidy(tmp_path / "fast.csv", x + 20.0, x, t, v))
    assert len(df) == 802


# ----------------------------------------------------------------- the pairs layouts
def _pair_lines(col1: list[str], t, x1, x2, v) -> str:
    return "\n".join(
        f"{c}\t{a:.5f}\t{b:.5f}\t{s:.5f}\t{s:.5f}\t4.5"
        for c, a, b, s in zip(col1, x1, x2, v, strict=True)
    )


def test_pairs_column1_frame_or_seconds_read_alike(tmp_path):
    t, x1, x2, v = _platoon()
    frames = tmp_path / "frames.txt"
    frames.write_text(_pair_lines([str(k + 1) for k in range(len(t))], t, x1, x2, v))
    seconds = tmp_path / "seconds.txt"
    seconds.write_text(_pair_lines([f"{1 + k * 0.1:.1f}" for k in range(len(t))], t, x1, x2, v))
    a, b = wio.read_pairs(frames), wio.read_pairs(seconds)
    pd.testing.assert_frame_equal(a.drop(columns="run"), b.drop(columns="run"))
    assert b["time_s"].iloc[-1] == pytest.approx(40.0)
    # the explicit key forces a reading; forcing frames on seconds says how to fix it
    wio.read_pairs(seconds, time_column="seconds")
    with pytest.raises(WavetimeInputError, match="looks like a time in seconds"):
        wio.read_pairs(seconds, time_column="frame")


def _ngsim_pair(path: Path, leader_ids: np.ndarray, x1, x2, v) -> Path:
    lines = [
        f"{int(lid)} 4 {a:.5f} {s:.5f} 0.1 4.5 2 77 4 {b:.5f} {s:.5f} 0.0 2"
        for lid, a, b, s in zip(leader_ids, x1, x2, v, strict=True)
    ]
    path.write_text("\n".join(lines) + "\n")
    return path


def test_ngsim_pair_layout_is_cut_at_the_leader_change(tmp_path):
    t, x1, x2, v = _platoon(duration_s=60.0)
    lead = x1.copy()
    lead[150:] += 25.0  # a new, farther leader from sample 150 on (15 s)
    ids = np.where(np.arange(len(t)) < 150, 11, 12)
    df = wio.read_pairs(_ngsim_pair(tmp_path / "Vehicle_77.txt", ids, lead, x2, v))
    # cut before sample 150: pieces of 14.9 s and 45 s; the 45 s one is kept
    assert df.attrs["split"]["pieces_s"] == [14.9, 45.0]
    assert len(df) == 2 * 451
    spacing = df[df.vehicle == 1].position_m.to_numpy() - df[df.vehicle == 2].position_m.to_numpy()
    assert np.allclose(spacing, 45.0)
    # the same file read as one pair would be a 25 m jump: the leader-id change explains it
    assert df.attrs["split"]["n_jumps"] == 0


def test_ngsim_pair_layout_too_short_after_the_cut_is_refused(tmp_path):
    t, x1, x2, v = _platoon(duration_s=50.0)
    ids = np.where(np.arange(len(t)) < 250, 11, 12)  # pieces of 24.9 and 25 s
    path = _ngsim_pair(tmp_path / "Vehicle_78.txt", ids, x1 + 25 * (ids == 12), x2, v)
    with pytest.raises(WavetimeInputError) as exc:
        wio.read_pairs(path)
    msg = str(exc.value)
    assert msg.startswith(str(path)) and "pieces of [24.9, 25.0] s" in msg
    assert "reader.min_duration_s" in msg  # the hint names the setting
    assert len(wio.read_pairs(path, wio.ReaderLimits(min_duration_s=20.0))) == 2 * 251


def test_keep_pieces_all_on_the_real_ngsim_pairs_are_the_files_leader_stretches():
    """The 12 NGSIM pair files of the Punzo package (``../shared/data``): with
    ``keep_pieces="all"`` the runs are exactly the stretches of one leader id of at least
    ``min_duration_s``, counted here from the raw column 1 (a file with none is refused)."""
    folder = SHARED / "punzo_cfc" / "ngsim"
    if not folder.is_dir():
        pytest.skip(f"{folder} not found (set WAVETIME_SHARED to the shared folder)")
    limits = wio.ReaderLimits(min_duration_s=15.0)
    n_runs = 0
    for f in sorted(folder.glob("Vehicle_*.txt")):
        leader = np.loadtxt(f, usecols=0).astype(int)
        bounds = np.r_[0, np.flatnonzero(np.diff(leader) != 0) + 1, leader.size]
        pairs = zip(bounds[:-1], bounds[1:], strict=True)
        starts = [a for a, b in pairs if (b - a - 1) * 0.1 >= 15 - 1e-9]
        stem = f.name.removesuffix(".txt")
        if not starts:
            with pytest.raises(WavetimeInputError, match="a run cut into pieces"):
                wio.read_pairs(f, limits, keep_pieces="all")
            continue
        want = [stem] if bounds.size == 2 else [f"{stem}_t{a}" for a in starts]
        got = wio.read_pairs(f, limits, keep_pieces="all")
        assert list(got["run"].unique()) == want, f.name
        n_runs += len(want)
    assert n_runs > 12  # more runs than files: some files give several pieces


# ----------------------------------------------------------------- config
def _base_config() -> dict:
    with open(REPO / "config" / "config.yaml") as fh:
        return yaml.safe_load(fh)


def test_per_dataset_reader_overrides_only_that_dataset():
    cfg = _base_config()
    cfg["datasets"]["hefei"]["reader"] = {
        "max_gap_s": 6.0,
        "on_bad_input": "exclude",
        "split_at_jumps": True,
    }
    rs = Settings.from_config(cfg).read_settings("hefei")
    assert rs.limits["max_gap_s"] == 6.0 and rs.on_bad_input == "exclude"
    assert rs.options == {"split_at_jumps": True}
    rs = Settings.from_config(cfg).read_settings("vicolungo")
    assert rs.limits["max_gap_s"] == 1.0 and rs.on_bad_input == "stop"
    assert rs.options == {"position_method": "path"}


def test_backward_limit_must_stay_below_the_wave_step():
    cfg = _base_config()
    cfg["datasets"]["hefei"]["reader"] = {"max_backward_m": 0.3}  # = 3 m/s * 0.1 s
    with pytest.raises(WavetimeInputError, match="datasets.hefei.reader.max_backward_m"):
        check_reader_settings(cfg)


def test_null_removes_any_shipped_entry_and_sections_follow_the_datasets_present():
    cfg = _base_config()
    for name in ("hefei", "vicolungo", "zalazone"):
        cfg["datasets"][name] = None
    cfg["platoon_calibration"]["sets"]["zalazone"] = None
    cfg["datasets"]["mine"] = {"format": "tidy", "path": "x", "pattern": "*.csv"}
    cfg["tables"] = {"table1": ["mine"], "table2": []}
    removed = drop_null_entries(cfg)
    assert removed == {
        "datasets": ["hefei", "vicolungo", "zalazone"],
        "platoon_calibration.sets": ["zalazone"],
    }
    runs = {"mine": {"b": "x/b.csv", "a": "x/a.csv"}}
    notes = resolve_dataset_defaults(cfg, runs, removed["datasets"])
    assert cfg["ssa"]["fit_datasets"] == ["mine"]
    assert cfg["ssa"]["leader"] == {"dataset": "mine", "run": "a"}
    assert cfg["figures"]["fig03"] == {"dataset": "mine", "run": "a"}
    assert cfg["figures"]["pair_datasets"] == ["mine"]
    assert cfg["platoon_calibration"]["sets"] == {"mine": {"dataset": "mine"}}
    assert cfg["trajectory_calibration"]["datasets"] == ["mine"]
    assert len(notes) == 7 and all("removed" in n for n in notes)


def test_a_platoon_set_removed_with_null_stays_removed():
    cfg = _base_config()
    for name in ("hefei", "vicolungo", "zalazone"):
        cfg["datasets"][name] = None
    cfg["datasets"]["peachtree"] = {"format": "ngsim", "path": "x", "pattern": "*.csv"}
    cfg["platoon_calibration"]["sets"]["peachtree"] = None  # the set made in place: not wanted
    removed = drop_null_entries(cfg)
    runs = {"peachtree": {"a": "x/a.csv"}}
    notes = resolve_dataset_defaults(
        cfg, runs, removed["datasets"], removed_sets=removed["platoon_calibration.sets"]
    )
    assert cfg["platoon_calibration"]["sets"] == {}  # not put back
    assert any("sets now []" in n for n in notes)


def test_default_picks_avoid_a_run_that_stands_for_a_refused_file(tmp_path):
    """Figs. 3/8 and the SSA leader pick the first run of a data set, but not one that stands
    for a file refused when its pieces were listed (refused_runs: the listing sidecars)."""
    from wavetime.pipeline.batch import file_runs
    from wavetime.workflow.discovery import file_runs_cached, refused_runs

    cfg = _base_config()
    for name in ("hefei", "vicolungo", "zalazone"):
        cfg["datasets"][name] = None
    cfg["datasets"]["mine"] = {
        "format": "pairs",
        "path": str(tmp_path),
        "pattern": "*.txt",
        "reader": {"keep_pieces": "all"},
    }
    cfg["results_dir"] = str(tmp_path / "results")
    cfg["tables"] = {"table1": ["mine"], "table2": []}
    removed = drop_null_entries(cfg)
    t, x1, x2, v = _platoon()
    _ngsim_pair(tmp_path / "Vehicle_2.txt", np.full(len(t), 1), x1, x2, v)
    bad = tmp_path / "Vehicle_1.txt"
    bad.write_text("not a pair file\n")
    cache = tmp_path / "results" / ".pieces" / "mine"
    limits, options = {"dt_s": 0.1}, {"keep_pieces": "all"}
    for f in (bad, tmp_path / "Vehicle_2.txt"):
        file_runs_cached(f, "pairs", limits, cache, file_runs, options)
    avoid = refused_runs(cfg, tmp_path)
    assert avoid == {"mine": {"Vehicle_1"}}
    runs = {"mine": {"Vehicle_1": "x", "Vehicle_2": "y"}}
    resolve_dataset_defaults(cfg, runs, removed["datasets"], avoid)
    assert cfg["figures"]["fig03"] == {"dataset": "mine", "run": "Vehicle_2"}
    assert cfg["ssa"]["leader"]["run"] == "Vehicle_2"


def test_fig10_shows_at_most_four_runs_of_a_set():
    from wavetime.pipeline import platoon_panels

    runs = [f"r{i}" for i in range(6)]
    std = pd.DataFrame(
        {
            "run": np.repeat(runs, 2),
            "vehicle": np.tile([1, 2], 6),
            "speed_std_emp_mps": 1.0,
            "speed_std_sim_mps": 1.0,
        }
    )
    length = pd.DataFrame(
        {
            "run": runs,
            "time_s": 0.0,
            "platoon_length_emp_m": 20.0,
            "platoon_length_sim_mean_m": 20.0,
        }
    )
    panels = platoon_panels(std, length, pd.DataFrame({"run": runs}), "set")
    assert [p["label"] for p in panels] == [f"set r{i}" for i in range(4)]


def test_platoon_calibration_of_a_set_with_no_usable_run_says_why():
    from wavetime.pipeline import platoon_calibration_experiment

    empty = wio.empty_canonical()
    t = np.round(np.arange(401) * 0.1, 9)  # a queue: the follower stands still throughout
    queue = pd.DataFrame(
        {
            "run": "queue",
            "vehicle": np.repeat([1, 2, 3], t.size),
            "time_s": np.tile(t, 3),
            "position_m": np.r_[100.0 + 0.01 * t, np.full(t.size, 92.0), np.full(t.size, 84.0)],
            "speed_mps": np.r_[np.full(t.size, 0.01), np.zeros(t.size), np.zeros(t.size)],
        }
    )
    out = platoon_calibration_experiment(
        [empty, queue],
        name="mine",
        window_start_s=20.0,
        bounds={},
        n_runs=2,
        ga={},
        seed=1,
        dt_s=0.1,
        l_veh_m=5.0,
    )
    assert out["note"].startswith("platoon_calibration set mine: no run usable for eq. 27")
    assert "a run excluded at ingest" in out["note"]
    assert "run queue:" in out["note"] and "a constant speed in the window" in out["note"]
    assert len(out["left_out"]) == 2
    for key in ("table3", "std_profile", "length_series", "example"):
        assert out[key].empty and len(out[key].columns) > 2


# ----------------------------------------------------------------- Snakemake runs
def _workdir(tmp_path: Path) -> Path:
    """A working directory for a run: the repository's config/ linked, outputs inside."""
    work = tmp_path / "work"
    work.mkdir()
    (work / "config").symlink_to(REPO / "config")
    return work


def _snakemake(work: Path, *args: str) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": str(REPO / "src")}
    cmd = [sys.executable, "-m", "snakemake", "-s", str(REPO / "Snakefile"), "-d", str(work)]
    return subprocess.run(
        [*cmd, *args], cwd=work, env=env, capture_output=True, text=True, timeout=1800
    )


@pytest.mark.integration
@pytest.mark.slow
def test_keep_pieces_all_through_the_dag(tmp_path):
    """``keep_pieces: all`` on a pairs data set: the pieces are listed when the DAG is built,
    each kept piece is a run of the analysis steps and Table 1, a file with no cut keeps its name, a
    bad file is excluded and counted, and a second run has nothing to do."""
    work = _workdir(tmp_path)
    folder = work / "mine"
    folder.mkdir()
    t, x1, x2, v = _platoon(duration_s=60.0)
    ids = np.where(np.arange(len(t)) < 150, 11, 12)  # a farther leader from 15 s on
    _ngsim_pair(folder / "Vehicle_77.txt", ids, x1 + 25.0 * (ids == 12), x2, v)
    _ngsim_pair(folder / "Vehicle_78.txt", np.full(len(t), 11), x1, x2, v)
    bad = _ngsim_pair(folder / "Vehicle_79.txt", np.full(len(t), 11), x1, x2, v)
    lines = bad.read_text().splitlines()
    cells = lines[99].split()
    cells[2] = "abc"  # line 100: the leader's position is not a number
    lines[99] = " ".join(cells)
    bad.write_text("\n".join(lines) + "\n")
    (work / "my.yaml").write_text(
        "datasets:\n  hefei: null\n  vicolungo: null\n  zalazone: null\n"
        "  mine:\n    format: pairs\n    path: mine\n    pattern: 'Vehicle_*.txt'\n"
        "    reader: {keep_pieces: all, min_duration_s: 10.0, on_bad_input: exclude}\n"
        "tables: {table1: [mine], table2: []}\n"
    )
    (work / "fast.yaml").write_text(FAST)
    res = _snakemake(work, "-c2", "tables", "--configfile", "my.yaml", "fast.yaml")
    assert res.returncode == 0, res.stderr[-3000:]
    newell = pd.read_parquet(work / "results" / "mine" / "newell.parquet")
    assert sorted(newell["run"]) == ["Vehicle_77_t0", "Vehicle_77_t150", "Vehicle_78"]
    canon = sorted(p.name for p in (work / "results" / "mine" / "canonical").glob("*.parquet"))
    assert canon == [f"{r}.parquet" for r in ("Vehicle_77_t0", "Vehicle_77_t150", "Vehicle_78")] + [
        "Vehicle_79.parquet"
    ]
    meta = read_metadata(work / "results" / "mine" / "canonical" / "Vehicle_79.parquet")
    assert "line 100" in meta["rejected"]
    assert (
        "mine: 4 run(s) read, 3 kept, 1 excluded (1 non-numeric cell); "
        "2 kept run(s) are pieces of runs cut at jumps or leader changes" in res.stderr
    ), res.stderr[-3000:]
    t1 = pd.read_parquet(work / "results" / "tables" / "table1.parquet")
    assert len(t1) > 0
    again = _snakemake(work, "-n", "tables", "--configfile", "my.yaml", "fast.yaml")
    assert "Nothing to be done" in again.stdout + again.stderr, again.stderr[-2000:]


@pytest.mark.slow
def test_bad_tidy_files_leave_no_parquet(tmp_path):
    work = _workdir(tmp_path)
    files = _bad_tidy_files(work / "bad")
    (work / "bad.yaml").write_text(
        "datasets:\n  hefei: null\n  vicolungo: null\n  zalazone: null\n"
        "  bad: {format: tidy, path: bad, pattern: '*.csv'}\n"
        "tables: {table1: [bad], table2: []}\n"
    )
    res = _snakemake(work, "-c1", "analysis", "--keep-going", "--configfile", "bad.yaml")
    assert res.returncode != 0
    for path, line in files.values():
        assert f"bad/{path.name}: line {line} (vehicle" in res.stderr, res.stderr[-3000:]
    assert not list((work / "results").rglob("*.parquet"))


def _readme_example() -> tuple[str, str]:
    """The YAML block and the first command of the README's "Your own data" section."""
    text = (REPO / "README.md").read_text()
    section = text.split("## Your own data", 1)[1].split("\n## ", 1)[0]
    block = re.search(r"```yaml\n(.*?)```", section, re.S)
    command = re.search(r"`(snakemake -c2 tables --configfile my\.yaml)`", section)
    assert block and command, "the README's example moved"
    return block.group(1), command.group(1)


@pytest.mark.integration
@pytest.mark.slow
def test_readme_example_runs_as_printed(tmp_path):
    config_text, command = _readme_example()
    work = _workdir(tmp_path)
    (work / "my.yaml").write_text(config_text)  # exactly as printed
    cfg = yaml.safe_load(config_text)
    folder = work / cfg["datasets"]["mine"]["path"]
    folder.mkdir()
    t, x1, x2, v = _platoon(duration_s=60.0)
    for k in range(2):  # two runs of a leader and a follower that speeds up and slows down
        v2 = v + 0.5 * np.sin(0.3 * t + k)
        step = 0.05 * (v2[1:] + v2[:-1] - v[1:] - v[:-1])  # trapezoid of (v2 - v) dt
        x_f = x2 + np.concatenate([[0.0], np.cumsum(step)])
        _tidy(folder / f"run_{k + 1:03d}.csv", x1, x_f, t, v, v2, run=f"run_{k + 1:03d}")
    args = command.split()[1:]
    res = _snakemake(work, *args)
    assert res.returncode == 0, res.stderr[-3000:]
    assert (work / "results" / "tables" / "table1.png").is_file()
    assert "mine: 2 run(s) read, 2 kept, 0 excluded" in res.stderr


# the six data sets of issue 9: (folder, config lines below `datasets:` beyond the three
# null lines, table, how many runs must be kept)
SIX = {
    "napoli": ("punzo_cfc/napoli", "pairs", "dataVehicle*.txt", None, "table1", 9),
    "astazero": ("punzo_cfc/astazero", "pairs", "dataVehicle*.txt", None, "table1", 8),
    "ngsim": ("punzo_cfc/ngsim", "pairs", "Vehicle_*.txt", "{on_bad_input: exclude}", "table1", 6),
    "casale": ("openacc_jrc/Casale", "openacc", "part*.csv.gz", None, "table2", 9),
    "cherasco": (
        "openacc_jrc/Cherasco",
        "openacc",
        "*.csv.gz",
        "{on_bad_input: exclude}",
        "table2",
        3,
    ),
    "jrc_low": (
        "openacc_jrc/JRC_low_speed",
        "openacc",
        "part*.csv.gz",
        "{max_gap_s: 6.0, on_bad_input: exclude}",
        "table2",
        18,
    ),
}

#: test-only settings (a second --configfile, not part of the user's 12 lines): a small GA
FAST = "newell:\n  n_starts: 1\n  ga: {pop_size: 8, generations: 4, polish_evals: 20}\n"


def six_config(name: str) -> str:
    folder, fmt, pattern, reader, table, _ = SIX[name]
    other = "table2" if table == "table1" else "table1"
    lines = [
        "datasets:",
        "  hefei: null",
        "  vicolungo: null",
        "  zalazone: null",
        f"  {name}:",
        f"    format: {fmt}",
        f"    path: {SHARED / folder}",
        f'    pattern: "{pattern}"',
    ]
    if reader:
        lines.append(f"    reader: {reader}")
    lines += ["tables:", f"  {table}: [{name}]", f"  {other}: []"]
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("name", list(SIX))
def test_six_configs_are_at_most_12_lines(name):
    assert len(six_config(name).splitlines()) <= 12


@pytest.mark.integration
@pytest.mark.slow
@pytest.mark.parametrize("name", list(SIX))
def test_six_real_datasets_run_through_tables(tmp_path, name):
    folder = SHARED / SIX[name][0]
    if not folder.is_dir():
        pytest.skip(f"{folder} not found (set WAVETIME_SHARED to the shared folder)")
    work = _workdir(tmp_path)
    (work / "my.yaml").write_text(six_config(name))
    (work / "fast.yaml").write_text(FAST)
    res = _snakemake(work, "-c2", "tables", "--configfile", "my.yaml", "fast.yaml")
    assert res.returncode == 0, res.stderr[-3000:]
    m = re.search(rf"{name}: (\d+) run\(s\) read, (\d+) kept, (\d+) excluded", res.stderr)
    assert m, res.stderr[-3000:]
    kept = int(m.group(2))
    assert kept >= SIX[name][5]
    table = SIX[name][4]
    meta = read_metadata(work / "results" / "tables" / f"{table}.parquet")
    assert len(meta.get("rejected_runs", [])) == int(m.group(3))
    for f in (work / "results" / name / "canonical").glob("*.parquet"):
        # every kept run passed position against speed: no step off by more than 5 m
        df = pd.read_parquet(f)
        for _, g in df.groupby("vehicle"):
            x, s = g["position_m"].to_numpy(), g["speed_mps"].to_numpy()
            assert np.abs(np.diff(x) - 0.05 * (s[1:] + s[:-1])).max() <= 5.0 + 1e-9


@pytest.mark.slow
@pytest.mark.parametrize("target", ["tables", "analysis"])
def test_named_targets_before_configfile_need_no_paths(tmp_path, target):
    config_text, _ = _readme_example()
    work = _workdir(tmp_path)
    (work / "my.yaml").write_text(config_text)
    folder = work / yaml.safe_load(config_text)["datasets"]["mine"]["path"]
    folder.mkdir()
    t, x1, x2, v = _platoon()
    _tidy(folder / "run_001.csv", x1, x2, t, v, run="run_001")
    res = _snakemake(work, "-n", target, "--configfile", "my.yaml")
    assert res.returncode == 0, res.stderr[-3000:]
    out = res.stdout + res.stderr
    assert "newell_mine_0" in out and ("paper_table" in out) == (target == "tables")
    # the shipped sections that named a removed data set now use 'mine', one line each
    notes = [ln for ln in res.stderr.splitlines() if ln.startswith("wavetime: note:")]
    assert any(ln.startswith("wavetime: note: ssa.fit_datasets:") for ln in notes)
    assert any("table2 is skipped" in ln for ln in notes)
