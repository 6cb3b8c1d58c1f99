"""Many Snakemake dry runs of one work directory, each a fork of one process that imported
Snakemake once. Helper module for the tests (``tests/test_reruns.py``); not a test file.

A ``snakemake -n`` of the smoke workflow costs about 3 s of CPU, more than two of them the
interpreter's start-up and Snakemake's own imports; the workflow's parse and DAG build are
the rest. :func:`dry_runs` starts one process (``python tests/dry_runs.py``) that imports
``snakemake.cli`` and then forks one child per command line, ``jobs`` at a time. Each child
changes to the work directory, sends its stdout and stderr to files and calls
``snakemake.cli.main(argv)``, the entry point of the ``snakemake`` executable, and exits
with its exit code: each dry run parses the Snakefile, validates its config and builds its
DAG afresh, in a process of its own, from the same imported but otherwise untouched state
(nothing of the workflow is imported before the fork). A child runs the exit handlers and
flushes its logs and streams, then leaves by ``os._exit``: the interpreter's teardown of
the forked image cost twice the dry run itself (about 0.3 s of CPU a dry run, not 1.1 s).
"""

from __future__ import annotations

import atexit
import gc
import json
import logging
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: a dry run taking longer than this is killed and reported as failed (exit code -9)
TIMEOUT_S = 600.0


def dry_runs(
    workdir: Path, argvs: list[list[str]], jobs: int = 2
) -> list[subprocess.CompletedProcess[str]]:
    """``snakemake *argv`` in ``workdir`` for each of ``argvs`` (``jobs`` at a time), as the
    results of :func:`subprocess.run` with ``capture_output=True, text=True`` would be."""
    with tempfile.TemporaryDirectory(prefix="dry_runs_") as tmp:
        out = Path(tmp)
        (out / "argvs.json").write_text(json.dumps(argvs))
        proc = subprocess.run(
            [sys.executable, __file__, str(workdir), str(out), str(jobs)],
            capture_output=True,
            text=True,
            timeout=TIMEOUT_S * (len(argvs) + 1),
        )
        assert proc.returncode == 0, proc.stderr[-4000:]
        return [
            subprocess.CompletedProcess(
                ["snakemake", *argv],
                int((out / f"{i}.rc").read_text()),
                (out / f"{i}.out").read_text(),
                (out / f"{i}.err").read_text(),
            )
            for i, argv in enumerate(argvs)
        ]


def _child(workdir: str, out: Path, i: int, argv: list[str]) -> None:
    """In the forked child: run Snakemake's command line; never returns."""
    os.chdir(workdir)
    for fd, name in ((1, f"{i}.out"), (2, f"{i}.err")):
        f = os.open(out / name, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        os.dup2(f, fd)
        os.close(f)
    sys.argv = ["snakemake", *argv]
    from snakemake.cli import main

    try:
        main(argv)  # exits (sys.exit) as the snakemake executable does
        code: object = 0
    except SystemExit as e:
        code = e.code
    if not isinstance(code, int):  # sys.exit(None) is 0; sys.exit("text") prints it, is 1
        if code is not None:
            print(code, file=sys.stderr)
        code = 0 if code is None else 1
    # then the exit handlers, the log handlers and the streams, and out: the interpreter's
    # teardown of the forked image (every module freed, ~0.7 s of CPU a dry run, more than
    # the dry run itself) is skipped (os._exit)
    atexit._run_exitfuncs()
    logging.shutdown()
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


def _warm() -> None:
    """Import once what every dry run imports: Snakemake's command line and its plugins (the
    registries are singletons, filled on first use), its DAG and scheduler modules, the
    library its source cache opens the Snakefile with, and the ``wavetime`` modules the
    workflow's common.smk imports. Imports only: no workflow is read, no file is written."""
    import importlib

    import snakemake.cli

    snakemake.cli.parse_args(["-n"])  # builds the parser: collects every plugin
    for name in (
        "snakemake.dag",
        "snakemake.persistence",
        "snakemake.scheduling.job_scheduler",
        "smart_open",  # read by Snakemake's source cache, on the first include
        "jsonschema",  # the Snakefile's config validation (wavetime.workflow.config)
        "wavetime.errors",
        "wavetime.workflow",
        "wavetime.workflow.batching",
        "wavetime.workflow.config",
        "wavetime.workflow.discovery",
        "wavetime.workflow.steps",
    ):
        importlib.import_module(name)


def _run_all(workdir: str, out: Path, jobs: int) -> None:
    _warm()
    # the warm image's objects out of the garbage collector's reach: a child's collections
    # neither walk nor touch (copy) them
    gc.freeze()
    argvs = json.loads((out / "argvs.json").read_text())
    todo = list(enumerate(argvs))
    running: dict[int, tuple[int, float]] = {}  # pid -> (index, start)
    while todo or running:
        while todo and len(running) < jobs:
            i, argv = todo.pop(0)
            sys.stdout.flush()
            sys.stderr.flush()
            pid = os.fork()
            if pid == 0:
                _child(workdir, out, i, argv)
            running[pid] = (i, time.monotonic())
        pid, status = os.waitpid(-1, os.WNOHANG)
        if pid == 0:
            for p, (_, start) in list(running.items()):
                if time.monotonic() - start > TIMEOUT_S:
                    os.kill(p, 9)
            time.sleep(0.05)
            continue
        i, _ = running.pop(pid)
        (out / f"{i}.rc").write_text(str(os.waitstatus_to_exitcode(status)))


if __name__ == "__main__":  # python tests/dry_runs.py WORKDIR OUTDIR JOBS (argvs in OUTDIR)
    # the module search path of the snakemake executable: its own folder first, not tests/
    sys.path[0] = str(Path(sys.executable).parent)
    _run_all(sys.argv[1], Path(sys.argv[2]), int(sys.argv[3]))
