"""Batching helpers (wavetime.pipeline.batch) and the cached piece listing of track files
(wavetime.workflow.discovery.file_runs_cached)."""

from __future__ import annotations

import os

import pandas as pd
import pytest

import wavetime.pipeline.batch as batch
from wavetime.meta import config_hash, read_metadata
from wavetime.pipeline.analysis import calibrate_run as _REAL_CALIBRATE
from wavetime.pipeline.batch import batches_of, reader_of, run_step, split_file
from wavetime.pipeline.batch_tables import read_batch_runs
from wavetime.synthetic_ngsim import synthetic_ngsim, write_ngsim
from wavetime.workflow.discovery import file_runs_cached
from wavetime.workflow.steps import BATCH_STEPS


def test_batches_are_consecutive_sorted_runs():
    runs = [f"r{i}" for i in (5, 1, 3, 2, 4)]
    assert batches_of(runs, 2) == [["r1", "r2"], ["r3", "r4"], ["r5"]]
    assert batches_of(runs, 10) == [sorted(runs)]
    assert batches_of(runs, 1) == [[r] for r in sorted(runs)]
    with pytest.raises(ValueError, match="batch size"):
        batches_of(runs, 0)


def test_reader_of_adds_only_the_runs_own_window():
    base = {"format": "openacc", "limits": {"dt_s": 0.1}, "options": {"vehicles": [1, 2]}}
    reader = {"base": base, "windows": {"a": [0.0, 10.0]}}
    assert reader_of(reader, "a")["options"] == {"vehicles": [1, 2], "time_window_s": [0.0, 10.0]}
    assert reader_of(reader, "b") == base
    assert "time_window_s" not in base["options"]  # the base is not modified


@pytest.fixture()
def small_file(tmp_path):
    data = synthetic_ngsim(n_per_lane=6, n_cutins=1, seed=2)
    return write_ngsim(data, tmp_path / "section.csv"), data


LIMITS = {"dt_s": 0.1, "min_duration_s": 30.0}
READER = {"format": "ngsim", "limits": LIMITS, "options": {}, "on_bad_input": "stop"}


@pytest.fixture()
def split_section(small_file, tmp_path):
    """The small section's ingest (split_file): ``(runs, canonical paths, bundle)``."""
    path, _ = small_file
    runs, _ = batch.file_runs(path, "ngsim", LIMITS)
    canon = [str(tmp_path / "c" / f"{r}.parquet") for r in runs]
    bundle = str(tmp_path / "bundle.parquet")
    split_file(path, runs, canon, READER, {bundle: runs})
    return runs, canon, bundle


def test_listing_is_cached_by_size_mtime_and_hash(small_file, tmp_path, monkeypatch):
    path, _ = small_file
    calls = []
    real = batch.file_runs

    def counting(*a, **k):
        calls.append(1)
        return real(*a, **k)

    monkeypatch.setattr(batch, "file_runs", counting)
    cache = tmp_path / "cache"
    first = file_runs_cached(path, "ngsim", LIMITS, cache, batch.file_runs)
    assert len(calls) == 1 and first == sorted(first) and len(first) > 0
    assert (
        file_runs_cached(path, "ngsim", LIMITS, cache, batch.file_runs) == first and len(calls) == 1
    )
    st = os.stat(path)
    os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns + 10**9))  # a touch: same bytes
    assert (
        file_runs_cached(path, "ngsim", LIMITS, cache, batch.file_runs) == first and len(calls) == 1
    )
    fewer = file_runs_cached(
        path, "ngsim", LIMITS | {"min_duration_s": 55.0}, cache, batch.file_runs
    )
    assert len(calls) == 2 and set(fewer) <= set(first)  # other limits: listed again
    with open(path, "a") as fh:  # an edit: listed again
        fh.write("\n")
    file_runs_cached(path, "ngsim", LIMITS, cache, batch.file_runs)
    assert len(calls) == 3


@pytest.mark.slow
def test_split_and_batch_from_the_bundle(small_file, split_section, tmp_path):
    path, _ = small_file
    runs, canon, bundle = split_section
    one = pd.read_parquet(canon[0])
    from_bundle = batch.read_canonical([bundle])
    assert list(from_bundle) == runs
    pd.testing.assert_frame_equal(from_bundle[runs[0]], one)
    with pytest.raises(Exception, match="pieces"):
        split_file(path, runs[:-1], canon[:-1], READER)
    outputs = _run_steps(runs[:2], bundle, tmp_path)
    for n in STEPS:
        tables = read_batch_runs(outputs[n])
        assert list(tables) == runs[:2], n
        assert read_metadata(outputs[n])["runs"] == runs[:2]
        assert read_metadata(outputs[n])["config_hash"] == config_hash(PARAMS[n])
    newell = read_batch_runs(outputs["newell"])
    assert [list(newell[r]["run"]) for r in runs[:2]] == [[runs[0]], [runs[1]]]
    wtt = read_batch_runs(outputs["wave_travel_time"])[runs[1]]
    assert list(wtt.columns) == ["time_s", "follower", "segment", "tau_tilde_s", "xi"]
    # the same tables as a batch of one run each: the batching changes no value
    one = _run_steps(runs[1:2], bundle, tmp_path / "one")
    for n in STEPS:
        pd.testing.assert_frame_equal(
            read_batch_runs(one[n])[runs[1]], read_batch_runs(outputs[n])[runs[1]]
        )


#: the batch steps in order, and settings small enough for a test
STEPS = list(BATCH_STEPS)
PARAMS = {
    "newell": {
        "tau_bounds_s": [0.1, 3.0],
        "w_bounds_mps": [3.0, 8.0],
        "vmax_mps": None,
        "n_starts": 1,
        "ga": {"pop_size": 8, "generations": 3},
        "seed": 1,
        "pool_w": False,
        "w_profile_points": 11,
    },
    "wave_travel_time": {"dt_s": 0.1, "segments": "none", "segment_params": {}},
    "adf_vasicek": {"dt_s": 0.1, "adf": {"regression": "c", "maxlag": 10}},
    "ou_robust": {
        "dt_s": 0.1,
        "step_s": 1.0,
        "min_obs": 20,
        "smoothing_s": 0.0,
        "segments": "none",
        "segment_params": {},
    },
    "ou_by_interval": {"dt_s": 0.1, "intervals_s": [0.1, 1.0]},
    "adequacy": {"dt_s": 0.1, "ljung_box_lags": 5, "regression": "c"},
    "tau_models": {
        "dt_s": 0.1,
        "step_s": 1.0,
        "smoothing_s": 0.0,
        "min_obs": 20,
        "speed": True,
    },
    "tau_models_steps": {"dt_s": 0.1, "steps_s": [1.0, 2.0], "min_obs": 20},
}


def _run_steps(runs, bundle, root, on_bad_input="stop"):
    """Every batch step over ``runs`` of a bundle, each reading the earlier ones' tables, as
    the workflow's rules do: ``{step: batch table}``."""
    outputs = {n: str(root / n / "0.parquet") for n in STEPS}
    for n in STEPS:
        inputs = {
            ("bundle" if r == "canonical" else r): [bundle if r == "canonical" else outputs[r]]
            for r in BATCH_STEPS[n].reads
        }
        run_step(n, runs, inputs, outputs[n], PARAMS[n], dataset="s", on_bad_input=on_bad_input)
    return outputs


def _raise_bad_input(*args, **kwargs):
    from wavetime.errors import input_error

    raise input_error("wavetime.wave", "follower 2", "tau~ <= 0", "a follower behind its leader")


def test_bad_input_after_ingest_names_the_file_and_follows_on_bad_input(
    small_file, split_section, tmp_path, monkeypatch
):
    """An error found in steps 2-5 (not at ingest) stops naming the run's input file, or under
    reader.on_bad_input: exclude leaves the run out with the message in its outputs' metadata
    (the later steps carry it)."""
    import wavetime.pipeline.analysis as analysis
    from wavetime.errors import WavetimeInputError
    from wavetime.meta import read_metadata, rejections

    path, _ = small_file
    runs, canon, bundle = split_section
    monkeypatch.setattr(analysis, "calibrate_run", _raise_bad_input)
    with pytest.raises(WavetimeInputError, match=r"section\.csv \(run .*follower 2"):
        _run_steps(runs[:1], bundle, tmp_path)
    assert not os.path.exists(tmp_path / "newell" / "0.parquet")
    calls = []

    def fake_calibrate(canon, **kwargs):
        calls.append(len(canon))
        if len(canon):
            _raise_bad_input()
        return _REAL_CALIBRATE(canon, **kwargs)

    monkeypatch.setattr(analysis, "calibrate_run", fake_calibrate)
    outputs = _run_steps(runs[:2], bundle, tmp_path, on_bad_input="exclude")
    # each run tried once, then left out with an empty table
    assert len(calls) == 4 and calls[1::2] == [0, 0] and min(calls[0::2]) > 0
    for n in STEPS:
        meta = read_metadata(outputs[n])
        assert meta["runs"] == runs[:2] and len(meta["rejected"]) == 2, n
        assert all("section.csv" in m and "tau~ <= 0" in m for m in meta["rejected"])
        assert all(len(t) == 0 for t in read_batch_runs(outputs[n]).values()), n
    assert len(rejections(outputs["adequacy"])) == 2  # what the gathers count
    assert read_metadata(canon[0])["source"] == str(path)


def test_ingest_records_and_landscape_runs_read_bundles_and_per_run_tables(
    small_file, split_section, tmp_path
):
    """One reader of canonical files for the input summary and the landscape: a bundle lists
    its runs (read once), a per-run table gives its own rejection and split."""
    from wavetime.meta import write_parquet
    from wavetime.pipeline import landscape_runs
    from wavetime.pipeline.batch import ingest_records, is_bundle, iter_canonical

    path, _ = small_file
    runs, canon, bundle = split_section
    one = str(tmp_path / "x" / "excluded_run.parquet")
    write_parquet(pd.read_parquet(canon[0]).iloc[:0], one, extra={"rejected": "bad file"})
    assert is_bundle(bundle) and not is_bundle(canon[0])
    recs = ingest_records([bundle, one])
    assert [r["run"] for r in recs] == [*runs, "excluded_run"]
    assert recs[-1]["rejected"] == "bad file" and all(r["rejected"] is None for r in recs[:-1])
    grid = {"tau_grid": [0.5, 2.0, 3], "w_grid": [4.0, 8.0, 3], "vmax_mps": None}
    newell = [(r, pd.DataFrame({"run": [r], "follower": [2]})) for r in runs]
    with pytest.raises(RuntimeError, match="paired with Newell run"):
        landscape_runs(iter_canonical([bundle]), reversed(newell), **grid)
    land = landscape_runs(iter_canonical([bundle]), newell, **grid)
    assert len(land) == 9 * len(runs) and set(land["run"]) == set(runs)


def test_a_track_file_fault_stops_its_ingest_or_costs_only_what_it_touches(small_file, tmp_path):
    """A track file with a fault (a non-numeric v_Vel on line 51) is listed by its pieces as
    under exclude; its ingest stops with the reader's line under stop (nothing written), or
    under exclude writes every listed piece, the row left out counted by its code."""
    from wavetime.errors import WavetimeInputError

    good, _ = small_file
    lines = good.read_text().splitlines()
    col = lines[0].split(",").index("v_Vel")
    cells = lines[50].split(",")
    cells[col] = "abc"
    lines[50] = ",".join(cells)
    bad = tmp_path / "bad_section.csv"
    bad.write_text("\n".join(lines) + "\n")
    clean, _ = batch.file_runs(good, "ngsim", LIMITS)
    runs, summary = batch.file_runs(bad, "ngsim", LIMITS)
    assert summary["faults"] == {"non_numeric": 1}
    untouched = {r.replace("section_", "") for r in clean} & {
        r.replace("bad_section_", "") for r in runs
    }
    assert len(runs) >= 1 and len(untouched) >= len(clean) - 1  # the rest goes on
    canon = [str(tmp_path / "c" / f"{r}.parquet") for r in runs]
    bundle = str(tmp_path / "bundle.parquet")
    stop = {"format": "ngsim", "limits": LIMITS, "options": {}, "on_bad_input": "stop"}
    with pytest.raises(WavetimeInputError, match=r"bad_section\.csv: line 51, column 'v_Vel'"):
        split_file(bad, runs, canon, stop, {bundle: runs})
    assert not any(os.path.exists(c) for c in canon) and not os.path.exists(bundle)
    split_file(bad, runs, canon, stop | {"on_bad_input": "exclude"}, {bundle: runs})
    assert all(len(pd.read_parquet(c)) for c in canon)
    assert read_metadata(canon[0])["pairing"]["faults"] == {"non_numeric": 1}


def test_a_refused_track_file_is_its_one_run_stopped_or_excluded(small_file, tmp_path):
    """A track file the reader refuses as a whole (no Preceding column) is listed as its one
    run; its ingest stops with the reader's message, or under on_bad_input: exclude writes
    that run empty with the message, in its canonical table and in the bundle, which
    the batch steps and the input summary carry."""
    from wavetime.errors import WavetimeInputError
    from wavetime.io import rejection_reason
    from wavetime.pipeline.batch import ingest_records

    good, _ = small_file
    bad = tmp_path / "bad_section.csv"
    bad.write_text(good.read_text().replace("Preceding", "Precedin", 1))
    runs, summary = batch.file_runs(bad, "ngsim", LIMITS)
    assert runs == ["bad_section"] and summary == {"kept": 0, "rejected": 1}
    canon = [str(tmp_path / "c" / "bad_section.parquet")]
    bundle = str(tmp_path / "bundle.parquet")
    stop = {"format": "ngsim", "limits": LIMITS, "options": {}, "on_bad_input": "stop"}
    with pytest.raises(WavetimeInputError, match=r"bad_section\.csv: column 'Preceding'"):
        split_file(bad, runs, canon, stop, {bundle: runs})
    assert not os.path.exists(canon[0]) and not os.path.exists(bundle)
    split_file(bad, runs, canon, stop | {"on_bad_input": "exclude"}, {bundle: runs})
    assert pd.read_parquet(canon[0]).empty
    assert "Precedin" in read_metadata(canon[0])["rejected"]
    recs = ingest_records([bundle])
    assert [r["run"] for r in recs] == ["bad_section"] and "Precedin" in recs[0]["rejected"]
    assert rejection_reason(recs[0]["rejected"]) == "missing column"  # its code, carried
    # what the batch steps get from the bundle: the empty run and its rejection, carried into
    # every batch table it writes (as for a refused run file)
    ((run, table, rejected, source),) = batch._canonical_inputs(runs, {"bundle": [bundle]})
    assert run == "bad_section" and table.empty and source.startswith(str(bad))
    assert len(rejected) == 1 and "Precedin" in rejected[0]
