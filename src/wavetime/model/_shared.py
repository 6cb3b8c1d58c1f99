"""Shared constants and helpers of :mod:`wavetime.model`."""

from __future__ import annotations

import math
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any, cast

import numba
import numpy as np
from numba import njit

from ..errors import input_error
from ..grid import DT_RTOL as DT_RTOL
from ..grid import SNAP_SAMPLES as SNAP_SAMPLES
from ..grid import ceil_snapped, snap

_WHERE = "wavetime.model"
# the grid tolerance and the snap rule are the package's (wavetime.grid), shared with newell
_snap = snap
_ceil_snapped = ceil_snapped


@njit(cache=True)
def _n_steps(t_last, tau):
    """Number of model steps of length ``tau`` that cover ``[0, t_last]`` (snapped ratio)."""
    return _ceil_snapped(t_last / tau)


def _max_threads() -> int:
    """numba's thread pool size (``numba.config`` sets its attributes at run time)."""
    return int(cast(Any, numba.config).NUMBA_NUM_THREADS)


@contextmanager
def _numba_threads(threads: int | None) -> Iterator[None]:
    """Run the enclosed numba kernels with ``threads`` threads (``None`` = numba's current)."""
    if threads is None:
        yield
        return
    if (
        isinstance(threads, bool)
        or not isinstance(threads, (int, np.integer))
        or not (1 <= threads <= _max_threads())
    ):
        raise input_error(
            _WHERE,
            "argument 'threads'",
            repr(threads),
            f"an integer in [1, {_max_threads()}]",
        )
    old = numba.get_num_threads()
    numba.set_num_threads(int(threads))
    try:
        yield
    finally:
        numba.set_num_threads(old)


def _check_dt(dt_s: float, tau_s: float, where: str) -> None:
    if not (isinstance(dt_s, (int, float, np.floating)) and math.isfinite(dt_s) and dt_s > 0):
        raise input_error(where, "argument 'dt_s'", repr(dt_s), "a finite step > 0")
    if tau_s < dt_s * (1.0 - SNAP_SAMPLES):
        raise input_error(where, "field 'tau_s'", repr(tau_s), f"tau >= dt_s = {dt_s}")
