"""Validation helpers and constants shared by the modules of :mod:`wavetime.ssa`."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import input_error

_MIN_OBS = 20
_TOL = 1e-6


def _positive(value: Any, name: str, source: str, *, allow_zero: bool = False) -> float:
    try:
        val = float(value)
    except (TypeError, ValueError):
        raise input_error(source, f"argument '{name}'", repr(value), "a number") from None
    ok = np.isfinite(val) and (val >= 0 if allow_zero else val > 0)
    if not ok:
        raise input_error(
            source,
            f"argument '{name}'",
            repr(value),
            "a finite number >= 0" if allow_zero else "a finite number > 0",
        )
    return val


def _lag_steps(lag_s: float, dt_s: float, name: str, source: str) -> int:
    lag = float(lag_s)
    k = int(round(lag / dt_s))
    if not np.isfinite(lag) or lag < 0 or abs(k * dt_s - lag) > _TOL * max(1.0, lag):
        raise input_error(
            source, f"argument '{name}'", repr(lag_s), f"a non-negative multiple of dt_s = {dt_s}"
        )
    return k
