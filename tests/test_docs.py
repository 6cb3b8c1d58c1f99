"""The docs a newcomer reads: README.md short, its links alive, every config key documented.

* README.md is at most 200 lines and holds the two set-up commands exactly; ``.ci/run`` runs
  exactly the README's test command.
* Every relative link of README.md, docs/*.md and the folders' README.md files resolves to
  a file or folder of the repository.
* Every key path of ``config/schema/config.schema.yaml`` (its ``properties`` walked
  recursively through ``$ref``, ``oneOf``/``anyOf``/``allOf``, and ``additionalProperties``
  / ``patternProperties`` as a ``<name>`` placeholder: ``datasets.<name>.reader.keep_pieces``)
  is written, in backticks, in ``config/README.md``; any ``<...>`` placeholder matches
  (``bottleneck.cases.<case>.p_rub``).
* Every benchmark script is listed in ``benchmarks/README.md``.
"""

from __future__ import annotations

import importlib
import re
import subprocess
import sys
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import pytest
import yaml

REPO = Path(__file__).resolve().parents[1]
README = REPO / "README.md"
CONFIG_README = REPO / "config" / "README.md"
SCHEMA = REPO / "config" / "schema" / "config.schema.yaml"

FULL_RUN = "pip install -c envs/requirements.txt -e . && snakemake -c2"
TEST_RUN = "pip install -c envs/requirements.txt -e '.[test]' && pytest"
PLACEHOLDER = "<>"


def _resolve(schema: Mapping[str, Any], node: Mapping[str, Any]) -> Mapping[str, Any]:
    """Follow ``$ref`` (``#/$defs/...``) until a node without one."""
    while "$ref" in node:
        ref = node["$ref"]
        assert ref.startswith("#/"), f"only local $ref are walked, found {ref!r}"
        target: Any = schema
        for part in ref[2:].split("/"):
            target = target[part]
        node = target
    return node


def schema_key_paths(schema: Mapping[str, Any]) -> Iterator[str]:
    """Every key path of the schema, dotted, with ``<>`` for a free-named key."""

    def walk(node: Mapping[str, Any], prefix: str) -> Iterator[str]:
        node = _resolve(schema, node)
        for combinator in ("oneOf", "anyOf", "allOf"):
            for sub in node.get(combinator, []):
                yield from walk(sub, prefix)
        for key, sub in (node.get("properties") or {}).items():
            path = f"{prefix}.{key}" if prefix else key
            yield path
            yield from walk(sub, path)
        free = [node.get("additionalProperties")]
        free += list((node.get("patternProperties") or {}).values())
        for sub in free:
            if isinstance(sub, Mapping):
                path = f"{prefix}.{PLACEHOLDER}" if prefix else PLACEHOLDER
                yield path
                yield from walk(sub, path)
        items = node.get("items")
        if isinstance(items, Mapping):
            yield from walk(items, prefix)

    yield from walk(schema, "")


def documented_tokens(text: str) -> set[str]:
    """Backticked tokens of a markdown text, each ``<...>`` placeholder normalised to ``<>``."""
    return {re.sub(r"<[^<>`]+>", PLACEHOLDER, t) for t in re.findall(r"`([^`\n]+)`", text)}


def test_key_path_walk_sees_refs_and_free_names():
    """The walk itself, on a small schema: $ref, additionalProperties and oneOf are followed."""
    schema = {
        "$defs": {"leaf": {"type": "object", "properties": {"x": {"type": "number"}}}},
        "properties": {
            "a": {"$ref": "#/$defs/leaf"},
            "b": {"type": "object", "additionalProperties": {"$ref": "#/$defs/leaf"}},
            "c": {"oneOf": [{"type": "object", "properties": {"y": {}}}, {"const": "auto"}]},
            "d": {"type": "object", "patternProperties": {"^z": {"type": "number"}}},
        },
    }
    assert sorted(schema_key_paths(schema)) == sorted(
        ["a", "a.x", "b", "b.<>", "b.<>.x", "c", "c.y", "d", "d.<>"]
    )
    assert documented_tokens("`b.<run>.x` and `d.<name>`, not b.<>.y") == {"b.<>.x", "d.<>"}


def test_every_schema_key_is_documented_in_config_readme():
    schema = yaml.safe_load(SCHEMA.read_text(encoding="utf-8"))
    paths = sorted(set(schema_key_paths(schema)))
    assert len(paths) > 100  # the walk reached the nested sections
    assert "datasets.<>.reader.keep_pieces" in paths
    tokens = documented_tokens(CONFIG_README.read_text(encoding="utf-8"))
    missing = [p for p in paths if p not in tokens]
    assert not missing, (
        f"{len(missing)} key path(s) of {SCHEMA.relative_to(REPO)} are not documented in "
        f"config/README.md (write each in backticks, <name> for a free-named key): {missing}"
    )


def _config_key_paths(node: Any, prefix: str = "") -> Iterator[str]:
    """Every key path of a config file (a dict nested in dicts), dotted."""
    if isinstance(node, Mapping):
        for key, sub in node.items():
            path = f"{prefix}.{key}" if prefix else str(key)
            yield path
            yield from _config_key_paths(sub, path)


def _matches(path: str, pattern: str) -> bool:
    """A config key path against a schema key path whose ``<>`` matches any one key."""
    a, b = path.split("."), pattern.split(".")
    return len(a) == len(b) and all(q in (PLACEHOLDER, k) for k, q in zip(a, b, strict=True))


def test_every_config_file_key_is_a_documented_schema_key():
    """config.yaml and smoke.yaml use only key paths the schema walk (and so config/README.md)
    covers: no key hides in a part of the schema that allows any name."""
    schema = yaml.safe_load(SCHEMA.read_text(encoding="utf-8"))
    patterns = set(schema_key_paths(schema))
    tokens = documented_tokens(CONFIG_README.read_text(encoding="utf-8"))
    for name in ("config.yaml", "smoke.yaml"):
        config = yaml.safe_load((REPO / "config" / name).read_text(encoding="utf-8"))
        paths = list(_config_key_paths(config))
        assert len(paths) > 50
        loose = [p for p in paths if not any(_matches(p, q) for q in patterns)]
        assert not loose, f"config/{name}: key paths not in the schema: {loose}"
        undocumented = [p for p in paths if not any(_matches(p, q) for q in tokens)]
        assert not undocumented, f"config/{name}: not in config/README.md: {undocumented}"


def test_readme_is_short_and_holds_the_two_commands():
    text = README.read_text(encoding="utf-8")
    n = len(text.splitlines())
    assert n <= 200, f"README.md has {n} lines; move detail to docs/ (at most 200)"
    assert FULL_RUN in text
    assert TEST_RUN in text


def test_ci_runs_exactly_the_readme_test_command():
    ci = (REPO / ".ci" / "run").read_text(encoding="utf-8")
    assert [line for line in ci.splitlines() if line.strip() == TEST_RUN] == [TEST_RUN]


def _markdown_files() -> list[Path]:
    files = [README, *sorted((REPO / "docs").glob("*.md"))]
    files += [p for p in sorted(REPO.glob("*/README.md"))]
    return [p for p in files if p.is_file()]


def _relative_links(text: str) -> list[str]:
    """Targets of inline markdown links ``[text](target)`` that are not URLs or anchors."""
    targets = re.findall(r"\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)", text)
    return [t for t in targets if not re.match(r"^([a-z][a-z0-9+.-]*:|#)", t)]


def test_relative_links_resolve():
    assert _relative_links("[a](docs/X.md#y) [b](https://x.org) [c](#top) [d](../e)") == [
        "docs/X.md#y",
        "../e",
    ]
    broken = []
    for md in _markdown_files():
        for target in _relative_links(md.read_text(encoding="utf-8")):
            path = (md.parent / target.split("#", 1)[0]).resolve()
            if not path.exists() or REPO not in (path, *path.parents):
                broken.append(f"{md.relative_to(REPO)}: {target}")
    assert not broken, broken


def test_readme_links_every_doc():
    text = README.read_text(encoding="utf-8")
    linked = {(REPO / t.split("#", 1)[0]).resolve() for t in _relative_links(text)}
    docs = [*sorted((REPO / "docs").glob("*.md")), CONFIG_README, REPO / "benchmarks/README.md"]
    unlinked = [str(p.relative_to(REPO)) for p in docs if p.resolve() not in linked]
    assert not unlinked, f"README.md does not link {unlinked} (add a row to 'Where to read more')"


def test_every_benchmark_is_listed():
    text = (REPO / "benchmarks" / "README.md").read_text(encoding="utf-8")
    scripts = [p.name for p in sorted((REPO / "benchmarks").glob("*.py"))]
    missing = [s for s in scripts if not s.startswith("_") and f"`{s}`" not in text]
    assert not missing, f"benchmarks/README.md does not list {missing}"


def _resolves(dotted: str) -> bool:
    """Whether ``wavetime.x.y`` names a module, or an attribute reached from the longest
    importable module prefix."""
    parts = dotted.split(".")
    for i in range(len(parts), 0, -1):
        try:
            obj: Any = importlib.import_module(".".join(parts[:i]))
        except ModuleNotFoundError:
            continue
        for name in parts[i:]:
            if not hasattr(obj, name):
                return False
            obj = getattr(obj, name)
        return True
    return False


def _named_objects(md: Path) -> set[str]:
    """``wavetime.…`` names in backticks, and the README outputs map's function column
    (written without the ``wavetime.`` prefix)."""
    text = md.read_text(encoding="utf-8")
    names = {
        m.group(1)
        for t in re.findall(r"`([^`\n]+)`", text)
        if (m := re.match(r"^(wavetime(?:\.[A-Za-z_][A-Za-z0-9_]*)+)", t))
    }
    if md == README:
        section = text.split("## Outputs", 1)[1].split("\n## ", 1)[0]
        for line in section.splitlines():
            cells = line.split("|")
            if len(cells) > 4:
                for t in re.findall(r"`([a-z_]+(?:\.[A-Za-z_][A-Za-z0-9_]*)+)`", cells[3]):
                    names.add(f"wavetime.{t}")
    return names


def test_named_functions_and_modules_exist():
    """Every ``wavetime.…`` name the docs cite is importable, so a rename shows up here
    (docs/DESIGN.md, the interface contract, is left to its own tests)."""
    assert _resolves("wavetime.io.read_tidy") and not _resolves("wavetime.io.no_such_reader")
    files = [p for p in _markdown_files() if p.name != "DESIGN.md"]
    missing = sorted(
        f"{md.relative_to(REPO)}: {name}"
        for md in files
        for name in _named_objects(md)
        if not _resolves(name)
    )
    assert len({n for md in files for n in _named_objects(md)}) > 50
    assert not missing, missing


def test_a_snakemake_run_in_a_test_not_marked_slow_fails():
    """conftest.py's guard: this test is not marked slow, so starting Snakemake fails it
    (the command is refused before it starts); another command runs as usual."""
    with pytest.raises(pytest.fail.Exception, match="mark it @pytest.mark.slow"):
        subprocess.run([sys.executable, "-m", "snakemake", "--version"], check=False)
    with pytest.raises(pytest.fail.Exception, match="runs Snakemake"):
        subprocess.run("snakemake -n", shell=True, check=False)
    assert subprocess.run([sys.executable, "-c", "pass"], check=False).returncode == 0
