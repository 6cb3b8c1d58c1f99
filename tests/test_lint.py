"""The workflow is lint-clean and snakefmt-formatted; the SLURM profile dry-runs."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent


def _run(*cmd: str) -> subprocess.CompletedProcess:
    return subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=600)


@pytest.mark.slow
def test_snakemake_lint_reports_nothing():
    proc = _run(str(BIN / "snakemake"), "--lint")
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert "Congratulations, your workflow is in a good condition!" in proc.stdout + proc.stderr


def test_snakefmt_check_passes():
    rules = sorted(str(p.relative_to(REPO)) for p in (REPO / "workflow/rules").glob("*.smk"))
    proc = _run(str(BIN / "snakefmt"), "--check", "Snakefile", *rules)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]


@pytest.mark.slow
def test_slurm_profile_dry_runs():
    pytest.importorskip("snakemake_executor_plugin_slurm")
    proc = _run(
        str(BIN / "snakemake"),
        "--profile",
        "workflow/profiles/slurm",
        "-n",
        "--forceall",
        "--configfile",
        "config/smoke.yaml",
        "--replace-workflow-config",
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    out = proc.stdout + proc.stderr
    assert "Job stats" in out
    # the profile batches runs: the smoke's 3 runs (per_run=50) form one group job, not three
    assert out.count("Group job per_run") == 1, out.count("Group job per_run")
