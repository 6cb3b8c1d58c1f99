"""Array checks shared by the science modules: inputs become clean numpy arrays or a
:class:`~wavetime.errors.WavetimeInputError` naming the argument and the sample."""

from __future__ import annotations

import numpy as np

from .errors import input_error

__all__ = ["as_finite_1d"]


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
