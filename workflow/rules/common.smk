# Config validation, run discovery and the input functions every stage uses.

import os
import re
import sys

# statsmodels' adfuller is ~10x slower with multi-threaded OpenBLAS on 2 cores; jobs run in
# parallel already, so each job's BLAS gets one thread
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from snakemake.exceptions import WorkflowError

from wavetime.config import (
    check_reader_settings,
    check_references,
    discover_runs,
    drop_null_entries,
    multi_run,
    reader_params as _reader_params,
    refused_runs,
    resolve_dataset_defaults,
    validate_config,
)
from wavetime.errors import WavetimeInputError
from wavetime.io import run_name
from wavetime.pipeline.batch import BATCH_TABLES, batches_of, ingest_records
from wavetime.meta import config_hash


# where the config came from, for error messages: Snakemake's own record of the config files
# (config/config.yaml, then every --configfile merged over it, or only those with
# --replace-workflow-config)
def _shown(path):
    rel = os.path.relpath(path)
    return path if rel.startswith("..") else rel


_given = [_shown(str(p)) for p in workflow.overwrite_configfiles]
_CONFIG_SOURCE = " + ".join(
    _given
    if workflow.config_settings.replace_workflow_config and _given
    else ["config/config.yaml", *_given]
)

# an entry set to null in a --configfile removes a shipped one (a data set, a platoon
# calibration set, ...; see README)
_REMOVED = drop_null_entries(config)

# one validation, against config/schema/config.schema.yaml (JSON schema, draft 2020-12), with
# messages that name the key and the config file; then the sections that name a removed
# data set are pointed at the data sets present (one line each)
try:
    validate_config(
        config,
        workflow.source_path("../../config/schema/config.schema.yaml"),
        _CONFIG_SOURCE,
    )
    # relative data set paths are relative to the working directory (-d), as rule inputs are
    RUNS = discover_runs(config, os.getcwd(), _CONFIG_SOURCE, check_refs=False)
    _refused = refused_runs(config, os.getcwd())
    for _note in resolve_dataset_defaults(
        config, RUNS, _REMOVED.get("datasets", []), _refused
    ):
        print(f"wavetime: note: {_note}", file=sys.stderr)
    check_references(config, RUNS, _CONFIG_SOURCE)
    check_reader_settings(config, _CONFIG_SOURCE)
except WavetimeInputError as exc:
    raise WorkflowError(f"wavetime: error: {exc}") from None


def _canonical(obj):
    """Key-sorted copy: Snakemake compares params by their repr, so the order of keys in a
    config file must not matter (only values trigger reruns)."""
    if isinstance(obj, dict):
        return {k: _canonical(obj[k]) for k in sorted(obj)}
    if isinstance(obj, list):
        return [_canonical(v) for v in obj]
    return obj


_sorted_config = _canonical(dict(config))
config.clear()
config.update(_sorted_config)

R = config["results_dir"]
DATASETS = sorted(RUNS)


wildcard_constraints:
    dataset="|".join(DATASETS),
    run="[^/]+",
    table="table[12]",


MODEL_FIGURES = ["fig09", "fig10", "fig11", "fig12", "fig13", "fig14"]


# Batching (docs/DESIGN.md): steps 1-5 run `batch_size` runs per job (batch.smk), on a
# cluster too (one SLURM job per batch). The per-run rules left (sensitivity_run,
# trajectory_calibration) share the group "spine": `--group-components spine=N`
# (workflow/profiles/slurm) merges N of them into one SLURM job.
BATCH_SIZE = int(config.get("batch_size", 250))


def raw_file(wildcards):
    """The raw file of one run."""
    return RUNS[wildcards.dataset][wildcards.run]


def runs_of(dataset):
    return sorted(RUNS[dataset])


def runs_by_file(dataset):
    """{raw file: [runs]} of a data set (a file of many runs, wavetime.config.multi_run,
    lists its pieces)."""
    files = {}
    for run in runs_of(dataset):
        files.setdefault(RUNS[dataset][run], []).append(run)
    return files


def _batches(dataset):
    """Batches of a data set's runs; those of a data set of many runs per file never span
    two files (each file's ingest job writes its batches' bundles)."""
    if not multi_run(config, dataset):
        return batches_of(runs_of(dataset), BATCH_SIZE)
    files = runs_by_file(dataset)
    return [b for f in sorted(files) for b in batches_of(files[f], BATCH_SIZE)]


BATCHES = {ds: _batches(ds) for ds in DATASETS}
BATCH_OF = {ds: {r: k for k, b in enumerate(BATCHES[ds]) for r in b} for ds in DATASETS}


# Steps 2-5 write one batch table per step and batch (wavetime.pipeline.batch_tables):
# {R}/{dataset}/batches/{step}/{k}.parquet, step one of BATCH_TABLES.values(); a track data
# set's canonical bundles are batches/canonical/{k}.parquet (docs/DESIGN.md, "Batching")


def batch_table(step, dataset, k):
    return f"{R}/{dataset}/batches/{step}/{k}.parquet"


def batch_tables(step, dataset):
    """A step's batch tables of a data set, in batch (= run) order."""
    return [batch_table(step, dataset, k) for k in range(len(BATCHES[dataset]))]


def run_batch_table(step, dataset, run):
    """The batch table of a step that holds one run."""
    return batch_table(step, dataset, BATCH_OF[dataset][run])


def canonical_inputs(dataset):
    """Every run's canonical table of a data set, as few files as there are: the bundles of a
    track data set, the per-run tables otherwise (wavetime.pipeline.batch.read_canonical).
    """
    if multi_run(config, dataset):
        return batch_tables("canonical", dataset)
    return per_run("{R}/{dataset}/canonical/{run}.parquet", dataset)


def counted(paths_of, datasets):
    """Files of several data sets in one flat list, and [[dataset, count], ...] to cut it
    back (wavetime.pipeline.batch_tables.by_dataset)."""
    lists = [(d, paths_of(d)) for d in datasets]
    return [f for _, fs in lists for f in fs], [[d, len(fs)] for d, fs in lists]


def pair_table_inputs(datasets):
    """The canonical tables and tau~ batch tables of data sets, for
    wavetime.pipeline.batch.read_pair_tables: (canon, canon_counts, wtt, wtt_counts)."""
    canon, canon_counts = counted(canonical_inputs, datasets)
    wtt, wtt_counts = counted(lambda d: batch_tables("wave_travel_time", d), datasets)
    return canon, canon_counts, wtt, wtt_counts


def per_run(pattern, dataset):
    """Expand a per-run output pattern over all runs of a dataset."""
    return [pattern.format(R=R, dataset=dataset, run=r) for r in runs_of(dataset)]


def reader_params(dataset, run):
    """Everything the reader of one run file needs (wavetime.config.reader_params)."""
    return _reader_params(config, dataset, run)


def batch_reader_params(dataset, runs):
    """The reader parameters of a batch, compactly (wavetime.pipeline.batch.reader_of gives
    each run's): the data set's, and the OpenACC time windows of the batch's runs."""
    windows = config["datasets"][dataset].get("time_windows_s", {})
    if config["datasets"][dataset]["format"] != "openacc":
        windows = {}
    return {
        "base": reader_params(dataset, None),
        "windows": {r: windows[r] for r in runs if windows.get(r) is not None},
    }


def spine_outputs():
    """Steps 1-5 of every data set (the `spine` target)."""
    out = []
    for ds in DATASETS:
        out += [
            f"{R}/{ds}/newell.parquet",
            f"{R}/{ds}/adf.parquet",
            f"{R}/{ds}/vasicek.parquet",
        ]
        out += batch_tables("wave_travel_time", ds)
    return out


def table_outputs():
    """Tables 1-2 of the tables that name a data set (the `tables` target)."""
    out = []
    for table, names in config["tables"].items():
        if names:
            out += [f"{R}/tables/{table}.parquet", f"{R}/tables/{table}.png"]
        else:
            print(
                f"wavetime: note: tables.{table} names no data set: {table} is skipped",
                file=sys.stderr,
            )
    return out


def _rejection_summary():
    """The end-of-run lines: per data set, runs read, kept, excluded by reason."""
    from wavetime.io import rejection_summary

    records = {}
    for ds in DATASETS:
        recs = ingest_records([p for p in canonical_inputs(ds) if os.path.exists(p)])
        if recs:
            records[ds] = recs
    lines = rejection_summary(records)
    if lines:
        print("wavetime: input summary (runs read at ingest):", file=sys.stderr)
        for line in lines:
            print(f"wavetime:   {line}", file=sys.stderr)


onsuccess:
    _rejection_summary()


onerror:
    _rejection_summary()


def all_outputs():
    out = []
    for ds in DATASETS:
        out += [
            f"{R}/{ds}/newell.parquet",
            f"{R}/{ds}/adf.parquet",
            f"{R}/{ds}/vasicek.parquet",
        ]
        out += batch_tables("wave_travel_time", ds)
    for table, names in config["tables"].items():
        if names:
            out += [f"{R}/tables/{table}.parquet", f"{R}/tables/{table}.png"]
            out += [
                f"{R}/tables/sensitivity_{table}.parquet",
                f"{R}/figures/sensitivity_{table}.png",
            ]
    out += expand(
        f"{R}/figures/{{fig}}.{{ext}}", fig=SPINE_FIGURES, ext=["png", "parquet"]
    )
    out += [f"{R}/figures/newell_landscape.png"]
    out += expand(
        f"{R}/figures/{{fig}}.{{ext}}", fig=MODEL_FIGURES, ext=["png", "parquet"]
    )
    out += [f"{R}/tables/table3.parquet", f"{R}/tables/table3.png"]
    if config["tables"].get("table1") and config["tables"].get("table2"):
        out += [f"{R}/tables/scorecard.parquet", f"{R}/tables/scorecard.png"]
    out += [f"{R}/{ds}/newell_identifiability.parquet" for ds in DATASETS]
    out += [f"{R}/figures/ou_by_interval.png", f"{R}/figures/ou_by_interval.parquet"]
    return out


def newell_params():
    n = config["newell"]
    return {
        "tau_bounds_s": n["tau_bounds_s"],
        "w_bounds_mps": n["w_bounds_mps"],
        "vmax_mps": n.get("vmax_mps"),
        "n_starts": n["n_starts"],
        "ga": n["ga"],
        "seed": config["seed"],
    }


def fig_run_inputs(fig):
    ref = config["figures"][fig]
    return {
        "canon": f"{R}/{ref['dataset']}/canonical/{ref['run']}.parquet",
        "wtt": run_batch_table("wave_travel_time", ref["dataset"], ref["run"]),
    }


def ngsim_input():
    path = (config["bottleneck"].get("ngsim") or {}).get("path")
    return [path] if path else []


def pset_runs(pset):
    s = config["platoon_calibration"]["sets"][pset]
    runs = s.get("runs") or runs_of(s["dataset"])
    return [f"{R}/{s['dataset']}/canonical/{r}.parquet" for r in runs]
