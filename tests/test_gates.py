"""The Python gates CI enforces: ruff (lint), ruff format, mypy on src/ — all clean.

The rule sets live in pyproject.toml ([tool.ruff], [tool.mypy]); .pre-commit-config.yaml runs
the same commands before a commit.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
BIN = Path(sys.executable).parent


def _tool(name: str) -> str:
    exe = BIN / name
    if not exe.exists():
        pytest.skip(f"{name} is not installed in this environment (pip install -e '.[test]')")
    return str(exe)


def _run(*cmd: str) -> subprocess.CompletedProcess:
    return subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, timeout=600)


def test_ruff_check_is_clean():
    proc = _run(_tool("ruff"), "check", "--no-cache", ".")
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-2000:]


def test_ruff_format_is_clean():
    proc = _run(_tool("ruff"), "format", "--check", "--no-cache", ".")
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-2000:]


@pytest.mark.slow
def test_mypy_is_clean():
    proc = _run(_tool("mypy"))
    assert proc.returncode == 0, proc.stdout[-4000:] + proc.stderr[-2000:]


def test_no_unexplained_suppressions():
    """A per-line `# noqa` or `# type: ignore` carries its reason on the same line."""
    bad = []
    files = [*REPO.glob("src/**/*.py"), *REPO.glob("tests/*.py"), *REPO.glob("workflow/**/*.py")]
    files += [*REPO.glob("benchmarks/*.py")]
    for path in files:
        if path.name == "test_gates.py":  # this test's own docstring names the tags
            continue
        for no, line in enumerate(path.read_text().splitlines(), 1):
            for tag in ("# noqa", "# type: ignore"):
                if tag in line and tag + "'" not in line and tag + '"' not in line:
                    tail = line.split(tag, 1)[1]
                    # the reason follows the code list: "# noqa: E731 - why"
                    if " - " not in tail and "—" not in tail:
                        bad.append(f"{path.relative_to(REPO)}:{no}: {line.strip()}")
    assert not bad, "\n".join(bad)
