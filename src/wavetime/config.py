"""Configuration checking and run discovery for the pipeline.

The workflow validates its config with :func:`validate_config` (JSON schema
``config/schema/config.schema.yaml``, draft-07, ``additionalProperties: false``) and then
enumerates the runs of every dataset with :func:`discover_runs`. Both raise
:class:`~wavetime.errors.WavetimeInputError` with one line naming the key, what was found
and what was expected — a misspelt key gets the closest valid name suggested.
"""

from __future__ import annotations

import difflib
import glob
import os
import re
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import jsonschema
import yaml

from .errors import WavetimeInputError
from .io import run_name


def _key_path(parts: Any) -> str:
    return ".".join(str(p) for p in parts) or "<top level>"


def _schema_at(schema: Mapping[str, Any], root: Mapping[str, Any]) -> Mapping[str, Any]:
    ref = schema.get("$ref")
    if ref and ref.startswith("#/"):
        node: Any = root
        for part in ref[2:].split("/"):
            node = node[part]
        return node
    return schema


def validate_config(
    config: Mapping[str, Any], schema_path: str | os.PathLike[str], source: str = "config"
) -> None:
    """Validate ``config`` against the JSON schema, with one-line messages.

    Parameters
    ----------
    config
        The loaded configuration mapping.
    schema_path
        Path to the YAML/JSON draft-07 schema.
    source
        Name of the config file(s), for the message.

    Raises
    ------
    WavetimeInputError
        On the first (most relevant) violation: misspelt/unknown key (with suggestion),
        missing required key, wrong type or out-of-range value.
    """
    with open(schema_path) as fh:
        schema = yaml.safe_load(fh)
    validator = jsonschema.validators.validator_for(schema)(schema)
    errors = sorted(validator.iter_errors(dict(config)), key=lambda e: (len(e.path), str(e.path)))
    if not errors:
        return
    err = errors[0]
    where = f"key '{_key_path(err.path)}'" if err.path else "top level"
    if err.validator == "additionalProperties":
        here = err.schema if isinstance(err.schema, Mapping) else {}
        allowed = list(_schema_at(here, schema).get("properties", {}))
        given = err.instance if isinstance(err.instance, Mapping) else {}
        extra = sorted(set(given) - set(allowed))
        bad = extra[0] if extra else "?"
        close = difflib.get_close_matches(bad, allowed, n=1)
        hint = f" (did you mean '{close[0]}'?)" if close else ""
        full = _key_path([*err.path, bad])
        raise WavetimeInputError(
            f"{source}: key '{full}': found an unknown key{hint}; expected one of {allowed}"
        )
    if err.validator == "required":
        missing = re.findall(r"'([^']+)' is a required property", err.message)
        name = missing[0] if missing else err.message
        raise WavetimeInputError(
            f"{source}: {where}: found no '{name}'; expected the required key '{name}'"
        )
    if err.validator == "type":
        raise WavetimeInputError(
            f"{source}: {where}: found {err.instance!r} ({type(err.instance).__name__}); "
            f"expected type {err.validator_value}"
        )
    if err.validator == "enum":
        raise WavetimeInputError(
            f"{source}: {where}: found {err.instance!r}; expected one of {err.validator_value}"
        )
    raise WavetimeInputError(f"{source}: {where}: found {err.instance!r}; expected {err.message}")


def discover_runs(
    config: Mapping[str, Any],
    base_dir: str | os.PathLike[str] = ".",
    source: str = "config",
    check_refs: bool = True,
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
    check_refs
        Also check the tables, figures and model sections' references
        (:func:`check_references`).

    Returns
    -------
    dict
        ``{dataset: {run: path}}``, runs sorted by name, each named by
        :func:`wavetime.io.run_name` (the rule the readers use for the ``run`` column);
        paths as written in the config joined with the file name (relative paths stay
        relative).

    Raises
    ------
    WavetimeInputError
        A dataset path that does not exist, a pattern that matches no file, two files that
        map to the same run name, or a table/figure naming an unknown dataset or run.
    """
    base = Path(base_dir)
    out: dict[str, dict[str, str]] = {}
    for name, ds in config["datasets"].items():
        folder = Path(ds["path"])
        resolved = folder if folder.is_absolute() else base / folder
        if not resolved.is_dir():
            raise WavetimeInputError(
                f"{source}: key 'datasets.{name}.path': found '{ds['path']}', which does not "
                f"exist or is not a folder; expected a folder of run files"
            )
        files = sorted(glob.glob(str(resolved / ds["pattern"])))
        files = [f for f in files if os.path.isfile(f)]
        if not files:
            raise WavetimeInputError(
                f"{source}: key 'datasets.{name}.pattern': found no file matching "
                f"'{ds['pattern']}' in '{ds['path']}'; expected at least one run file"
            )
        runs: dict[str, str] = {}
        if multi_run(config, name):
            # a track file holds many runs (its leader-follower pieces), and so does a run
            # file whose pieces are kept (keep_pieces: all): listed once, cached
            cache = _pieces_dir(config, base, name)
            for f in files:
                reader = reader_params(config, name, run_name(f))
                for run in track_runs_cached(
                    f, ds["format"], reader["limits"], cache, reader["options"]
                ):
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
    if check_refs:
        check_references(config, out, source)
    return out


#: formats whose file is a road section of many vehicles, cut into leader-follower runs
TRACK_FORMATS = ("ngsim", "highd")

#: OpenACC keys of a data set entry that are reader options
OPENACC_OPTIONS = ("position_method", "latlon_unit", "max_jump_m", "max_position_gap_s", "vehicles")


def _pieces_dir(config: Mapping[str, Any], base: Path, dataset: str) -> Path:
    """``{results_dir}/.pieces/{dataset}``: the sidecars of :func:`track_runs_cached`."""
    root = Path(config.get("results_dir", "results"))
    return (root if root.is_absolute() else base / root) / ".pieces" / dataset


def multi_run(config: Mapping[str, Any], dataset: str) -> bool:
    """Whether a data set's files each hold many runs, listed when the DAG is built: a track
    format (its leader-follower pieces), or ``keep_pieces: all`` (the pieces of each run
    cut at position jumps or leader changes, :func:`wavetime.io.validate_canonical`)."""
    ds = config["datasets"][dataset]
    if ds["format"] in TRACK_FORMATS:
        return True
    merged = dict(config.get("reader") or {}) | dict(ds.get("reader") or {})
    return merged.get("keep_pieces", "longest") == "all"


def reader_params(config: Mapping[str, Any], dataset: str, run: str | None) -> dict[str, Any]:
    """Everything the reader of one run file needs (so a change reruns exactly that ingest):
    ``reader.*`` with the data set's own ``reader: {...}`` over it (:func:`reader_settings`),
    the OpenACC keys of the data set and the run's ``time_windows_s`` entry.

    Returns
    -------
    dict
        ``format, limits, options, on_bad_input``.
    """
    ds = config["datasets"][dataset]
    limits, reader_opts, on_bad_input = reader_settings(config, dataset)
    opts: dict[str, Any] = {}
    if ds["format"] == "openacc":
        opts = {k: ds[k] for k in OPENACC_OPTIONS if k in ds}
        window = (ds.get("time_windows_s") or {}).get(run)
        if window is not None:
            opts["time_window_s"] = window
    opts.update(reader_opts)
    return {"format": ds["format"], "limits": limits, "options": opts, "on_bad_input": on_bad_input}


def _sha256(path: str | os.PathLike[str]) -> str:
    import hashlib

    h = hashlib.sha256()
    with open(path, "rb") as fh:
        for block in iter(lambda: fh.read(1 << 22), b""):
            h.update(block)
    return h.hexdigest()


def track_runs_cached(
    path: str | os.PathLike[str],
    fmt: str,
    limits: Mapping[str, Any],
    cache_dir: str | os.PathLike[str],
    options: Mapping[str, Any] | None = None,
) -> list[str]:
    """The runs of a file of many runs (:func:`multi_run`), cached in a sidecar.

    Reading an NGSIM or highD file and cutting it into pieces takes seconds
    (:func:`wavetime.pipeline.batch.track_runs`); the workflow needs the run names every
    time it builds its DAG. They are kept in ``{cache_dir}/{file name}.json`` with the
    file's size, mtime and SHA-256 and the reader limits and options that cut it: the same
    size and mtime (and limits, options) reuse the list; a changed mtime with the same size
    is checked by the hash (a touch reuses it); anything else lists the pieces again.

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
    options
        The reader options of a run-file format (``keep_pieces``, ``split_at_jumps``, ...).

    Returns
    -------
    list of str
        The run names, sorted.
    """
    import json

    from .meta import _jsonable, atomic_path
    from .pipeline.batch import track_runs

    st = os.stat(path)
    key = {"format": fmt, "limits": _jsonable(dict(limits)), "size": st.st_size}
    if options:
        key["options"] = _jsonable(dict(options))
    side = Path(cache_dir) / f"{Path(path).name}.json"
    old: dict[str, Any] = {}
    if side.is_file():
        try:
            old = json.loads(side.read_text())
        except (OSError, ValueError):
            old = {}
    same = bool(old) and all(old.get(k) == v for k, v in key.items())
    if same and old.get("mtime_ns") == st.st_mtime_ns:
        return list(old["runs"])
    digest = _sha256(path)
    if same and old.get("sha256") == digest:
        runs = list(old["runs"])
        summary = old.get("summary", {})
    else:
        runs, summary = track_runs(Path(path), fmt, limits, options)
    record = key | {"mtime_ns": st.st_mtime_ns, "sha256": digest, "runs": runs}
    record["summary"] = summary
    with atomic_path(side) as tmp:
        tmp.write_text(json.dumps(record, sort_keys=True))
    return runs


def check_references(
    config: Mapping[str, Any], out: Mapping[str, Mapping[str, str]], source: str = "config"
) -> None:
    """Every data set and run named by ``tables``, ``figures``, ``ssa``, the calibrations.

    Raises
    ------
    WavetimeInputError
        A reference to an unknown data set or run, naming the key.
    """
    for table, names in (config.get("tables") or {}).items():
        for n in names:
            if n not in out:
                raise WavetimeInputError(
                    f"{source}: key 'tables.{table}': found dataset '{n}'; expected one of "
                    f"{sorted(out)}"
                )
    refs: list[tuple[str, Any]] = [
        (f"figures.{k}", v) for k, v in (config.get("figures") or {}).items()
    ]
    refs += [(f"ssa.{k}", v) for k, v in (config.get("ssa") or {}).items()]
    refs += [
        (f"platoon_calibration.sets.{k}", v)
        for k, v in ((config.get("platoon_calibration") or {}).get("sets") or {}).items()
    ]
    refs += [
        (
            "trajectory_calibration.datasets",
            (config.get("trajectory_calibration") or {}).get("datasets", []),
        )
    ]
    for key, ref in refs:
        if isinstance(ref, Mapping) and "dataset" in ref:
            if ref["dataset"] not in out:
                raise WavetimeInputError(
                    f"{source}: key '{key}.dataset': found '{ref['dataset']}'; "
                    f"expected one of {sorted(out)}"
                )
            wanted = [ref["run"]] if "run" in ref else list(ref.get("runs", []))
            for run in wanted:
                if run not in out[ref["dataset"]]:
                    raise WavetimeInputError(
                        f"{source}: key '{key}.run': found '{run}'; expected a run of "
                        f"dataset '{ref['dataset']}': {sorted(out[ref['dataset']])[:5]}…"
                    )
        elif isinstance(ref, list):
            for n in ref:
                if isinstance(n, str) and n not in out:
                    raise WavetimeInputError(
                        f"{source}: key '{key}': found '{n}'; expected one of {sorted(out)}"
                    )


#: keys whose entries are named and can be removed with ``null`` in a --configfile
NULLABLE_ENTRIES = (
    ("datasets",),
    ("platoon_calibration", "sets"),
    ("bottleneck", "cases"),
    ("sensitivity", "adf_variants"),
)


def drop_null_entries(config: dict[str, Any]) -> dict[str, list[str]]:
    """Remove the entries set to ``null`` (a --configfile removing a shipped entry), in place.

    Snakemake merges a --configfile over ``config/config.yaml``, so ``hefei: null`` is the
    way to remove a shipped data set; the same holds for ``platoon_calibration.sets``,
    ``bottleneck.cases``, ``sensitivity.adf_variants`` and a data set's
    ``time_windows_s``. Returns ``{"datasets": [removed names], ...}`` (dotted keys).
    """
    removed: dict[str, list[str]] = {}
    for path in NULLABLE_ENTRIES:
        node: Any = config
        for part in path:
            node = node.get(part) if isinstance(node, Mapping) else None
        if not isinstance(node, dict):
            continue
        gone = sorted(k for k, v in node.items() if v is None)
        for k in gone:
            del node[k]
        if gone:
            removed[".".join(path)] = gone
    for ds in (config.get("datasets") or {}).values():
        windows = ds.get("time_windows_s") if isinstance(ds, dict) else None
        if isinstance(windows, dict):
            for k in [k for k, v in windows.items() if v is None]:
                del windows[k]
    return removed


def refused_runs(
    config: Mapping[str, Any], base_dir: str | os.PathLike[str] = "."
) -> dict[str, set[str]]:
    """The runs that stand for a file the reader refused when its pieces were listed
    (:func:`track_runs_cached`'s sidecars, ``summary.rejected``), per data set of many
    runs per file (:func:`multi_run`): they will be empty, excluded or stopped at ingest."""
    import json

    out: dict[str, set[str]] = {}
    for name in config["datasets"]:
        if not multi_run(config, name):
            continue
        for side in sorted(_pieces_dir(config, Path(base_dir), name).glob("*.json")):
            try:
                rec = json.loads(side.read_text())
            except (OSError, ValueError):
                continue
            if (rec.get("summary") or {}).get("rejected"):
                out.setdefault(name, set()).update(rec.get("runs", []))
    return out


def resolve_dataset_defaults(
    config: dict[str, Any],
    runs: Mapping[str, Mapping[str, str]],
    removed: Sequence[str],
    avoid: Mapping[str, set[str]] | None = None,
) -> list[str]:
    """Point the sections that name a data set at the data sets present, in place.

    A reference to a data set that the config removed (``datasets.X: null``) is a
    shipped default, not the user's choice: it is replaced by the data sets present, and
    one line says so. ``tables.*`` and ``figures.pair_datasets`` keep the present data sets
    they name (a table left empty is skipped); ``figures.fig03/fig08`` and ``ssa.leader``
    take the first run of the first data set of Table 1 (else the first data set);
    ``ssa.fit_datasets`` and ``trajectory_calibration.datasets`` that data set; a
    ``platoon_calibration`` set on a removed data set is dropped, and with none left one
    set is made on the first OpenACC data set (a platoon; else the first data set). A
    reference to a data set that was never defined is left for :func:`check_references`.
    A run in ``avoid`` (:func:`refused_runs`: a refused file) is not picked while the data
    set has another.

    Returns
    -------
    list of str
        One note per changed key (``"ssa.fit_datasets: [hefei] -> [mine] (...)"``).
    """
    gone = set(removed)
    skip = avoid or {}

    def first_run(d: str) -> str:
        names = sorted(runs[d])
        return next((r for r in names if r not in skip.get(d, set())), names[0])

    present = sorted(runs)
    if not gone or not present:
        return []
    notes: list[str] = []
    why = "the data set(s) it named were removed"

    def stale(names: Sequence[Any]) -> bool:
        return any(isinstance(n, str) and n in gone for n in names)

    tables = config.get("tables") or {}
    t1 = [d for d in tables.get("table1") or [] if d in runs]
    first = (t1 or present)[0]
    platoon = next((d for d in present if config["datasets"][d].get("format") == "openacc"), first)
    for name, names in list(tables.items()):
        if stale(names):
            kept = [d for d in names if d not in gone]
            tables[name] = kept
            notes.append(
                f"tables.{name}: {names} -> {kept} ({why}"
                + ("; the table is skipped)" if not kept else ")")
            )
    figures = config.get("figures") or {}
    for key in ("fig03", "fig08"):
        ref = figures.get(key)
        if isinstance(ref, Mapping) and ref.get("dataset") in gone:
            new = {"dataset": first, "run": first_run(first)}
            figures[key] = new
            notes.append(f"figures.{key}: {dict(ref)} -> {new} ({why})")
    pair = figures.get("pair_datasets")
    if isinstance(pair, list) and stale(pair):
        kept = [d for d in pair if d not in gone] or present
        figures["pair_datasets"] = kept
        notes.append(f"figures.pair_datasets: {pair} -> {kept} ({why})")
    ssa = config.get("ssa") or {}
    fit = ssa.get("fit_datasets")
    if isinstance(fit, list) and stale(fit):
        kept = [d for d in fit if d not in gone] or [first]
        ssa["fit_datasets"] = kept
        notes.append(f"ssa.fit_datasets: {fit} -> {kept} ({why})")
    leader = ssa.get("leader")
    if isinstance(leader, Mapping) and leader.get("dataset") in gone:
        d = (ssa.get("fit_datasets") or [first])[0]
        new = {"dataset": d, "run": first_run(d)}
        ssa["leader"] = new
        notes.append(f"ssa.leader: {dict(leader)} -> {new} ({why})")
    pc = config.get("platoon_calibration") or {}
    sets = pc.get("sets")
    if isinstance(sets, dict):
        dropped = sorted(k for k, v in sets.items() if v.get("dataset") in gone)
        for k in dropped:
            del sets[k]
        if dropped:
            if not sets:
                sets[platoon] = {"dataset": platoon}
            notes.append(
                f"platoon_calibration.sets: dropped {dropped} ({why}); sets now {sorted(sets)}"
            )
    tc = config.get("trajectory_calibration") or {}
    tds = tc.get("datasets")
    if isinstance(tds, list) and stale(tds):
        kept = [d for d in tds if d not in gone] or [first]
        tc["datasets"] = kept
        notes.append(f"trajectory_calibration.datasets: {tds} -> {kept} ({why})")
    return notes


#: data set ``reader:`` keys that are reader options, not :class:`~wavetime.io.ReaderLimits`
READER_OPTION_KEYS = ("split_at_jumps", "time_column", "keep_pieces")


def reader_settings(
    config: Mapping[str, Any], dataset: str
) -> tuple[dict[str, Any], dict[str, Any], str]:
    """The reader settings of one data set: ``reader.*`` with ``datasets.X.reader`` over it.

    Returns
    -------
    (limits, options, on_bad_input)
        ``limits``: :class:`~wavetime.io.ReaderLimits` fields (with ``dt_s``), ``options``:
        ``split_at_jumps``/``time_column``/``keep_pieces`` where set, ``on_bad_input``:
        stop | exclude.
    """
    merged = dict(config.get("reader") or {})
    merged.update(config["datasets"][dataset].get("reader") or {})
    on_bad_input = str(merged.pop("on_bad_input", "stop"))
    options = {k: merged.pop(k) for k in READER_OPTION_KEYS if k in merged}
    merged["dt_s"] = config["dt_s"]
    return merged, options, on_bad_input


def check_reader_settings(config: Mapping[str, Any], source: str = "config") -> None:
    """A backward move the readers accept must be one the wave equation accepts.

    ``wavetime.wave`` needs every leader step above ``-w dt`` (eq. 4 has a unique root);
    with ``max_backward_m`` below ``w_low dt`` (``newell.w_bounds_mps[0]``) every backward
    move that could stop a later step is caught at ingest, naming the file.

    Raises
    ------
    WavetimeInputError
        ``max_backward_m >= w_low * dt_s`` for some data set, naming the key.
    """
    from .io import ReaderLimits

    w_low = float(config["newell"]["w_bounds_mps"][0])
    limit = w_low * float(config["dt_s"])
    for name in sorted(config["datasets"]):
        limits, _, _ = reader_settings(config, name)
        back = float(limits.get("max_backward_m", ReaderLimits.max_backward_m))
        if back >= limit * (1 - 1e-9):
            own = "max_backward_m" in (config["datasets"][name].get("reader") or {})
            key = f"datasets.{name}.reader.max_backward_m" if own else "reader.max_backward_m"
            raise WavetimeInputError(
                f"{source}: key '{key}': found {back:g} m; expected less than "
                f"newell.w_bounds_mps[0] * dt_s = {limit:g} m (a larger backward step "
                "has no unique wave travel time, eq. 4)"
            )
