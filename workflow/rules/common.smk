# Config validation, run discovery and the input functions every stage uses.

import os

# statsmodels' adfuller is ~10x slower with multi-threaded OpenBLAS on 2 cores; jobs run in
# parallel already, so each job's BLAS gets one thread
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from snakemake.exceptions import WorkflowError

from wavetime.config import discover_runs, validate_config
from wavetime.errors import WavetimeInputError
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

# a dataset set to null in a --configfile removes a shipped one (see README)
config["datasets"] = {
    k: v for k, v in config.get("datasets", {}).items() if v is not None
}

# one validation, against config/schema/config.schema.yaml (JSON schema, draft 2020-12), with
# messages that name the key and the config file
try:
    validate_config(
        config,
        workflow.source_path("../../config/schema/config.schema.yaml"),
        _CONFIG_SOURCE,
    )
    RUNS = discover_runs(config, workflow.basedir, _CONFIG_SOURCE)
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


# Cluster batching: the per-run rules (ingest, newell_calibrate, wave_travel_time,
# stationarity, sensitivity_run, trajectory_calibration) share the group "spine"; on a
# cluster `--group-components spine=N` (set in workflow/profiles/slurm) merges N runs' chains
# into one job, so job overhead does not dominate with 1e4-1e5 pairs. Local runs ignore
# groups. (Snakemake reads group components only from the command line or a profile, after
# the Snakefile is parsed, so the batch size lives in the profile, not in config.yaml.)


def raw_file(wildcards):
    """The raw file of one run."""
    return RUNS[wildcards.dataset][wildcards.run]


def runs_of(dataset):
    return sorted(RUNS[dataset])


def per_run(pattern, dataset):
    """Expand a per-run output pattern over all runs of a dataset."""
    return [pattern.format(R=R, dataset=dataset, run=r) for r in runs_of(dataset)]


OPENACC_OPTIONS = [
    "position_method",
    "latlon_unit",
    "max_jump_m",
    "max_position_gap_s",
    "vehicles",
]


def reader_params(dataset, run):
    """Everything the reader of one run needs (so a change reruns exactly that ingest)."""
    ds = config["datasets"][dataset]
    limits = dict(config.get("reader", {}))
    on_bad_input = limits.pop("on_bad_input", "stop")
    limits["dt_s"] = config["dt_s"]
    opts = {}
    if ds["format"] == "openacc":
        opts = {k: ds[k] for k in OPENACC_OPTIONS if k in ds}
        window = ds.get("time_windows_s", {}).get(run)
        if window is not None:
            opts["time_window_s"] = window
    return {
        "format": ds["format"],
        "limits": limits,
        "options": opts,
        "on_bad_input": on_bad_input,
    }


def all_outputs():
    out = []
    for ds in DATASETS:
        out += [
            f"{R}/{ds}/newell.parquet",
            f"{R}/{ds}/adf.parquet",
            f"{R}/{ds}/vasicek.parquet",
        ]
        out += per_run("{R}/{dataset}/wave_travel_time/{run}.parquet", ds)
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
        "wtt": f"{R}/{ref['dataset']}/wave_travel_time/{ref['run']}.parquet",
    }


def ngsim_input():
    path = (config["bottleneck"].get("ngsim") or {}).get("path")
    return [path] if path else []


def pset_runs(pset):
    s = config["platoon_calibration"]["sets"][pset]
    runs = s.get("runs") or runs_of(s["dataset"])
    return [f"{R}/{s['dataset']}/canonical/{r}.parquet" for r in runs]
