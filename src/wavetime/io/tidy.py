"""Reader of the user's own tidy CSV (format ``tidy``, schema in :mod:`wavetime.io`)."""

from __future__ import annotations

import csv
import io
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import Reason, input_error
from ._shared import (
    _DEFAULT_LIMITS,
    CANONICAL_COLUMNS,
    LINE_COLUMN,
    ReaderLimits,
    _check_delimiter,
    _drop_blank_rows,
    _first_content_line,
    _parser_error,
    _read_text,
    _require_columns,
)
from .validate import validate_canonical


def read_tidy(
    path: str | Path,
    limits: ReaderLimits = _DEFAULT_LIMITS,
    *,
    split_at_jumps: bool = False,
    keep_pieces: str = "longest",
    split_at_gaps: bool = False,
) -> pd.DataFrame:
    """Read the user's own tidy CSV (schema in the module docstring) into the canonical table.

    Parameters
    ----------
    path
        A comma-separated UTF-8 file (BOM accepted, gzip accepted) with the columns
        ``run, vehicle, time_s, position_m, speed_mps``; extra columns are dropped.
    limits
        Passed to :func:`validate_canonical`.
    split_at_jumps
        Passed to :func:`validate_canonical` (cut at position jumps instead of stopping).
    keep_pieces
        ``"longest"`` or ``"all"``: which pieces of a cut run are kept
        (:func:`validate_canonical`).
    split_at_gaps
        Passed to :func:`validate_canonical` (cut around gaps longer than ``max_gap_s``,
        keep every piece of at least ``min_duration_s``).

    Returns
    -------
    pandas.DataFrame
        The canonical table (:data:`CANONICAL_COLUMNS`).

    Raises
    ------
    WavetimeInputError
        Empty file, header only, wrong delimiter, missing/misspelt column, and every
        check of :func:`validate_canonical`, each naming the file and line or column.
    """
    p = Path(path)
    text = _read_text(p)
    first = _first_content_line(text)
    if first is None:
        raise input_error(
            p,
            "file",
            "an empty file",
            f"a header row ({','.join(CANONICAL_COLUMNS)}) and data rows",
            reason=Reason.FILE,
        )
    n_lead, header = first
    expected_header = f"comma-separated columns {', '.join(CANONICAL_COLUMNS)}"
    _check_delimiter(p, header, n_lead + 1, ",", expected_header)
    names = [f.strip() for f in next(csv.reader([header]))]
    _require_columns(p, names, CANONICAL_COLUMNS)  # before pandas renames duplicates
    try:
        df = pd.read_csv(
            io.StringIO(text),
            skiprows=n_lead,
            skip_blank_lines=False,
            dtype={"run": str},
            low_memory=False,
        )
    except pd.errors.EmptyDataError:
        raise input_error(
            p,
            "file",
            "an empty file",
            f"a header row ({','.join(CANONICAL_COLUMNS)}) and data rows",
            reason=Reason.FILE,
        ) from None
    except pd.errors.ParserError as exc:
        raise _parser_error(
            p, exc, f"as many fields as the header on every line ({expected_header})"
        ) from None
    df.columns = [str(c).strip() for c in df.columns]
    _require_columns(p, list(df.columns), CANONICAL_COLUMNS)
    lines = np.arange(len(df), dtype=np.int64) + n_lead + 2
    keep = _drop_blank_rows(df).index
    df = df.loc[keep, list(CANONICAL_COLUMNS)].reset_index(drop=True)
    df[LINE_COLUMN] = lines[keep]
    if df.empty:
        raise input_error(
            p,
            f"line {n_lead + 1}",
            "a header row only, no data rows",
            "data rows below the header",
            reason=Reason.LAYOUT,
        )
    return validate_canonical(
        df,
        p,
        limits,
        split_at_jumps=split_at_jumps,
        keep_pieces=keep_pieces,
        split_at_gaps=split_at_gaps,
    )
