"""Argument checks shared by the science modules (as statsmodels' ``tools/validation``).

Each turns an argument into a clean value (a numpy array, an ``int``) or raises a
:class:`~wavetime.errors.WavetimeInputError` naming who checks (``source``/``where``), the
argument and the sample. One definition each, imported wherever an estimator or simulator
checks its inputs:

* :func:`as_finite_1d` — a 1-D array of finite floats;
* :func:`check_pair` — a leader-follower pair of series on one constant time grid;
* :func:`check_seed` — a seed, an integer >= 0;
* :func:`check_count` — an integer >= a lower bound (``n_runs``, a follower index).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .errors import input_error
from .grid import DT_RTOL, constant_step

__all__ = ["as_finite_1d", "check_count", "check_pair", "check_seed"]


def as_finite_1d(values: object, name: str, source: str) -> np.ndarray:
    """``values`` as a 1-D float array, or a :class:`WavetimeInputError` naming the sample.

    Parameters
    ----------
    values
        Anything ``numpy.asarray`` accepts.
    name, source
        The argument's name and who checks it, for the message.
    """
    arr = np.asarray(values, dtype=float)
    if arr.ndim != 1:
        raise input_error(
            source, f"argument '{name}'", f"an array of shape {arr.shape}", "a 1-D array"
        )
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        raise input_error(
            source, f"argument '{name}', sample {bad[0]}", f"{arr[bad[0]]!r}", "finite values only"
        )
    return arr


def check_pair(
    time_s: Any,
    leader: Any,
    follower: Any,
    *,
    names: tuple[str, str, str],
    source: str,
    min_samples: int = 2,
    dt_s: float | None = None,
    rtol: float = DT_RTOL,
    atol: float = 0.0,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """A leader-follower pair on one constant time grid, as contiguous float arrays.

    Parameters
    ----------
    time_s, leader, follower
        The sample times and the two series (positions, speeds, ...).
    names
        The three arguments' names, for the messages.
    source
        Who checks, for the messages.
    min_samples
        Fewest samples accepted (at least 2: the step must be measurable).
    dt_s, rtol, atol
        The declared step (``None``: the median step) and the tolerance of
        :func:`wavetime.grid.constant_step`.

    Returns
    -------
    tuple
        ``(time_s, leader, follower, dt)``.
    """
    t, a, b = (
        np.ascontiguousarray(as_finite_1d(x, n, source))
        for x, n in zip((time_s, leader, follower), names, strict=True)
    )
    if not (t.size == a.size == b.size):
        raise input_error(
            source,
            "arguments " + ", ".join(f"'{n}'" for n in names),
            f"lengths {t.size}, {a.size}, {b.size}",
            "equal lengths",
        )
    low = max(int(min_samples), 2)
    if t.size < low:
        raise input_error(
            source, f"argument '{names[0]}'", f"{t.size} sample(s)", f"at least {low} samples"
        )
    dt = constant_step(
        t, source=source, what=f"argument '{names[0]}'", dt_s=dt_s, rtol=rtol, atol=atol
    )
    return t, a, b, dt


def check_seed(seed: Any, where: str) -> int:
    """``seed`` as an ``int`` (an integer >= 0; ``bool`` is refused)."""
    return check_count("seed", seed, where, low=0)


def check_count(name: str, value: Any, where: str, low: int = 1) -> int:
    """``value`` as an ``int`` (an integer >= ``low``; ``bool`` and floats are refused)."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
        raise input_error(where, f"argument '{name}'", repr(value), f"an integer >= {low}")
    return int(value)
