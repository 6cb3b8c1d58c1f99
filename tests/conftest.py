"""Shared fixtures: the shipped raw data and writers of small synthetic inputs (wavetime.io)."""

from __future__ import annotations

import os

# statsmodels' adfuller is ~10x slower with multi-threaded OpenBLAS on a 2-core machine;
# set before numpy is first imported (the workflow sets the same for its jobs)
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import gzip
import subprocess
from pathlib import Path

import numpy as np
import pytest

RAW = Path(__file__).resolve().parents[1] / "data" / "raw"


@pytest.fixture(autouse=True)
def _snakemake_runs_are_marked_slow(request, monkeypatch):
    """A test not marked ``slow`` that starts Snakemake in a subprocess fails, naming the mark.

    ``pytest -m "not slow"`` is the edit loop (docs/DEVELOPING.md); every Snakemake run
    belongs to the slow part. (A module- or session-scoped fixture that runs Snakemake is set
    up before this fixture and is not seen: mark its tests slow too.)
    """
    if request.node.get_closest_marker("slow") is not None:
        return
    real_init = subprocess.Popen.__init__

    def init(self, args, *rest, **kwargs):
        if isinstance(args, (str, bytes)):
            words = os.fsdecode(args).split()
        else:
            words = [os.fsdecode(w) for w in ([args] if isinstance(args, os.PathLike) else args)]
        if any(Path(w).name == "snakemake" for w in words):
            pytest.fail(
                f"{request.node.nodeid} runs Snakemake ({' '.join(words)[:120]}"
                "): mark it @pytest.mark.slow (docs/DEVELOPING.md)",
                pytrace=False,
            )
        real_init(self, args, *rest, **kwargs)

    monkeypatch.setattr(subprocess.Popen, "__init__", init)


@pytest.fixture(scope="session")
def smoke_run(request, tmp_path_factory) -> Path:
    """One finished smoke run (config/smoke.yaml at -c2, in a fresh work directory), read by
    tests/test_workflow.py and tests/test_reruns.py: one whole-DAG run instead of one per module.

    Its tests only read it: dry runs, byte comparisons, copies; the one file written into it
    is the HTML report (``results-smoke/report.html``), which no other test reads or counts.
    """
    from test_workflow import finished_smoke_workdir

    if any("one_core_run" in item.fixturenames for item in request.session.items):
        # the one-core run (one job at a time) goes alongside this one: the second core
        request.getfixturevalue("one_core_run")
    return finished_smoke_workdir(tmp_path_factory, "smoke")


@pytest.fixture(scope="session")
def one_core_run(tmp_path_factory, request):
    """The smoke config at -c1 and ``batch_size: 1`` in a fresh work directory, started in the
    background (``BackgroundRun.wait()`` gives its result); ``smoke_run`` starts it first when
    a collected test uses it, so that the two whole-DAG runs share the two cores."""
    from test_workflow import BackgroundRun, make_workdir

    wd = make_workdir(tmp_path_factory.mktemp("one_core") / "wd")
    run = BackgroundRun(wd, "--config", "batch_size=1", cores=1)
    request.addfinalizer(run.stop)
    return run


#: Settings, on top of config/smoke.yaml, for the tests that run the *default target* on a
#: user's data set only to show that it completes (tests/test_ngsim_dag.py,
#: tests/test_user_data_dag.py): the steps whose outputs those tests read nothing of beyond
#: "they were made" at their smallest. The shared smoke run (``smoke_run``) makes them at the
#: smoke sizes and tests/test_workflow.py, tests/test_reruns.py check them there.
#: ``sensitivity``: one scaled w (the smoke run's BIC variant stays), no position noise (six
#: variants per run -> two); ``trajectory_calibration``: R = 2 (each run's job simulates R
#: platoons per GA evaluation); ``sqrt_n`` (Fig. 9) and ``bottleneck`` (Fig. 11): shorter and
#: fewer simulations (data-free: the same figures as the smoke run's at other sizes).
#: The platoon calibration (Table 3, Fig. 10), the SSA fit (Fig. 14) and Tables 1-2, which
#: the tests do read, keep the smoke settings.
UNASSERTED_SMALL: dict = {
    "sensitivity": {"w_scales": [0.8], "position_noise_m": []},
    "trajectory_calibration": {"n_runs": 2},
    "sqrt_n": {"n_followers": 4, "duration_s": 100.0, "warmup_s": 25.0, "n_runs": 2},
    "bottleneck": {"duration_s": 60.0},
}


@pytest.fixture(scope="session")
def raw_dir() -> Path:
    """The shipped raw data folder (``data/raw``)."""
    return RAW


def _platoon_rows(
    n_vehicles: int = 3,
    duration_s: float = 40.0,
    dt: float = 0.1,
    spacing_m: float = 20.0,
    run: str = "r1",
):
    """A valid tidy platoon: leader speed 15 + 2 sin(0.2 t) m/s, followers ``spacing_m`` behind.

    Returns a list of ``(run, vehicle, time_s, position_m, speed_mps)`` tuples, vehicle-major.
    """
    t = np.round(np.arange(int(round(duration_s / dt)) + 1) * dt, 10)
    v = 15.0 + 2.0 * np.sin(0.2 * t)
    x = 15.0 * t + 10.0 * (1.0 - np.cos(0.2 * t))  # integral of v
    rows = []
    for n in range(1, n_vehicles + 1):
        for tk, xk, vk in zip(t, x - spacing_m * (n - 1), v, strict=True):
            rows.append((run, n, float(tk), float(xk), float(vk)))
    return rows


def _write_tidy(
    path: Path, rows, header: str = "run,vehicle,time_s,position_m,speed_mps", fmt=None
) -> Path:
    """Write tidy rows as CSV text (``fmt`` formats one row; default: repr of the values)."""
    fmt = fmt or (lambda r: ",".join(str(x) for x in r))
    path.write_text(header + "\n" + "\n".join(fmt(r) for r in rows) + "\n", encoding="utf-8")
    return path


def _openacc_text(
    n_vehicles: int = 3,
    duration_s: float = 40.0,
    spacing_m: float = 20.0,
    speed_mps: float = 15.0,
    heading_rad: float = 0.5,
    zalazone_order: bool = False,
    degrees: bool = False,
    drop_columns: tuple[str, ...] = (),
    edit=None,
    with_drivers: bool = True,
) -> str:
    """A synthetic OpenACC file: straight road, constant speed, vehicles ``spacing_m`` apart.

    Five metadata rows (with trailing commas, as in Vicolungo), a header, 10 Hz rows.
    ``IVS<i>`` = the antenna distance minus 4 m. ``edit(cols: dict[str, ndarray])`` may
    modify the columns before they are written (values NaN are written as empty cells).
    """
    t = np.round(1000.0 + np.arange(int(round(duration_s * 10)) + 1) * 0.1, 6)
    u = np.array([np.cos(heading_rad), np.sin(heading_rad)])
    cols: dict[str, np.ndarray] = {"Time": t}
    for i in range(1, n_vehicles + 1):
        s = speed_mps * (t - t[0]) - spacing_m * (i - 1)
        e, n = 100.0 + s * u[0], -50.0 + s * u[1]
        lat, lon = 0.7966 + n / 6.371e6, 0.1476 + e / (6.371e6 * np.cos(0.7966))
        if degrees:
            lat, lon = np.degrees(lat), np.degrees(lon)
        block = {
            "Speed": np.full_like(t, speed_mps),
            "Lat": lat,
            "Lon": lon,
            "Alt": np.full_like(t, 300.0),
            "E": e,
            "N": n,
        }
        order = (
            ("Speed", "E", "N", "Lon", "Lat", "Alt")
            if zalazone_order
            else ("Speed", "Lat", "Lon", "Alt", "E", "N")
        )
        for q in order:
            cols[f"{q}{i}"] = block[q]
    for i in range(1, n_vehicles):
        cols[f"IVS{i}"] = np.full_like(t, spacing_m - 4.0)
    if edit is not None:
        edit(cols)
    for c in drop_columns:
        cols.pop(c)
    names = list(cols)
    pad = "," * 8
    meta = [
        f"Date,28,2,2019{pad}",
        "Vehicle_order," + ",".join(f"car{i}" for i in range(1, n_vehicles + 1)) + pad,
        f"Number_of_vehicles,{n_vehicles}{pad}",
        "ACC,0",
        "Distance_setting,min",
    ]
    drivers = [f"Driver{i}" for i in range(1, n_vehicles + 1)] if with_drivers else []
    body = []
    for k in range(len(t)):
        cells = ["" if np.isnan(cols[c][k]) else repr(float(cols[c][k])) for c in names]
        body.append(",".join(cells + ["Human"] * len(drivers)))
    return "\n".join(meta + [",".join(names + drivers)] + body) + "\n"


def _write_openacc(path: Path, text: str, gz: bool = False) -> Path:
    """Write OpenACC text, gzip-compressed when ``gz``."""
    if gz:
        path.write_bytes(gzip.compress(text.encode()))
    else:
        path.write_text(text, encoding="utf-8")
    return path


@pytest.fixture
def platoon_rows():
    """``platoon_rows(n_vehicles, duration_s, dt, spacing_m, run)`` -> tidy row tuples."""
    return _platoon_rows


@pytest.fixture
def write_tidy():
    """``write_tidy(path, rows, header=..., fmt=None)`` -> path."""
    return _write_tidy


@pytest.fixture
def openacc_text():
    """``openacc_text(**options)`` -> text of a synthetic OpenACC file."""
    return _openacc_text


@pytest.fixture
def write_openacc():
    """``write_openacc(path, text, gz=False)`` -> path."""
    return _write_openacc
