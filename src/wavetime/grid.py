"""The constant time grid every trajectory lives on: one tolerance, one snap rule, one check.

Every science module works on samples at a constant step ``dt`` (0.1 s in the paper). The
readers (:mod:`wavetime.io`) put the data on such a grid and report a file's bad rows by line;
the functions here are the checks the science functions apply to their array arguments, and
the rule for ratios that are integers up to rounding (``0.7 / 0.1 = 6.999999999999999``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .errors import input_error

__all__ = ["DT_RTOL", "SNAP_SAMPLES", "constant_step", "snap", "ceil_snapped"]

#: Relative tolerance on the constancy of a sampling step (``|step - dt| <= DT_RTOL dt``).
DT_RTOL = 1e-6
#: A ratio (``tau / dt``, ``t / tau``) this close to an integer is snapped to it.
SNAP_SAMPLES = 1e-9


@njit(cache=True)
def snap(q):
    """``q``, or the nearest integer (as a float) when ``q`` is within :data:`SNAP_SAMPLES` of it.

    The one rule for ratios such as ``t / tau`` or ``tau / dt`` that are integers up to
    rounding; numba-compiled so the kernels use it too.
    """
    rq = math.floor(q + 0.5)
    if abs(q - rq) < SNAP_SAMPLES:
        return float(rq)
    return q


@njit(cache=True)
def ceil_snapped(q):
    """``ceil`` of the snapped ratio (:func:`snap`): the first integer ``>= q`` up to rounding."""
    return int(math.ceil(snap(q)))


def constant_step(
    time_s: np.ndarray,
    *,
    source: str,
    what: str = "argument 'time_s'",
    dt_s: float | None = None,
    rtol: float = DT_RTOL,
    atol: float = 0.0,
) -> float:
    """The constant sampling step of ``time_s``, or an error naming the first bad sample.

    Parameters
    ----------
    time_s
        Finite sample times (1-D, at least 2 values).
    source, what
        Who checks, and the argument's description, for the message.
    dt_s
        The declared step; ``None``: the median step.
    rtol, atol
        A step ``s`` is on the grid when ``|s - dt| <= rtol dt + atol``.

    Returns
    -------
    float
        The step ``dt`` (the declared one when given).

    Raises
    ------
    WavetimeInputError
        Fewer than 2 samples, a time not after the previous one, or a step off the grid: the
        message names the sample (index into ``time_s``), the step found and the one expected.
    """
    t = np.asarray(time_s, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise input_error(source, what, f"{t.size} sample(s)", "at least 2 samples")
    steps = np.diff(t)
    back = np.flatnonzero(~(steps > 0))
    if back.size:
        i = int(back[0]) + 1
        raise input_error(
            source,
            f"{what}, sample {i}",
            f"t = {float(t[i])!r} s after {float(t[i - 1])!r} s",
            "strictly increasing times",
        )
    dt = float(np.median(steps)) if dt_s is None else float(dt_s)
    off = np.flatnonzero(np.abs(steps - dt) > rtol * dt + atol)
    if off.size:
        i = int(off[0]) + 1
        raise input_error(
            source,
            f"{what}, sample {i} (t = {t[i]:.6g} s)",
            f"a step of {float(steps[i - 1])!r} s",
            f"a constant step of {dt!r} s"
            if dt_s is None
            else f"a constant step dt_s = {dt!r} s (± {rtol * dt + atol:.3g} s)",
        )
    return dt
