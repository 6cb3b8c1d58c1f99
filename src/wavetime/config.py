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
from collections.abc import Mapping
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
    config: Mapping[str, Any], base_dir: str | os.PathLike[str] = ".", source: str = "config"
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
        for f in files:
            run = run_name(f)
            if run in runs:
                raise WavetimeInputError(
                    f"{source}: dataset '{name}': found two files for run '{run}' "
                    f"({runs[run]}, {f}); expected one file per run"
                )
            runs[run] = str(folder / Path(f).name)
        out[name] = runs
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
    return out
