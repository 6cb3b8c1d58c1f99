"""Batching: the runs of a data set cut into consecutive batches, one job per step and batch.

The per-run steps (ingest and steps 2-5 of the analysis) run ``batch_size`` runs per job
(``docs/DESIGN.md``, "Batching"), so start-up and imports are paid once per step and batch,
and each step writes one *batch table* per batch (``{results}/{dataset}/batches/{step}/{k}``
``.parquet``, step one of :data:`wavetime.workflow.steps.BATCH_STEPS`;
:mod:`wavetime.pipeline.batch_tables`). A data set of many runs per file also has its
canonical bundles, ``batches/canonical/{k}.parquet``. The gathered tables are the same bytes
whatever the batch size.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence

__all__ = ["batches_of", "dataset_batches"]


def batches_of(runs: Sequence[str], size: int) -> list[list[str]]:
    """Consecutive batches of ``size`` runs of the sorted ``runs`` (the last may be short).

    Adding or removing a run changes the inputs of its batch and of the batches after it in
    sort order, so those (and only those) rerun.
    """
    if int(size) < 1:
        raise ValueError(f"batch size must be >= 1, got {size!r}")
    ordered = sorted(runs)
    n = int(size)
    return [ordered[k : k + n] for k in range(0, len(ordered), n)]


def dataset_batches(
    runs: Mapping[str, str], size: int, by_file: bool
) -> tuple[list[list[str]], dict[str, int]]:
    """The batches of one data set's runs (``{run: raw file}``) and each run's batch.

    Batches of a data set of many runs per file (``by_file``) never span two files: each
    file's ingest job writes its batches' bundles.
    """
    if by_file:
        files: dict[str, list[str]] = {}
        for run in sorted(runs):
            files.setdefault(runs[run], []).append(run)
        batches = [b for f in sorted(files) for b in batches_of(files[f], size)]
    else:
        batches = batches_of(list(runs), size)
    return batches, {r: k for k, b in enumerate(batches) for r in b}
