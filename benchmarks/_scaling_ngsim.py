"""NGSIM-layout throughput (issue 10) for ``bench_scaling.py --ngsim N [N ...]``.

For every ``N`` a synthetic NGSIM section (``wavetime.synthetic_ngsim``: 3 lanes, Newell's
rule, one cut-in per ~22 pairs, sized for at least ``N`` pairs of >= 30 s, the sizing of
``bench_ngsim.py``) is written as a classic NGSIM CSV and run through the data analysis as one data
set (``format: ngsim``, ``batch_size`` runs per job, the production ``newell`` section):
targets ``newell, adf, vasicek, ou_robust`` ``.parquet`` (with ``--tau-models`` also
``tau_models`` and ``tau_models_steps``, issue 17: the job CPU target is then 0.12 s/pair and
the report also gives the job CPU without those two steps, against issue 10's 0.1 s). Measured:

* **DAG build**: ``snakemake -n`` twice (first: the file's pieces are listed and cached in
  ``{results}/.pieces``; second: from the cache);
* **wall** and **CPU** of the run: the whole process tree (``RUSAGE_CHILDREN``), Snakemake's
  own (psutil), and *job CPU* = tree - Snakemake;
* **start-up + imports per job**: for each kind of job (ingest, each batch step, the
  gathers and the table) a fresh interpreter importing every module that kind's first job
  had loaded when it exited (:func:`replayed_startup_cpu_s`), CPU measured, times the number
  of jobs of that kind in the dry run; also printed, the former estimate from hand-listed
  imports (``snakemake.script`` for the script preamble, ``wavetime.pipeline.batch`` and the
  science its step calls: :data:`STEP_IMPORTS`), which over-counted the jobs that import
  less than the list (a gather: 1.80 s listed, 0.31 s CPU for the whole job);
* **peak RSS of any job**: ``max_rss`` of the jobs' benchmark TSVs;
* **CPU per rule**, exact: every Python process of the run writes its own CPU
  (``getrusage`` at exit) and its Snakemake rule, through a ``sitecustomize`` put on the jobs'
  ``PYTHONPATH`` (:data:`_SITE`; the gathers and the table, which have no benchmark file,
  included); and the ``cpu_time`` column of the benchmark TSVs, summed by rule. The TSVs
  undercount: Snakemake samples a job's CPU every 0.5 s for its first 15 s, then every
  30 s, and keeps the last sample, so the CPU after it is lost (up to 30 s per job; at 10^4
  pairs in batches of 2500 that was most of the 34 ms/pair the TSVs did not attribute);
* **numba warm-up**: before the timed run the kernels are compiled into their caches by the
  same analysis on a 60-pair section (untimed, its CPU printed): a kernel compiles once per
  change of its source file (a fresh checkout: every kernel), which a long run pays once,
  not per pair; ``--cold`` skips it.

The 10^5 prediction is ``DAG build at 10^5`` (a dry run on 10 placeholder files whose cached
piece lists name 10^4 runs each: the steady state; the first listing of real files costs the
measured read + pairing time, ``bench_ngsim.py``) + job CPU per pair at the largest ``N`` x
10^5 / cores + Snakemake's CPU per pair x 10^5 (it runs beside the jobs; counted in full).
"""

from __future__ import annotations

import json
import math
import os
import re
import resource
import shutil
import subprocess
import sys
import time
from pathlib import Path

import yaml

from wavetime.io import ReaderLimits
from wavetime.meta import _jsonable

REPO = Path(__file__).resolve().parents[1]
TARGETS = ("newell", "adf", "vasicek", "ou_robust")
#: issue 17: the tau~ model comparison and its step invariance, with ``--tau-models``
TAU_TARGETS = ("tau_models", "tau_models_steps")
#: the tau~ steps' rules (their CPU is left out of "job CPU without tau~ models")
TAU_RULES = ("tau_models", "tau_models_steps")
_BASE = "import snakemake.script, pandas, pyarrow.parquet, wavetime.pipeline.batch"
_STATS = (
    "; from statsmodels.tsa.stattools import adfuller, kpss"
    "; from statsmodels.stats.diagnostic import acorr_ljungbox"
    "; from arch.unitroot import ADF, PhillipsPerron"
)
#: what a job of each kind imports (workflow/scripts/batch_step.py and the step's science,
#: wavetime.pipeline.batch.RUN_STEPS; the ingest; the gathers and the table)
STEP_IMPORTS = {
    "ingest": f"{_BASE}, wavetime.io",
    "newell": f"{_BASE}, wavetime.pipeline.analysis, wavetime.newell, wavetime.wave_speed",
    "wave_travel_time": f"{_BASE}, wavetime.pipeline.analysis, wavetime.wave",
    "adf_vasicek": f"{_BASE}, wavetime.pipeline.analysis, wavetime.stats{_STATS}",
    "ou_robust": f"{_BASE}, wavetime.pipeline.robust, wavetime.stats",
    "ou_by_interval": f"{_BASE}, wavetime.pipeline.robust, wavetime.stats",
    "adequacy": f"{_BASE}, wavetime.pipeline.robust, wavetime.stats{_STATS}",
    "tau_models": f"{_BASE}, wavetime.pipeline.tau_models, wavetime.tau_models",
    "tau_models_steps": f"{_BASE}, wavetime.pipeline.tau_models, wavetime.tau_models",
    "other": f"{_BASE}, wavetime.pipeline, wavetime.stats, wavetime.plots{_STATS}",
}
_KIND = re.compile(
    r"^(ingest|"
    + "|".join(sorted((k for k in STEP_IMPORTS if k != "ingest"), key=len, reverse=True))
    + r")_"
)
#: the ``sitecustomize`` of the benchmarked jobs: each Python process writes, at exit, its own
#: CPU and its rule (a Snakemake script job's ``snakemake.rule``) to ``$WAVETIME_BENCH_CPU_DIR``
_SITE = """\
import os

if os.environ.get("WAVETIME_BENCH_CPU_DIR"):
    import atexit

    def _wavetime_bench_cpu():
        import json, resource, sys

        job = getattr(sys.modules.get("__main__"), "snakemake", None)
        r = resource.getrusage(resource.RUSAGE_SELF)
        rec = {"rule": getattr(job, "rule", None), "cpu_s": r.ru_utime + r.ru_stime}
        # what the process had imported, for the replayed start-up (replayed_startup_cpu_s)
        rec["modules"] = sorted(m for m in sys.modules if not m.startswith("__"))
        path = os.path.join(os.environ["WAVETIME_BENCH_CPU_DIR"], f"{os.getpid()}.json")
        with open(path, "w") as f:
            json.dump(rec, f)

    atexit.register(_wavetime_bench_cpu)
"""
#: pairs of the untimed warm-up run that compiles the numba kernels into their caches
WARM_PAIRS = 60

TARGET = {
    "job CPU per pair (s)": 0.1,
    "start-up share of job CPU": 0.10,
    "wall 10^4 pairs (s)": 600.0,
    "10^5 predicted (h)": 1.5,
    "DAG build 10^5 (s)": 60.0,
    "peak job RSS (MiB)": 1024.0,
}


def _workdir(root: Path, batch_size: int) -> Path:
    wd = root / "wd"
    for item in ("Snakefile", "workflow", "config", "envs", "data/paper"):
        src = REPO / item
        (wd / item).parent.mkdir(parents=True, exist_ok=True)
        if src.is_dir():
            shutil.copytree(src, wd / item, ignore=shutil.ignore_patterns("__pycache__"))
        else:
            shutil.copy2(src, wd / item)
    full = yaml.safe_load((REPO / "config" / "config.yaml").read_text())
    cfg = {
        "datasets": {
            "hefei": None,
            "vicolungo": None,
            "ngsim": {"format": "ngsim", "path": "data/ngsim", "pattern": "*.csv"},
        },
        "newell": full["newell"],
        "batch_size": batch_size,
        "tables": {"table1": ["ngsim"], "table2": []},
    }
    (wd / "ngsim.yaml").write_text(yaml.safe_dump(cfg))
    (wd / "data" / "ngsim").mkdir(parents=True, exist_ok=True)
    return wd


def _cmd(cores: int, *extra: str, tau: bool = False) -> list[str]:
    exe = Path(sys.executable).with_name("snakemake")
    tg = [f"results-smoke/ngsim/{t}.parquet" for t in TARGETS + (TAU_TARGETS if tau else ())]
    return [
        str(exe),
        f"-c{cores}",
        *extra,
        *tg,
        "--configfile",
        "config/smoke.yaml",
        "ngsim.yaml",
        "--replace-workflow-config",
        "--max-jobs-per-timespan",
        "1000/10s",
    ]


def _env(root: Path | None = None) -> dict[str, str]:
    """The jobs' environment: one BLAS thread; with ``root``, the per-process CPU records
    (:data:`_SITE`) in ``root / "cpu"``."""
    env = dict(os.environ, OPENBLAS_NUM_THREADS="1", OMP_NUM_THREADS="1")
    if root is not None:
        site, cpu = root / "site", root / "cpu"
        site.mkdir(parents=True, exist_ok=True)
        cpu.mkdir(parents=True, exist_ok=True)
        (site / "sitecustomize.py").write_text(_SITE)
        env["PYTHONPATH"] = os.pathsep.join(filter(None, [str(site), env.get("PYTHONPATH")]))
        env["WAVETIME_BENCH_CPU_DIR"] = str(cpu)
    return env


def cpu_records(root: Path) -> dict[str, float]:
    """Exact CPU seconds by job kind (ingest, each step, ``other``: the gathers and the table)
    from the records of :data:`_SITE`; processes that are not a job (Snakemake) are left out."""
    out: dict[str, float] = {}
    for f in sorted((root / "cpu").glob("*.json")):
        rec = json.loads(f.read_text())
        if not rec.get("rule"):
            continue
        kind = _kind_of(rec["rule"])
        out[kind] = out.get(kind, 0.0) + float(rec["cpu_s"])
    return out


def _timed(
    cmd: list[str], cwd: Path, env: dict[str, str] | None = None
) -> tuple[float, float, str]:
    env = env or _env()
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, env=env)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd[:3])} ... failed:\n{proc.stderr[-3000:]}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return wall, cpu, proc.stdout + proc.stderr


def startup_cpu_s() -> dict[str, float]:
    """CPU of a fresh interpreter importing what a job of each kind imports (median of 3)."""
    out = {}
    for kind, imports in STEP_IMPORTS.items():
        vals = []
        for _ in range(3):
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            subprocess.run([sys.executable, "-c", imports], check=True)
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            vals.append((after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime))
        out[kind] = sorted(vals)[1]
    return out


#: a fresh interpreter importing the modules listed in the file ``sys.argv[1]``, in order (a
#: module that fails to import alone is skipped)
_REPLAY = """\
import importlib, sys
for m in open(sys.argv[1]).read().split():
    try:
        importlib.import_module(m)
    except BaseException:
        pass
"""


def _kind_of(rule: str) -> str:
    k = _KIND.match(rule)
    return k.group(1) if k and not rule.endswith("_gather") else "other"


def replayed_startup_cpu_s(root: Path) -> dict[str, float]:
    """Start-up + imports per job kind, from what the jobs really imported: for each kind, a
    fresh interpreter imports every module its first job (by rule name) had loaded at exit
    (:data:`_SITE`), CPU measured (median of 3). Unlike :func:`startup_cpu_s` (hand-listed
    imports) this counts each step's lazy science imports exactly and no more: the hand list
    gave the gathers 1.80 s of start-up where the whole gather job took 0.31 s CPU."""
    first: dict[str, dict] = {}
    for f in sorted((root / "cpu").glob("*.json")):
        rec = json.loads(f.read_text())
        if not rec.get("rule") or not rec.get("modules"):
            continue
        kind = _kind_of(rec["rule"])
        if kind not in first or rec["rule"] < first[kind]["rule"]:
            first[kind] = rec
    out = {}
    env = _env()
    for kind, rec in sorted(first.items()):
        mods = root / f"modules_{kind}.txt"
        mods.write_text("\n".join(rec["modules"]))
        vals = []
        for _ in range(3):
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            subprocess.run([sys.executable, "-c", _REPLAY, str(mods)], check=True, env=env)
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            vals.append((after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime))
        out[kind] = sorted(vals)[1]
    return out


def job_kinds(dry_run: str) -> dict[str, int]:
    """Jobs of each kind of :data:`STEP_IMPORTS` in a dry run's log."""
    counts: dict[str, int] = {}
    for line in dry_run.splitlines():
        m = re.match(r"^\s*(?:local)?rule (\w+):", line)
        if m:
            kind = _kind_of(m.group(1))
            counts[kind] = counts.get(kind, 0) + 1
    return counts


def _section(root: Path, n: int, batch_size: int, seed: int) -> Path:
    """A working directory with a synthetic NGSIM section of >= ``n`` pairs."""
    from wavetime.synthetic_ngsim import synthetic_ngsim, write_ngsim

    wd = _workdir(root, batch_size)
    syn = synthetic_ngsim(
        n_per_lane=math.ceil(1.12 * n / 3) + 1, n_cutins=max(1, n // 22), seed=seed
    )
    write_ngsim(syn, wd / "data" / "ngsim" / f"ngsim_{n}.csv")
    return wd


def warm_numba(cores: int, batch_size: int, root: Path, tau: bool = False) -> float:
    """CPU of the untimed warm-up: the analysis of a :data:`WARM_PAIRS`-pair section, which
    compiles every numba kernel it calls into its cache (module docstring)."""
    wd = _section(root, WARM_PAIRS, batch_size, seed=2)
    _, cpu, _ = _timed(_cmd(cores, tau=tau), wd)
    return cpu


def measure(
    n: int, cores: int, batch_size: int, root: Path, seed: int = 1, tau: bool = False
) -> dict:
    """One NGSIM-layout section of >= ``n`` pairs through the data analysis (module docstring)."""
    import pandas as pd
    import psutil

    wd = _section(root, n, batch_size, seed)
    dag_first, _, _ = _timed(_cmd(cores, "-n", tau=tau), wd)
    dag_cached, _, dry = _timed(_cmd(cores, "-n", tau=tau), wd)
    env = _env(root)
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    log_path = root / "snakemake.log"
    with open(log_path, "w") as log:
        p = subprocess.Popen(
            _cmd(cores, tau=tau), cwd=wd, stdout=log, stderr=subprocess.STDOUT, env=env
        )
        own = 0.0
        sp = psutil.Process(p.pid)
        while p.poll() is None:
            try:
                c = sp.cpu_times()
                own = c.user + c.system
            except psutil.Error:
                pass
            time.sleep(0.2)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if p.returncode != 0:
        raise RuntimeError(f"snakemake failed:\n{log_path.read_text()[-3000:]}")
    tree = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    res = wd / "results-smoke"
    pairs = len(pd.read_parquet(res / "ngsim" / "newell.parquet"))
    tsv = {f: pd.read_csv(f, sep="\t") for f in sorted((res / "benchmarks").rglob("*.tsv"))}
    max_rss = max(float(pd.to_numeric(t["max_rss"], errors="coerce").max()) for t in tsv.values())
    by_rule: dict[str, float] = {}
    for f, t in tsv.items():
        rule = f.relative_to(res / "benchmarks").parts[0]
        cpu = float(pd.to_numeric(t["cpu_time"], errors="coerce").fillna(0.0).sum())
        by_rule[rule] = by_rule.get(rule, 0.0) + cpu
    kinds = job_kinds(dry)
    n_jobs = sum(kinds.values())
    return {
        "kinds": kinds,
        "n": n,
        "pairs": pairs,
        "cores": cores,
        "batch_size": batch_size,
        "jobs": n_jobs,
        "dag_first_s": dag_first,
        "dag_cached_s": dag_cached,
        "wall_s": wall,
        "tree_cpu_s": tree,
        "snakemake_cpu_s": own,
        "job_cpu_s": tree - own,
        "max_job_rss_mib": max_rss,
        "cpu_by_rule_s": by_rule,
        "exact_cpu_by_rule_s": cpu_records(root),
        "startup_replayed_s": replayed_startup_cpu_s(root),
        "tau": tau,
    }


def dag_at(
    n_runs: int, cores: int, batch_size: int, root: Path, files: int = 10, tau: bool = False
) -> float:
    """Dry-run time of the data analysis on ``n_runs`` runs of ``files`` placeholder NGSIM
    files whose cached piece lists (``{results}/.pieces``) name the runs
    (wavetime.workflow.discovery.file_runs_cached trusts a sidecar of the same size, mtime
    and limits)."""
    from wavetime.workflow import Settings

    wd = _workdir(root, batch_size)
    cfg = yaml.safe_load((wd / "config" / "smoke.yaml").read_text())
    cfg.update(yaml.safe_load((wd / "ngsim.yaml").read_text()))
    limits = Settings.from_config(cfg).read_settings("ngsim").limits
    ReaderLimits(**limits)  # the same fields the workflow passes
    side = wd / "results-smoke" / ".pieces" / "ngsim"
    side.mkdir(parents=True)
    per = math.ceil(n_runs / files)
    for i in range(files):
        f = wd / "data" / "ngsim" / f"section_{i}.csv"
        f.write_text("placeholder\n")
        st = f.stat()
        runs = sorted(f"section_{i}_f{k + 2}_l{k + 1}_t0" for k in range(per))
        rec = {
            "format": "ngsim",
            "limits": _jsonable(dict(limits)),
            "size": st.st_size,
            "mtime_ns": st.st_mtime_ns,
            "sha256": "",
            "runs": runs,
            "summary": {},
        }
        (side / f"{f.name}.json").write_text(json.dumps(rec, sort_keys=True))
    wall, _, _ = _timed(_cmd(cores, "-n", tau=tau), wd)
    return wall


def _startup_share(r: dict, startup: dict[str, float]) -> tuple[float, float]:
    """``(share, hand-listed share)`` of a row: start-up CPU over job CPU, from the replayed
    imports when every kind has them, else from the hand-listed ones (both stored in ``r``)."""
    listed = sum(startup[k] * n for k, n in r["kinds"].items()) / r["job_cpu_s"]
    replayed = r.get("startup_replayed_s") or {}
    share = listed
    if replayed and all(k in replayed for k in r["kinds"]):
        share = sum(replayed[k] * n for k, n in r["kinds"].items()) / r["job_cpu_s"]
    r["startup_share"], r["startup_share_listed"] = share, listed
    return share, listed


def report(rows: list[dict], dag_1e5: float | None, startup: dict[str, float], predict: int) -> str:
    shown = ", ".join(f"{k} {v:.2f}" for k, v in startup.items())
    lines = [
        f"start-up + imports of one job (fresh interpreter), s CPU: {shown}",
        "pairs  cores  batch  jobs  DAG first/cached s  wall s  pairs/s  job CPU s/pair"
        "  start-up share  Snakemake CPU s  peak job RSS MiB",
    ]
    for r in rows:
        share, listed = _startup_share(r, startup)
        if share != listed:
            shown = ", ".join(f"{k} {v:.2f}" for k, v in r["startup_replayed_s"].items())
            lines[1:1] = [
                f"start-up replayed (the modules each kind's job imported), N = {r['pairs']}, "
                f"s CPU: {shown}",
                f"  start-up share of job CPU: replayed {share:.1%}, hand-listed {listed:.1%}",
            ]
        lines.append(
            f"{r['pairs']:5d}  {r['cores']:5d}  {r['batch_size']:5d}  {r['jobs']:4d}  "
            f"{r['dag_first_s']:8.1f} / {r['dag_cached_s']:5.1f}  {r['wall_s']:6.1f}  "
            f"{r['pairs'] / r['wall_s']:7.1f}  {r['job_cpu_s'] / r['pairs']:14.3f}  "
            f"{share:14.1%}  {r['snakemake_cpu_s']:15.1f}  {r['max_job_rss_mib']:16.0f}"
        )
    big = max(rows, key=lambda r: r["pairs"])
    rules = big.get("cpu_by_rule_s", {})
    if rules:
        shown = ", ".join(f"{k} {1000 * v / big['pairs']:.1f}" for k, v in sorted(rules.items()))
        lines.append(f"benchmark-TSV CPU per pair by rule (ms, N = {big['pairs']}): {shown}")
    exact = big.get("exact_cpu_by_rule_s", {})
    if exact:
        shown = ", ".join(f"{k} {1000 * v / big['pairs']:.1f}" for k, v in sorted(exact.items()))
        rest = big["job_cpu_s"] - sum(exact.values())
        lines.append(
            f"exact CPU per pair by job kind (ms, N = {big['pairs']}; 'other': the gathers and"
            f" the table): {shown}; {1000 * sum(exact.values()) / big['pairs']:.1f} in all,"
            f" {1000 * rest / big['pairs']:.1f} of the job CPU in no Python job"
        )
    per_job = big["job_cpu_s"] / big["pairs"]
    per_snake = big["snakemake_cpu_s"] / big["pairs"]
    pred_h = ((dag_1e5 or 0.0) + predict * (per_job / big["cores"] + per_snake)) / 3600
    got = {
        "job CPU per pair (s)": per_job,
        "start-up share of job CPU": big["startup_share"],
        "wall 10^4 pairs (s)": big["wall_s"] * 10_000 / big["pairs"],
        "10^5 predicted (h)": pred_h,
        "DAG build 10^5 (s)": dag_1e5 if dag_1e5 is not None else float("nan"),
        "peak job RSS (MiB)": max(r["max_job_rss_mib"] for r in rows),
    }
    target = dict(TARGET)
    if big.get("tau"):
        # issue 17: the whole job CPU with the tau~ comparison, and without it issue 10's
        tau_cpu = sum((exact or rules).get(r, 0.0) for r in TAU_RULES)
        got["job CPU per pair without tau~ (s)"] = (big["job_cpu_s"] - tau_cpu) / big["pairs"]
        target["job CPU per pair without tau~ (s)"] = TARGET["job CPU per pair (s)"]
        target["job CPU per pair (s)"] = 0.12
    lines.append(f"targets (largest N = {big['pairs']} pairs, {big['cores']} cores):")
    for k, v in got.items():
        ok = "met" if v <= target[k] else ("NOT MET" if v == v else "not measured")
        lines.append(f"  {k:34s} {v:10.3f}   target <= {target[k]:g}   {ok}")
    return "\n".join(lines)


def run(
    sizes: list[int],
    cores: int,
    batch_size: int,
    dag_runs: int,
    predict: int,
    keep: bool,
    tau: bool = False,
    warm: bool = True,
    json_path: Path | None = None,
) -> int:
    """Measure every size, print the report and, with ``json_path``, write its rows there
    (each size's measurements with its start-up shares, the DAG build at ``dag_runs``, the
    hand-listed start-up per kind)."""
    import tempfile

    rows, dirs = [], []
    try:
        startup = startup_cpu_s()
        if warm:
            root = Path(tempfile.mkdtemp(prefix="wavetime_ngsim_warm_"))
            dirs.append(root)
            cpu = warm_numba(cores, batch_size, root, tau=tau)
            print(
                f"numba warm-up ({WARM_PAIRS}-pair section, untimed): {cpu:.1f} s CPU", flush=True
            )
        for n in sizes:
            root = Path(tempfile.mkdtemp(prefix=f"wavetime_ngsim_{n}_"))
            dirs.append(root)
            print(f"NGSIM-layout section of >= {n} pairs in {root} ...", flush=True)
            rows.append(measure(n, cores, batch_size, root, tau=tau))
            print(f"  {rows[-1]['pairs']} pairs, {rows[-1]['wall_s']:.1f} s wall", flush=True)
        dag = None
        if dag_runs:
            root = Path(tempfile.mkdtemp(prefix="wavetime_ngsim_dag_"))
            dirs.append(root)
            print(f"dry run on {dag_runs} runs (cached piece lists) in {root} ...", flush=True)
            dag = dag_at(dag_runs, cores, batch_size, root, tau=tau)
    except RuntimeError as exc:
        print(f"FAILED: {exc}", file=sys.stderr)
        return 1
    finally:
        if not keep:
            for d in dirs:
                shutil.rmtree(d, ignore_errors=True)
    print(report(rows, dag, startup, predict))
    if json_path is not None:
        saved = {"rows": rows, "dag_s": dag, "dag_runs": dag_runs, "startup_listed_s": startup}
        json_path.write_text(json.dumps(_jsonable(saved), indent=1, sort_keys=True))
    return 0
