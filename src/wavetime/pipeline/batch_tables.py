"""Batch tables: the per-run tables of one batch of runs stacked in one Parquet file.

Steps 2-5 of the data analysis write, per batch of runs, one table per step (``newell``, τ̃,
ADF/Vasicek, the robust fit, the Δt diagnostic, the adequacy tests) instead of one file per
run and step (``docs/DESIGN.md``, "Batching": 10⁵ pairs would otherwise put 7·10⁵ paths in
Snakemake's DAG). A batch table is the runs' tables concatenated in run order, each row
tagged by a ``run`` column (added in front where the per-run table has none, e.g. τ̃); its
``wavetime`` metadata holds the step's ``config_hash`` (the same for every run), the batch's
``runs`` in order, and every run's carried input rejections (``rejected``, in run order), so
:func:`wavetime.meta.rejections` of a batch table is that of its runs' tables.

:func:`read_batch_runs` gives back each run's table, with the columns, order and values it
had before stacking; the gathers concatenate batch tables and sort them, which gives the same
rows as concatenating the per-run tables (empty tables are left out of both).
"""

from __future__ import annotations

import os
from collections.abc import Iterable, Iterator, Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd

from ..meta import read_metadata, write_parquet

__all__ = [
    "RUN_COLUMN",
    "by_dataset",
    "iter_batches",
    "read_batch_runs",
    "read_batches",
    "stack_runs",
    "write_batch_table",
]

#: the column that tags each row of a batch table with its run
RUN_COLUMN = "run"


def stack_runs(frames: Mapping[str, pd.DataFrame]) -> tuple[pd.DataFrame, bool]:
    """The runs' tables of a batch in one table, in the mapping's (run) order.

    Parameters
    ----------
    frames
        ``{run: table}``; a table without a ``run`` column gets one in front.

    Returns
    -------
    table, added
        The stacked table (empty tables are left out; if every table is empty, the first
        one, so the columns are kept) and whether the ``run`` column was added.

    Notes
    -----
    One ``concat`` of the tables, then the ``run`` column (object dtype) built once by
    ``numpy.repeat`` and put in front: the same table as tagging each table before the
    concat, in a twentieth of the time (the tau~ of 500 NGSIM pairs: 1.0-2.4 -> 0.03-0.06 s
    CPU at a load average of 19, benchmarks/README.md).
    """
    if not frames:
        return pd.DataFrame(), False
    added = any(RUN_COLUMN not in f.columns for f in frames.values())
    kept = {run: f for run, f in frames.items() if len(f)}
    if not kept:
        first = next(iter(frames.values()))
        if added:
            first = first.drop(columns=[RUN_COLUMN], errors="ignore")
            first.insert(0, RUN_COLUMN, pd.Series([], index=first.index, dtype=object))
        return first.reset_index(drop=True), added
    parts = list(kept.values())
    if added:
        # drop only where present: drop(errors="ignore") costs 5 ms a table even then
        parts = [f.drop(columns=[RUN_COLUMN]) if RUN_COLUMN in f.columns else f for f in parts]
    table = pd.concat(parts, ignore_index=True)
    if added:
        names = np.empty(len(kept), dtype=object)
        names[:] = list(kept)
        tags = np.repeat(names, [len(f) for f in parts])
        table.insert(0, RUN_COLUMN, pd.Series(tags, index=table.index, dtype=object))
    return table, added


def write_batch_table(
    frames: Mapping[str, pd.DataFrame],
    path: str | os.PathLike[str],
    params: Any,
    rejected: Sequence[str] = (),
    extra: Mapping[str, Any] | None = None,
) -> None:
    """Write a batch's per-run tables of one step as one batch table.

    Parameters
    ----------
    frames
        ``{run: table}`` in run order (:func:`stack_runs`).
    path
        The batch table's path.
    params
        The step's parameters (its ``config_hash``, the same for every run).
    rejected
        The batch's carried input rejections, in run order.
    extra
        Further metadata (e.g. ``units``).
    """
    table, added = stack_runs(frames)
    meta = dict(extra or {}) | {
        "runs": list(frames),
        "rejected": list(rejected),
        "run_column_added": added,
    }
    write_parquet(table, path, params=params, extra=meta)


def read_batch_runs(
    path: str | os.PathLike[str], runs: Iterable[str] | None = None
) -> dict[str, pd.DataFrame]:
    """``{run: table}`` of a batch table, each run's table as it was before stacking.

    Parameters
    ----------
    path
        A batch table (:func:`write_batch_table`).
    runs
        The runs wanted (default: every run of the batch). A run of the batch with no rows
        (excluded at ingest, or no series) gets an empty table with the batch's columns.

    Raises
    ------
    KeyError
        A requested run is not in the batch.
    """
    meta = read_metadata(path)
    members = list(meta.get("runs", []))
    wanted = members if runs is None else list(runs)
    missing = [r for r in wanted if r not in members]
    if missing:
        raise KeyError(f"{path}: runs {missing} are not in this batch (it holds {members})")
    table = pd.read_parquet(path)
    drop = bool(meta.get("run_column_added"))
    body = table.drop(columns=[RUN_COLUMN]) if drop else table
    groups = _run_blocks(table, body)
    out = {}
    for run in wanted:
        g = groups.get(run, body.iloc[:0])
        out[run] = g.reset_index(drop=True)
    return out


def _run_blocks(table: pd.DataFrame, body: pd.DataFrame) -> dict[str, pd.DataFrame]:
    """``{run: its rows of body}`` by the ``run`` column of ``table`` (row-aligned).

    A batch table holds each run's rows in one block (:func:`stack_runs`), so each run's
    table is one slice, found from the run column's codes; rows of a run in several blocks
    (a table not written by :func:`stack_runs`) are gathered by ``groupby`` as before. Both
    give the same rows, columns and dtypes; slicing costs a quarter of ``groupby`` (reading
    the tau~ of 500 NGSIM pairs: 0.65-1.5 -> 0.16-0.43 s CPU at a load average of 19,
    benchmarks/README.md).
    """
    if RUN_COLUMN not in table.columns or not len(table):
        return {}
    codes, names = pd.factorize(table[RUN_COLUMN], sort=False)
    if codes.min() < 0 or np.any(np.diff(codes) < 0):  # a missing run, or a run in pieces
        return {str(r): body.loc[g.index] for r, g in table.groupby(RUN_COLUMN, sort=False)}
    starts = np.flatnonzero(np.r_[True, codes[1:] != codes[:-1]])
    ends = np.r_[starts[1:], len(table)]
    return {str(names[codes[a]]): body.iloc[a:b] for a, b in zip(starts, ends, strict=True)}


def iter_batches(paths: Iterable[str | os.PathLike[str]]) -> Iterator[tuple[str, pd.DataFrame]]:
    """``(run, table)`` of every run of several batch tables, in order, one file at a time."""
    for p in paths:
        yield from read_batch_runs(p).items()


def read_batches(paths: Iterable[str | os.PathLike[str]]) -> dict[str, pd.DataFrame]:
    """``{run: table}`` of every run of several batch tables of one data set, in order."""
    return dict(iter_batches(paths))


def by_dataset(paths: Sequence[str], counts: Sequence[Sequence[Any]]) -> dict[str, list[str]]:
    """Cut a flat list of files back into ``{dataset: [files]}`` by ``[[dataset, count], ...]``
    (the workflow passes several data sets' files as one input list)."""
    out: dict[str, list[str]] = {}
    pos = 0
    for dataset, n in counts:
        out[str(dataset)] = [str(p) for p in paths[pos : pos + int(n)]]
        pos += int(n)
    if pos != len(paths):
        raise ValueError(f"counts {list(counts)} cover {pos} files, got {len(paths)}")
    return out
