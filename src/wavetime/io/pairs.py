"""Reader of the Punzo-format leader-follower files (format ``pairs``, Hefei)."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import input_error
from ._shared import (
    _DEFAULT_LIMITS,
    LINE_COLUMN,
    ReaderLimits,
    _check_delimiter,
    _drop_blank_rows,
    _finite,
    _first_content_line,
    _numeric,
    _parser_error,
    _read_text,
    run_name,
)
from .validate import validate_canonical

_PAIRS_COLUMNS = (
    "frame",
    "leader position",
    "follower position",
    "leader speed",
    "follower speed",
    "leader length",
)


def read_pairs(path: str | Path, limits: ReaderLimits = _DEFAULT_LIMITS) -> pd.DataFrame:
    """Read a Punzo-format leader-follower file (Hefei ``dataVehicle<ID>.txt``).

    Six whitespace-separated columns, no header: frame index (units of ``dt_s``), leader
    position [m], follower position [m], leader speed [m/s], follower speed [m/s], leader
    length [m] (read and checked, not returned).

    Parameters
    ----------
    path
        The pair file (plain or gzip).
    limits
        Passed to :func:`validate_canonical`.

    Returns
    -------
    pandas.DataFrame
        The canonical table: ``run`` = :func:`run_name` of the file, vehicle 1 = leader (col 2, 4),
        vehicle 2 = follower (col 3, 5), ``time_s = (frame - first frame) * dt_s``.
        The pair's spacing ``d_n(t) = x_{n-1}(t) - x_n(t)`` (section 3.1) is col 2 - col 3.
    """
    p = Path(path)
    text = _read_text(p)
    first = _first_content_line(text)
    expected = "6 whitespace-separated columns: " + ", ".join(_PAIRS_COLUMNS)
    if first is None:
        raise input_error(p, "file", "an empty file", expected)
    n_lead, line = first
    _check_delimiter(p, line, n_lead + 1, " ", expected)
    n_fields = len(line.split())
    if n_fields != len(_PAIRS_COLUMNS):
        raise input_error(p, f"line {n_lead + 1}", f"{n_fields} fields", expected)
    try:
        df = pd.read_csv(
            io.StringIO(text),
            sep=r"\s+",
            header=None,
            skiprows=n_lead,
            skip_blank_lines=False,
            engine="c",
            low_memory=False,
        )
    except pd.errors.ParserError as exc:
        raise _parser_error(p, exc, expected) from None
    lines_all = np.arange(len(df), dtype=np.int64) + n_lead + 1
    keep = _drop_blank_rows(df).index
    df = df.loc[keep].reset_index(drop=True)
    lines = lines_all[keep]
    cols = []
    for j, name in enumerate(_PAIRS_COLUMNS):
        label = f"column {j + 1} ({name})"
        values = _numeric(p, df[j], name, lines, label=label)
        _finite(p, values, label, lines, "a finite number (6 fields on every line)")
        cols.append(values)
    frame, x_lead, x_foll, v_lead, v_foll, _length = cols
    time = (frame - frame[0]) * limits.dt_s
    n = len(frame)
    run = run_name(p)
    out = pd.DataFrame(
        {
            "run": [run] * (2 * n),
            "vehicle": np.repeat([1, 2], n),
            "time_s": np.concatenate([time, time]),
            "position_m": np.concatenate([x_lead, x_foll]),
            "speed_mps": np.concatenate([v_lead, v_foll]),
            LINE_COLUMN: np.concatenate([lines, lines]),
        }
    )
    return validate_canonical(out, p, limits)
