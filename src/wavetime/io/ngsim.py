"""Reader of NGSIM vehicle-trajectory files (section 6.2, Fig. 11)."""

from __future__ import annotations

import io
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ..errors import Reason, WavetimeInputError, input_error
from ._shared import (
    _DEFAULT_LIMITS,
    FT_TO_M,
    LINE_COLUMN,
    NGSIM_COLUMNS,
    NGSIM_FRAME_S,
    ReaderLimits,
    _closest,
    _drop_blank_rows,
    _finite,
    _first_content_line,
    _numeric,
    _parser_error,
    _read_text,
    _where,
)

# normalised name (lower case, alphanumerics only) -> output role; both the classic
# (Space_Hdwy, v_Length) and the data.transportation.gov / Socrata spellings normalise alike
_NGSIM_REQUIRED = {
    "vehicleid": "Vehicle_ID",
    "frameid": "Frame_ID",
    "localy": "Local_Y",
    "vvel": "v_Vel",
    "laneid": "Lane_ID",
}
# positions in the headerless classic layout (18 columns; 24/25 in the arterial files)
_NGSIM_POSITIONS = {"vehicleid": 0, "frameid": 1, "localy": 5, "vvel": 11, "laneid": 13}


def _norm(name: str) -> str:
    return re.sub(r"[^a-z0-9]", "", str(name).lower())


def read_ngsim(
    path: str | Path, lanes: Sequence[int] | None = None, *, limits: ReaderLimits = _DEFAULT_LIMITS
) -> pd.DataFrame:
    """Read an NGSIM vehicle-trajectory file (section 6.2, Fig. 11: US-101 lanes 1 and 5).

    Accepted layouts: a CSV with a header in the classic spelling (``Vehicle_ID,
    Frame_ID, Total_Frames, Global_Time, Local_X, Local_Y, ..., v_Vel, v_Acc, Lane_ID,
    Preceding, Following, Space_Hdwy, Time_Hdwy``) or the data.transportation.gov one
    (``v_length``, ``Space_Headway``, ``Location`` ...; names are matched ignoring case and
    underscores), or the headerless whitespace-separated classic ``trajectories-*.txt``
    (columns by position). Only ``Vehicle_ID, Frame_ID, Local_Y, v_Vel, Lane_ID`` are used.

    Parameters
    ----------
    path
        The file (plain or gzip). One location per file: a ``Location`` column with
        several values is an error.
    lanes
        Keep only rows in these ``Lane_ID`` values (a lane-changing vehicle keeps only
        its rows in those lanes).
    limits
        ``max_speed_mps`` is checked.

    Returns
    -------
    pandas.DataFrame
        ``vehicle_id`` (int64), ``lane`` (int64), ``time_s = (Frame_ID - first
        Frame_ID) * 0.1`` (first frame of the file), ``position_m = Local_Y * 0.3048``,
        ``speed_mps = v_Vel * 0.3048``; sorted by ``vehicle_id, time_s``. Exact
        duplicate rows are dropped; a (vehicle, frame) given twice with different values
        is an error.
    """
    p = Path(path)
    expected = "an NGSIM trajectory table with Vehicle_ID, Frame_ID, Local_Y, v_Vel, Lane_ID"
    df, lines, headerless, n_lead = _read_ngsim_table(p, expected)
    src = _ngsim_columns(p, df, headerless, n_lead, expected)
    values = _ngsim_values(p, df, src, lines, limits)
    speed = values["vvel"] * FT_TO_M
    out = pd.DataFrame(
        {
            "vehicle_id": values["vehicleid"].astype(np.int64),
            "lane": values["laneid"].astype(np.int64),
            "frame": values["frameid"].astype(np.int64),
            "position_m": values["localy"] * FT_TO_M,
            "speed_mps": speed,
            LINE_COLUMN: lines,
        }
    )
    out = out.drop_duplicates(subset=["vehicle_id", "lane", "frame", "position_m", "speed_mps"])
    dup = out.duplicated(subset=["vehicle_id", "frame"], keep=False)
    if dup.any():
        rows_ = out.loc[dup].sort_values(["vehicle_id", "frame", LINE_COLUMN])
        a, b = rows_.iloc[0], rows_.iloc[1]
        raise _conflict_error(
            p, int(b[LINE_COLUMN]), int(a["vehicle_id"]), int(a["frame"]), int(a[LINE_COLUMN])
        )
    if lanes is not None:
        wanted = _wanted_lanes(p, lanes, pd.unique(out["lane"]), src["laneid"][1])
        out = out.loc[out["lane"].isin(wanted)]
    frame0 = int(values["frameid"].min())
    out["time_s"] = np.round((out["frame"].to_numpy() - frame0) * NGSIM_FRAME_S, 9)
    out = out.sort_values(["vehicle_id", "time_s"], kind="stable").reset_index(drop=True)
    return out.loc[:, list(NGSIM_COLUMNS)]


def _read_ngsim_table(p: Path, expected: str) -> tuple[pd.DataFrame, np.ndarray, bool, int]:
    """Parse the file (comma or whitespace, header or not); drop blank rows.

    Returns the table, each row's 1-based source line, whether the file is headerless,
    and the number of blank lines before the first content line.
    """
    text = _read_text(p)
    n_lead, _, _, headerless, sep = _first_line_layout(p, text, expected)
    try:
        df = pd.read_csv(
            io.StringIO(text),
            sep=sep,
            header=None if headerless else 0,
            skiprows=n_lead,
            skip_blank_lines=False,
            low_memory=False,
        )
    except pd.errors.ParserError as exc:
        raise _parser_error(p, exc, expected) from None
    lines_all = np.arange(len(df), dtype=np.int64) + n_lead + (1 if headerless else 2)
    keep = _drop_blank_rows(df).index
    return df.loc[keep].reset_index(drop=True), lines_all[keep], headerless, n_lead


def _ngsim_columns(
    p: Path, df: pd.DataFrame, headerless: bool, n_lead: int, expected: str
) -> dict[str, tuple[Any, str]]:
    """``{role: (column key in df, label for messages)}`` of the five columns used.

    Headerless files by position (classic layout); otherwise by normalised name, with
    the closest header column suggested for a missing one, and a ``Location`` column
    with several values rejected.
    """
    if headerless:
        if df.shape[1] < 14:
            raise _too_few_fields(p, n_lead, df.shape[1])
        return {
            key: (df.columns[pos], f"column {pos + 1} ({_NGSIM_REQUIRED[key]})")
            for key, pos in _NGSIM_POSITIONS.items()
        }
    if df.empty:
        raise _header_only(p, n_lead)
    by_norm, src = _columns_by_name(p, list(df.columns), _NGSIM_REQUIRED, expected)
    if "location" in by_norm:
        _one_location(
            p, by_norm["location"], pd.unique(df[by_norm["location"]].dropna().astype(str))
        )
    return src


def _first_line_layout(p: Path, text: str, expected: str) -> tuple[int, str, list[str], bool, str]:
    """The layout of ``text`` from its first content line (a ``;``-separated file is an error).

    Returns the number of blank lines before it, the line, its fields, whether the file is
    headerless (the first field is a number) and the separator (``,`` or whitespace).
    """
    first = _first_content_line(text)
    if first is None:
        raise input_error(p, "file", "an empty file", expected, reason=Reason.FILE)
    n_lead, line = first
    tokens = re.split(r"[,\s]+", line.strip())
    headerless = bool(re.fullmatch(r"[-+]?\d+(\.\d*)?", tokens[0]))
    if ";" in line and "," not in line:
        raise input_error(
            p,
            f"line {n_lead + 1}",
            f"{line[:60]!r}: the delimiter looks wrong (';')",
            "comma- or whitespace-separated columns",
            reason=Reason.LAYOUT,
        )
    sep = "," if "," in line else r"\s+"
    return n_lead, line, tokens, headerless, sep


def _columns_by_name(
    p: Path, columns: list[Any], required: dict[str, str], expected: str
) -> tuple[dict[str, Any], dict[str, tuple[Any, str]]]:
    """Header columns by normalised name, and ``{role: (column, label)}`` of the required ones.

    A missing required column is an error naming the closest header column.
    """
    names = [str(c) for c in columns]
    by_norm = {_norm(c): c for c in columns}
    src: dict[str, tuple[Any, str]] = {}
    for key, canonical in required.items():
        if key not in by_norm:
            near = _closest(canonical, names)
            hint = f"; closest header column '{near}' (misspelt?)" if near else ""
            raise input_error(
                p,
                f"column '{canonical}'",
                f"no such column{hint}; header has {names}",
                f"a column '{canonical}' ({expected})",
                reason=Reason.MISSING_COLUMN,
            )
        src[key] = (by_norm[key], str(by_norm[key]))
    return by_norm, src


def _one_location(p: Path, column: Any, locations: Any) -> None:
    """Several distinct values in the ``Location`` column are an error (one location a file)."""
    if len(locations) > 1:
        raise input_error(
            p,
            f"column '{column}'",
            f"several locations {sorted(locations)}",
            "one location per file (filter the export first)",
            reason=Reason.LAYOUT,
        )


def _wanted_lanes(p: Path, lanes: Sequence[int], present: Any, label: str) -> list[int]:
    """``lanes`` as ints; a lane without rows (``present``: the lanes in the file) is an error."""
    wanted = [int(x) for x in lanes]
    found = sorted(int(x) for x in present)
    absent = [x for x in wanted if x not in found]
    if absent:
        raise input_error(
            p,
            f"column '{label}'",
            f"no rows in lane(s) {absent} (lanes present: {found})",
            f"rows in lanes {wanted}",
            reason=Reason.BAD_OPTION,
        )
    return wanted


def _conflict_error(
    p: Path, line: int, vehicle: int, frame: int, first_line: int
) -> WavetimeInputError:
    """A (vehicle, frame) given again on ``line`` with other values than on ``first_line``."""
    return input_error(
        p,
        f"line {line}",
        f"vehicle {vehicle} at frame {frame} again, with other values (first on line {first_line})",
        "one row per vehicle and frame",
        reason=Reason.DUPLICATE_RECORD,
    )


def _too_few_fields(p: Path, n_lead: int, n_fields: int) -> WavetimeInputError:
    return input_error(
        p,
        f"line {n_lead + 1}",
        f"{n_fields} fields without a header",
        "the 18 classic NGSIM columns (or a header row)",
        reason=Reason.LAYOUT,
    )


def _header_only(p: Path, n_lead: int) -> WavetimeInputError:
    return input_error(
        p,
        f"line {n_lead + 1}",
        "a header row only, no data rows",
        "data rows below the header",
        reason=Reason.LAYOUT,
    )


def _ngsim_values(
    p: Path,
    df: pd.DataFrame,
    src: dict[str, tuple[Any, str]],
    lines: np.ndarray,
    limits: ReaderLimits,
) -> dict[str, np.ndarray]:
    """The five columns as finite floats; integer IDs; ``0 <= v_Vel <= max_speed_mps``."""
    values = {}
    for key, (col, label) in src.items():
        v = _numeric(p, df[col], label, lines, label=label)
        _finite(p, v, label, lines)
        values[key] = v
    for key in ("vehicleid", "frameid", "laneid"):
        v = values[key]
        bad = np.flatnonzero(v != np.round(v))
        if bad.size:
            i = int(bad[0])
            raise input_error(
                p,
                _where(lines, i, column=src[key][1]),
                f"{v[i]:g}",
                "an integer",
                reason=Reason.BAD_VALUE,
            )
    speed = values["vvel"] * FT_TO_M
    tol = limits.negative_speed_tol_mps
    neg = np.flatnonzero(speed < -tol)
    values["vvel"] = np.where(speed < 0, 0.0, values["vvel"])  # GNSS-like noise: set to 0
    if neg.size:
        i = int(neg[0])
        raise input_error(
            p,
            _where(lines, i, column=src["vvel"][1]),
            f"a negative speed {speed[i] / FT_TO_M:g} ft/s",
            f"v_Vel >= 0 (ft/s; down to -negative_speed_tol_mps = {-tol:g} m/s is set to 0)",
            reason=Reason.NEGATIVE_SPEED,
        )
    fast = np.flatnonzero(speed > limits.max_speed_mps)
    if fast.size:
        i = int(fast[0])
        raise input_error(
            p,
            _where(lines, i, column=src["vvel"][1]),
            f"{values['vvel'][i]:g} ft/s",
            f"v_Vel <= {limits.max_speed_mps / FT_TO_M:.4g} ft/s "
            f"(max_speed_mps = {limits.max_speed_mps:g} m/s)",
            reason=Reason.SPEED_TOO_HIGH,
        )
    return values


# ----------------------------------------------------------------------------- with leaders
#: columns of a *track table* (:func:`read_ngsim_tracks`, :func:`wavetime.io.read_highd`):
#: every vehicle's samples with its lane and its leader, on one grid of ``attrs["dt_s"]``
TRACK_COLUMNS = (
    "vehicle_id",
    "lane",
    "frame",
    "time_s",
    "position_m",
    "speed_mps",
    "leader_id",
)
