"""Shared constants and checks of :mod:`wavetime.scorecard` (private)."""

from __future__ import annotations

from typing import Any

import pandas as pd

from ..errors import input_error

_WHERE = "wavetime.scorecard"

#: Columns of ``data/paper/paper_numbers.csv``, in this order.
PAPER_COLUMNS = ("artefact", "quantity", "statistic", "paper", "unit", "page_ref", "note")
#: Columns of the scorecard, in this order.
SCORECARD_COLUMNS = (
    "artefact",
    "quantity",
    "statistic",
    "paper",
    "ours",
    "unit",
    "dataset",
    "relative_difference",
    "why",
)
#: A section 4 interval whose leader's minimum speed is below this counts as "leader stopped".
STOP_SPEED_MPS = 1.0
#: The paper's sampling step (s), for the series length a t-statistic implies.
PAPER_DT_S = 0.1
KMH_PER_MPS = 3.6

_QUALITATIVE = "qualitative"
_NOT_COMPARABLE = "not comparable"
_NOT_COMPUTED = "not computed"


# =========================================================================== helpers
class _Missing(Exception):
    """Our value cannot be computed; the message is the reason."""


def _require(df: Any, name: str, columns: tuple[str, ...] | list[str]) -> pd.DataFrame:
    if not isinstance(df, pd.DataFrame):
        raise input_error(
            _WHERE, f"argument '{name}'", type(df).__name__, "a pandas DataFrame or None"
        )
    missing = [c for c in columns if c not in df.columns]
    if missing:
        raise input_error(
            _WHERE,
            f"argument '{name}'",
            f"columns {list(df.columns)} (missing {missing})",
            f"columns {list(columns)}",
        )
    return df


#: Suffix of the statistic of a scorecard row that compares the paper's number with our
#: processing-robust estimator (Tables 1-2; docs/ALPHA.md).
ROBUST_SUFFIX = " (robust fit)"
