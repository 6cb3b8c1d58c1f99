"""Run discovery: the runs of every data set, named as the readers name them.

:func:`discover_runs` lists the run files of every data set (``path`` + ``pattern``); a file of
many runs (:func:`multi_run`: a track file, NGSIM or highD, or a run file whose pieces are
kept) is listed by its pieces, cached beside the results (:func:`file_runs_cached`), so the
DAG is built without reading the data again. Listing a file's pieces needs the reader: the
caller passes it (``list_runs``), so this module imports nothing of the science.
"""

from __future__ import annotations

import glob
import hashlib
import json
import os
import tempfile
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from ..errors import WavetimeInputError
from .settings import Dataset, Reader, from_params, keep_pieces, read_settings, to_params

__all__ = [
    "COMPRESSION_SUFFIXES",
    "DATA_SUFFIXES",
    "TRACK_FORMATS",
    "ListRuns",
    "discover_runs",
    "multi_run",
    "pieces_dir",
    "refused_runs",
    "run_name",
    "file_runs_cached",
]

#: formats whose file is a road section of many vehicles, cut into leader-follower runs
#: (or K-vehicle platoon runs, ``datasets.X.reader.platoon_vehicles``)
TRACK_FORMATS = ("ngsim", "highd")

#: compression suffixes stripped from a run file's name (at most one)
COMPRESSION_SUFFIXES = (".gz", ".bz2", ".xz", ".zip")
#: data suffixes stripped from a run file's name (at most one, after the compression one)
DATA_SUFFIXES = (".csv", ".tsv", ".txt", ".dat")

#: ``list_runs(path, format, limits, options) -> (runs, summary)``: the pieces of a file of
#: many runs (:func:`wavetime.pipeline.batch.file_runs`)
ListRuns = Callable[[Path, str, Mapping[str, Any], Mapping[str, Any]], tuple[list[str], dict]]


def run_name(path: str | os.PathLike[str]) -> str:
    """Return the run identifier of a raw file: its name without its file suffixes.

    The one rule used both by run discovery (:func:`discover_runs`, the ``{run}`` wildcard)
    and by the readers (the ``run`` column), so that ``canonical/{run}.parquet`` always holds
    the run its path names. Of the file name (directories dropped), strip at most one
    compression suffix (``.gz``, ``.bz2``, ``.xz``, ``.zip``), then at most one data suffix
    (``.csv``, ``.tsv``, ``.txt``, ``.dat``); both case-insensitive. Nothing else is
    stripped, so dots inside a run name survive (``run_2019.03.01.csv`` ->
    ``run_2019.03.01``) and an unknown suffix stays part of the name (``run.json`` ->
    ``run.json``).

    ``.tar`` is neither: a tar archive bundles several files and is not one run file,
    so it is not stripped (``a.csv.tar`` -> ``a.csv.tar``, ``a.tar.gz`` -> ``a.tar``);
    unpack archives before pointing a dataset at them. A name that would become empty
    (``.csv``) is kept whole.

    Examples: ``data/raw/hefei/dataVehicle101.txt`` -> ``dataVehicle101``;
    ``JRC-VC_280219_part2.csv.gz`` -> ``JRC-VC_280219_part2``; ``a.tsv.gz`` -> ``a``;
    ``a.dat`` -> ``a``.
    """
    name = Path(path).name
    stem = name
    for group in (COMPRESSION_SUFFIXES, DATA_SUFFIXES):
        for suffix in group:
            if stem.lower().endswith(suffix):
                stem = stem[: -len(suffix)]
                break
    return stem or name


def _dataset(config: Mapping[str, Any], name: str) -> Dataset:
    return from_params(Dataset, config["datasets"][name])


def multi_run(config: Mapping[str, Any], dataset: str) -> bool:
    """Whether a data set's files each hold many runs, listed when the DAG is built: a track
    format (its leader-follower pieces), or ``keep_pieces: all`` (the pieces of each run
    cut at position jumps or leader changes, :func:`wavetime.io.validate_canonical`)."""
    ds = _dataset(config, dataset)
    # split_at_gaps keeps every piece of a file cut at its gaps: a file of many runs too
    return ds.format in TRACK_FORMATS or keep_pieces(ds) == "all" or bool(ds.reader.split_at_gaps)


def pieces_dir(config: Mapping[str, Any], base: str | os.PathLike[str], dataset: str) -> Path:
    """``{results_dir}/.pieces/{dataset}``: the sidecars of :func:`file_runs_cached`."""
    root = Path(config.get("results_dir", "results"))
    return (root if root.is_absolute() else Path(base) / root) / ".pieces" / dataset


def discover_runs(
    config: Mapping[str, Any],
    base_dir: str | os.PathLike[str] = ".",
    source: str = "config",
    list_runs: ListRuns | None = None,
) -> dict[str, dict[str, str]]:
    """Enumerate the raw run files of every configured dataset.

    Parameters
    ----------
    config
        A validated configuration.
    base_dir
        Directory that relative dataset paths are resolved against.
    source
        Name of the config file(s), for messages.
    list_runs
        The pieces of a file of many runs when its cached list is stale
        (:data:`ListRuns`); needed only if a data set is :func:`multi_run`.

    Returns
    -------
    dict
        ``{dataset: {run: path}}``, runs sorted by name, each named by :func:`run_name`
        (the rule the readers use for the ``run`` column); paths as written in the config
        joined with the file name (relative paths stay relative).

    Raises
    ------
    WavetimeInputError
        A dataset path that does not exist, a pattern that matches no file, or two files
        that map to the same run name.
    """
    base = Path(base_dir)
    reader = from_params(Reader, config.get("reader"))
    out: dict[str, dict[str, str]] = {}
    for name, entry in config["datasets"].items():
        ds = from_params(Dataset, entry)
        folder = Path(ds.path)
        resolved = folder if folder.is_absolute() else base / folder
        if not resolved.is_dir():
            raise WavetimeInputError(
                f"{source}: key 'datasets.{name}.path': found '{ds.path}', which does not "
                f"exist or is not a folder; expected a folder of run files"
            )
        files = sorted(glob.glob(str(resolved / ds.pattern)))
        files = [f for f in files if os.path.isfile(f)]
        if not files:
            raise WavetimeInputError(
                f"{source}: key 'datasets.{name}.pattern': found no file matching "
                f"'{ds.pattern}' in '{ds.path}'; expected at least one run file"
            )
        runs: dict[str, str] = {}
        if multi_run(config, name):
            if list_runs is None:
                raise TypeError(f"data set {name!r} holds many runs per file: pass list_runs")
            # a track file holds many runs (its leader-follower pieces), and so does a run
            # file whose pieces are kept (keep_pieces: all): listed once, cached
            cache = pieces_dir(config, base, name)
            for f in files:
                rs = read_settings(reader, ds, float(config["dt_s"]), run_name(f))
                for run in file_runs_cached(f, ds.format, rs.limits, cache, list_runs, rs.options):
                    if run in runs:
                        raise WavetimeInputError(
                            f"{source}: dataset '{name}': found run '{run}' in two files "
                            f"({runs[run]}, {f}); expected file names that differ"
                        )
                    runs[run] = str(folder / Path(f).name)
            out[name] = dict(sorted(runs.items()))
            continue
        for f in files:
            run = run_name(f)
            if run in runs:
                raise WavetimeInputError(
                    f"{source}: dataset '{name}': found two files for run '{run}' "
                    f"({runs[run]}, {f}); expected one file per run"
                )
            runs[run] = str(folder / Path(f).name)
        out[name] = runs
    return out


def _sha256(path: str | os.PathLike[str]) -> str:
    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 22), b""):
            h.update(block)
    return h.hexdigest()


def _write_text(path: Path, text: str) -> None:
    """Atomically (a killed DAG build leaves the old sidecar or none, never half a one)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w") as fh:
            fh.write(text)
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)


def file_runs_cached(
    path: str | os.PathLike[str],
    fmt: str,
    limits: Mapping[str, Any],
    cache_dir: str | os.PathLike[str],
    list_runs: ListRuns,
    options: Mapping[str, Any] | None = None,
) -> list[str]:
    """The runs of a file of many runs (:func:`multi_run`), cached in a sidecar.

    Reading an NGSIM or highD file and cutting it into pieces takes seconds
    (``list_runs``, :func:`wavetime.pipeline.batch.file_runs`); the workflow needs the run
    names every time it builds its DAG. They are kept in ``{cache_dir}/{file name}.json``
    with the file's size, mtime and SHA-256 and the reader limits and options that cut it:
    the same size and mtime (and limits, options) reuse the list; a changed mtime with the
    same size is checked by the hash (a touch reuses it); anything else lists the pieces
    again.

    Parameters
    ----------
    path
        The track file, or a run file of a ``keep_pieces: all`` data set.
    fmt
        ``"ngsim"``, ``"highd"``, or a run-file format (``tidy``, ``pairs``, ``openacc``).
    limits
        :class:`wavetime.io.ReaderLimits` fields (with ``dt_s``).
    cache_dir
        Folder of the sidecars (the workflow uses ``{results_dir}/.pieces/{dataset}``).
    list_runs
        Lists the pieces when the sidecar is stale (:data:`ListRuns`).
    options
        The reader options of a run-file format (``keep_pieces``, ``split_at_jumps``, ...).

    Returns
    -------
    list of str
        The run names, sorted.
    """
    st = os.stat(path)
    key: dict[str, Any] = {"format": fmt, "limits": _sorted(limits), "size": st.st_size}
    if options:
        key["options"] = _sorted(options)
    side = Path(cache_dir) / f"{Path(path).name}.json"
    old: dict[str, Any] = {}
    if side.is_file():
        try:
            old = json.loads(side.read_text())
        except (OSError, ValueError):
            old = {}
    # an option set before and unset now (platoon_vehicles removed) is a change too
    same = bool(old) and all(old.get(k) == key.get(k) for k in {*key, "options"})
    if same and old.get("mtime_ns") == st.st_mtime_ns:
        return list(old["runs"])
    digest = _sha256(path)
    if same and old.get("sha256") == digest:
        runs = list(old["runs"])
        summary = old.get("summary", {})
    else:
        runs, summary = list_runs(Path(path), fmt, limits, options or {})
    record = key | {"mtime_ns": st.st_mtime_ns, "sha256": digest, "runs": runs}
    record["summary"] = summary
    _write_text(side, json.dumps(record, sort_keys=True))
    return runs


def _sorted(obj: Any) -> Any:
    """JSON-ready copy with keys sorted (what the sidecar stores and compares)."""
    return json.loads(json.dumps(to_params(obj), sort_keys=True))


def refused_runs(
    config: Mapping[str, Any], base_dir: str | os.PathLike[str] = "."
) -> dict[str, set[str]]:
    """The runs that stand for a file the reader refused when its pieces were listed
    (:func:`file_runs_cached`'s sidecars, ``summary.rejected``), per data set of many
    runs per file (:func:`multi_run`): they will be empty, excluded or stopped at ingest."""
    out: dict[str, set[str]] = {}
    for name in config["datasets"]:
        if not multi_run(config, name):
            continue
        for side in sorted(pieces_dir(config, base_dir, name).glob("*.json")):
            try:
                rec = json.loads(side.read_text())
            except (OSError, ValueError):
                continue
            if (rec.get("summary") or {}).get("rejected"):
                out.setdefault(name, set()).update(rec.get("runs", []))
    return out
