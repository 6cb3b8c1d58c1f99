"""The config is an input too: each bad config gets a one-line error naming the key."""

from __future__ import annotations

import copy
import gzip
from pathlib import Path

import pytest
import yaml

from wavetime import io as wio
from wavetime.errors import WavetimeInputError
from wavetime.workflow.config import check_references, validate_config
from wavetime.workflow.discovery import discover_runs, run_name

REPO = Path(__file__).resolve().parents[1]
SCHEMA = REPO / "config/schema/config.schema.yaml"


@pytest.fixture()
def cfg():
    return yaml.safe_load((REPO / "config/config.yaml").read_text())


def test_shipped_configs_are_valid(cfg):
    validate_config(cfg, SCHEMA)
    runs = discover_runs(cfg, REPO)
    assert len(runs["hefei"]) == 10 and len(runs["vicolungo"]) == 2
    smoke = yaml.safe_load((REPO / "config/smoke.yaml").read_text())
    validate_config(smoke, SCHEMA)
    assert discover_runs(smoke, REPO)


def _mutate(cfg, path, value):
    c = copy.deepcopy(cfg)
    node = c
    for k in path[:-1]:
        node = node[k]
    if value is KeyError:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return c


@pytest.mark.parametrize(
    "path, value, expected",
    [
        (("adf", "regresion"), "c", ["adf.regresion", "did you mean 'regression'", "unknown key"]),
        (("newell", "n_starts"), "three", ["newell.n_starts", "'three'", "integer"]),
        (("dt_s",), -0.1, ["dt_s", "-0.1"]),
        (("datasets", "hefei", "format"), "csv", ["datasets.hefei.format", "'csv'", "pairs"]),
        (("newell", "tau_bounds_s"), KeyError, ["newell", "tau_bounds_s", "required"]),
        (("seed",), 1.5, ["seed", "1.5", "integer"]),
    ],
)
def test_bad_config_values(cfg, path, value, expected):
    bad = _mutate(cfg, path, value) if value is not KeyError else _mutate(cfg, path, KeyError)
    if path == ("adf", "regresion"):
        bad = copy.deepcopy(cfg)
        bad["adf"]["regresion"] = value
    with pytest.raises(WavetimeInputError) as err:
        validate_config(bad, SCHEMA, source="my.yaml")
    msg = str(err.value)
    assert msg.startswith("my.yaml: ") and "\n" not in msg
    for e in expected:
        assert e in msg, (e, msg)


def test_path_that_does_not_exist(cfg):
    bad = _mutate(cfg, ("datasets", "hefei", "path"), "data/raw/nowhere")
    with pytest.raises(WavetimeInputError, match=r"datasets\.hefei\.path.*nowhere.*does not exist"):
        discover_runs(bad, REPO)


def test_dataset_with_no_files(cfg):
    bad = _mutate(cfg, ("datasets", "hefei", "pattern"), "*.parquet")
    with pytest.raises(WavetimeInputError, match=r"datasets\.hefei\.pattern.*no file matching"):
        discover_runs(bad, REPO)


def test_table_naming_unknown_dataset(cfg):
    bad = _mutate(cfg, ("tables", "table1"), ["hefie"])
    with pytest.raises(WavetimeInputError, match=r"tables\.table1.*'hefie'.*expected one of"):
        check_references(bad, discover_runs(bad, REPO))


def test_figure_naming_unknown_run(cfg):
    bad = _mutate(cfg, ("figures", "fig03"), {"dataset": "vicolungo", "run": "nope"})
    with pytest.raises(WavetimeInputError, match=r"figures\.fig03\.run.*'nope'"):
        check_references(bad, discover_runs(bad, REPO))


@pytest.mark.parametrize(
    "name, run",
    [
        # the shipped data keep their names
        ("dataVehicle101.txt", "dataVehicle101"),
        ("JRC-VC_280219_part2.csv.gz", "JRC-VC_280219_part2"),
        ("JRC-VC_280219_part3.csv.gz", "JRC-VC_280219_part3"),
        ("dynamic_part1.csv.gz", "dynamic_part1"),
        ("my_run.csv", "my_run"),
        # one compression suffix, then one data suffix
        ("a.tsv.gz", "a"),
        ("a.dat.gz", "a"),
        ("a.txt.bz2", "a"),
        ("a.csv.xz", "a"),
        ("a.csv.zip", "a"),
        ("a.dat", "a"),
        ("a.tsv", "a"),
        ("a.gz", "a"),
        ("A.CSV.GZ", "A"),  # case-insensitive
        ("a.csv.txt", "a.csv"),  # at most one data suffix
        ("a.gz.gz", "a.gz"),  # at most one compression suffix
        ("a.csv.gz.csv", "a.csv.gz"),  # compression only outermost
        # .tar is neither a compression nor a data suffix: not stripped
        ("a.csv.tar", "a.csv.tar"),
        ("a.tar.gz", "a.tar"),
        # nothing else is stripped
        ("run_2019.03.01.csv", "run_2019.03.01"),
        ("run.json", "run.json"),
        ("run", "run"),
        (".csv", ".csv"),  # would be empty: kept whole
    ],
)
def test_run_name(name, run):
    assert run_name(f"some/dir/{name}") == run
    assert run_name(Path("some/dir") / name) == run


def test_one_run_name_function():
    assert run_name is wio.run_name


def _pair_rows(sep: str) -> str:
    # 40 s at 0.1 s: leader 20 m ahead of its follower, both at 10 m/s
    rows = []
    for k in range(401):
        t = k * 0.1
        rows.append(sep.join(f"{x:g}" for x in (k, 20 + 10 * t, 10 * t, 10, 10, 4.5)))
    return "\n".join(rows) + "\n"


def test_discovered_run_is_the_run_the_reader_writes(tmp_path):
    """``canonical/{run}.parquet`` holds ``run == {run}``: discovery and reader agree."""
    (tmp_path / "a.dat.gz").write_bytes(gzip.compress(_pair_rows(" ").encode()))
    (tmp_path / "b.tsv.gz").write_bytes(gzip.compress(_pair_rows("\t").encode()))
    (tmp_path / "dataVehicle7.txt").write_text(_pair_rows(" "))
    cfg = {"datasets": {"mine": {"format": "pairs", "path": str(tmp_path), "pattern": "*"}}}
    runs = discover_runs(cfg, tmp_path)["mine"]
    for run, path in runs.items():
        df = wio.read_trajectories(path, "pairs")
        assert df["run"].unique().tolist() == [run]
    assert sorted(runs) == ["a", "b", "dataVehicle7"]
