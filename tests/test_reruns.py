"""Exact partial reruns: every leaf key of config/config.yaml, changed on a finished smoke run,
plans (``snakemake -n``) exactly the outputs that key can change.

What each key can change is written here by hand, from what each rule reads: ``NODES`` names
the outputs of each step, ``READS`` what each step reads (its inputs), and each row of
``KEYS`` the steps whose settings the key enters (their ``params``); the outputs a key can
change are those steps' outputs and everything downstream of them in ``READS``. None of it
is derived from the workflow's code: a rule whose ``params`` miss a setting (a stale output)
or carry one they do not need (a needless rerun) fails the test.
"""

from __future__ import annotations

import fnmatch
import json
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
import yaml
from dry_runs import dry_runs
from test_workflow import REPO, run_smoke

pytestmark = pytest.mark.slow

RESULTS = "results-smoke"
BOTH = ("hefei", "vicolungo")  # the smoke run's data sets; table1 pools hefei, table2 vicolungo
TABLE_OF = {"hefei": "table1", "vicolungo": "table2"}


def _per_dataset(name: str, *patterns: str) -> dict[str, tuple[str, ...]]:
    return {f"{name}/{d}": tuple(p.format(d=d) for p in patterns) for d in BOTH}


#: the outputs of each step (globs under results-smoke/)
NODES: dict[str, tuple[str, ...]] = {
    **_per_dataset("canonical", "{d}/canonical/*"),
    **_per_dataset("newell", "{d}/batches/newell/*"),
    **_per_dataset("newell.parquet", "{d}/newell.parquet"),
    **_per_dataset(
        "identifiability", "{d}/newell_identifiability.parquet", "{d}/newell_landscape.parquet"
    ),
    "newell_landscape.png": ("figures/newell_landscape.png",),
    **_per_dataset("wave_travel_time", "{d}/batches/wave_travel_time/*"),
    **_per_dataset("adf_vasicek", "{d}/batches/adf_vasicek/*"),
    **_per_dataset("adf_vasicek.parquet", "{d}/adf.parquet", "{d}/vasicek.parquet"),
    **_per_dataset("ou_robust", "{d}/batches/ou_robust/*"),
    **_per_dataset("ou_robust.parquet", "{d}/ou_robust.parquet"),
    **_per_dataset("ou_by_interval", "{d}/batches/ou_by_interval/*"),
    **_per_dataset("ou_by_interval.parquet", "{d}/ou_by_interval.parquet"),
    **_per_dataset("adequacy", "{d}/batches/adequacy/*"),
    **_per_dataset("adequacy.parquet", "{d}/adequacy.parquet"),
    **_per_dataset("sensitivity", "{d}/sensitivity/*"),
    **_per_dataset("traj", "{d}/stochastic_calibration/*"),
    "table1": ("tables/table1.*",),
    "table2": ("tables/table2.*",),
    "sensitivity_table1": ("tables/sensitivity_table1.*", "figures/sensitivity_table1.*"),
    "sensitivity_table2": ("tables/sensitivity_table2.*", "figures/sensitivity_table2.*"),
    "fig03": ("figures/fig03.*",),
    "fig08": ("figures/fig08.*",),
    "figs04-07": ("figures/fig0[4-7].*", "figures/pair_windows.parquet"),
    "fig_ou_by_interval": ("figures/ou_by_interval.*",),
    "fig09": ("figures/fig09.*",),
    "bottleneck_c": ("model/bottleneck_c.parquet",),
    "bottleneck_d": ("model/bottleneck_d.parquet",),
    "fig11": ("figures/fig11.*",),
    "fig14": ("figures/fig14.*", "model/ssa.parquet"),
    "platoon": ("model/platoon_calibration/*",),
    "table3": ("tables/table3.*",),
    "fig10": ("figures/fig10.*",),
    "fig12-13": ("figures/fig12.*", "figures/fig13.*"),
    "scorecard": ("tables/scorecard.*",),
    **_per_dataset("tau_models", "{d}/batches/tau_models/*"),
    **_per_dataset("tau_models.parquet", "{d}/tau_models.parquet"),
    **_per_dataset("tau_models_steps", "{d}/batches/tau_models_steps/*"),
    **_per_dataset("tau_models_steps.parquet", "{d}/tau_models_steps.parquet"),
    **_per_dataset(
        "tau_models_dataset",
        "{d}/tau_which_process.parquet",
        "{d}/tau_pooled.parquet",
        "{d}/tau_variogram.parquet",
        "{d}/tau_steps.parquet",
    ),
    "fig_tau_models": (
        "figures/tau_variogram.*",
        "figures/tau_steps.*",
        "tables/tau_which_process.*",
    ),
    # issue 19: the smoke run's one platoon data set (prediction.datasets: [vicolungo])
    "prediction/vicolungo": (
        "vicolungo/speed_sd_by_position.parquet",
        "vicolungo/platoon_scores.parquet",
        "vicolungo/prediction_growth.parquet",
        "vicolungo/prediction_params.parquet",
        "tables/prediction_vicolungo.*",
        "figures/prediction_vicolungo.*",
    ),
}


def _reads() -> dict[str, tuple[str, ...]]:
    """What each step reads (its rule's inputs), written from the rule files by hand."""
    out: dict[str, tuple[str, ...]] = {}
    for d in BOTH:
        canon, newell, wtt = f"canonical/{d}", f"newell/{d}", f"wave_travel_time/{d}"
        out |= {
            newell: (canon,),
            f"newell.parquet/{d}": (newell,),
            f"identifiability/{d}": (canon, newell),
            wtt: (canon, newell),
            f"adf_vasicek/{d}": (wtt,),
            f"adf_vasicek.parquet/{d}": (f"adf_vasicek/{d}",),
            f"ou_robust/{d}": (wtt, canon, newell),
            f"ou_robust.parquet/{d}": (f"ou_robust/{d}",),
            f"ou_by_interval/{d}": (wtt,),
            f"ou_by_interval.parquet/{d}": (f"ou_by_interval/{d}",),
            f"adequacy/{d}": (wtt,),
            f"adequacy.parquet/{d}": (f"adequacy/{d}",),
            f"sensitivity/{d}": (canon, newell),
            f"sensitivity_{TABLE_OF[d]}": (f"sensitivity/{d}",),
            TABLE_OF[d]: tuple(
                f"{n}/{d}" for n in ("adf_vasicek.parquet", "ou_robust.parquet", "adequacy.parquet")
            )
            + (f"newell.parquet/{d}",),
            f"tau_models/{d}": (wtt, canon, newell),
            f"tau_models.parquet/{d}": (f"tau_models/{d}",),
            f"tau_models_steps/{d}": (wtt, f"tau_models/{d}"),
            f"tau_models_steps.parquet/{d}": (f"tau_models_steps/{d}",),
            f"tau_models_dataset/{d}": (
                f"tau_models.parquet/{d}",
                f"tau_models_steps.parquet/{d}",
                wtt,
            ),
        }
    out |= {
        # the landscape figure shows the first data set's first pair
        "newell_landscape.png": ("identifiability/hefei",),
        "fig03": ("canonical/vicolungo",),
        "fig08": ("canonical/vicolungo", "wave_travel_time/vicolungo"),
        "figs04-07": tuple(f"{n}/{d}" for n in ("canonical", "wave_travel_time") for d in BOTH),
        "fig_ou_by_interval": tuple(
            f"{n}/{d}" for n in ("ou_by_interval.parquet", "ou_robust.parquet") for d in BOTH
        ),
        "fig11": ("bottleneck_c", "bottleneck_d"),
        "fig14": ("canonical/hefei",),  # ssa.fit_datasets and ssa.leader: hefei
        "platoon": ("canonical/vicolungo",),  # the one set: vicolungo
        "table3": ("platoon",),
        "fig10": ("platoon",),
        # trajectory_calibration.datasets of the smoke run: hefei
        "traj/hefei": ("canonical/hefei",),
        "fig12-13": ("traj/hefei", "canonical/hefei"),
        "fig_tau_models": tuple(f"tau_models_dataset/{d}" for d in BOTH),
        "prediction/vicolungo": (
            "canonical/vicolungo",
            "newell.parquet/vicolungo",
            "ou_robust.parquet/vicolungo",
            "tau_models.parquet/vicolungo",
        ),
        "scorecard": (
            "table1",
            "table2",
            "table3",
            "figs04-07",
            "fig09",
            "fig12-13",
            "fig14",
            # the dt diagnostic of Table 2's data sets, from their runs
            "canonical/vicolungo",
            "wave_travel_time/vicolungo",
            # the claim "xi is an OU process": every data set's model comparison
            *(f"tau_models.parquet/{d}" for d in BOTH),
            # the claim "the model reproduces oscillation growth" (Fig. 10)
            "prediction/vicolungo",
        ),
    }
    return out


READS = _reads()


def _expand(nodes: tuple[str, ...]) -> set[str]:
    out = set()
    for n in nodes:
        out |= {m for m in NODES if fnmatch.fnmatch(m, n)}
    assert out or not nodes, nodes
    return out


def downstream(nodes: tuple[str, ...]) -> set[str]:
    """The steps ``nodes`` and every step that reads one of them, transitively."""
    out = _expand(nodes)
    while True:
        more = {m for m, reads in READS.items() if m not in out and out & set(reads)}
        if not more:
            return out
        out |= more


@dataclass(frozen=True)
class Change:
    """Set the key to ``value`` (at ``at``, a dotted key of the smoke config, if given) and
    expect the outputs of ``steps`` (globs of NODES names, their settings' consumers) and
    of everything downstream of them."""

    value: Any
    steps: tuple[str, ...]
    at: str | None = None


@dataclass(frozen=True)
class Skip:
    reason: str


def _each(section: str, values: dict[str, Any], reads: tuple[str, ...]) -> dict[str, Change]:
    """One row per key of ``section``: changed to ``values[key]``, read by the steps ``reads``."""
    return {f"{section}.{k}": Change(v, reads) for k, v in values.items()}


_GA_KEYS = {
    "pop_size": 12,
    "generations": 9,
    "crossover_rate": 0.8,
    "mutation_rate": 0.3,
    "mutation_scale": 0.2,
    "elite": 1,
    "tournament": 2,
    "polish_evals": 40,
}
_PARAMS = {
    "vmax_mps": 25.0,
    "a_mps2": 0.8,
    "tau_s": 1.2,
    "sigma_tilde_s": 0.06,
    "s0_m": 2.5,
    "tau_tilde_max_s": 2.4,
}
_BOUNDS = {k: [0.05, v * 1.5] for k, v in _PARAMS.items()}
NOT_IN_SMOKE = "the data set is not in the smoke run; the same key is checked on hefei/vicolungo"
NEWELL_GA = ("newell/*", "fig14")  # the SSA comparison calibrates Newell with the same GA
ADF = ("adf_vasicek/*", "sensitivity/*", "fig14")
OSCILLATION = ("wave_travel_time/vicolungo", "ou_robust/vicolungo", "sensitivity/vicolungo")
MODEL_LENGTH = (
    "fig09",
    "bottleneck_*",
    "fig14",
    "platoon",
    "traj/*",
    "fig12-13",
    "prediction/*",
)

#: every leaf key of config/config.yaml: what it is changed to, and which steps read it
KEYS: dict[str, Change | Skip] = {
    "results_dir": Skip("every output moves to the new folder: a new run, not a rerun"),
    "seed": Change(
        9,
        (
            "newell/*",
            "table1",
            "table2",
            "fig09",
            "bottleneck_*",
            "fig14",
            "platoon",
            "traj/*",
            "sensitivity/*",
            "tau_models_dataset/*",  # the bootstraps of the tau~ model tables
        ),
    ),
    "dt_s": Change(
        0.2,
        (
            "canonical/*",
            "fig09",
            "bottleneck_*",
            "fig14",
            "platoon",
            "traj/*",
            "tau_models/*",
            "tau_models_steps/*",
            "tau_models_dataset/*",
        ),
    ),
    "batch_size": Change(500, ()),  # the same batches (3 runs): nothing to be done
    **_each(
        "reader",
        {
            "dt_tol_s": 0.002,
            "max_speed_mps": 80.0,
            "max_gap_s": 2.0,
            "min_duration_s": 25.0,
            "min_vehicles": 3,
            "on_bad_input": "exclude",
        },
        ("canonical/*",),
    ),
    "datasets.hefei.format": Change("tidy", ("canonical/hefei",)),
    "datasets.hefei.path": Skip("names another folder: other raw files, not a setting"),
    "datasets.hefei.pattern": Skip("names other raw files (the DAG's inputs), not a setting"),
    "datasets.hefei.segments": Change(
        "oscillation", ("wave_travel_time/hefei", "ou_robust/hefei", "sensitivity/hefei")
    ),
    "datasets.vicolungo.format": Change("tidy", ("canonical/vicolungo",)),
    "datasets.vicolungo.path": Skip("names another folder: other raw files, not a setting"),
    "datasets.vicolungo.pattern": Skip("names other raw files (the DAG's inputs), not a setting"),
    "datasets.vicolungo.position_method": Change("speed", ("canonical/vicolungo",)),
    "datasets.vicolungo.segments": Change("none", OSCILLATION),
    "datasets.vicolungo.time_windows_s.JRC-VC_280219_part3": Change(
        [0.0, 170.0], ("canonical/vicolungo",)
    ),
    **{
        f"datasets.zalazone.{k}": Skip(NOT_IN_SMOKE)
        for k in ("format", "path", "pattern", "position_method", "segments")
    },
    "datasets.zalazone.latlon_unit": Change(
        "deg", ("canonical/vicolungo",), at="datasets.vicolungo.latlon_unit"
    ),
    "newell.tau_bounds_s": Change([0.2, 3.0], NEWELL_GA),
    "newell.w_bounds_mps": Change([2.5, 8.0], NEWELL_GA),
    "newell.vmax_mps": Change(30.0, (*NEWELL_GA, "identifiability/*")),
    "newell.n_starts": Change(3, NEWELL_GA),
    **_each("newell.ga", _GA_KEYS, NEWELL_GA),
    "newell.pool_w": Change(True, ("newell/*",)),
    "newell.w_profile_points": Change(31, ("newell/*",)),
    "newell.landscape.tau_s": Change([0.1, 3.0, 10], ("identifiability/*",)),
    "newell.landscape.w_mps": Change([1.0, 10.0, 8], ("identifiability/*",)),
    # only the data sets cut into oscillation intervals read them (vicolungo)
    "segments.min_drop_mps": Change(2.5, OSCILLATION),
    "segments.min_interval_s": Change(35.0, OSCILLATION),
    "segments.onset_fraction": Change(0.7, OSCILLATION),
    "adf.regression": Change("ct", (*ADF, "adequacy/*")),
    "adf.maxlag": Change(15, ADF),
    "adf.autolag": Change("BIC", ADF),
    "adf.alpha_level": Change(0.1, ADF),
    "ou_robust.step_s": Change(2.0, ("ou_robust/*",)),
    "ou_robust.min_obs": Change(40, ("ou_robust/*",)),
    "ou_robust.smoothing_s": Change(0.0, ("ou_robust/*",)),
    "ou_robust.intervals_s": Change([0.1, 1.0], ("ou_by_interval/*",)),
    "ou_robust.n_boot": Change(1000, ("table1", "table2")),
    "ou_robust.ljung_box_lags": Change(5, ("adequacy/*",)),
    # the tables' inputs and the scorecard's labels
    "tables.table1": Change(["hefei", "vicolungo"], ("table1", "sensitivity_table1", "scorecard")),
    "tables.table2": Change(["hefei", "vicolungo"], ("table2", "sensitivity_table2", "scorecard")),
    # the smoke's vicolungo has one run: a figure is moved to a hefei run (both keys at once)
    "figures.fig03.dataset": Change(
        {"dataset": "hefei", "run": "dataVehicle101"}, ("fig03",), at="figures.fig03"
    ),
    "figures.fig03.run": Change(
        {"dataset": "hefei", "run": "dataVehicle102"}, ("fig03",), at="figures.fig03"
    ),
    "figures.fig08.dataset": Change(
        {"dataset": "hefei", "run": "dataVehicle101"}, ("fig08",), at="figures.fig08"
    ),
    "figures.fig08.run": Change(
        {"dataset": "hefei", "run": "dataVehicle102"}, ("fig08",), at="figures.fig08"
    ),
    "figures.pair_datasets": Change(["hefei"], ("figs04-07",)),
    "figures.window_s": Change(50.0, ("figs04-07",)),
    "model.l_veh_m": Change(4.5, MODEL_LENGTH),
    **_each("model.paper_table3", _PARAMS, ("fig09", "table3")),
    **_each(
        "sqrt_n",
        {
            "n_followers": 6,
            "leader_speed_mps": 10.0,
            "duration_s": 150.0,
            "warmup_s": 40.0,
            "n_runs": 10,
        },
        ("fig09",),
    ),
    **_each("bottleneck.params", _PARAMS, ("bottleneck_*",)),
    **_each(
        "bottleneck",
        {
            "road_length_m": 600.0,
            "zone_start_frac": 0.7,
            "zone_length_m": 90.0,
            "density_veh_per_km": 28.0,
            "duration_s": 150.0,
            "output_dt_s": 0.5,
        },
        ("bottleneck_*",),
    ),
    **{
        f"bottleneck.cases.{c}.{k}": Change(v, (f"bottleneck_{c}",))
        for c in ("c", "d")
        for k, v in {"p_rub": 0.2, "d_rub_mps2": 1.0, "h_rub_s": 3.0}.items()
    },
    # any existing file: a dry run does not read it
    "bottleneck.ngsim.path": Change("data/raw/hefei/dataVehicle101.txt", ("fig11",)),
    "bottleneck.ngsim.lanes": Change([1, 2], ("fig11",)),
    "ssa.fit_datasets": Change(["hefei", "vicolungo"], ("fig14",)),
    "ssa.leader.dataset": Change(
        {"dataset": "hefei", "run": "dataVehicle102"}, ("fig14",), at="ssa.leader"
    ),
    "ssa.leader.run": Change("dataVehicle102", ("fig14",)),
    "ssa.smooth_s": Change(1.0, ("fig14",)),
    **_each(
        "ssa.bounds",
        {
            "vmax_mps": 25.0,
            "a_max_mps2": 2.0,
            "b_max_mps2": 2.5,
            "s_jam_m": 2.5,
            "time_gap_s": 0.6,
            "time_gap_max_s": 2.5,
        },
        ("fig14",),
    ),
    # the set's runs are its inputs, not its settings
    "platoon_calibration.sets.vicolungo.dataset": Change("hefei", ("platoon",)),
    "platoon_calibration.sets.zalazone.dataset": Skip(
        "the set is not in the smoke run; the same key is checked on sets.vicolungo"
    ),
    "platoon_calibration.window_start_s": Change(15.0, ("platoon",)),
    "platoon_calibration.n_runs": Change(4, ("platoon",)),
    **_each("platoon_calibration.bounds", _BOUNDS, ("platoon",)),
    **_each("platoon_calibration.ga", _GA_KEYS, ("platoon",)),
    # a data set added: its runs are calibrated, hefei's are not calibrated again
    "trajectory_calibration.datasets": Change(
        ["hefei", "vicolungo"], ("traj/vicolungo", "fig12-13", "scorecard")
    ),
    "trajectory_calibration.n_runs": Change(8, ("traj/*", "fig12-13")),
    **_each("trajectory_calibration.bounds", _BOUNDS, ("traj/*",)),
    **_each("trajectory_calibration.ga", _GA_KEYS, ("traj/*",)),
    "sensitivity.position_noise_m": Change([0.01], ("sensitivity/*",)),
    # issue 17: the tau~ model comparison (docs/TAU_MODELS.md)
    "tau_models.step_s": Change(2.0, ("tau_models/*", "tau_models_dataset/*")),
    "tau_models.steps_s": Change([1.0, 2.0], ("tau_models_steps/*",)),
    "tau_models.smoothing_s": Change(0, ("tau_models/*",)),
    "tau_models.min_obs": Change(40, ("tau_models/*", "tau_models_steps/*")),
    "tau_models.speed": Change(False, ("tau_models/*",)),
    "tau_models.n_boot": Change(300, ("tau_models_dataset/*",)),
    "tau_models.variogram_boot": Change(30, ("tau_models_dataset/*",)),
    "tau_models.pooled_boot": Change(39, ("tau_models_dataset/*",)),
    "tau_models.pooled_boot_max_work": Change(10**6, ("tau_models_dataset/*",)),
    "sensitivity.w_scales": Change([0.9, 1.0], ("sensitivity/*",)),
    "sensitivity.adf_variants.BIC.autolag": Change("t-stat", ("sensitivity/*",)),
    # the smoke run has one variant (BIC): the other variants' keys are checked on it
    **{
        f"sensitivity.adf_variants.{v}.{k}": Change(
            x, ("sensitivity/*",), at=f"sensitivity.adf_variants.BIC.{k}"
        )
        for v in ("fixed_lag_5", "fixed_lag_40")
        for k, x in (("autolag", None), ("maxlag", 7))
    },
    # issue 19: the prediction of the platoons (docs/PREDICTION.md); the smoke run predicts
    # vicolungo; without a platoon data set only the scorecard's Fig. 10 row changes
    "prediction.datasets": Change([], ("scorecard",)),
    **_each(
        "prediction",
        {
            "n_runs": 10,
            "models": ["paper", "newell"],
            "score_step_s": 2.0,
            "n_boot": 50,
            "block_s": 5.0,
            "laval_margin_m": 2.0,
            "laval_free_headway_s": 5.0,
            "laval_min_steps": 20,
        },
        ("prediction/*",),
    ),
}


def leaf_keys(node: Any, prefix: tuple[str, ...] = ()) -> list[str]:
    if isinstance(node, dict) and node:
        return [k for key, v in node.items() for k in leaf_keys(v, (*prefix, str(key)))]
    return [".".join(prefix)]


def test_every_leaf_key_of_the_config_has_a_row():
    keys = leaf_keys(yaml.safe_load((REPO / "config/config.yaml").read_text()))
    missing = [k for k in keys if k not in KEYS]
    assert not missing, missing
    assert not set(KEYS) - set(keys), sorted(set(KEYS) - set(keys))


def _outputs(wd: Path) -> set[str]:
    root = wd / RESULTS
    skip = ("logs/", "benchmarks/", ".pieces/", "report.html")
    return {
        str(p.relative_to(root))
        for p in root.rglob("*")
        if p.is_file() and not str(p.relative_to(root)).startswith(skip)
    }


def _set(cfg: dict, dotted: str, value: Any) -> None:
    parts = dotted.split(".")
    for p in parts[:-1]:
        cfg = cfg.setdefault(p, {})
    cfg[parts[-1]] = value


def _argv(wd: Path, key: str, change: Change, tmp: Path) -> list[str]:
    """The dry run's command line (after ``snakemake``) with the key changed."""
    # a JSON round trip: the smoke file's YAML anchors (shared bounds, GA) become copies
    cfg = json.loads(json.dumps(yaml.safe_load((wd / "config/smoke.yaml").read_text())))
    _set(cfg, change.at or key, change.value)
    path = tmp / f"{re.sub(r'[^A-Za-z0-9_.-]', '_', key)}.yaml"
    path.write_text(yaml.safe_dump(cfg))
    return ["-n", "--configfile", str(path), "--replace-workflow-config"]


def _planned(key: str, stdout: str, stderr: str) -> set[str]:
    """The outputs a dry run plans (its jobs' ``output:`` lines)."""
    planned = set()
    for line in stdout.splitlines():
        m = re.match(r"^\s+output: (.*)$", line)
        if m:
            planned |= {f.removeprefix(f"{RESULTS}/") for f in m.group(1).split(", ")}
    if not planned:
        assert "Nothing to be done" in stdout + stderr, (key, stdout[-2000:])
    return planned


def _matches(path: str, nodes: set[str]) -> bool:
    return any(fnmatch.fnmatch(path, p) for n in nodes for p in NODES[n])


def test_each_key_reruns_exactly_what_reads_it(smoke_run, tmp_path):
    wd = smoke_run
    outputs = _outputs(wd)
    assert len(outputs) > 70
    assert all(_matches(o, set(NODES)) for o in outputs), [
        o for o in outputs if not _matches(o, set(NODES))
    ]
    rows = [(k, c) for k, c in KEYS.items() if isinstance(c, Change)]
    # each key's `snakemake -n` a process of its own, two at a time (tests/dry_runs.py)
    procs = dry_runs(wd, [_argv(wd, k, c, tmp_path) for k, c in rows], jobs=2)
    wrong = {}
    for (key, change), proc in zip(rows, procs, strict=True):
        assert proc.returncode == 0, (key, proc.stderr[-2000:])
        got = _planned(key, proc.stdout, proc.stderr)
        can = downstream(change.steps)
        expected = {o for o in outputs if _matches(o, can)}
        extra = sorted(p for p in got if not _matches(p, can))  # reruns it need not
        stale = sorted(expected - got)  # outputs it can change, not planned
        if extra or stale:
            wrong[key] = {"needless": extra, "stale": stale}
    assert not wrong, json.dumps(wrong, indent=1)


def test_a_finished_run_has_nothing_to_do(smoke_run):
    proc = run_smoke(smoke_run, "-n")
    assert "Nothing to be done" in proc.stdout + proc.stderr
