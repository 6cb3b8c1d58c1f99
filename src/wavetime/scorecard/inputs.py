"""The scorecard's inputs: section 4 intervals and reading the optional input files."""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ..errors import input_error
from ..meta import read_metadata
from ._shared import (
    _WHERE,
    _require,
)


# =========================================================================== section 4 intervals
def interval_summary(canon: pd.DataFrame, wtt: pd.DataFrame) -> pd.DataFrame:
    """The oscillation intervals of one run and the platoon leader's minimum speed in each (sec. 4).

    Parameters
    ----------
    canon
        The run's canonical table (``run, vehicle, time_s, speed_mps``; vehicle 1 = leader).
    wtt
        The run's wave travel time table (``time_s, follower, segment``), whose segments are
        the oscillation intervals (cut at the platoon leader, the same for every follower).

    Returns
    -------
    pandas.DataFrame
        One row per segment: ``run, segment, t_start_s, t_end_s, leader_min_speed_mps`` (the
        leader's minimum recorded speed over ``[t_start_s, t_end_s]``, the segment's first and
        last sample), the ``intervals`` input of :func:`build_scorecard`.

    Raises
    ------
    WavetimeInputError
        Missing columns, or no vehicle 1 in ``canon``.
    """
    _require(canon, "canon", ["run", "vehicle", "time_s", "speed_mps"])
    _require(wtt, "wtt", ["time_s", "segment"])
    lead = canon[canon["vehicle"] == 1]
    if lead.empty:
        raise input_error(
            _WHERE,
            "argument 'canon', column 'vehicle'",
            "no vehicle 1",
            "the platoon leader as vehicle 1",
        )
    run = str(canon["run"].iloc[0])
    t = lead["time_s"].to_numpy(dtype=float)
    v = lead["speed_mps"].to_numpy(dtype=float)
    rows = []
    for seg, g in wtt.groupby("segment", sort=True):
        a, b = float(g["time_s"].min()), float(g["time_s"].max())
        m = (t >= a - 1e-9) & (t <= b + 1e-9)
        rows.append(
            {
                "run": run,
                "segment": int(seg),
                "t_start_s": a,
                "t_end_s": b,
                "leader_min_speed_mps": float(np.min(v[m])) if m.any() else math.nan,
            }
        )
    return pd.DataFrame(
        rows, columns=["run", "segment", "t_start_s", "t_end_s", "leader_min_speed_mps"]
    )


# =========================================================================== reading inputs
_FRAME_INPUTS = (
    "table1",
    "table2",
    "table3",
    "fig04",
    "fig05",
    "fig06",
    "fig09",
    "fig12",
    "fig13",
    "intervals",
)


def _read_ssa(path: Path) -> dict[str, Any] | None:
    if path.suffix == ".json":
        try:
            data = json.loads(path.read_text())
        except json.JSONDecodeError as exc:
            raise input_error(
                path, "file", f"invalid JSON ({exc})", "a JSON object with alpha_per_s, sigma"
            ) from None
        return data if isinstance(data, dict) else None
    meta = read_metadata(path)
    for cand in (meta.get("ssa"), meta):
        if isinstance(cand, Mapping) and ("alpha_per_s" in cand or "alpha" in cand):
            return dict(cand)
    df = pd.read_parquet(path)
    if len(df) and ("alpha_per_s" in df.columns or "alpha" in df.columns):
        return {
            k: df[k].iloc[0]
            for k in ("alpha_per_s", "alpha", "sigma", "mean_reverting")
            if k in df.columns
        }
    return None


def read_scorecard_inputs(paths: Mapping[str, str | os.PathLike[str] | None]) -> dict[str, Any]:
    """Read the scorecard's optional inputs from files; absent ones become None.

    Parameters
    ----------
    paths
        Keys among ``table1, table2, table3, fig04, fig05, fig06, fig09, fig12, fig13,
        intervals`` (Parquet files) and ``ssa`` (Parquet whose ``wavetime`` metadata - or its
        ``ssa`` entry, or its first row - holds ``alpha_per_s``/``alpha``, ``sigma``,
        ``mean_reverting``; or a ``.json`` object). A value that is None or a file that does
        not exist gives None (the scorecard then says "not computed").

    Returns
    -------
    dict
        Keyword arguments for :func:`build_scorecard` (``table1_meta``/``table2_meta`` are read
        from the tables' metadata).

    Raises
    ------
    WavetimeInputError
        An unknown key.
    """
    known = set(_FRAME_INPUTS) | {"ssa"}
    out: dict[str, Any] = {}
    for key, value in paths.items():
        if key not in known:
            raise input_error(
                _WHERE, f"key '{key}' of argument 'paths'", repr(key), f"one of {sorted(known)}"
            )
        p = None if value is None else Path(value)
        if p is not None and not p.is_file():
            p = None  # absent file: the scorecard says "not computed"
        if key == "ssa":
            out["ssa"] = None if p is None else _read_ssa(p)
            continue
        out[key] = None if p is None else pd.read_parquet(p)
        if key in ("table1", "table2"):
            out[f"{key}_meta"] = None if p is None else read_metadata(p)
    return out
