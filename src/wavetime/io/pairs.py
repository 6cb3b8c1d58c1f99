"""Reader of the Punzo-format leader-follower files (format ``pairs``, Hefei)."""

from __future__ import annotations

import io
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import Reason, input_error
from ._shared import (
    _DEFAULT_LIMITS,
    LINE_COLUMN,
    NGSIM_FRAME_S,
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
#: the 13-column NGSIM pair layout of the Punzo, Zheng & Montanino package (``Vehicle_<ID>.txt``):
#: the 1-based columns read, by meaning; the others are not used
_NGSIM_PAIR_COLUMNS = {
    1: "leader id",
    3: "leader position",
    4: "leader speed",
    6: "leader length",
    8: "follower id",
    10: "follower position",
    11: "follower speed",
}
_N_NGSIM_PAIR = 13
TIME_COLUMN_CHOICES = ("auto", "frame", "seconds")


def _time_from_column1(
    p: Path, col1: np.ndarray, lines: np.ndarray, limits: ReaderLimits, time_column: str
) -> np.ndarray:
    """``time_s`` from column 1, a frame index (step 1) or a time in seconds (step ``dt_s``).

    ``time_column="auto"`` recognises the layout from the median step of column 1.
    """
    if time_column not in TIME_COLUMN_CHOICES:
        raise input_error(
            p,
            "option 'time_column'",
            repr(time_column),
            f"one of {list(TIME_COLUMN_CHOICES)}",
            reason=Reason.BAD_OPTION,
        )
    dt, tol = limits.dt_s, limits.dt_tol_s
    step = float(np.median(np.diff(col1))) if col1.size > 1 else float("nan")
    looks_frame = abs(step - 1.0) <= tol
    looks_seconds = abs(step - dt) <= tol
    key = "datasets.<name>.reader.time_column"
    if time_column == "auto":
        if looks_frame:
            time_column = "frame"
        elif looks_seconds:
            time_column = "seconds"
        else:
            raise input_error(
                p,
                f"line {int(lines[0])}, column 1 (frame or time)",
                f"a median step of {step:.6g} in column 1: neither 1 (a frame index of "
                f"dt_s = {dt:g} s) nor dt_s = {dt:g} (a time in seconds)",
                f"a frame index or a time in s sampled at dt_s (if the data are sampled every "
                f"{step:.6g} s, set dt_s: {step:.6g}; to force a reading set "
                f"{key}: frame or seconds)",
                reason=Reason.SAMPLING_STEP,
            )
    elif time_column == "frame" and not looks_frame and looks_seconds:
        raise input_error(
            p,
            f"line {int(lines[0])}, column 1 (frame)",
            f"a median step of {step:.6g}, which is dt_s: column 1 looks like a time in seconds",
            f"frames numbered 1, 2, 3, ... with {key}: frame (set it to seconds or auto)",
            reason=Reason.SAMPLING_STEP,
        )
    if time_column == "frame":
        return (col1 - col1[0]) * dt
    return col1 - col1[0]


def read_pairs(
    path: str | Path,
    limits: ReaderLimits = _DEFAULT_LIMITS,
    *,
    time_column: str = "auto",
    split_at_jumps: bool = False,
    keep_pieces: str = "longest",
    split_at_gaps: bool = False,
) -> pd.DataFrame:
    """Read a Punzo-format leader-follower file (Hefei, Naples, AstaZero, NGSIM pairs).

    Two layouts, told apart by the number of whitespace-separated columns (no header):

    * 6 columns (``dataVehicle<ID>.txt``): frame index or time, leader position [m],
      follower position [m], leader speed [m/s], follower speed [m/s], leader length [m]
      (read and checked, not returned). Column 1 is a frame index (units of ``dt_s``:
      Hefei, Naples) or a time in seconds (AstaZero), recognised from its median step
      (1 or ``dt_s``) or set by ``time_column``.
    * 13 columns (NGSIM ``Vehicle_<ID>.txt``): leader id (col 1), leader position (3),
      speed (4), length (6), follower id (8), follower position (10), speed (11); one row
      per 0.1 s NGSIM frame (:data:`NGSIM_FRAME_S`). A change of the leader id is a leader
      change: the pair is cut there and its longest piece kept (at least
      ``min_duration_s``), or with ``keep_pieces="all"`` every piece that long, each its
      own run.

    Parameters
    ----------
    path
        The pair file (plain or gzip).
    limits
        Passed to :func:`validate_canonical`.
    time_column
        ``"auto"`` (default), ``"frame"`` or ``"seconds"``: how column 1 of the 6-column
        layout is read.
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
        The canonical table: ``run`` = :func:`run_name` of the file, vehicle 1 = leader,
        vehicle 2 = follower. The pair's spacing ``d_n(t) = x_{n-1}(t) - x_n(t)``
        (section 3.1) is leader position - follower position.
    """
    p = Path(path)
    text = _read_text(p)
    first = _first_content_line(text)
    expected = (
        "6 whitespace-separated columns: "
        + ", ".join(_PAIRS_COLUMNS)
        + f" (or the {_N_NGSIM_PAIR}-column NGSIM pair layout)"
    )
    if first is None:
        raise input_error(p, "file", "an empty file", expected, reason=Reason.FILE)
    n_lead, line = first
    _check_delimiter(p, line, n_lead + 1, " ", expected)
    n_fields = len(line.split())
    if n_fields not in (len(_PAIRS_COLUMNS), _N_NGSIM_PAIR):
        raise input_error(
            p, f"line {n_lead + 1}", f"{n_fields} fields", expected, reason=Reason.LAYOUT
        )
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
    names = (
        dict(enumerate(_PAIRS_COLUMNS, start=1))
        if n_fields == len(_PAIRS_COLUMNS)
        else _NGSIM_PAIR_COLUMNS
    )
    col: dict[str, np.ndarray] = {}
    for j, name in names.items():
        label = f"column {j} ({name})"
        values = _numeric(p, df[j - 1], name, lines, label=label)
        _finite(p, values, label, lines, f"a finite number ({n_fields} fields on every line)")
        col[name] = values
    cuts = None
    if n_fields == len(_PAIRS_COLUMNS):
        time = _time_from_column1(p, col["frame"], lines, limits, time_column)
    else:
        foll = col["follower id"]
        other = np.flatnonzero(foll != foll[0])
        if other.size:
            i = int(other[0])
            raise input_error(
                p,
                f"line {int(lines[i])}, column 8 (follower id)",
                f"follower id {foll[i]:g} after {foll[0]:g}",
                "one follower per file",
                reason=Reason.LAYOUT,
            )
        time = np.arange(len(foll), dtype=np.float64) * NGSIM_FRAME_S
        lead_id = col["leader id"]
        cuts = np.concatenate([[False], lead_id[1:] != lead_id[:-1]])
    x_lead, x_foll = col["leader position"], col["follower position"]
    v_lead, v_foll = col["leader speed"], col["follower speed"]
    n = len(time)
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
    both = None if cuts is None else np.concatenate([cuts, cuts])
    return validate_canonical(
        out,
        p,
        limits,
        split_at_jumps=split_at_jumps,
        cuts=both,
        keep_pieces=keep_pieces,
        split_at_gaps=split_at_gaps,
    )
