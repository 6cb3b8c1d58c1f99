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

_WHERE = "wavetime.model"
#: A ``tau / dt`` this close to an integer is snapped to it.
SNAP_SAMPLES = 1e-9
#: Relative tolerance on the constancy of a sampling step (``|step - dt| <= DT_RTOL dt``).
DT_RTOL = 1e-6


@njit(cache=True)
def _snap(q):
    """``q``, or the nearest integer (as a float) when ``q`` is within :data:`SNAP_SAMPLES` of it.

    The one rule for ratios such as ``t / tau`` or ``tau / dt`` that are integers up to rounding
    (``0.7 / 0.1 = 6.999999999999999``).
    """
    rq = math.floor(q + 0.5)
    if abs(q - rq) < SNAP_SAMPLES:
        return float(rq)
    return q


@njit(cache=True)
def _ceil_snapped(q):
    """``ceil`` of the snapped ratio (:func:`_snap`): the first integer ``>= q`` up to rounding."""
    return int(math.ceil(_snap(q)))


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
