"""The Python gates CI enforces: ruff (lint), ruff format, mypy on src/ — all clean.

The rule sets live in pyproject.toml ([tool.ruff], [tool.mypy]); .pre-commit-config.yaml runs
the same commands before a commit.
"""

from __future__ import annotations

import ast
import re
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


_IMPORT_TAG = re.compile(r"#\s*(lazy|cycle):\s*\S.{3,}")


def untagged_function_imports(source: str) -> list[int]:
    """Line numbers of imports inside a function whose reason is not said: neither the import's
    own lines nor the comments directly above its group of imports carry ``# lazy: why`` (a
    heavy dependency loaded only where it is used) or ``# cycle: why`` (the imported module
    imports this one)."""
    lines = source.splitlines()
    bad = []
    for fn in ast.walk(ast.parse(source)):
        if not isinstance(fn, ast.FunctionDef | ast.AsyncFunctionDef):
            continue
        imports = [n for n in ast.walk(fn) if isinstance(n, ast.Import | ast.ImportFrom)]
        covered = {i for n in imports for i in range(n.lineno, (n.end_lineno or n.lineno) + 1)}
        for node in imports:
            own = lines[node.lineno - 1 : node.end_lineno]
            above, i = [], node.lineno - 1
            while i >= 1 and (i in covered or lines[i - 1].lstrip().startswith("#")):
                above.append(lines[i - 1])
                i -= 1
            if not any(_IMPORT_TAG.search(line) for line in [*own, *above]):
                bad.append(node.lineno)
    return sorted(set(bad))


def test_function_level_imports_say_why():
    """An import inside a function in src/ says why it is not at the top of its module
    (docs/DEVELOPING.md, "Imports"); cheap imports without a cycle go to the top."""
    probe = "def f():\n    import os\n\n\ndef g():\n    # lazy: scipy, 0.6 s\n    import os\n"
    assert untagged_function_imports(probe) == [2]  # the check itself can fail
    bad = [
        f"{path.relative_to(REPO)}:{no}"
        for path in sorted(REPO.glob("src/**/*.py"))
        for no in untagged_function_imports(path.read_text())
    ]
    assert not bad, "imports inside functions without '# lazy: why' or '# cycle: why':\n" + (
        "\n".join(bad)
    )
