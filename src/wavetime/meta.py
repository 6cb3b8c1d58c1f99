"""Deterministic, atomic writers and the provenance metadata every output carries.

Every Parquet file wavetime writes carries one schema-metadata key, ``wavetime``, whose value
is JSON ``{"version": ..., "config_hash": ..., "units": ...}``. ``config_hash`` is the SHA-256
(first 16 hex digits) of the canonical JSON of the parameters that produced the file (the
rule's ``params``), so the same config gives the same bytes and a changed value is visible.
No timestamps are written anywhere; PNGs are written without the matplotlib version/date
chunks.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from . import __version__

METADATA_KEY = "wavetime"


def _jsonable(obj: Any) -> Any:
    """Convert nested mappings/sequences/numpy scalars into plain JSON types."""
    if isinstance(obj, Mapping):
        return {str(k): _jsonable(v) for k, v in sorted(obj.items(), key=lambda kv: str(kv[0]))}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, Path):
        return str(obj)
    if hasattr(obj, "items"):  # snakemake Namedlist / Params
        return _jsonable(dict(obj.items()))
    return obj


def config_hash(params: Any) -> str:
    """Return a short stable hash of ``params`` (canonical, key-sorted JSON).

    Parameters
    ----------
    params
        Any nesting of mappings, sequences and scalars.

    Returns
    -------
    str
        The first 16 hex digits of the SHA-256 of the canonical JSON.
    """
    text = json.dumps(_jsonable(params), sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


@contextmanager
def atomic_path(path: str | os.PathLike[str]) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; rename it onto ``path`` only on success.

    A killed or failing writer therefore never leaves a partial file under the final name.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    tmp_path = Path(tmp)
    try:
        yield tmp_path
        os.chmod(tmp_path, 0o644)  # mkstemp creates 0600; outputs are ordinary files
        os.replace(tmp_path, path)
    finally:
        if tmp_path.exists():
            tmp_path.unlink()


def write_parquet(
    df: pd.DataFrame,
    path: str | os.PathLike[str],
    params: Any = None,
    extra: Mapping[str, Any] | None = None,
) -> None:
    """Write ``df`` to Parquet deterministically and atomically, with the ``wavetime`` key.

    Parameters
    ----------
    df
        The table; its row order is kept as given (callers sort it), the index is dropped.
    path
        Destination file.
    params
        The parameters that produced the table (hashed into ``config_hash``).
    extra
        Further JSON-able provenance (e.g. counts of excluded series) stored in the key.
    """
    # nthreads=1: pyarrow otherwise starts a thread pool per call (two threads per table,
    # even of 100 rows); the arrays are the same. 4.3 -> 1.8 ms CPU per small table, which
    # is a third of an NGSIM ingest's CPU (one canonical table per pair; benchmarks/README.md)
    table = pa.Table.from_pandas(df.reset_index(drop=True), preserve_index=False, nthreads=1)
    meta = {"version": __version__, "config_hash": config_hash(params)}
    if extra:
        meta.update(_jsonable(dict(extra)))
    table = table.replace_schema_metadata({METADATA_KEY: json.dumps(meta, sort_keys=True)})
    with atomic_path(path) as tmp:
        pq.write_table(table, tmp, compression="zstd", write_statistics=True)


def read_metadata(path: str | os.PathLike[str]) -> dict[str, Any]:
    """The decoded ``wavetime`` metadata of a Parquet file written by :func:`write_parquet`."""
    schema = pq.read_schema(path)
    raw = (schema.metadata or {}).get(METADATA_KEY.encode())
    return json.loads(raw) if raw else {}


def save_png(fig: Any, path: str | os.PathLike[str], dpi: int = 120) -> None:
    """Save a matplotlib figure as PNG, byte-reproducibly and atomically.

    The ``Software`` chunk is dropped (it carries the matplotlib version), so identical
    figures give identical bytes.
    """
    import matplotlib.pyplot as plt  # lazy: matplotlib (~0.35 s) only where a figure is saved

    with atomic_path(path) as tmp:
        fig.savefig(tmp, format="png", dpi=dpi, metadata={"Software": None})
    plt.close(fig)


def derive_seed(base: int, *keys: object) -> int:
    """Derive a reproducible 63-bit seed from the config seed and a job's identity.

    Parameters
    ----------
    base
        The config's seed (a non-negative integer).
    *keys
        Identity of the job (dataset, run, follower, start index, …); each is taken as its
        ``str``, so ``3`` and ``"3"`` name the same job.

    Returns
    -------
    int
        A seed in ``[0, 2**63)``, the same on every machine and in every process (unlike
        ``hash``, which is salted per process).

    Notes
    -----
    numpy's :class:`~numpy.random.SeedSequence` does the mixing: the config seed is its
    entropy and the job identity its ``spawn_key`` (each key's UTF-8 bytes read as one
    integer, so distinct strings give distinct keys), the idiom numpy documents for
    independent child streams. The seed is the first 64-bit word of its state, shifted to
    63 bits so it is a non-negative ``int64`` wherever it is stored.
    """
    key = tuple(int.from_bytes(str(k).encode("utf-8"), "little") for k in keys)
    ss = np.random.SeedSequence(int(base), spawn_key=key)
    return int(ss.generate_state(1, np.uint64)[0]) >> 1


def rejections(paths: Any) -> list[str]:
    """The input-rejection messages carried by Parquet files (``wavetime.rejected``).

    A run rejected on input (``reader.on_bad_input: exclude``) has an empty canonical table
    whose metadata holds the reader's message; every per-run step copies it forward, so a
    gather can say which runs were excluded, and why.
    """
    if isinstance(paths, (str, os.PathLike)):
        paths = [paths]
    out: list[str] = []
    for p in paths:
        msg = read_metadata(p).get("rejected")
        if msg:
            out.extend(msg if isinstance(msg, list) else [msg])
    return out
