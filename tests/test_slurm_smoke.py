"""Integration (issue 10): the smoke config through ``workflow/profiles/slurm`` on a real SLURM.

Runs ``.ci/slurm_smoke.sh``, which submits the DAG with snakemake-executor-plugin-slurm,
runs it again locally with ``-c2`` and fails unless every output file is byte-identical.
Skipped unless SLURM is usable here: ``sbatch`` on PATH and a controller that answers
``scontrol ping``, or ``WAVETIME_SLURM=1`` (then the script sets up a one-node cluster itself,
which needs root on Debian/Ubuntu).
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
SCRIPT = REPO / ".ci" / "slurm_smoke.sh"
pytestmark = [pytest.mark.integration, pytest.mark.slow]


def _slurm_reason_to_skip() -> str | None:
    """Why SLURM is not usable here, or ``None`` if the smoke should run."""
    if os.environ.get("WAVETIME_SLURM") == "1":
        return None
    if shutil.which("sbatch") is None or shutil.which("scontrol") is None:
        return "no SLURM client (sbatch/scontrol) on PATH; set WAVETIME_SLURM=1 to set one up"
    try:
        ping = subprocess.run(["scontrol", "ping"], capture_output=True, text=True, timeout=30)
    except subprocess.TimeoutExpired:
        return "scontrol ping timed out"
    if ping.returncode != 0 or "UP" not in ping.stdout:
        return f"no SLURM controller answers scontrol ping: {ping.stdout.strip()}"
    # the executor plugin polls job states with sacct: without accounting it would wait forever
    try:
        acct = subprocess.run(["sacct", "-n", "-X"], capture_output=True, text=True, timeout=30)
    except (subprocess.TimeoutExpired, FileNotFoundError):
        return "sacct does not answer"
    if acct.returncode != 0 or "error" in acct.stderr.lower():
        return (
            "SLURM accounting (sacct) is not reachable: "
            f"{acct.stderr.strip().splitlines()[-1] if acct.stderr.strip() else acct.returncode}; "
            "set WAVETIME_SLURM=1 to let .ci/slurm_smoke.sh (re)start it"
        )
    return None


_reason = _slurm_reason_to_skip()


@pytest.mark.skipif(_reason is not None, reason=_reason or "")
def test_slurm_profile_outputs_equal_the_local_run() -> None:
    env = dict(os.environ)
    # the jobs' python must be this interpreter's (sbatch --export=ALL passes PATH on)
    env["PATH"] = f"{Path(sys.executable).parent}{os.pathsep}{env.get('PATH', '')}"
    proc = subprocess.run(
        ["bash", str(SCRIPT)], cwd=REPO, env=env, capture_output=True, text=True, timeout=1800
    )
    tail = (proc.stdout + proc.stderr)[-4000:]
    assert proc.returncode == 0, tail
    assert "byte-identical" in proc.stderr, tail
