"""Integration: the smoke config through the real Snakemake DAG, in a temporary directory.

Checks every output's schema and provenance metadata, that touching one raw file reruns only
the jobs downstream of it, and (issue 4) that outputs are byte-identical across -c1 / -c2.
"""

from __future__ import annotations

import hashlib
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import yaml

from wavetime.meta import read_metadata
from wavetime.pipeline.batch_tables import read_batch_runs
from wavetime.results import (
    ADEQUACY_TABLE,
    ADF_TABLE,
    NEWELL_TABLE,
    ROBUST_TABLE,
    VASICEK_TABLE,
    columns,
)

REPO = Path(__file__).resolve().parents[1]
SMOKE = REPO / "config" / "smoke.yaml"
pytestmark = [pytest.mark.integration, pytest.mark.slow]


def _snakemake() -> list[str]:
    exe = Path(sys.executable).with_name("snakemake")
    return [str(exe)] if exe.exists() else [sys.executable, "-m", "snakemake"]


def make_workdir(dest: Path) -> Path:
    """Copy the workflow and only the raw files the smoke config uses into ``dest``."""
    dest.mkdir(parents=True, exist_ok=True)
    for item in ["Snakefile", "workflow", "config", "envs", "data/paper"]:
        src = REPO / item
        (dest / item).parent.mkdir(parents=True, exist_ok=True)
        (shutil.copytree if src.is_dir() else shutil.copy2)(src, dest / item)
    cfg = yaml.safe_load(SMOKE.read_text())
    for ds in cfg["datasets"].values():
        folder = REPO / ds["path"]
        for f in sorted(folder.glob(ds["pattern"])):
            target = dest / ds["path"] / f.name
            target.parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(f, target)
    return dest


def run_smoke(workdir: Path, *extra: str, cores: int = 2) -> subprocess.CompletedProcess:
    cmd = [
        *_snakemake(),
        f"-c{cores}",
        "--configfile",
        "config/smoke.yaml",
        "--replace-workflow-config",
        *extra,
    ]
    return subprocess.run(cmd, cwd=workdir, capture_output=True, text=True, timeout=900)


class BackgroundRun:
    """``run_smoke`` started now, its stdout and stderr going to files beside the work
    directory (a pipe nobody reads while it runs would fill and stall Snakemake)."""

    def __init__(self, workdir: Path, *extra: str, cores: int = 2) -> None:
        self.workdir = workdir
        self._out = workdir.with_name(workdir.name + ".out")
        self._err = workdir.with_name(workdir.name + ".err")
        cmd = [*_snakemake(), f"-c{cores}", "--configfile", "config/smoke.yaml"]
        cmd += ["--replace-workflow-config", *extra]
        with open(self._out, "w") as out, open(self._err, "w") as err:
            self.proc = subprocess.Popen(
                cmd, cwd=workdir, stdout=out, stderr=err, start_new_session=True
            )

    def wait(self, timeout: float = 900) -> subprocess.CompletedProcess:
        self.proc.wait(timeout=timeout)
        return subprocess.CompletedProcess(
            self.proc.args, self.proc.returncode, self._out.read_text(), self._err.read_text()
        )

    def stop(self) -> None:
        """Kill the run and its jobs if it still runs (a session that never waited for it)."""
        if self.proc.poll() is None:
            os.killpg(self.proc.pid, 9)
            self.proc.wait()


def finished_smoke_workdir(tmp_path_factory, name: str) -> Path:
    """A fresh work directory ``name`` with one finished smoke run (fails the test if not)."""
    wd = make_workdir(tmp_path_factory.mktemp(name))
    proc = run_smoke(wd)
    assert proc.returncode == 0, proc.stderr[-4000:]
    return wd


def run_datasets(work: Path, datasets: dict, targets: list[str], *, timeout: float) -> None:
    """Make ``targets`` in ``work`` on the smoke config with ``datasets`` in place of its own
    (a second config file, ``variants.yaml``); fails the test on a non-zero exit."""
    (work / "variants.yaml").write_text(yaml.safe_dump({"datasets": datasets}))
    cmd = [
        *_snakemake(),
        "-c2",
        *targets,
        "--configfile",
        "config/smoke.yaml",
        "variants.yaml",
        "--replace-workflow-config",
    ]
    proc = subprocess.run(cmd, cwd=work, capture_output=True, text=True, timeout=timeout)
    assert proc.returncode == 0, proc.stderr[-4000:]


#: the per-series tables of every data set and their columns, in order (wavetime.results)
CONTRACT = {
    t.name: columns(t)
    for t in (NEWELL_TABLE, ADF_TABLE, VASICEK_TABLE, ROBUST_TABLE, ADEQUACY_TABLE)
}


def test_outputs_follow_the_contract(smoke_run):
    res = smoke_run / "results-smoke"
    cfg = yaml.safe_load(SMOKE.read_text())
    for ds, spec in cfg["datasets"].items():
        for name, cols in CONTRACT.items():
            df = pd.read_parquet(res / ds / name)
            assert list(df.columns) == cols, (ds, name, list(df.columns), cols)
            assert len(df) > 0
            meta = read_metadata(res / ds / name)
            assert meta["version"] and len(meta["config_hash"]) == 16
        # one batch per data set (batch_size 250): tau~ of every run in batches/.../0.parquet
        wtts = read_batch_runs(res / ds / "batches" / "wave_travel_time" / "0.parquet")
        for f in sorted((REPO / spec["path"]).glob(spec["pattern"])):
            run = re.sub(r"\.(csv\.gz|txt|csv)$", "", f.name)
            wtt = wtts[run]
            assert list(wtt.columns) == ["time_s", "follower", "segment", "tau_tilde_s", "xi"]
            assert wtt["tau_tilde_s"].notna().any()
            canon = pd.read_parquet(res / ds / "canonical" / f"{run}.parquet")
            assert list(canon.columns)[:5] == [
                "run",
                "vehicle",
                "time_s",
                "position_m",
                "speed_mps",
            ]
    for t in ["table1", "table2"]:
        tab = pd.read_parquet(res / "tables" / f"{t}.parquet")
        # the paper's estimator, then the robust one (issue 8), alpha, mu, sigma each
        assert list(tab["parameter"]) == ["alpha", "mu", "sigma"] * 2
        est = list(tab["estimator"].str.split(":").str[0])
        assert est == ["paper"] * 3 + ["robust"] * 3
        need = {"sample_size", "median", "mean", "std", "mean_abs_t", "median_low", "median_high"}
        assert need <= set(tab.columns)
        assert (res / "tables" / f"{t}.png").stat().st_size > 1000
    tab3 = pd.read_parquet(res / "tables" / "table3.parquet")
    assert {"vmax_mps", "a_mps2", "tau_s", "sigma_tilde_s", "s0_m", "tau_tilde_max_s"} <= set(tab3)
    assert len(tab3) == 2 and tab3["set"].iloc[0].startswith("paper")
    fig12 = pd.read_parquet(res / "figures" / "fig12.parquet")
    assert (fig12["armpse"] > 0).all() and len(fig12) == 2
    fig09 = pd.read_parquet(res / "figures" / "fig09.parquet")
    assert {"car", "std_sim_mps", "std_theory_mps"} <= set(fig09)
    ssa = pd.read_parquet(res / "model" / "ssa.parquet")
    assert {"alpha_per_s", "sigma", "lambda_per_s"} <= set(ssa)
    for fig in [f"fig{i:02d}" for i in range(3, 15)]:
        assert (res / "figures" / f"{fig}.png").read_bytes()[:4] == b"\x89PNG"
        assert len(pd.read_parquet(res / "figures" / f"{fig}.parquet")) > 0


def test_report_renders_in_a_headless_browser(smoke_run):
    sys.path.insert(0, str(REPO / "tests"))
    from report_check import browser_available, check_report

    report = smoke_run / "results-smoke" / "report.html"
    proc = run_smoke(smoke_run, "--report", str(report))
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert report.stat().st_size > 100_000
    if not browser_available():
        pytest.skip("chromium/chromedriver not installed (.ci/install_browser.sh installs them)")
    assert check_report(report) == []


#: steps 1-5 run per batch (workflow/rules/batch.smk): rule {step}_<dataset>_<k>
_BATCH_RULE = re.compile(
    r"^(ingest|ingest_file|newell|wave_travel_time|adf_vasicek|ou_robust|ou_by_interval"
    r"|adequacy)_.+_\d+$"
)


def _job_counts(dry_run_stdout: str) -> dict[str, int]:
    """Jobs per rule of a dry run; the batch rules of one step are counted together."""
    block = dry_run_stdout.split("Job stats:")[-1]
    counts: dict[str, int] = {}
    for line in block.splitlines():
        m = re.match(r"^(\w+)\s+(\d+)$", line.strip())
        if m and m.group(1) != "total":
            b = _BATCH_RULE.match(m.group(1))
            name = b.group(1) if b else m.group(1)
            counts[name] = counts.get(name, 0) + int(m.group(2))
    return counts


def test_editing_one_raw_file_reruns_only_its_downstream(smoke_run, tmp_path):
    # a copy of the finished run (files, mtimes and .snakemake metadata): the module's
    # fixture stays as it was for the tests that compare bytes with it
    wd = tmp_path / "edited"
    shutil.copytree(smoke_run, wd, symlinks=True)
    proc = run_smoke(wd, "-n")
    assert proc.returncode == 0
    assert "Nothing to be done" in proc.stdout + proc.stderr
    raw = wd / "data/raw/hefei/dataVehicle101.txt"
    os.utime(raw, None)  # a touch alone: Snakemake compares checksums, nothing reruns
    assert "Nothing to be done" in (lambda p: p.stdout + p.stderr)(run_smoke(wd, "-n"))
    with open(raw, "a") as fh:  # an edit (a trailing blank line: same data, new content)
        fh.write("\n")
    proc = run_smoke(wd, "-n")
    counts = _job_counts(proc.stdout)
    # the one run's chain, then the hefei gathers/table and the figures that read hefei runs
    # the batch holding the run: its ingest (step 1) and steps 2-5
    assert counts.get("ingest") == 1, counts
    for step in ["newell", "wave_travel_time", "adf_vasicek", "ou_robust", "adequacy"]:
        assert counts.get(step) == 1, (step, counts)
    # the gathers of hefei's newell, ou_robust, ou_by_interval, adequacy, and of its tau~
    # model comparison (tau_models, tau_models_steps; issue 17)
    assert counts.get("gather") == 6, counts
    for rule in ["adf_vasicek_gather", "newell_identifiability"]:
        assert counts.get(rule) == 1, (rule, counts)
    assert counts.get("paper_table") == 1  # table1 only: table2 is vicolungo
    for rule in [
        "fig03_spatiotemporal",
        "fig08_oscillation",
        "platoon_calibration",
        "fig09_sqrt_n",
        "bottleneck_case",
    ]:
        assert rule not in counts, (rule, counts)  # they read no Hefei run


def _hashes(root: Path) -> dict[str, str]:
    out = {}
    for p in sorted(root.rglob("*")):
        if p.suffix in (".parquet", ".png") and "benchmarks" not in p.parts:
            out[str(p.relative_to(root))] = hashlib.sha256(p.read_bytes()).hexdigest()
    return out


def test_same_bytes_on_one_core_at_one_run_per_job(smoke_run, one_core_run):
    """The smoke config at -c1 and ``batch_size: 1`` (one job per run) against the fixture's
    -c2 run at the default batch size (one batch per data set): every output the same bytes,
    except the batch tables themselves (``batches/``: their cut is the batching;
    tests/test_ngsim_dag.py compares them across core counts). The -c1 run is a fresh work
    directory of its own, started beside the -c2 run (tests/conftest.py: one_core_run)."""
    proc = one_core_run.wait()
    assert proc.returncode == 0, proc.stderr[-3000:]
    wd = one_core_run.workdir
    assert "newell_hefei_1" in proc.stdout + proc.stderr  # one job per Hefei run
    a, b = _hashes(smoke_run / "results-smoke"), _hashes(wd / "results-smoke")
    a, b = ({k: v for k, v in h.items() if "/batches/" not in k} for h in (a, b))
    assert a.keys() == b.keys() and len(a) > 20
    differ = [k for k in a if a[k] != b[k]]
    assert not differ, differ


def test_changing_one_config_value_reruns_exactly_its_jobs(smoke_run, tmp_path):
    cfg = yaml.safe_load((smoke_run / "config/smoke.yaml").read_text())
    cfg["adf"]["maxlag"] = 15
    changed = tmp_path / "changed.yaml"
    changed.write_text(yaml.safe_dump(cfg))
    cmd = [*_snakemake(), "-n", "--configfile", str(changed), "--replace-workflow-config"]
    proc = subprocess.run(cmd, cwd=smoke_run, capture_output=True, text=True, timeout=300)
    counts = _job_counts(proc.stdout)
    # adf.* reaches the ADF/Vasicek batches (one per data set here, 2 + 1 runs) and the
    # sensitivity runs through params; nothing upstream (tests/test_reruns.py: every key)
    assert counts.get("adf_vasicek") == 2 and counts.get("sensitivity_run") == 3, counts
    for rule in [
        "ingest",
        "newell",
        "wave_travel_time",
        "ou_robust",
        "adequacy",
        "trajectory_calibration",
        "platoon_calibration",
        "fig09_sqrt_n",
        "bottleneck_case",
    ]:
        assert rule not in counts, (rule, counts)


def test_kill_9_then_rerun_incomplete_gives_the_same_bytes(smoke_run, tmp_path):
    import signal
    import time

    wd = make_workdir(tmp_path)
    # the `tables` target (ingest, analysis batches, gathers, Tables 1-2): the kill lands among
    # running jobs all the same, and the resume is not a second whole smoke run
    cmd = [
        *_snakemake(),
        "-c2",
        "tables",
        "--configfile",
        "config/smoke.yaml",
        "--replace-workflow-config",
    ]
    proc = subprocess.Popen(
        cmd, cwd=wd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True
    )
    deadline = time.time() + 300
    res = wd / "results-smoke"
    while time.time() < deadline and len(list(res.rglob("*.parquet"))) < 5:
        time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGKILL)  # the Snakemake process and its jobs
    proc.wait()
    # writers are atomic: whatever carries a final name after the kill is a complete file
    import pyarrow.parquet as pq

    for f in res.rglob("*.parquet"):
        if not f.name.startswith("."):
            pq.read_metadata(f)
    unlock = subprocess.run([*cmd, "--unlock"], cwd=wd, capture_output=True, text=True)
    assert unlock.returncode == 0, unlock.stderr[-2000:]
    resumed = subprocess.run(
        [*cmd, "--rerun-incomplete"], cwd=wd, capture_output=True, text=True, timeout=900
    )
    assert resumed.returncode == 0, resumed.stderr[-3000:]
    a, b = _hashes(smoke_run / "results-smoke"), _hashes(res)
    assert "tables/table1.parquet" in b and len(b) >= 10 and b.keys() <= a.keys()
    assert [k for k in b if a[k] != b[k]] == []


def _with_bad_run(wd: Path, tmp_path: Path, on_bad_input: str) -> Path:
    """Add a third Hefei run with a non-numeric cell on line 50; return the config path."""
    good = (wd / "data/raw/hefei/dataVehicle101.txt").read_text().splitlines()
    cells = good[49].split()
    cells[2] = "abc"
    good[49] = "\t".join(cells)
    (wd / "data/raw/hefei/dataVehicle109.txt").write_text("\n".join(good) + "\n")
    cfg = yaml.safe_load(SMOKE.read_text())
    cfg["datasets"]["hefei"]["pattern"] = "dataVehicle10[129].txt"
    cfg["reader"]["on_bad_input"] = on_bad_input
    path = tmp_path / f"bad_{on_bad_input}.yaml"
    path.write_text(yaml.safe_dump(cfg))
    return path


def test_keep_going_one_bad_run_does_not_stop_the_others(tmp_path):
    wd = make_workdir(tmp_path / "wd")
    cfg = _with_bad_run(wd, tmp_path, "stop")
    res = "results-smoke/hefei"
    # batch_size=1: batch k holds the k-th run in sorted order (101, 102, 109)
    targets = [f"{res}/batches/wave_travel_time/{k}.parquet" for k in range(3)]
    proc = subprocess.run(
        [
            *_snakemake(),
            "-c2",
            "--keep-going",
            # --keep-going goes on with the other *jobs*: with runs batched, a bad run stops its
            # batch; one run per batch gives the per-run behaviour (docs/YOUR_DATA.md)
            "--config",
            "batch_size=1",
            "--configfile",
            str(cfg),
            "--replace-workflow-config",
            *targets,
        ],
        cwd=wd,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode != 0
    line = [ln for ln in proc.stderr.splitlines() if ln.startswith("wavetime: error:")]
    assert line and "dataVehicle109.txt: line 50" in line[0] and "abc" in line[0], proc.stderr[
        -2000:
    ]
    assert "Traceback" not in proc.stderr
    assert not (wd / res / "canonical/dataVehicle109.parquet").exists()  # nothing partial
    for k, r in enumerate((101, 102)):
        tables = read_batch_runs(wd / res / f"batches/wave_travel_time/{k}.parquet")
        assert list(tables) == [f"dataVehicle{r}"] and len(tables[f"dataVehicle{r}"]) > 0


def test_exclude_mode_counts_the_rejected_run_in_the_table(tmp_path):
    wd = make_workdir(tmp_path / "wd")
    cfg = _with_bad_run(wd, tmp_path, "exclude")
    proc = subprocess.run(
        [
            *_snakemake(),
            "-c2",
            "--configfile",
            str(cfg),
            "--replace-workflow-config",
            "results-smoke/tables/table1.parquet",
        ],
        cwd=wd,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    table = wd / "results-smoke/tables/table1.parquet"
    meta = read_metadata(table)
    assert len(meta["rejected_runs"]) == 1 and "dataVehicle109.txt" in meta["rejected_runs"][0]
    assert pd.read_parquet(table)["sample_size"].iloc[0] == 2


def test_config_error_names_the_config_files_and_is_reported_once(tmp_path):
    """One validation (not two), and the message names the files Snakemake merged — taken from
    Snakemake's own record of --configfile, not guessed from sys.argv."""
    bad = tmp_path / "mine.yaml"
    bad.write_text("adf:\n  regresion: c\n")
    proc = subprocess.run(
        [*_snakemake(), "-n", "--configfile", str(bad)],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=300,
    )
    out = proc.stdout + proc.stderr
    assert proc.returncode != 0
    lines = [ln for ln in out.splitlines() if ln.startswith("wavetime: error:")]
    assert len(lines) == 1, out[-2000:]
    assert f"config/config.yaml + {bad}: key 'adf.regresion'" in lines[0]
    assert "did you mean 'regression'" in lines[0]
    replaced = subprocess.run(
        [*_snakemake(), "-n", "--configfile", str(bad), "--replace-workflow-config"],
        cwd=REPO,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert f"wavetime: error: {bad}: " in replaced.stdout + replaced.stderr
