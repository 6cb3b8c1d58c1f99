"""envs/ (conda file, pinned pip requirements) agree with pyproject.toml."""

from __future__ import annotations

import re
from pathlib import Path

import tomllib
import yaml
from packaging.requirements import Requirement

REPO = Path(__file__).resolve().parents[1]


def _pins(lines):
    pins = {}
    for line in lines:
        line = line.strip()
        m = re.match(r"^([A-Za-z0-9_.\-]+)==([^\s;#]+)", line)
        if m:
            pins[m.group(1).lower().replace("_", "-")] = m.group(2)
    return pins


def test_requirements_pin_every_dependency_within_pyproject_range():
    project = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]
    reqs = [Requirement(r) for r in project["dependencies"]]
    reqs += [Requirement(r) for r in project["optional-dependencies"]["test"]]
    pins = _pins((REPO / "envs/requirements.txt").read_text().splitlines())
    for r in reqs:
        name = r.name.lower().replace("_", "-")
        assert name in pins, f"{name} not pinned in envs/requirements.txt"
        assert r.specifier.contains(pins[name], prereleases=True), (name, pins[name], str(r))


def test_conda_env_matches_requirements():
    env = yaml.safe_load((REPO / "envs/environment.yaml").read_text())
    pip_list = next(d["pip"] for d in env["dependencies"] if isinstance(d, dict))
    conda_pins = _pins(pip_list)
    pins = _pins((REPO / "envs/requirements.txt").read_text().splitlines())
    project = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]
    for dep in project["dependencies"]:
        name = Requirement(dep).name.lower().replace("_", "-")
        assert conda_pins.get(name) == pins[name], name
