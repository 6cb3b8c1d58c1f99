"""The typed settings (wavetime.workflow): one default per key, the schema and config.yaml agree
with it, the Snakefile's layer imports no science, and src/ has no import cycle."""

from __future__ import annotations

import ast
import dataclasses
import subprocess
import sys
import typing
from pathlib import Path

import pytest
import yaml

from wavetime.workflow import Settings, from_params, to_params
from wavetime.workflow import settings as ws
from wavetime.workflow.steps import (
    AdfVasicekStep,
    NewellStep,
    adf_vasicek_step,
    newell_step,
    wave_travel_time_step,
)

REPO = Path(__file__).resolve().parents[1]
SRC = REPO / "src"
SCHEMA = yaml.safe_load((REPO / "config/schema/config.schema.yaml").read_text())
CONFIG = yaml.safe_load((REPO / "config/config.yaml").read_text())

#: config.yaml keys whose value is not the default, on purpose (and why)
NOT_THE_DEFAULT = {
    # the shipped run adds the GPS-like position noise rows to the sensitivity table;
    # without the key there are none
    ("sensitivity", "position_noise_m"),
    # the shipped tables pool the shipped data sets; a table that names none is skipped
    ("tables", "table1"),
    ("tables", "table2"),
    # the shipped run predicts the shipped platoon data sets; without the key, none
    ("prediction", "datasets"),
}


def test_workflow_imports_no_science():
    code = (
        "import sys, wavetime.workflow, wavetime.workflow.config, wavetime.workflow.steps,"
        " wavetime.workflow.discovery, wavetime.workflow.batching, wavetime.errors\n"
        "heavy = [m for m in ('numba', 'statsmodels', 'matplotlib', 'scipy', 'arch', 'pandas')"
        " if m in sys.modules]\n"
        "assert not heavy, heavy"
    )
    subprocess.run([sys.executable, "-c", code], check=True, env={"PYTHONPATH": str(SRC)})


def test_snakefile_imports_only_the_workflow_layer():
    """The rules import wavetime.workflow and wavetime.errors at the top (anything else only
    inside a function that runs after the DAG is built, each saying why)."""
    for path in [REPO / "Snakefile", *sorted((REPO / "workflow/rules").glob("*.smk"))]:
        for line in path.read_text().splitlines():
            if line.startswith(("from wavetime", "import wavetime")):
                module = line.split()[1]
                assert module.startswith(("wavetime.workflow", "wavetime.errors")), (path, line)


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(SRC).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _runtime_nodes(tree: ast.AST):
    """Every node but those under ``if TYPE_CHECKING:`` (never imported at run time)."""
    for node in ast.iter_child_nodes(tree):
        if isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
            yield from (n for child in node.orelse for n in [child, *_runtime_nodes(child)])
            continue
        yield node
        yield from _runtime_nodes(node)


def _import_graph() -> dict[str, set[str]]:
    """Module -> the wavetime modules it imports (at the top or inside a function)."""
    files = {_module_name(p): p for p in SRC.rglob("*.py")}
    graph: dict[str, set[str]] = {m: set() for m in files}
    for mod, path in files.items():
        package = mod if path.name == "__init__.py" else mod.rpartition(".")[0]
        for node in _runtime_nodes(ast.parse(path.read_text())):
            targets = []
            if isinstance(node, ast.Import):
                targets = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    anchor = package.split(".")[: len(package.split(".")) - node.level + 1]
                    base = ".".join([*anchor, *([base] if base else [])])
                targets = [base] + [f"{base}.{a.name}" for a in node.names]
            for t in targets:
                if t in files and t != mod and not mod.startswith(t + "."):
                    graph[mod].add(t)
    return graph


#: imports that close a cycle, each with its reason (remove the entry when the cycle goes)
KNOWN_CYCLE_EDGES = {
    ("wavetime.model.platoon", "wavetime.model.chain"): (
        "issue 19: simulate_platoon's linear tau~ law calls simulate_chain inside a function,"
        " and chain imports PlatoonSimulation from platoon"
    ),
}


def test_no_import_cycle_in_src():
    """Static (ast), every import counted, also those inside functions (not those for the
    type checker alone); an import of a package's own parent (a submodule importing a
    sibling) is not an edge."""
    graph = _import_graph()
    assert "wavetime.workflow.settings" in graph and graph["wavetime.pipeline.batch"]
    for a, b in KNOWN_CYCLE_EDGES:
        assert b in graph[a], f"{a} no longer imports {b}: drop it from KNOWN_CYCLE_EDGES"
        graph[a].discard(b)
    state: dict[str, int] = {}
    stack: list[str] = []

    def visit(m: str) -> None:
        state[m] = 1
        stack.append(m)
        for n in sorted(graph[m]):
            if state.get(n) == 1:
                cycle = stack[stack.index(n) :] + [n]
                pytest.fail("import cycle: " + " -> ".join(cycle))
            if n not in state:
                visit(n)
        stack.pop()
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m)


def _resolve(node: dict) -> dict:
    ref = node.get("$ref")
    if ref:
        target = SCHEMA
        for part in ref[2:].split("/"):
            target = target[part]
        return {**target, **{k: v for k, v in node.items() if k != "$ref"}}
    return node


def _section_class(hint):
    """The settings dataclass of a field (through Optional and dict[str, X])."""
    args = [a for a in typing.get_args(hint) if a is not type(None)]
    if dataclasses.is_dataclass(hint):
        return hint, False
    if typing.get_origin(hint) is dict and dataclasses.is_dataclass(args[-1]):
        return args[-1], True
    if len(args) == 1 and dataclasses.is_dataclass(args[0]):
        return args[0], False
    return None, False


def _defaults(cls, schema: dict, path: tuple = ()):
    """(key path, schema node, dataclass field) of every property, walking both."""
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls)}
    props = schema.get("properties", {})
    assert set(props) == set(fields), (path, sorted(set(props) ^ set(fields)))
    for name, node in props.items():
        node = _resolve(node)
        yield (*path, name), node, fields[name]
        sub, named = _section_class(hints[name])
        if sub is not None:
            inner = _resolve(node["additionalProperties"]) if named else node
            if "properties" in inner:
                yield from _defaults(sub, inner, (*path, name, "*") if named else (*path, name))


def _field_default(f):
    if f.default is not dataclasses.MISSING:
        return to_params(f.default)
    if f.default_factory is not dataclasses.MISSING:
        return to_params(f.default_factory())
    return dataclasses.MISSING


def test_schema_defaults_are_the_settings_defaults():
    """Every schema key maps to a settings field; a schema default is the field's default and
    every field default of a scalar key is in the schema (each default written once, in the
    dataclass, and shown in the schema); config.yaml shows it."""
    checked = 0
    for path, node, f in _defaults(Settings, SCHEMA):
        default = _field_default(f)
        if path[0] == "reader" and f.metadata.get("omit_unset"):
            default = ws.READER_LIMIT_DEFAULTS[path[-1]]  # None: the reader's default
        scalar = "properties" not in node and "additionalProperties" not in node
        if "default" in node:
            assert default == node["default"], (path, default, node["default"])
            checked += 1
        elif scalar and default is not dataclasses.MISSING and not f.metadata.get("omit_unset"):
            pytest.fail(f"{'.'.join(path)}: settings default {default!r} not in the schema")
        if "default" in node and "*" not in path and path not in NOT_THE_DEFAULT:
            value = CONFIG
            for part in path[:-1]:
                value = value.get(part, {})
            if path[-1] in value:
                assert value[path[-1]] == node["default"], (path, value[path[-1]])
    assert checked >= 30


def test_reader_limit_defaults_are_the_readers():
    from wavetime.io import ReaderLimits

    assert dataclasses.asdict(ReaderLimits()) == ws.READER_LIMIT_DEFAULTS
    reader = SCHEMA["properties"]["reader"]["properties"]
    for key, node in reader.items():
        if key != "on_bad_input":
            assert _resolve(node)["default"] == ws.READER_LIMIT_DEFAULTS[key], key


def _reversed(obj):
    if isinstance(obj, dict):
        return {k: _reversed(obj[k]) for k in reversed(list(obj))}
    if isinstance(obj, list):
        return [_reversed(v) for v in obj]
    return obj


@pytest.mark.parametrize("name", ["config.yaml", "smoke.yaml"])
def test_key_order_of_a_config_changes_no_params(name):
    cfg = yaml.safe_load((REPO / "config" / name).read_text())
    a, b = Settings.from_config(cfg), Settings.from_config(_reversed(cfg))
    assert a == b
    for ds in a.datasets:
        for step in (newell_step(a), adf_vasicek_step(a), wave_travel_time_step(a, ds)):
            other = {NewellStep: newell_step(b), AdfVasicekStep: adf_vasicek_step(b)}
            again = other.get(type(step)) or wave_travel_time_step(b, ds)
            assert repr(to_params(step)) == repr(to_params(again))
        assert repr(to_params(a.read_settings(ds))) == repr(to_params(b.read_settings(ds)))
    assert repr(to_params(a)) == repr(to_params(b))


def test_params_round_trip():
    s = Settings.from_config(CONFIG)
    assert from_params(Settings, to_params(s)) == s
    step = newell_step(s)
    assert from_params(type(step), to_params(step)) == step
    # unset GA fields are GAConfig's defaults: not written into the params
    assert "tol" not in to_params(s.newell.ga) and to_params(s.newell.ga)["pop_size"] == 16


def test_absent_optional_keys_take_the_one_default():
    cfg = yaml.safe_load((REPO / "config/config.yaml").read_text())
    for key in ("ou_robust", "adf", "segments", "reader", "batch_size"):
        del cfg[key]
    del cfg["newell"]["w_profile_points"], cfg["newell"]["landscape"]
    s = Settings.from_config(cfg)
    assert s.ou_robust.smoothing_s == "auto" and s.newell.w_profile_points == 41
    assert s.batch_size == 250 and s.adf.autolag == "AIC" and s.newell.landscape.tau_s[2] == 59
    assert s.read_settings("hefei").on_bad_input == "stop"
