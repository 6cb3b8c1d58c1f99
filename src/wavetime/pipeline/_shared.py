"""Private helpers shared by the modules of :mod:`wavetime.pipeline`."""

from __future__ import annotations

import numpy as np
import pandas as pd


def _run_of(canon: pd.DataFrame) -> str:
    return str(canon["run"].iloc[0]) if len(canon) else ""


def _series_of(wtt: pd.DataFrame, column: str) -> dict[tuple[int, int], np.ndarray]:
    """``{(follower, segment): values of column}``, keys sorted, rows in table order.

    What ``wtt.groupby(["follower", "segment"], sort=True)`` gives, without its cost (about
    1.7 ms per call on a one-series table, three calls per pair in :func:`robust_run`):
    a stable lexicographic sort and cuts where a key changes."""
    fol = wtt["follower"].to_numpy()
    seg = wtt["segment"].to_numpy()
    if fol.size == 0:
        return {}
    order = np.lexsort((seg, fol))
    fol, seg, val = fol[order], seg[order], wtt[column].to_numpy()[order]
    cut = np.flatnonzero((fol[1:] != fol[:-1]) | (seg[1:] != seg[:-1])) + 1
    starts, ends = np.r_[0, cut], np.r_[cut, fol.size]
    return {(int(fol[a]), int(seg[a])): val[a:b] for a, b in zip(starts, ends, strict=True)}
