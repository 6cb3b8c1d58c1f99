"""How the data analysis's cost grows with the number of leader-follower pairs.

Usage::

    python benchmarks/bench_scaling.py [--pairs 10 100 1000] [--quick] [--platoon 11]
                                       [--cores 2] [--seed 1] [--duration-s 250]
                                       [--position-noise-m 0] [--segments none]
                                       [--dag-pairs 100000] [--predict 100000] [--slots 200]
                                       [--batch-size 100] [--job-overhead-s 30]
                                       [--snakemake-args "..."] [--json PATH] [--keep]
    python benchmarks/bench_scaling.py --from-json PATH [model options]

For every ``N`` of ``--pairs`` (``--quick``: 10 and 50) it

1. generates ``N`` synthetic leader-follower pairs in the documented tidy CSV format
   (``wavetime.io.read_tidy``: one file per run, columns ``run, vehicle, time_s,
   position_m, speed_mps``, vehicle 1 = leader), packed into platoons of ``--platoon``
   vehicles (11 vehicles = 10 pairs per run, so 10/100/1000 pairs = 1/10/100 runs);
   deterministic from ``--seed`` (run ``k`` is the same whatever ``N``);
2. copies ``Snakefile``, ``workflow/``, ``config/``, ``envs/`` and ``data/paper/`` into a
   temporary working directory,
   writes a complete config there (``config/smoke.yaml`` with only the synthetic dataset,
   ``tables: {table1: [synth], table2: []}``, every figure/model reference pointed at it,
   and the *real* ``newell`` section of ``config/config.yaml``, so the per-pair GA cost is
   the production one), and runs, as a subprocess,
   ``snakemake -c<cores> --configfile cfg.yaml --replace-workflow-config`` on the analysis
   targets only (``results/synth/{newell,adf,vasicek}.parquet``,
   ``results/tables/table1.parquet``), so no model-half rule runs;
3. measures the wall time, the dry-run (DAG build) time, the CPU time of the whole
   process tree (``resource.getrusage(RUSAGE_CHILDREN)`` difference), Snakemake's own CPU
   time and peak RSS (sampled with psutil every 0.1 s: ``RUSAGE_CHILDREN``'s ``ru_maxrss``
   would be the largest *descendant*, i.e. a job), the peak RSS of the whole process tree,
   and, from the benchmark TSVs Snakemake writes under ``results/benchmarks/`` for the
   rules with ``benchmark:`` (the batch steps ``{step}_<dataset>_<k>``), the sum of the ``s``
   and ``cpu_time`` columns and the maximum ``max_rss``; per-rule wall times of every job
   come from the timestamps in Snakemake's log (1 s resolution). A second Snakemake run
   with ``--forcerun gather adf_vasicek_gather paper_table`` times the five
   jobs that are not per-run (four gathers and Table 1) (its wall minus the dry run's).

It prints one row per ``N``, a per-rule breakdown of the largest ``N``, a least-squares fit
``wall = a + b N`` (``a``: fixed overhead — Snakemake start-up, DAG, the gathers' fixed
part; ``b``: marginal seconds per pair on ``--cores`` cores), a sanity check of the
calibrated ``(tau, w)`` against the generating values, and the prediction for
``--predict`` pairs (default 1e5):

* **local**, ``--cores`` cores: ``a + b N``; and, from CPU, DAG build + job CPU / cores +
  gathers ("Snakemake light"). Snakemake's own *scheduling* CPU (its CPU minus the dry
  run's time) is not linear in the job count: with the default ``--max-jobs-per-timespan
  100/1s`` every pass of its scheduling loop that selects jobs arms another 1 s
  re-evaluation timer, so the passes per second grow with the jobs already handled, and
  each pass costs O(ready jobs). It is extrapolated as a power law through the two largest
  sizes; if that exceeds the run's length, Snakemake keeps a core busy and the jobs get
  ``cores - 1`` ("saturated" line);
* **cluster**: ``--slots`` concurrent 1-core jobs, the per-run jobs of ``--batch-size``
  runs grouped into one cluster job (Snakemake ``group:``), each cluster job costing
  ``--job-overhead-s`` (queueing + Python/Snakemake start-up) plus, sequentially on one
  core, ``batch_size x pairs_per_run x`` the marginal per-pair job CPU. Wall = DAG build
  (dry-run line in the job count, or the dry run measured at ``--dag-pairs`` pairs scaled
  linearly in jobs) + ``ceil(cluster jobs / slots)`` x cluster job + the gathers and the
  table (the forced re-run's time, a line in the run count). Snakemake's scheduling CPU
  runs on the head node alongside the jobs and is reported, not added. Lines are
  least-squares fits over the measured sizes (a negative slope, i.e. noise, is replaced by
  a constant). A table for ``batch_size`` 1, 10, ``--batch-size`` and 1000 is printed.

``--snakemake-args "..."`` is appended to every Snakemake call (e.g.
``"--max-jobs-per-timespan 1000/10s"`` to see the scheduling cost without the 1 s timer
chains). ``--json PATH`` saves the raw measurements; ``--from-json PATH`` prints the
report again from them without running anything (with other model options, e.g.
``--batch-size``, ``--slots``, ``--job-overhead-s``, ``--predict``).

``--dag-pairs P`` additionally times a dry run (``snakemake -n``) on ``P`` pairs' worth of
*empty* run files (the DAG does not read them), to see whether DAG building stays linear.

Synthetic data (section 3 vocabulary): the leader cruises at ``v0 ~ U(12, 15) m/s`` with a
zero-mean Ornstein-Uhlenbeck perturbation (time constant 10 s, s.d. 0.6 m/s, smoothed over
1 s so accelerations stay below ~1.5 m/s^2) and two decelerations (depth ``U(5, 9) m/s``,
cosine ramps at 0.8-1.5 m/s^2 down and 0.5-1.0 m/s^2 up, held 3-10 s), clipped at 0.
Follower ``n`` follows Newell's congested branch (eq. 1-3) with a mean-reverting time shift:
``x_n(t) = x_{n-1}(t - tau_n(t)) - w_n tau_n``, ``tau_n ~ U(1.0, 1.8) s``,
``w_n ~ U(5, 7) m/s`` (inside the config's bounds), ``tau_n(t) = tau_n`` + a smoothed OU
(time constant 10 s, s.d. 0.08 s, clipped at 0.3 s) — so the wave travel time
``tau~_n(t)`` the pipeline computes is a mean-reverting process, as the paper finds, and
the spacing is at least ``w_n tau_n >= 5 m``. Before ``t0 + tau_n(t)`` the leader is
extrapolated backwards at its initial speed. Speeds are the derivative of the noise-free
positions; measurement noise N(0, 5 cm/s) on speeds (clipped at 0) and N(0,
``--position-noise-m``) on positions (default 0, like the smoothed Hefei data: white position
noise of even 2 cm dominates xi = d tau~/dt, drives the lag-1 autocorrelation eta1 of eq. 15
below 0 and makes 70 % of the Vasicek fits invalid; without it the fits look like Hefei's,
alpha ~ 0.03 1/s, eta1 ~ 0.996) is added to every vehicle. All draws come from
``numpy.random.default_rng`` seeded with ``wavetime.meta.derive_seed(seed, "bench_scaling",
run)``.

``--ngsim N [N ...]`` instead runs synthetic NGSIM-layout sections of ``N`` pairs (issue 10:
``format: ngsim``, batches of ``--batch-size`` runs) and prints the issue's throughput
targets, measured (``benchmarks/_scaling_ngsim.py``; ``--dag-pairs`` then sizes the dry run on
cached piece lists, e.g. ``--ngsim 1000 10000 --dag-pairs 100000 --batch-size 500``; a
60-pair run first compiles the numba kernels into their caches, untimed, unless ``--cold``;
the CPU of every job is also recorded exactly, by rule).

Temporary directories are removed at the end (also on error or Ctrl-C) unless ``--keep``.
"""

from __future__ import annotations

import argparse
import contextlib
import copy
import json
import math
import os
import re
import resource
import shlex
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from dataclasses import dataclass, field
from datetime import datetime
from pathlib import Path

import numpy as np
import pandas as pd
import psutil
import yaml
from scipy.ndimage import gaussian_filter1d

from wavetime.meta import derive_seed

REPO = Path(__file__).resolve().parents[1]
DATASET = "synth"
RESULTS = "results"
DT_S = 0.1
#: the per-run steps, one job per step and batch (workflow/rules/batch.smk)
PER_RUN_RULES = (
    "ingest",
    "newell",
    "wave_travel_time",
    "adf_vasicek",
    "ou_robust",
    "ou_by_interval",
    "adequacy",
)
GATHER_RULES = ("gather", "adf_vasicek_gather", "paper_table")
#: the jobs of GATHER_RULES for the targets: the newell, ou_robust and adequacy gathers, ADF /
#: Vasicek's, Table 1
GATHER_JOBS = 5


# ----------------------------------------------------------------------------- data
def _ou(rng: np.random.Generator, n: int, dt: float, tc_s: float, sd: float) -> np.ndarray:
    """Stationary Ornstein-Uhlenbeck path (exact discretisation), mean 0, s.d. ``sd``."""
    a = math.exp(-dt / tc_s)
    eps = rng.standard_normal(n) * sd * math.sqrt(1.0 - a * a)
    out = np.empty(n)
    out[0] = rng.standard_normal() * sd
    for k in range(1, n):
        out[k] = a * out[k - 1] + eps[k]
    return out


def _dip(t: np.ndarray, start: float, t_down: float, hold: float, t_up: float) -> np.ndarray:
    """0 -> 1 -> 0 profile with cosine ramps: a deceleration, a hold, a recovery."""
    y = np.zeros_like(t)
    s = (t - start) / t_down
    m = (s > 0) & (s <= 1)
    y[m] = 0.5 * (1.0 - np.cos(np.pi * s[m]))
    t1 = start + t_down
    y[(t > t1) & (t <= t1 + hold)] = 1.0
    u = (t - t1 - hold) / t_up
    m = (u > 0) & (u <= 1)
    y[m] = 0.5 * (1.0 + np.cos(np.pi * u[m]))
    return y


def leader_speed_mps(rng: np.random.Generator, t: np.ndarray) -> np.ndarray:
    """A cruise at U(12, 15) m/s with an OU perturbation and two decelerations, >= 0."""
    n = t.size
    v0 = rng.uniform(12.0, 15.0)
    target = np.full(n, v0)
    span = t[-1] - t[0]
    for lo, hi in ((0.15, 0.35), (0.55, 0.75)):
        depth = rng.uniform(5.0, 9.0)
        target -= depth * _dip(
            t,
            t[0] + rng.uniform(lo, hi) * span,
            depth / rng.uniform(0.8, 1.5),
            rng.uniform(3.0, 10.0),
            depth / rng.uniform(0.5, 1.0),
        )
    wobble = gaussian_filter1d(_ou(rng, n, DT_S, 10.0, 0.6), sigma=1.0 / DT_S, mode="nearest")
    return np.maximum(target + wobble, 0.0)


def _positions(x0_m: float, v_mps: np.ndarray) -> np.ndarray:
    """Trapezoidal integral of the speed from ``x0_m``."""
    return x0_m + np.concatenate([[0.0], np.cumsum(0.5 * (v_mps[1:] + v_mps[:-1]) * DT_S)])


def newell_follower(
    rng: np.random.Generator,
    t: np.ndarray,
    x_lead_m: np.ndarray,
    v_lead_mps: np.ndarray,
    tau_s: float,
    w_mps: float,
) -> np.ndarray:
    """Newell's congested branch (eq. 1-3) with a mean-reverting time shift tau_n(t)."""
    shift = tau_s + gaussian_filter1d(
        _ou(rng, t.size, DT_S, 10.0, 0.08), sigma=1.0 / DT_S, mode="nearest"
    )
    tq = t - np.maximum(shift, 0.3)
    x = np.interp(tq, t, x_lead_m)
    before = tq < t[0]
    x[before] = x_lead_m[0] + v_lead_mps[0] * (tq[before] - t[0])
    return x - w_mps * tau_s


def synthetic_run(
    seed: int, run: str, n_vehicles: int, duration_s: float, noise_m: float = 0.0
) -> tuple[pd.DataFrame, list[dict]]:
    """One platoon run as a tidy table, and the generating (tau, w) of its pairs."""
    rng = np.random.default_rng(derive_seed(seed, "bench_scaling", run))
    t = np.round(np.arange(int(round(duration_s / DT_S)) + 1) * DT_S, 10)
    v = leader_speed_mps(rng, t)
    x = _positions(1000.0, v)
    frames, truth = [], []
    for veh in range(1, n_vehicles + 1):
        if veh > 1:
            tau, w = rng.uniform(1.0, 1.8), rng.uniform(5.0, 7.0)
            x = newell_follower(rng, t, x, v, tau, w)
            v = np.maximum(np.gradient(x, DT_S), 0.0)
            truth.append({"run": run, "follower": veh, "tau_true_s": tau, "w_true_mps": w})
        frames.append(
            pd.DataFrame(
                {
                    "run": run,
                    "vehicle": veh,
                    "time_s": t,
                    "position_m": x + rng.normal(0.0, noise_m, t.size),
                    "speed_mps": np.maximum(v + rng.normal(0.0, 0.05, t.size), 0.0),
                }
            )
        )
    return pd.concat(frames, ignore_index=True), truth


def run_names(n_pairs: int, platoon: int) -> list[tuple[str, int]]:
    """``(run, n_vehicles)`` of the runs holding ``n_pairs`` pairs (the last may be short)."""
    per = platoon - 1
    out, left, k = [], n_pairs, 0
    while left > 0:
        k += 1
        out.append((f"run_{k:05d}", min(per, left) + 1))
        left -= per
    return out


def write_dataset(
    folder: Path, n_pairs: int, platoon: int, seed: int, duration_s: float, noise_m: float = 0.0
) -> list[dict]:
    folder.mkdir(parents=True, exist_ok=True)
    truth: list[dict] = []
    for run, n_veh in run_names(n_pairs, platoon):
        df, tr = synthetic_run(seed, run, n_veh, duration_s, noise_m)
        df.to_csv(folder / f"{run}.csv", index=False, float_format="%.3f")
        truth += tr
    return truth


# ----------------------------------------------------------------------------- config
def build_config(runs: list[str], segments: str, batch_size: int | None = None) -> dict:
    """``config/smoke.yaml`` on the synthetic dataset only, with the real Newell GA."""
    smoke = yaml.safe_load((REPO / "config" / "smoke.yaml").read_text())
    full = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    cfg = copy.deepcopy(smoke)
    for key, val in full.items():  # keys the smoke config may lack (it must be complete)
        cfg.setdefault(key, copy.deepcopy(val))
    cfg["results_dir"] = RESULTS
    if batch_size is not None and "batch_size" in cfg:  # groups: ignored by local runs
        cfg["batch_size"] = int(batch_size)
    cfg["datasets"] = {
        DATASET: {
            "format": "tidy",
            "path": f"data/{DATASET}",
            "pattern": "*.csv",
            "segments": segments,
        }
    }
    cfg["newell"] = copy.deepcopy(full["newell"])
    cfg["tables"] = {"table1": [DATASET], "table2": []}
    ref = {"dataset": DATASET, "run": runs[0]}
    cfg["figures"].update(fig03=dict(ref), fig08=dict(ref), pair_datasets=[DATASET])
    if "ssa" in cfg:
        cfg["ssa"]["fit_datasets"] = [DATASET]
        cfg["ssa"]["leader"] = dict(ref)
    if "platoon_calibration" in cfg:
        cfg["platoon_calibration"]["sets"] = {DATASET: {"dataset": DATASET}}
    if "trajectory_calibration" in cfg:
        cfg["trajectory_calibration"]["datasets"] = [DATASET]
    return cfg


def targets() -> list[str]:
    return [
        f"{RESULTS}/{DATASET}/newell.parquet",
        f"{RESULTS}/{DATASET}/adf.parquet",
        f"{RESULTS}/{DATASET}/vasicek.parquet",
        f"{RESULTS}/tables/table1.parquet",
    ]


WORKFLOW_ITEMS = ("Snakefile", "workflow", "config", "envs", "data/paper")


def make_workdir(root: Path, runs: list[str], segments: str, batch_size: int | None = None) -> Path:
    """A working directory with the workflow (what the integration tests copy) and cfg.yaml."""
    wd = root / "wd"
    wd.mkdir()
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", ".snakemake")
    for item in WORKFLOW_ITEMS:
        src = REPO / item
        if not src.exists():
            continue
        (wd / item).parent.mkdir(parents=True, exist_ok=True)
        if src.is_dir():
            shutil.copytree(src, wd / item, ignore=ignore)
        else:
            shutil.copy2(src, wd / item)
    cfg = build_config(runs, segments, batch_size)
    (wd / "cfg.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    return wd


# ----------------------------------------------------------------------------- running
def snakemake_exe() -> str:
    exe = Path(sys.executable).parent / "snakemake"
    return str(exe) if exe.exists() else (shutil.which("snakemake") or "snakemake")


def snakemake_base(args: argparse.Namespace) -> list[str]:
    """The Snakemake command line without targets (``--snakemake-args`` appended)."""
    return [
        snakemake_exe(),
        f"-c{args.cores}",
        "--configfile",
        "cfg.yaml",
        "--replace-workflow-config",
        *shlex.split(args.snakemake_args),
    ]


@dataclass
class Proc:
    rc: int
    wall_s: float
    tree_cpu_s: float  # user+sys of Snakemake and every job (RUSAGE_CHILDREN diff)
    own_cpu_s: float  # Snakemake's own user+sys (psutil, last sample)
    own_rss_mib: float  # Snakemake's own peak RSS (psutil samples)
    tree_rss_mib: float  # peak of the summed RSS of the process tree (psutil samples)
    children_maxrss_mib: float  # ru_maxrss of RUSAGE_CHILDREN (largest descendant so far)
    log: str
    load: tuple[float, float, float]


def run_cmd(cmd: list[str], cwd: Path, log_path: Path) -> Proc:
    """Run ``cmd`` in ``cwd``, output to ``log_path``, sampling its memory and CPU."""
    env = dict(os.environ)
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        env.setdefault(var, "1")
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    peak = {"own": 0, "tree": 0, "cpu": 0.0}
    stop = threading.Event()
    t0 = time.perf_counter()
    with open(log_path, "w") as log:
        p = subprocess.Popen(cmd, cwd=cwd, stdout=log, stderr=subprocess.STDOUT, env=env)

        def sample() -> None:
            try:
                sp = psutil.Process(p.pid)
            except psutil.Error:
                return
            while not stop.is_set():
                try:
                    own = sp.memory_info().rss
                    c = sp.cpu_times()
                    tree = own
                    for ch in sp.children(recursive=True):
                        with contextlib.suppress(psutil.Error):
                            tree += ch.memory_info().rss
                except psutil.Error:
                    return
                peak["own"] = max(peak["own"], own)
                peak["tree"] = max(peak["tree"], tree)
                peak["cpu"] = c.user + c.system
                stop.wait(0.1)

        th = threading.Thread(target=sample, daemon=True)
        th.start()
        try:
            rc = p.wait()
        finally:
            if p.poll() is None:
                p.kill()
                p.wait()
            stop.set()
            th.join()
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return Proc(
        rc=rc,
        wall_s=wall,
        tree_cpu_s=cpu,
        own_cpu_s=peak["cpu"],
        own_rss_mib=peak["own"] / 2**20,
        tree_rss_mib=peak["tree"] / 2**20,
        children_maxrss_mib=after.ru_maxrss / 1024.0,
        log=log_path.read_text(errors="replace"),
        load=os.getloadavg(),
    )


_TS = re.compile(r"^\[(\w{3} \w{3} +\d+ \d\d:\d\d:\d\d \d{4})\]$")
_RULE = re.compile(r"^(?:local)?rule (\w+):$")
_JOBID = re.compile(r"^\s+jobid: (\d+)$")
_FINISHED = re.compile(r"^Finished jobid: (\d+)")


def job_times(log: str) -> pd.DataFrame:
    """Per-job ``rule, start, end, wall_s`` from Snakemake's log timestamps (1 s resolution)."""
    ts = None
    pending = None
    start: dict[int, tuple[str, datetime]] = {}
    end: dict[int, datetime] = {}
    for line in log.splitlines():
        if m := _TS.match(line):
            ts = datetime.strptime(" ".join(m.group(1).split()), "%a %b %d %H:%M:%S %Y")
        elif m := _RULE.match(line):
            pending = m.group(1)
        elif (m := _JOBID.match(line)) and pending is not None:
            start[int(m.group(1))] = (pending, ts)
            pending = None
        elif m := _FINISHED.match(line):
            end[int(m.group(1))] = ts
    rows = [
        {"rule": r, "wall_s": (end[j] - s).total_seconds()}
        for j, (r, s) in start.items()
        if j in end and s is not None
    ]
    return pd.DataFrame(rows, columns=["rule", "wall_s"])


def n_jobs(log: str) -> int:
    m = re.search(r"^total\s+(\d+)\s*$", log, flags=re.M)
    return int(m.group(1)) if m else 0


def bench_tsvs(results: Path) -> pd.DataFrame:
    """Every benchmark TSV under ``results/benchmarks/`` with its rule (first folder)."""
    rows = []
    base = results / "benchmarks"
    for f in sorted(base.rglob("*.tsv")):
        df = pd.read_csv(f, sep="\t")
        df["rule"] = f.relative_to(base).parts[0]
        rows.append(df)
    if not rows:
        return pd.DataFrame(columns=["rule", "s", "max_rss", "cpu_time"])
    out = pd.concat(rows, ignore_index=True)
    for c in ("s", "max_rss", "cpu_time"):
        out[c] = pd.to_numeric(out[c], errors="coerce")
    return out


def failure_report(wd: Path, log: str) -> str:
    """The tail of Snakemake's output and the first failing job's log."""
    lines = [ln for ln in log.splitlines() if ln.strip()]
    out = ["--- snakemake output (last 30 lines) ---", *lines[-30:]]
    for m in re.finditer(r"log: (\S+) \(check log file", log):
        p = wd / m.group(1)
        if p.exists():
            out += [f"--- {m.group(1)} ---", p.read_text(errors="replace").strip()[-3000:]]
            break
    return "\n".join(out)


@dataclass
class Result:
    pairs: int
    runs: int
    jobs: int
    proc: Proc
    dry_s: float
    gather_s: float
    bench: pd.DataFrame
    jobs_df: pd.DataFrame
    accuracy: dict = field(default_factory=dict)

    def to_json(self) -> dict:
        d = {
            k: getattr(self, k) for k in ("pairs", "runs", "jobs", "dry_s", "gather_s", "accuracy")
        }
        d["proc"] = {k: v for k, v in vars(self.proc).items() if k != "log"}
        d["bench"] = self.bench.to_dict(orient="list")
        d["jobs_df"] = self.jobs_df.to_dict(orient="list")
        return d

    @classmethod
    def from_json(cls, d: dict) -> Result:
        proc = Proc(log="", **{k: (tuple(v) if k == "load" else v) for k, v in d["proc"].items()})
        return cls(
            pairs=d["pairs"],
            runs=d["runs"],
            jobs=d["jobs"],
            proc=proc,
            dry_s=d["dry_s"],
            gather_s=d["gather_s"],
            bench=pd.DataFrame(d["bench"]),
            jobs_df=pd.DataFrame(d["jobs_df"]),
            accuracy=d["accuracy"],
        )


def accuracy(wd: Path, truth: list[dict]) -> dict:
    """How the calibrated (tau, w) and the stationarity verdicts look on the synthetic data."""
    res = wd / RESULTS / DATASET
    est = pd.read_parquet(res / "newell.parquet")
    m = est.merge(pd.DataFrame(truth), on=["run", "follower"])
    adf = pd.read_parquet(res / "adf.parquet")
    vas = pd.read_parquet(res / "vasicek.parquet")
    return {
        "tau_abs_err_median_s": float((m["tau_s"] - m["tau_true_s"]).abs().median()),
        "w_abs_err_median_mps": float((m["w_mps"] - m["w_true_mps"]).abs().median()),
        "delta_rel_err_median": float(
            ((m["tau_s"] * m["w_mps"]) / (m["tau_true_s"] * m["w_true_mps"]) - 1).abs().median()
        ),
        "rmspe_median": float(m["rmspe"].median()),
        "adf_mean_reverting": float(adf["mean_reverting"].astype(float).mean()),
        "vasicek_valid": float(vas["valid"].astype(float).mean()),
        "series": int(len(adf)),
    }


def measure(n_pairs: int, args: argparse.Namespace, root: Path) -> Result:
    runs = run_names(n_pairs, args.platoon)
    wd = make_workdir(root, [r for r, _ in runs], args.segments, args.batch_size)
    truth = write_dataset(
        wd / "data" / DATASET,
        n_pairs,
        args.platoon,
        args.seed,
        args.duration_s,
        args.position_noise_m,
    )
    base = snakemake_base(args)
    dry = run_cmd([*base, *targets(), "-n", "-q", "rules"], wd, root / "dry.log")
    if dry.rc != 0:
        raise RuntimeError(f"dry run failed for {n_pairs} pairs\n{failure_report(wd, dry.log)}")
    proc = run_cmd([*base, *targets()], wd, root / "run.log")
    if proc.rc != 0:
        raise RuntimeError(
            f"snakemake failed (exit {proc.rc}) on {n_pairs} synthetic pairs\n"
            f"{failure_report(wd, proc.log)}"
        )
    again = run_cmd([*base, *targets(), "--forcerun", *GATHER_RULES], wd, root / "gather.log")
    if again.rc != 0 or n_jobs(again.log) != GATHER_JOBS:
        raise RuntimeError(f"re-running the gathers failed\n{failure_report(wd, again.log)}")
    res = Result(
        pairs=n_pairs,
        runs=len(runs),
        jobs=n_jobs(proc.log),
        proc=proc,
        dry_s=dry.wall_s,
        gather_s=again.wall_s - dry.wall_s,
        bench=bench_tsvs(wd / RESULTS),
        jobs_df=job_times(proc.log),
    )
    res.accuracy = accuracy(wd, truth)
    return res


def dry_run_at(n_pairs: int, args: argparse.Namespace, root: Path) -> tuple[float, int, float]:
    """Dry-run wall time, job count and Snakemake peak RSS on ``n_pairs`` pairs of empty files."""
    runs = run_names(n_pairs, args.platoon)
    wd = make_workdir(root, [r for r, _ in runs], args.segments, args.batch_size)
    folder = wd / "data" / DATASET
    folder.mkdir(parents=True)
    for r, _ in runs:
        (folder / f"{r}.csv").touch()
    p = run_cmd([*snakemake_base(args), *targets(), "-n", "-q", "rules"], wd, root / "dry.log")
    if p.rc != 0:
        raise RuntimeError(f"dry run on {n_pairs} pairs failed\n{failure_report(wd, p.log)}")
    return p.wall_s, n_jobs(p.log), p.own_rss_mib


# ----------------------------------------------------------------------------- report
def fmt_table(rows: list[list], header: list[str]) -> str:
    cells = [header] + [[str(c) for c in r] for r in rows]
    widths = [max(len(r[i]) for r in cells) for i in range(len(header))]
    lines = ["  ".join(c.rjust(w) for c, w in zip(r, widths, strict=True)) for r in cells]
    lines.insert(1, "  ".join("-" * w for w in widths))
    return "\n".join(lines)


def linfit(x: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """Least-squares ``(a, b)`` of ``y = a + b x``; through the origin for a single point."""
    if len(x) < 2 or np.ptp(x) == 0:
        return 0.0, float(np.mean(y) / np.mean(x)) if np.mean(x) else 0.0
    b, a = np.polyfit(x, y, 1)
    if b < 0:  # measurement noise; a cost does not fall with size
        return float(np.mean(y)), 0.0
    return float(a), float(b)


def cluster_wall_s(
    n_pairs: int,
    pairs_per_run: int,
    cpu_per_pair_s: float,
    dag_s: float,
    gather_s: float,
    slots: int,
    batch_size: int,
    overhead_s: float,
) -> float:
    """Wall time on a cluster of ``slots`` 1-core job slots (model in the module docstring)."""
    runs = math.ceil(n_pairs / pairs_per_run)
    cluster_jobs = math.ceil(runs / batch_size)
    per_job = overhead_s + min(batch_size, runs) * pairs_per_run * cpu_per_pair_s
    return dag_s + math.ceil(cluster_jobs / slots) * per_job + gather_s


def report(
    results: list[Result], args: argparse.Namespace, dag: tuple[int, float, int, float] | None
) -> None:
    per = args.platoon - 1
    rows = []
    for r in results:
        b = r.bench
        rows.append(
            [
                r.pairs,
                r.runs,
                r.jobs,
                f"{r.proc.wall_s:.1f}",
                f"{r.dry_s:.1f}",
                f"{r.gather_s:.1f}",
                f"{r.proc.wall_s / r.pairs:.3f}",
                f"{b['s'].sum() / r.pairs:.3f}",
                f"{b['cpu_time'].sum() / r.pairs:.3f}",
                f"{r.proc.tree_cpu_s / r.pairs:.3f}",
                f"{r.proc.own_cpu_s:.1f}",
                f"{b['max_rss'].max():.0f}",
                f"{r.proc.own_rss_mib:.0f}",
                f"{r.proc.tree_rss_mib:.0f}",
                " ".join(f"{x:.2f}" for x in r.proc.load),
            ]
        )
    print(
        f"\nData analysis on synthetic data: {args.platoon}-vehicle platoons ({per} pairs/run), "
        f"{args.duration_s:g} s at {DT_S} s, {args.cores} cores, newell GA of "
        "config/config.yaml\n"
    )
    print(
        fmt_table(
            rows,
            [
                "pairs",
                "runs",
                "jobs",
                "wall s",
                "dry-run s",
                "gathers s",
                "s/pair",
                "bench s/pair",
                "bench cpu/pair",
                "tree CPU s/pair",
                "smk CPU s",
                "peak job RSS MiB",
                "smk RSS MiB",
                "tree RSS MiB",
                "load 1/5/15 after",
            ],
        )
    )
    print("""
  wall s            Snakemake run, start to exit (includes start-up and DAG build)
  dry-run s         `snakemake -n -q rules` on the same data (parse + DAG only)
  gathers s         wall of a second run with --forcerun of the 2 gathers + table, minus
                    the dry run (they run on the head node/cluster after all per-run jobs)
  bench s/pair      sum of the benchmark TSVs' `s` column (the batch steps
                    jobs: the rules with `benchmark:`) / pairs
  bench cpu/pair    same for the TSVs' `cpu_time` column
  tree CPU s/pair   user+sys CPU of Snakemake and all its jobs (RUSAGE_CHILDREN) / pairs
  smk CPU s         Snakemake's own CPU (parse, DAG, scheduling); smk RSS its own peak RSS
  peak job RSS      max of the TSVs' `max_rss`; tree RSS: peak summed RSS of all processes""")

    last = results[-1]
    jt = last.jobs_df
    if not jt.empty:
        brows = []
        for rule, g in jt.groupby("rule", sort=False):
            bt = last.bench[last.bench["rule"] == rule]
            brows.append(
                [
                    rule,
                    len(g),
                    f"{g['wall_s'].mean():.2f}",
                    f"{g['wall_s'].sum():.0f}",
                    f"{bt['cpu_time'].mean():.2f}" if len(bt) else "-",
                    f"{bt['max_rss'].max():.0f}" if len(bt) else "-",
                ]
            )
        print(
            f"\nPer rule at {last.pairs} pairs (wall from Snakemake's log, 1 s resolution; "
            "cpu/RSS where the rule has benchmark:)\n"
        )
        print(
            fmt_table(
                brows,
                ["rule", "jobs", "mean wall s/job", "sum wall s", "mean cpu s/job", "max RSS MiB"],
            )
        )

    print("\nSanity (calibrated vs generating values, stationarity verdicts):")
    for r in results:
        a = r.accuracy
        print(
            f"  {r.pairs:>6} pairs: median |tau - tau_true| = {a['tau_abs_err_median_s']:.3f} s,"
            f" |w - w_true| = {a['w_abs_err_median_mps']:.2f} m/s, "
            f"|delta/delta_true - 1| = {a['delta_rel_err_median']:.3f}, "
            f"median RMSPE {a['rmspe_median']:.4f}; ADF mean-reverting "
            f"{a['adf_mean_reverting']:.0%}, Vasicek valid {a['vasicek_valid']:.0%} "
            f"of {a['series']} series"
        )

    n = np.array([r.pairs for r in results], float)
    wall = np.array([r.proc.wall_s for r in results])
    if len(results) < 2:
        print("\n(one size only: no fit, no prediction)")
        if dag is not None:
            print(
                f"dry run (DAG only) on {dag[0]:,} pairs of empty files: {dag[1]:,.1f} s, "
                f"{dag[2]:,} jobs, Snakemake peak RSS {dag[3]:,.0f} MiB"
            )
        return
    slope, intercept = np.polyfit(n, wall, 1)
    fit = intercept + slope * n
    ss = float(((wall - wall.mean()) ** 2).sum())
    r2 = 1.0 - float(((wall - fit) ** 2).sum()) / ss if ss > 0 else float("nan")
    print(
        f"\nLinear fit wall = a + b * pairs ({len(n)} points): a = {intercept:.1f} s "
        f"(fixed overhead), b = {slope:.3f} s/pair on {args.cores} cores, R^2 = {r2:.4f}"
    )

    P = args.predict
    runs_p = math.ceil(P / per)
    jobs_p = len(PER_RUN_RULES) * runs_p + GATHER_JOBS
    # marginal costs: least-squares lines through all sizes
    job_cpu = np.array([max(r.proc.tree_cpu_s - r.proc.own_cpu_s, 0.0) for r in results])
    cpu_a, cpu_pp = linfit(n, job_cpu)
    jobs = np.array([r.jobs for r in results], float)
    dry_a, dry_pj = linfit(jobs, np.array([r.dry_s for r in results]))
    runs = np.array([r.runs for r in results], float)
    gat_a, gat_pr = linfit(runs, np.array([r.gather_s for r in results]))
    # Snakemake's scheduling CPU (own CPU minus the parse + DAG a dry run takes): a power law
    # through the two largest sizes, since it is not linear in the job count
    sched = np.array([max(r.proc.own_cpu_s - r.dry_s, 1e-3) for r in results])
    reliable = sched[-2] >= 1.0 and jobs[-1] >= 3 * jobs[-2]
    if reliable:
        expo = math.log(sched[-1] / sched[-2]) / math.log(jobs[-1] / jobs[-2])
        growth = f"grows as jobs^{expo:.2f}"
    else:  # too little to tell a power from noise: linear
        expo = 1.0
        growth = "too small to fit a power: taken linear"
    sched_p = float(sched[-1] * (jobs_p / jobs[-1]) ** expo)
    dag_p = dry_a + dry_pj * jobs_p  # parse + DAG, before any job
    gather_p = gat_a + gat_pr * runs_p
    local_fit = intercept + slope * P
    job_cpu_p = cpu_a + cpu_pp * P
    print(f"""
Marginal costs (least-squares lines over the {len(n)} sizes):
  job CPU (all jobs, Snakemake excluded) = {cpu_a:.1f} s + {cpu_pp:.3f} s/pair
  dry run (parse + DAG) = {dry_a:.1f} s + {dry_pj * 1000:.2f} ms/job
  gathers + table wall (forced re-run minus dry run) = {gat_a:.1f} s + {gat_pr * 1000:.1f} ms/run
  Snakemake's scheduling CPU (own CPU - dry run): {sched[-2]:.1f} s at {jobs[-2]:.0f} jobs, \
{sched[-1]:.1f} s at {jobs[-1]:.0f} jobs: {growth}""")
    if dag is not None:
        dp, ds, dj, drss = dag
        print(
            f"  measured dry run on {dp:,} pairs of empty files: {ds:,.1f} s for {dj:,} jobs, "
            f"Snakemake peak RSS {drss:,.0f} MiB (the dry-run line predicts "
            f"{dry_a + dry_pj * dj:,.1f} s)"
        )
        # the large dry run fixes the DAG slope better than the small sizes do
        dag_p = dry_a + max(ds - dry_a, 0.0) * jobs_p / max(dj, 1)
    t_light = dag_p + job_cpu_p / args.cores + gather_p
    print(f"""
Prediction for {P:,} pairs ({runs_p:,} runs, {jobs_p:,} jobs):
  local, {args.cores} cores, from the wall fit:   {local_fit:>10,.0f} s = {local_fit / 3600:.1f} h
  local, from CPU, Snakemake light: {t_light:>10,.0f} s = {t_light / 3600:.1f} h \
(DAG {dag_p:,.0f} s + job CPU {job_cpu_p:,.0f} s / {args.cores} cores + gathers {gather_p:,.0f} s)
  Snakemake's scheduling CPU extrapolated (jobs^{expo:.2f}): {sched_p:,.3g} s""")
    if args.cores > 1 and sched_p > t_light:
        t_sat = dag_p + job_cpu_p / (args.cores - 1) + gather_p
        print(
            f"  -> more than the run lasts: Snakemake would keep one core busy, leaving "
            f"{args.cores - 1} to the jobs: {t_sat:,.0f} s = {t_sat / 3600:.1f} h"
        )
    print(f"""  cluster: {args.slots} concurrent 1-core slots. A cluster job = the per-run jobs
  (ingest and steps 2-5, {", ".join(PER_RUN_RULES[1:])}) of batch_size runs, one after
  another on one core: {args.job_overhead_s:g} s (queue + start-up) + batch_size x {per} pairs
  x {cpu_pp:.3f} s. Wall = DAG build {dag_p:,.0f} s + waves x cluster job + gathers and table
  {gather_p:,.0f} s. Snakemake's scheduling CPU runs on the head node alongside the jobs (its
  extrapolation above: up to a busy head-node core), not counted in the wall.""")
    crows = []
    for bs in sorted({1, 10, args.batch_size, 1000}):
        cj = math.ceil(runs_p / bs)
        per_job = args.job_overhead_s + min(bs, runs_p) * per * cpu_pp
        w = cluster_wall_s(P, per, cpu_pp, dag_p, gather_p, args.slots, bs, args.job_overhead_s)
        crows.append(
            [
                bs,
                f"{cj:,}",
                f"{math.ceil(cj / args.slots):,}",
                f"{per_job:,.0f}",
                f"{w:,.0f}",
                f"{w / 3600:.2f}",
                f"{cj * per_job / 3600:,.0f}",
            ]
        )
    print(
        fmt_table(
            crows,
            ["batch_size", "cluster jobs", "waves", "s/cluster job", "wall s", "wall h", "core-h"],
        )
    )


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--pairs", type=int, nargs="+", default=[10, 100, 1000])
    ap.add_argument("--quick", action="store_true", help="pairs 10 and 50")
    ap.add_argument("--platoon", type=int, default=11, help="vehicles per run (>= 2)")
    ap.add_argument("--duration-s", type=float, default=250.0)
    ap.add_argument(
        "--position-noise-m",
        type=float,
        default=0.0,
        help="white noise s.d. added to positions (default 0: smoothed data)",
    )
    ap.add_argument("--segments", choices=["none", "oscillation"], default="none")
    ap.add_argument("--cores", type=int, default=2)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--predict", type=int, default=100_000)
    ap.add_argument(
        "--dag-pairs",
        type=int,
        default=0,
        help="also time a dry run on this many pairs of empty files (0: skip)",
    )
    ap.add_argument("--slots", type=int, default=200)
    ap.add_argument("--batch-size", type=int, default=100)
    ap.add_argument("--job-overhead-s", type=float, default=30.0)
    ap.add_argument(
        "--snakemake-args",
        default="",
        help="extra Snakemake options, e.g. '--max-jobs-per-timespan 1000/10s'",
    )
    ap.add_argument("--keep", action="store_true", help="keep the temporary directories")
    ap.add_argument(
        "--json", type=Path, default=None, help="also write the raw measurements to this JSON file"
    )
    ap.add_argument(
        "--from-json",
        type=Path,
        default=None,
        help="print the report of a --json file again (runs nothing; the model "
        "options --predict --slots --batch-size --job-overhead-s apply)",
    )
    ap.add_argument(
        "--ngsim",
        type=int,
        nargs="+",
        default=None,
        help="NGSIM-layout sections of these pair counts instead (issue 10 targets; "
        "benchmarks/_scaling_ngsim.py); --batch-size is then the config's batch_size, "
        "--dag-pairs the size of the cached-listing dry run",
    )
    ap.add_argument(
        "--tau-models",
        action="store_true",
        help="with --ngsim: also run the tau~ model comparison and its step invariance "
        "(issue 17; job CPU target 0.12 s/pair, and without them 0.1 s/pair)",
    )
    ap.add_argument(
        "--cold",
        action="store_true",
        help="with --ngsim: no numba warm-up run first (a fresh checkout's first jobs then "
        "also compile the kernels)",
    )
    args = ap.parse_args(argv)
    if args.ngsim:
        if args.from_json is not None:
            ap.error("--from-json re-prints the synthetic-pairs runs only, not --ngsim")
        sys.path.insert(0, str(Path(__file__).resolve().parent))
        from _scaling_ngsim import run as run_ngsim

        return run_ngsim(
            sorted(set(args.ngsim)),
            args.cores,
            args.batch_size,
            args.dag_pairs,
            args.predict,
            args.keep,
            tau=args.tau_models,
            warm=not args.cold,
            json_path=args.json,
        )
    if args.platoon < 2:
        ap.error("--platoon must be at least 2 (a leader and a follower)")
    if args.from_json is not None:
        saved = json.loads(args.from_json.read_text())
        for key in ("platoon", "cores", "duration_s"):
            setattr(args, key, saved["args"][key])
        dag = tuple(saved["dag"]) if saved["dag"] else None
        report([Result.from_json(d) for d in saved["results"]], args, dag)
        return 0
    sizes = [10, 50] if args.quick else sorted(set(args.pairs))
    print(
        f"cores: {os.cpu_count()}, load average at start: "
        + " ".join(f"{x:.2f}" for x in os.getloadavg()),
        flush=True,
    )
    results: list[Result] = []
    dag = None
    tmp_dirs: list[str] = []
    try:
        for n in sizes:
            root = Path(tempfile.mkdtemp(prefix=f"wavetime_scaling_{n}_"))
            tmp_dirs.append(str(root))
            print(f"running {n} pairs in {root} ...", flush=True)
            r = measure(n, args, root)
            print(
                f"  {r.proc.wall_s:.1f} s wall, {r.jobs} jobs, load "
                + " ".join(f"{x:.2f}" for x in r.proc.load),
                flush=True,
            )
            results.append(r)
            if not args.keep:
                shutil.rmtree(root, ignore_errors=True)
        if args.dag_pairs:
            root = Path(tempfile.mkdtemp(prefix="wavetime_scaling_dag_"))
            tmp_dirs.append(str(root))
            print(f"dry run on {args.dag_pairs} pairs of empty files in {root} ...", flush=True)
            ds, dj, drss = dry_run_at(args.dag_pairs, args, root)
            dag = (args.dag_pairs, ds, dj, drss)
    except RuntimeError as exc:
        print(f"\nFAILED: {exc}", file=sys.stderr)
        return 1
    finally:
        if not args.keep:
            for d in tmp_dirs:
                shutil.rmtree(d, ignore_errors=True)
        else:
            print("kept: " + " ".join(tmp_dirs))
    if args.json is not None:
        args.json.write_text(
            json.dumps(
                {
                    "args": {
                        k: (str(v) if isinstance(v, Path) else v) for k, v in vars(args).items()
                    },
                    "dag": dag,
                    "results": [r.to_json() for r in results],
                },
                indent=1,
            )
        )
    report(results, args, dag)
    return 0


if __name__ == "__main__":
    sys.exit(main())
