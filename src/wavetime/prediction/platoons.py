"""A recorded platoon as arrays: positions and speeds by platoon position and time."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..errors import input_error

_WHERE = "wavetime.prediction"


@dataclass(frozen=True, eq=False)
class Platoon:
    """One run of a platoon data set (canonical table, docs/DESIGN.md) as arrays.

    Attributes
    ----------
    run
        Run identifier.
    time_s
        ``(T,)`` common sample times (rebased to 0).
    position_m, speed_mps
        ``(V, T)`` by platoon position (row 0 = position 1, the leader).
    dt_s
        Grid step.
    """

    run: str
    time_s: np.ndarray
    position_m: np.ndarray
    speed_mps: np.ndarray
    dt_s: float

    @property
    def n_vehicles(self) -> int:
        """Vehicles ``V`` (leader included)."""
        return int(self.position_m.shape[0])

    @classmethod
    def from_canonical(cls, canon: pd.DataFrame, dt_s: float, source: str = "") -> Platoon:
        """Arrays of one run's canonical table (``run, vehicle, time_s, position_m, speed_mps``).

        Vehicles are the platoon positions in order (1 = leader); all must share one time grid.
        """
        where = source or _WHERE
        need = ["run", "vehicle", "time_s", "position_m", "speed_mps"]
        miss = [c for c in need if c not in canon.columns]
        if miss:
            raise input_error(where, f"column '{miss[0]}'", "missing", f"columns {need}")
        runs = canon["run"].astype(str).unique()
        if len(runs) != 1:
            raise input_error(where, "column 'run'", f"{len(runs)} runs", "one run")
        wide_x = canon.pivot(index="time_s", columns="vehicle", values="position_m").sort_index()
        wide_v = canon.pivot(index="time_s", columns="vehicle", values="speed_mps").sort_index()
        if wide_x.isna().any().any() or wide_x.shape[1] < 2:
            raise input_error(
                where,
                f"run '{runs[0]}'",
                f"{wide_x.shape[1]} vehicles, {int(wide_x.isna().sum().sum())} missing samples",
                ">= 2 vehicles on one common time grid",
            )
        t = wide_x.index.to_numpy(dtype=float)
        return cls(
            str(runs[0]),
            t - t[0],
            np.ascontiguousarray(wide_x.to_numpy(dtype=float).T),
            np.ascontiguousarray(wide_v.to_numpy(dtype=float).T),
            float(dt_s),
        )
