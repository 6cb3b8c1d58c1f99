"""Batch tables (wavetime.pipeline.batch_tables): a batch's per-run tables in one file, read
back run by run as they were, and gathered into the same table as the per-run files were."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from wavetime.meta import read_metadata, rejections, write_parquet
from wavetime.pipeline import concat_sorted
from wavetime.pipeline.batch_tables import (
    by_dataset,
    read_batch_runs,
    read_batches,
    stack_runs,
    write_batch_table,
)


def _stats(run: str, n: int, seed: int) -> pd.DataFrame:
    """A per-run result table like the analysis steps': a run column, ints, floats, strings, a
    column that is all missing in some runs."""
    rng = np.random.default_rng(seed)
    return pd.DataFrame(
        {
            "run": [run] * n,
            "follower": np.arange(2, 2 + n, dtype=np.int64),
            "segment": np.zeros(n, dtype=np.int64),
            "alpha": rng.uniform(0.1, 1.0, n),
            "status": ["ok" if k % 2 else "no_fit" for k in range(n)],
            "note": [None] * n if seed % 2 else [f"n{k}" for k in range(n)],
        }
    )


def _series(n: int, seed: int) -> pd.DataFrame:
    """A per-run series without a run column (as tau~)."""
    rng = np.random.default_rng(seed)
    t = np.round(np.arange(n) * 0.1, 1)
    return pd.DataFrame(
        {"time_s": t, "follower": 2, "segment": 0, "tau_tilde_s": 1 + rng.normal(0, 0.1, n)}
    )


def test_each_run_reads_back_as_it_was(tmp_path):
    frames = {"a": _series(30, 1), "b": _series(0, 2), "c": _series(12, 3)}
    path = tmp_path / "wtt.parquet"
    write_batch_table(frames, path, params={"dt_s": 0.1}, rejected=["b: excluded"])
    back = read_batch_runs(path)
    assert list(back) == ["a", "b", "c"]
    for run in ("a", "c"):
        pd.testing.assert_frame_equal(back[run], frames[run], check_exact=True)
    assert len(back["b"]) == 0 and list(back["b"].columns) == list(frames["a"].columns)
    meta = read_metadata(path)
    assert meta["runs"] == ["a", "b", "c"] and meta["run_column_added"] is True
    assert rejections(path) == ["b: excluded"]
    # one run only; a run that is not in the batch is an error naming the file
    assert list(read_batch_runs(path, ["c"])) == ["c"]
    with pytest.raises(KeyError, match="wtt.parquet.*'z'"):
        read_batch_runs(path, ["z"])


def test_a_table_with_a_run_column_is_stacked_as_is():
    frames = {"a": _stats("a", 3, 1), "b": _stats("b", 2, 2)}
    table, added = stack_runs(frames)
    assert not added and list(table.columns) == list(frames["a"].columns)
    assert list(table["run"]) == ["a"] * 3 + ["b"] * 2
    every_empty, _ = stack_runs({"a": _stats("a", 0, 1)})
    assert len(every_empty) == 0 and "alpha" in every_empty.columns


def test_stacking_is_tagging_each_table_then_concatenating():
    """stack_runs (one concat, the run column built once) gives the table of its definition:
    each table tagged with its run (object dtype, in front), the non-empty ones concatenated;
    also when only some tables have a run column and when the columns differ."""
    frames = {
        "a": _series(4, 1),
        "b": _series(0, 2),
        "c": _series(3, 3).assign(extra=1.5),
        "d": _series(2, 4).assign(run="d"),
    }
    tagged = []
    for run, f in frames.items():
        f = f.drop(columns=["run"], errors="ignore")
        f.insert(0, "run", pd.Series([run] * len(f), index=f.index, dtype=object))
        tagged.append(f)
    expected = pd.concat([f for f in tagged if len(f)], ignore_index=True)
    table, added = stack_runs(frames)
    assert added
    pd.testing.assert_frame_equal(table, expected, check_exact=True)
    empty, _ = stack_runs({"a": _series(0, 1)})
    pd.testing.assert_frame_equal(empty, tagged[1].reset_index(drop=True), check_exact=True)


def test_a_run_in_several_blocks_reads_back_whole(tmp_path):
    """A table not written by stack_runs, a run's rows in two blocks: each run's table is all
    its rows in file order (the groupby path), as for the one-block tables."""
    table = pd.concat([_stats("a", 2, 1), _stats("b", 3, 2), _stats("a", 1, 3)], ignore_index=True)
    path = tmp_path / "t.parquet"
    write_parquet(table, path, params={}, extra={"runs": ["a", "b"], "run_column_added": False})
    back = read_batch_runs(path)
    for run, rows in (("a", [0, 1, 5]), ("b", [2, 3, 4])):
        want = pd.read_parquet(path).iloc[rows].reset_index(drop=True)
        pd.testing.assert_frame_equal(back[run], want, check_exact=True)


def test_gathering_batch_tables_gives_the_per_run_gather(tmp_path):
    """The gathers (concat_sorted of the files, then Parquet) give the same bytes from batch
    tables, whatever the cut into batches, as from one file per run."""
    runs = [f"r{k:02d}" for k in range(9)]
    frames = {r: _stats(r, (k * 3) % 5, k) for k, r in enumerate(runs)}  # some are empty
    keys = ["run", "follower", "segment"]

    def gathered(paths, dest):
        write_parquet(concat_sorted([pd.read_parquet(p) for p in paths], keys), dest, {"k": 1})
        return dest.read_bytes()

    per_run = []
    for r in runs:
        per_run.append(tmp_path / f"{r}.parquet")
        write_parquet(frames[r], per_run[-1], params={"k": 1})
    ref = gathered(per_run, tmp_path / "ref.parquet")
    for size in (1, 2, 4, 9):
        paths = []
        for k in range(0, len(runs), size):
            paths.append(tmp_path / f"b{size}_{k}.parquet")
            write_batch_table({r: frames[r] for r in runs[k : k + size]}, paths[-1], {"k": 1})
        assert gathered(paths, tmp_path / f"g{size}.parquet") == ref, size
        back = read_batches(paths)
        for r, path in zip(runs, per_run, strict=True):
            if len(frames[r]):
                # the values of its per-run file; a column missing in every row of one run
                # but not of another takes the batch's type (str here, not null)
                pd.testing.assert_frame_equal(
                    back[r], pd.read_parquet(path), check_exact=True, check_dtype=size == 1
                )


def test_by_dataset_cuts_the_flat_list_back():
    assert by_dataset(["a0", "a1", "b0"], [["a", 2], ["b", 1]]) == {"a": ["a0", "a1"], "b": ["b0"]}
    with pytest.raises(ValueError, match="cover 2 files, got 3"):
        by_dataset(["a0", "a1", "b0"], [["a", 2]])
