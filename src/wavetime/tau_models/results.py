"""The τ̃ model family's result types live in :mod:`wavetime.results` (``TauModelFit``,
``TauPooledFit``, ``TAU_MODELS_TABLE``: columns and units from the fields, in one place);
here the names this subpackage uses and a frame builder."""

from __future__ import annotations

from typing import Any

import pandas as pd

from ..results import TAU_MODELS_TABLE, TauModelFit, TauPooledFit, columns, units

MemberFit = TauModelFit
PooledFit = TauPooledFit

__all__ = ["MemberFit", "PooledFit", "TAU_MODELS_TABLE", "columns", "units", "to_frame"]


def to_frame(rows: list[Any], layout: Any) -> pd.DataFrame:
    """A table of result objects with the columns of ``layout`` (a result class or a
    :class:`wavetime.results.Table`; typed empty table when there are none)."""
    cols = columns(layout)
    if not rows:
        return pd.DataFrame({c: pd.Series([], dtype=object) for c in cols})
    # flat result objects: one tuple per row by getattr (dataclasses.asdict copies
    # recursively; a frame from dicts or from columns costs 2-4x more for a run's few rows)
    recs = [tuple(getattr(r, c) for c in cols) for r in rows]
    return pd.DataFrame.from_records(recs, columns=cols)
