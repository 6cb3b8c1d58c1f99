"""The paper's numbers: reading and validating ``data/paper/paper_numbers.csv``."""

from __future__ import annotations

import math
import os
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import input_error
from ._shared import (
    _NOT_COMPARABLE,
    _QUALITATIVE,
    PAPER_COLUMNS,
)


# =========================================================================== paper numbers
def _is_qualitative(note: str) -> bool:
    return str(note).strip().lower().startswith(_QUALITATIVE)


def _is_not_comparable(note: str, statistic: str) -> bool:
    return str(note).strip().lower().startswith(_NOT_COMPARABLE) or statistic == "input"


def load_paper_numbers(path: str | os.PathLike[str]) -> pd.DataFrame:
    """Read and validate ``data/paper/paper_numbers.csv`` (the numbers the paper reports).

    Parameters
    ----------
    path
        CSV with exactly the columns :data:`PAPER_COLUMNS`, one number per row.

    Returns
    -------
    pandas.DataFrame
        The columns of :data:`PAPER_COLUMNS` in that order; ``paper`` as float (NaN only for
        qualitative claims), the other columns as str.

    Raises
    ------
    WavetimeInputError
        Missing file or columns, an empty key field, a duplicated
        ``(artefact, quantity, statistic)``, or a ``paper`` value that is not a finite number
        (blank is allowed only when ``note`` starts with ``qualitative``). Rows are named by
        their line in the file.
    """
    p = Path(path)
    if not p.is_file():
        raise input_error(
            p, "file", "no such file", "the paper numbers CSV (data/paper/paper_numbers.csv)"
        )
    try:
        raw = pd.read_csv(p, dtype=str, keep_default_na=False)
    except (pd.errors.ParserError, UnicodeDecodeError, pd.errors.EmptyDataError) as exc:
        raise input_error(
            p, "file", f"unreadable CSV ({exc})", f"a CSV with columns {list(PAPER_COLUMNS)}"
        ) from None
    cols = [str(c).strip() for c in raw.columns]
    if sorted(cols) != sorted(PAPER_COLUMNS):
        missing = [c for c in PAPER_COLUMNS if c not in cols]
        extra = [c for c in cols if c not in PAPER_COLUMNS]
        raise input_error(
            p,
            "header",
            f"columns {cols} (missing {missing}, unexpected {extra})",
            f"exactly the columns {list(PAPER_COLUMNS)}",
        )
    raw.columns = cols
    df = raw[list(PAPER_COLUMNS)].apply(lambda s: s.str.strip())
    values = []
    for i, row in enumerate(df.itertuples(index=False)):
        line = f"row {i + 1} (line {i + 2})"
        for name in ("artefact", "quantity", "statistic", "unit", "page_ref"):
            if not getattr(row, name):
                raise input_error(
                    p, f"{line}, column '{name}'", "an empty value", "a non-empty text"
                )
        text = row.paper
        if text == "":
            if not _is_qualitative(row.note):
                raise input_error(
                    p,
                    f"{line}, column 'paper'",
                    "an empty value",
                    "a finite number (blank only when 'note' starts with 'qualitative')",
                )
            values.append(math.nan)
            continue
        try:
            v = float(text)
        except ValueError:
            raise input_error(p, f"{line}, column 'paper'", repr(text), "a finite number") from None
        if not math.isfinite(v):
            raise input_error(p, f"{line}, column 'paper'", repr(text), "a finite number")
        values.append(v)
    df["paper"] = np.asarray(values, dtype=float)
    dup = df.duplicated(["artefact", "quantity", "statistic"], keep="first")
    if dup.any():
        i = int(np.flatnonzero(dup.to_numpy())[0])
        r = df.iloc[i]
        raise input_error(
            p,
            f"row {i + 1} (line {i + 2})",
            f"a second row for ({r['artefact']}, {r['quantity']}, {r['statistic']})",
            "one row per (artefact, quantity, statistic)",
        )
    return df.reset_index(drop=True)
