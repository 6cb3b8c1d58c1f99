# Config validation, run discovery and the input functions every stage uses.

import os
import re
import sys

# statsmodels' adfuller is ~10x slower with multi-threaded OpenBLAS on 2 cores; jobs run in
# parallel already, so each job's BLAS gets one thread
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from snakemake.exceptions import WorkflowError

# the workflow layer alone: no science is imported to build the DAG
from wavetime.errors import WavetimeInputError
from wavetime.workflow import Settings, to_params
from wavetime.workflow.batching import dataset_batches
from wavetime.workflow.config import (
    check_reader_settings,
    check_references,
    drop_null_entries,
    resolve_dataset_defaults,
    validate_config,
)
from wavetime.workflow.discovery import discover_runs, multi_run, refused_runs, run_name
from wavetime.workflow.steps import (
    BATCH_STEPS,
    STEP_PRIORITY,
    adf_vasicek_step,
    batch_step_settings,
    newell_step,
    prediction_datasets,
    prediction_step,
    tau_models_dataset_step,
    trajectory_calibration_step,
    wave_travel_time_step,
)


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


def _list_file_runs(path, fmt, limits, options):
    """The pieces of a file of many runs whose cached list is stale: the reader is imported
    here, only then (it imports scipy)."""
    from wavetime.pipeline.batch import file_runs

    return file_runs(path, fmt, limits, options)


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
    RUNS = discover_runs(config, os.getcwd(), _CONFIG_SOURCE, _list_file_runs)
    _refused = refused_runs(config, os.getcwd())
    for _note in resolve_dataset_defaults(
        config,
        RUNS,
        _REMOVED.get("datasets", []),
        _refused,
        removed_sets=_REMOVED.get("platoon_calibration.sets", []),
    ):
        print(f"wavetime: note: {_note}", file=sys.stderr)
    check_references(config, RUNS, _CONFIG_SOURCE)
    check_reader_settings(config, _CONFIG_SOURCE)
except WavetimeInputError as exc:
    raise WorkflowError(f"wavetime: error: {exc}") from None

# every rule's params come from these settings, built once (wavetime.workflow.settings)
S = Settings.from_config(config)

R = S.results_dir
DATASETS = sorted(RUNS)


wildcard_constraints:
    dataset="|".join(DATASETS),
    run="[^/]+",
    table="table[12]",


MODEL_FIGURES = ["fig09", "fig10", "fig11", "fig12", "fig13", "fig14"]


# Batching (docs/DESIGN.md): steps 1-5 run `batch_size` runs per job (batch.smk), on a
# cluster too (one SLURM job per step and batch). The per-run rules left (sensitivity_run,
# trajectory_calibration) share the group "per_run": `--group-components per_run=N`
# (workflow/profiles/slurm) merges N of them into one SLURM job.
BATCH_SIZE = S.batch_size


def raw_file(wildcards):
    """The raw file of one run."""
    return RUNS[wildcards.dataset][wildcards.run]


def runs_of(dataset):
    return sorted(RUNS[dataset])


def runs_by_file(dataset):
    """{raw file: [runs]} of a data set (a file of many runs, wavetime.workflow.discovery.
    multi_run, lists its pieces)."""
    files = {}
    for run in runs_of(dataset):
        files.setdefault(RUNS[dataset][run], []).append(run)
    return files


# batches of every data set and each run's batch (wavetime.workflow.batching)
BATCHES, BATCH_OF = {}, {}
for _ds in DATASETS:
    BATCHES[_ds], BATCH_OF[_ds] = dataset_batches(
        RUNS[_ds], BATCH_SIZE, multi_run(config, _ds)
    )


# Steps 2-5 write one batch table per step and batch (wavetime.pipeline.batch_tables):
# {R}/{dataset}/batches/{step}/{k}.parquet, step one of BATCH_STEPS; a track data set's
# canonical bundles are batches/canonical/{k}.parquet (docs/DESIGN.md, "Batching")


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
    """Everything the reader of one run file needs (Settings.read_settings)."""
    return to_params(S.read_settings(dataset, run))


def batch_reader_params(dataset, runs):
    """The reader parameters of a batch, compactly (wavetime.pipeline.batch.reader_of gives
    each run's): the data set's, and the OpenACC time windows of the batch's runs."""
    ds = S.datasets[dataset]
    windows = ds.time_windows_s if ds.format == "openacc" else {}
    chosen = ds.vehicles_by_run if ds.format == "openacc" else {}
    out = {
        "base": reader_params(dataset, None),
        "windows": {r: list(windows[r]) for r in runs if windows.get(r) is not None},
    }
    vehicles = {r: list(chosen[r]) for r in runs if chosen.get(r) is not None}
    # only when set: the ingest's params (config_hash) are otherwise as before
    if vehicles:
        out["vehicles"] = vehicles
    return out


def analysis_outputs():
    """Steps 1-5 of the analysis of every data set (the `analysis` target)."""
    out = []
    for ds in DATASETS:
        out += [
            f"{R}/{ds}/newell.parquet",
            f"{R}/{ds}/adf.parquet",
            f"{R}/{ds}/vasicek.parquet",
        ]
        out += batch_tables("wave_travel_time", ds)
    return out


def table_names():
    """The tables of Tables 1-2 that name a data set (a table naming none is skipped)."""
    return [t for t, names in to_params(S.tables).items() if names]


def table_datasets(table):
    return list(getattr(S.tables, table))


def table_outputs():
    """Tables 1-2 of the tables that name a data set (the `tables` target)."""
    for table, names in to_params(S.tables).items():
        if not names:
            print(
                f"wavetime: note: tables.{table} names no data set: {table} is skipped",
                file=sys.stderr,
            )
    return [
        f"{R}/tables/{t}.{ext}" for t in table_names() for ext in ("parquet", "png")
    ]


def _file_summaries():
    """Per data set, the listing summaries of its files of many runs (the sidecars in
    {results_dir}/.pieces/{dataset}): pieces dropped as short, stationary pieces, faults
    left out, files that yield no run, the periods/locations of an NGSIM export."""
    import json
    from pathlib import Path

    from wavetime.workflow.discovery import pieces_dir

    out = {}
    for ds in DATASETS:
        folder = pieces_dir(config, os.getcwd(), ds)
        d = S.datasets[ds]
        names = {f.name for f in Path(d.path).glob(d.pattern)}
        recs = []
        for side in sorted(folder.glob("*.json")) if folder.is_dir() else []:
            name = side.name.removesuffix(".json")
            if name in names:
                try:
                    summary = json.loads(side.read_text()).get("summary") or {}
                except (OSError, ValueError):
                    continue
                recs.append({"file": name, **summary})
        if recs:
            out[ds] = recs
    return out


def _rejection_summary():
    """The end-of-run lines: per data set, runs read, kept, excluded by reason."""
    # after the run only: the readers' summary and the tables' metadata (pyarrow)
    from wavetime.io import rejection_summary
    from wavetime.pipeline.batch import ingest_records

    records = {}
    for ds in DATASETS:
        recs = ingest_records([p for p in canonical_inputs(ds) if os.path.exists(p)])
        if recs:
            records[ds] = recs
    lines = rejection_summary(records, _file_summaries())
    if lines:
        print("wavetime: input summary (runs read at ingest):", file=sys.stderr)
        for line in lines:
            print(f"wavetime:   {line}", file=sys.stderr)


onsuccess:
    _rejection_summary()


onerror:
    _rejection_summary()


def all_outputs():
    out = analysis_outputs() + table_outputs()
    for table in table_names():
        out += [
            f"{R}/tables/sensitivity_{table}.parquet",
            f"{R}/figures/sensitivity_{table}.png",
        ]
    out += expand(
        f"{R}/figures/{{fig}}.{{ext}}", fig=DATA_FIGURES, ext=["png", "parquet"]
    )
    out += [f"{R}/figures/newell_landscape.png"]
    out += expand(
        f"{R}/figures/{{fig}}.{{ext}}", fig=MODEL_FIGURES, ext=["png", "parquet"]
    )
    out += [f"{R}/tables/table3.parquet", f"{R}/tables/table3.png"]
    if S.tables.table1 and S.tables.table2:
        out += [f"{R}/tables/scorecard.parquet", f"{R}/tables/scorecard.png"]
    out += [f"{R}/{ds}/newell_identifiability.parquet" for ds in DATASETS]
    out += [f"{R}/figures/ou_by_interval.png", f"{R}/figures/ou_by_interval.parquet"]
    out += tau_models_outputs()
    out += prediction_outputs()
    return out


def prediction_outputs():
    """Issue 19: the prediction of each platoon data set (prediction.smk)."""
    out = []
    for ds in prediction_datasets(S):
        out += [
            f"{R}/{ds}/speed_sd_by_position.parquet",
            f"{R}/{ds}/platoon_scores.parquet",
            f"{R}/tables/prediction_{ds}.png",
            f"{R}/figures/prediction_{ds}.png",
        ]
    return out


def tau_models_outputs():
    """Issue 17: which process tau~ follows (tau_models.smk)."""
    out = [f"{R}/{ds}/tau_models.parquet" for ds in DATASETS]
    out += [
        f"{R}/figures/tau_{f}.{e}"
        for f in ("variogram", "steps")
        for e in ("png", "parquet")
    ]
    out += [f"{R}/tables/tau_which_process.{e}" for e in ("png", "parquet")]
    return out


def fig_run_inputs(fig):
    ref = getattr(S.figures, fig)
    return {
        "canon": f"{R}/{ref.dataset}/canonical/{ref.run}.parquet",
        "wtt": run_batch_table("wave_travel_time", ref.dataset, ref.run),
    }


def ngsim_input():
    path = S.bottleneck.ngsim.path
    return [path] if path else []


def pset_runs(pset):
    s = S.platoon_calibration.sets[pset]
    runs = s.runs or runs_of(s.dataset)
    return [f"{R}/{s.dataset}/canonical/{r}.parquet" for r in runs]


# the per-run batch rules of batch.smk: their names, outputs and inputs
def _rule_name(step, dataset, k):
    return f"{step}_{re.sub(r'[^A-Za-z0-9_]', '_', dataset)}_{k}"


def _paths(folder, dataset, runs):
    return [f"{R}/{dataset}/{folder}/{r}.parquet" for r in runs]


def _step_inputs(step, dataset, k, tracks):
    """What one step of batch k reads (BATCH_STEPS[step].reads): the canonical tables (or
    the bundle) and the batch tables of earlier steps."""
    out = {}
    for name in BATCH_STEPS[step].reads:
        if name != "canonical":
            out[name] = [batch_table(name, dataset, k)]
        elif tracks:
            out["bundle"] = [batch_table("canonical", dataset, k)]
        else:
            out["canonical"] = _paths("canonical", dataset, BATCHES[dataset][k])
    return out
