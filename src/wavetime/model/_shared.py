"""Shared constants and helpers of :mod:`wavetime.model`."""

from __future__ import annotations

import math
from collections.abc import Iterator
from contextlib import contextmanager

import numba
import numpy as np

from ..errors import input_error

_WHERE = "wavetime.model"
#: A ``tau / dt`` this close to an integer is snapped to it.
SNAP_SAMPLES = 1e-9


@contextmanager
def _numba_threads(threads: int | None) -> Iterator[None]:
    """Run the enclosed numba kernels with ``threads`` threads (``None`` = numba's current)."""
    if threads is None:
        yield
        return
    if (
        isinstance(threads, bool)
        or not isinstance(threads, (int, np.integer))
        or not (1 <= threads <= numba.config.NUMBA_NUM_THREADS)
    ):
        raise input_error(
            _WHERE,
            "argument 'threads'",
            repr(threads),
            f"an integer in [1, {numba.config.NUMBA_NUM_THREADS}]",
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
