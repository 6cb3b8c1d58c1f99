"""Checking the config before the DAG is built: the schema, ``null`` entries, references.

The workflow validates its config with :func:`validate_config` (JSON schema
``config/schema/config.schema.yaml``, draft 2020-12, ``additionalProperties: false``), drops
the entries a ``--configfile`` set to ``null`` (:func:`drop_null_entries`), points the
sections that name a removed data set at the data sets present
(:func:`resolve_dataset_defaults`) and checks every reference to a data set or run
(:func:`check_references`) and the reader limits against the wave equation
(:func:`check_reader_settings`). Each raises :class:`~wavetime.errors.WavetimeInputError`
with one line naming the key, what was found and what was expected; a misspelt key gets
the closest valid name suggested.
"""

from __future__ import annotations

import difflib
import os
import re
from collections.abc import Mapping, Sequence
from typing import Any

from ..errors import WavetimeInputError
from .discovery import TRACK_FORMATS
from .settings import READER_LIMIT_DEFAULTS, Dataset, Reader, from_params, read_settings

__all__ = [
    "NULLABLE_ENTRIES",
    "check_reader_settings",
    "check_references",
    "drop_null_entries",
    "resolve_dataset_defaults",
    "validate_config",
]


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
        Path to the YAML/JSON schema (draft 2020-12).
    source
        Name of the config file(s), for the message.

    Raises
    ------
    WavetimeInputError
        On the first (most relevant) violation: misspelt/unknown key (with suggestion),
        missing required key, wrong type or out-of-range value.
    """
    # only the Snakefile validates (jobs import this package for its settings alone)
    import jsonschema  # lazy: only the Snakefile validates; jobs import the settings
    import yaml  # lazy: only the Snakefile validates; jobs import the settings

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


def resolve_dataset_defaults(
    config: dict[str, Any],
    runs: Mapping[str, Mapping[str, str]],
    removed: Sequence[str],
    avoid: Mapping[str, set[str]] | None = None,
    removed_sets: Sequence[str] = (),
) -> list[str]:
    """Point the sections that name a data set at the data sets present, in place.

    A reference to a data set that the config removed (``datasets.X: null``) is a
    shipped default, not the user's choice: it is replaced by the data sets present, and
    one line says so. ``tables.*`` and ``figures.pair_datasets`` keep the present data sets
    they name (a table left empty is skipped); ``figures.fig03/fig08`` and ``ssa.leader``
    take the first run of the first data set of Table 1 (else the first data set);
    ``ssa.fit_datasets`` and ``trajectory_calibration.datasets`` that data set; a
    ``platoon_calibration`` set on a removed data set is dropped, and with none left one
    set is made on the first OpenACC data set (a platoon; else the first data set), unless
    the config removed a set of that name (``removed_sets``: ``platoon_calibration.sets.X:
    null``), which then stays removed (Table 3 and Fig. 10 say there is no set). A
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

    def drop_gone(section: dict[str, Any], where: str, key: str, fallback: list[str]) -> None:
        """A list of data sets at ``where.key`` less the removed ones (``fallback`` if none)."""
        names = section.get(key)
        if isinstance(names, list) and stale(names):
            kept = [d for d in names if d not in gone] or fallback
            section[key] = kept
            notes.append(f"{where}.{key}: {names} -> {kept} ({why})")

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
    drop_gone(figures, "figures", "pair_datasets", present)
    ssa = config.get("ssa") or {}
    drop_gone(ssa, "ssa", "fit_datasets", [first])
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
            if not sets and platoon not in removed_sets:  # a set removed with null stays so
                sets[platoon] = {"dataset": platoon}
            notes.append(
                f"platoon_calibration.sets: dropped {dropped} ({why}); sets now {sorted(sets)}"
            )
    drop_gone(
        config.get("trajectory_calibration") or {}, "trajectory_calibration", "datasets", [first]
    )
    return notes


def check_reader_settings(config: Mapping[str, Any], source: str = "config") -> None:
    """A backward move the readers accept must be one the wave equation accepts, and
    ``platoon_vehicles`` is set only on a track format.

    ``wavetime.wave`` needs every leader step above ``-w dt`` (eq. 4 has a unique root);
    with ``max_backward_m`` below ``w_low dt`` (``newell.w_bounds_mps[0]``) every backward
    move that could stop a later step is caught at ingest, naming the file.

    Raises
    ------
    WavetimeInputError
        ``max_backward_m >= w_low * dt_s`` for some data set, or ``platoon_vehicles`` on a
        run-file format, naming the key.
    """
    w_low = float(config["newell"]["w_bounds_mps"][0])
    limit = w_low * float(config["dt_s"])
    reader = from_params(Reader, config.get("reader"))
    for name in sorted(config["datasets"]):
        rs = read_settings(reader, from_params(Dataset, config["datasets"][name]), config["dt_s"])
        if "platoon_vehicles" in rs.options and rs.format not in TRACK_FORMATS:
            raise WavetimeInputError(
                f"{source}: key 'datasets.{name}.reader.platoon_vehicles': found it on format "
                f"'{rs.format}'; expected it only on a track format {list(TRACK_FORMATS)} "
                "(a run file's platoon is its vehicles already)"
            )
        back = float(rs.limits.get("max_backward_m", READER_LIMIT_DEFAULTS["max_backward_m"]))
        if back >= limit * (1 - 1e-9):
            own = "max_backward_m" in (config["datasets"][name].get("reader") or {})
            key = f"datasets.{name}.reader.max_backward_m" if own else "reader.max_backward_m"
            raise WavetimeInputError(
                f"{source}: key '{key}': found {back:g} m; expected less than "
                f"newell.w_bounds_mps[0] * dt_s = {limit:g} m (a larger backward step "
                "has no unique wave travel time, eq. 4)"
            )
