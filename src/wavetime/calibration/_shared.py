"""Shared constants and helpers of :mod:`wavetime.calibration` (bounds, checks, GA output)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from ..errors import input_error
from ..ga import GAConfig
from ..grid import DT_RTOL, constant_step
from ..model import (
    PARAM_NAMES,
    StochasticNewellParams,
)

_WHERE = "wavetime.calibration"
#: Search box used when ``bounds`` is not given (Table 3's values lie inside).
DEFAULT_BOUNDS: dict[str, tuple[float, float]] = {
    "vmax_mps": (10.0, 50.0),
    "a_mps2": (0.1, 4.0),
    "tau_s": (0.2, 3.0),
    "sigma_tilde_s": (0.0, 0.15),
    "s0_m": (0.1, 8.0),
    "tau_tilde_max_s": (0.5, 5.0),
}
#: GA settings of :func:`calibrate_trajectory` when ``ga`` is None
#: (benchmarks/bench_calibration.py).
DEFAULT_TRAJECTORY_GA = GAConfig(pop_size=24, generations=25, polish_evals=300)
#: GA settings of :func:`calibrate_platoon` when ``ga`` is None
#: (benchmarks/bench_calibration.py).
DEFAULT_PLATOON_GA = GAConfig(pop_size=24, generations=25, polish_evals=300)


# =========================================================================== helpers
def _check_dt_arg(dt_s: Any, data_dt_s: float, where: str) -> float:
    if (
        isinstance(dt_s, bool)
        or not isinstance(dt_s, (int, float, np.floating))
        or not math.isfinite(dt_s)
        or dt_s <= 0
    ):
        raise input_error(where, "argument 'dt_s'", repr(dt_s), "a finite step > 0")
    if abs(float(dt_s) - data_dt_s) > DT_RTOL * data_dt_s:
        raise input_error(
            where,
            "argument 'dt_s'",
            repr(dt_s),
            f"the sampling step of the targets, {data_dt_s} s (the model runs on the data's grid)",
        )
    return float(data_dt_s)


def _grid_step(time_s: np.ndarray, source: str, where: str) -> float:
    """The constant step of ``time_s`` (error naming the first off-grid sample otherwise)."""
    return constant_step(time_s, source=source, what=f"{where}'time_s'")


def _parse_bounds(
    bounds: Mapping[str, Any] | None, dt_s: float, where: str
) -> tuple[np.ndarray, np.ndarray]:
    """``(box (6, 2), free (6,) bool)`` from a name -> (low, high) mapping."""
    if bounds is None:
        bounds = DEFAULT_BOUNDS
    if not isinstance(bounds, Mapping):
        raise input_error(
            where,
            "argument 'bounds'",
            type(bounds).__name__,
            f"a mapping of {list(PARAM_NAMES)} to (low, high)",
        )
    unknown = sorted(set(map(str, bounds)) - set(PARAM_NAMES))
    if unknown:
        raise input_error(
            where,
            f"key '{unknown[0]}' of 'bounds'",
            "an unknown parameter",
            f"one of {list(PARAM_NAMES)}",
        )
    box = np.empty((6, 2))
    for j, name in enumerate(PARAM_NAMES):
        if name not in bounds:
            raise input_error(
                where,
                "argument 'bounds'",
                f"no entry for '{name}'",
                f"(low, high) for every one of {list(PARAM_NAMES)} (low == high fixes a parameter)",
            )
        try:
            lo, hi = (float(v) for v in bounds[name])
        except (TypeError, ValueError):
            raise input_error(
                where, f"key '{name}' of 'bounds'", repr(bounds[name]), "a pair (low, high)"
            ) from None
        floor = 0.0 if name == "sigma_tilde_s" else None
        ok = math.isfinite(lo) and math.isfinite(hi) and lo <= hi
        ok = ok and (lo >= 0.0 if floor is not None else lo > 0.0)
        if not ok:
            need = ">= 0" if floor is not None else "> 0"
            raise input_error(
                where,
                f"key '{name}' of 'bounds'",
                repr(bounds[name]),
                f"finite low <= high with low {need}",
            )
        box[j] = lo, hi
    if box[2, 0] < dt_s * (1.0 - 1e-9):
        raise input_error(
            where,
            "key 'tau_s' of 'bounds'",
            f"lower bound {box[2, 0]} s",
            f"a lower bound >= the grid step dt_s = {dt_s} s (the model needs tau >= dt)",
        )
    free = box[:, 1] > box[:, 0]
    if not free.any():
        raise input_error(
            where,
            "argument 'bounds'",
            "every parameter fixed (low == high)",
            "at least one parameter with low < high",
        )
    return box, free


def _expand(pop: np.ndarray, box: np.ndarray, free: np.ndarray) -> np.ndarray:
    """Full ``(P, 6)`` parameter rows from the GA's free coordinates."""
    full = np.tile(box[:, 0], (pop.shape[0], 1))
    full[:, free] = pop
    return np.ascontiguousarray(full)


def _as_params(params: Any, l_veh_m: float, where: str) -> StochasticNewellParams:
    if isinstance(params, StochasticNewellParams):
        return params
    if isinstance(params, Mapping):
        missing = [n for n in PARAM_NAMES if n not in params]
        if missing:
            raise input_error(
                where,
                "argument 'params'",
                f"no entry for '{missing[0]}'",
                f"values for {list(PARAM_NAMES)}",
            )
        return StochasticNewellParams.from_array([params[n] for n in PARAM_NAMES], l_veh_m=l_veh_m)
    return StochasticNewellParams.from_array(params, l_veh_m=l_veh_m)


def _params_dict(p: StochasticNewellParams) -> dict[str, float]:
    out = {n: float(v) for n, v in zip(PARAM_NAMES, p.as_array(), strict=True)}
    out["w_mps"] = float(p.w_mps)
    out["tau_tilde_min_s"] = float(p.tau_tilde_min_s)
    return out


def _ga_bookkeeping(res: Any, free: np.ndarray) -> dict[str, Any]:
    return {
        "n_evals": int(res.n_evals),
        "n_generations": int(res.n_generations),
        "n_polish_evals": int(res.n_polish_evals),
        "history": np.asarray(res.history, dtype=float).copy(),
        "collapsed": bool(res.collapsed),
        "free_parameters": [n for n, f in zip(PARAM_NAMES, free, strict=True) if f],
    }
