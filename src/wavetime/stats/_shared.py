"""Helpers shared by the ADF and Vasicek modules of :mod:`wavetime.stats`."""

from __future__ import annotations

import numpy as np

_LOG_2PI = float(np.log(2.0 * np.pi))


def _series(xi: object, min_obs: int) -> tuple[np.ndarray, str]:
    """Strip leading/trailing NaN; return the series and ``"ok"`` or the reason it is unusable."""
    x = np.asarray(xi, dtype=float).ravel()
    keep = np.flatnonzero(~np.isnan(x))
    if keep.size == 0:
        return x[:0], f"too short: n < {min_obs}"
    x = x[keep[0] : keep[-1] + 1]
    n_bad = int(np.count_nonzero(~np.isfinite(x)))
    if n_bad:
        return x, f"non-finite: {n_bad} interior values"
    if x.size < min_obs:
        return x, f"too short: n < {min_obs}"
    if np.all(x == x[0]):
        return x, "constant series"
    return x, "ok"


# --------------------------------------------------------------------------- ADF
