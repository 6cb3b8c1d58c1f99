"""Shared pieces of the readers: column names, :class:`ReaderLimits`, text reading and
cell checks, and the location text of error messages.
"""

from __future__ import annotations

import difflib
import gzip
import math
import re
import zlib
from collections.abc import Sequence
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ..errors import Reason, WavetimeInputError, input_error
from ..results import CANONICAL_TABLE, columns

# the run naming rule and the reader limits' defaults are the workflow's too (run discovery,
# the config's reader section): they live in the science-free wavetime.workflow
from ..workflow.discovery import COMPRESSION_SUFFIXES as COMPRESSION_SUFFIXES
from ..workflow.discovery import DATA_SUFFIXES as DATA_SUFFIXES
from ..workflow.discovery import run_name as run_name
from ..workflow.settings import READER_LIMIT_DEFAULTS as _DEFAULTS

CANONICAL_COLUMNS = tuple(columns(CANONICAL_TABLE))
NGSIM_COLUMNS = ("vehicle_id", "lane", "time_s", "position_m", "speed_mps")
#: reserved column a reader may pass to :func:`validate_canonical`: the 1-based line of
#: each row in the source file, used in error messages (dropped from the result).
LINE_COLUMN = "_source_line"

FT_TO_M = 0.3048  # international foot, exactly
NGSIM_FRAME_S = 0.1  # NGSIM frames are 1/10 s
_OTHER_DELIMITERS = {";": "';'", "\t": "a tab", "|": "'|'"}


# ----------------------------------------------------------------------------- limits
@dataclass(frozen=True)
class ReaderLimits:
    """Sampling and plausibility limits applied by :func:`validate_canonical`.

    Parameters
    ----------
    dt_s
        Sampling step, 0.1 s in the paper (section 3.1; ``t = m dt`` below eq. 6).
    dt_tol_s
        Tolerance on every time step and on the grid alignment.
    max_speed_mps
        Largest plausible speed.
    max_gap_s
        Steps of ``k*dt_s`` (whole missing samples) up to this are filled by linear
        interpolation onto the grid; longer gaps are an error.
    min_duration_s
        Shortest accepted run (``(n_samples - 1) * dt_s``).
    min_vehicles
        Fewest vehicles in a run (a leader and at least one follower).
    spacing_tol_m
        A follower is "ahead of its leader" where ``x(n-1) - x(n) <= -spacing_tol_m``.
    max_step_error_m
        Largest accepted disagreement, in one step of ``dt_s``, between the position change
        and the distance the recorded speeds give (trapezoid, ``(v_k + v_{k+1}) dt / 2``):
        a larger one is a *position jump* (a leader change in a pair file, a GPS jump).
    max_backward_m
        Largest accepted backward move in one step (``x_{k+1} < x_k - max_backward_m`` is
        an error). Keep it below ``w dt`` for the smallest wave speed ``w`` calibrated,
        so that the wave equation (eq. 4) has a unique root.
    negative_speed_tol_mps
        GNSS-like speeds: a speed in ``[-negative_speed_tol_mps, 0)`` (a receiver at
        standstill reports -0.02 m/s) is set to 0 and counted (``attrs["zeroed_speeds"]``);
        a speed below ``-negative_speed_tol_mps`` is an error. 0.5 m/s is well above the
        Doppler noise at standstill (a few cm/s) and well below any real reversing.
    stationary_speed_mps
        A leader-follower pair whose leader's mean speed over the run is below this is
        *stationary* (a queue at a signal), flagged at ingest and counted
        (:func:`wavetime.io._cuts.stationary_pairs`).
    """

    dt_s: float = float(_DEFAULTS["dt_s"])
    dt_tol_s: float = float(_DEFAULTS["dt_tol_s"])
    max_speed_mps: float = float(_DEFAULTS["max_speed_mps"])
    max_gap_s: float = float(_DEFAULTS["max_gap_s"])
    min_duration_s: float = float(_DEFAULTS["min_duration_s"])
    min_vehicles: int = int(_DEFAULTS["min_vehicles"])
    spacing_tol_m: float = float(_DEFAULTS["spacing_tol_m"])
    max_step_error_m: float = float(_DEFAULTS["max_step_error_m"])
    max_backward_m: float = float(_DEFAULTS["max_backward_m"])
    negative_speed_tol_mps: float = float(_DEFAULTS["negative_speed_tol_mps"])
    stationary_speed_mps: float = float(_DEFAULTS["stationary_speed_mps"])

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise input_error(
                    "ReaderLimits",
                    f"field '{f.name}'",
                    repr(value),
                    "a number",
                    reason=Reason.BAD_VALUE,
                )
            if not math.isfinite(value) or value < 0:
                raise input_error(
                    "ReaderLimits",
                    f"field '{f.name}'",
                    repr(value),
                    "a finite number >= 0",
                    reason=Reason.BAD_VALUE,
                )
        if self.dt_s <= 0:
            raise input_error(
                "ReaderLimits",
                "field 'dt_s'",
                repr(self.dt_s),
                "a step > 0",
                reason=Reason.BAD_VALUE,
            )
        if self.dt_tol_s >= self.dt_s / 2:
            raise input_error(
                "ReaderLimits",
                "field 'dt_tol_s'",
                repr(self.dt_tol_s),
                f"less than dt_s/2 = {self.dt_s / 2:g}",
                reason=Reason.BAD_VALUE,
            )
        if int(self.min_vehicles) != self.min_vehicles or self.min_vehicles < 1:
            raise input_error(
                "ReaderLimits",
                "field 'min_vehicles'",
                repr(self.min_vehicles),
                "an integer >= 1",
                reason=Reason.BAD_VALUE,
            )


_DEFAULT_LIMITS = ReaderLimits()


# ----------------------------------------------------------------------------- text helpers
def _without_bom(path: Path, raw: bytes) -> bytes:
    """``raw`` without a UTF-8 byte-order mark; a UTF-16 one is refused (every reader's rule)."""
    if raw[:2] in (b"\xff\xfe", b"\xfe\xff"):
        raise input_error(
            path,
            "line 1",
            "a UTF-16 byte-order mark",
            "UTF-8 text (a UTF-8 BOM is accepted)",
            reason=Reason.FILE,
        )
    return raw[3:] if raw.startswith(b"\xef\xbb\xbf") else raw


def _not_utf8_error(path: Path, exc: UnicodeDecodeError) -> WavetimeInputError:
    """The one-line refusal of a file pandas could not decode as UTF-8."""
    return input_error(
        path, "file", f"bytes that are not UTF-8 ({exc.reason})", "UTF-8 text", reason=Reason.FILE
    )


def _gzip_error(p: Path, exc: BaseException) -> WavetimeInputError:
    """The one-line refusal of a corrupt or truncated gzip file."""
    return input_error(
        p,
        "gzip stream",
        f"a corrupt or truncated gzip file ({exc})",
        "a valid gzip file",
        reason=Reason.FILE,
    )


def _read_bytes(p: Path, size: int = -1) -> tuple[bytes, bool]:
    """The first ``size`` bytes of ``p`` (``-1``: all), gunzipped when its magic bytes say
    gzip, and whether they did; a missing file, a directory or a broken gzip stream is a
    one-line refusal naming the file."""
    try:
        with open(p, "rb") as fh:
            raw = fh.read(size)
    except FileNotFoundError:
        raise input_error(
            p, "file", "no such file", "an existing trajectory file", reason=Reason.FILE
        ) from None
    except IsADirectoryError:
        raise input_error(
            p, "file", "a directory", "a trajectory file", reason=Reason.FILE
        ) from None
    gz = raw[:2] == b"\x1f\x8b"
    if gz:
        try:
            if size < 0:
                raw = gzip.decompress(raw)
            else:
                with gzip.open(p, "rb") as fh:
                    raw = fh.read(size)
        except (OSError, EOFError, zlib.error) as exc:
            raise _gzip_error(p, exc) from None
    return raw, gz


def _read_text(path: str | Path) -> str:
    """Return the decoded text of ``path`` (gzip detected by its magic bytes, BOM stripped)."""
    p = Path(path)
    raw, _ = _read_bytes(p)
    raw = _without_bom(p, raw)
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = raw[: exc.start].count(b"\n") + 1
        bad = raw[exc.start : exc.start + 4]
        raise input_error(
            p,
            f"line {line}",
            f"bytes that are not UTF-8 ({bad!r} at byte {exc.start})",
            "UTF-8 text (a UTF-8 BOM is accepted)",
            reason=Reason.FILE,
        ) from None


def _lines_head(text: str, n: int) -> list[str]:
    """First ``n`` physical lines of ``text`` (``\\r`` stripped), as pandas counts them."""
    return [ln.rstrip("\r") for ln in text.split("\n", n)[:n]]


def _first_content_line(text: str, max_lines: int = 1000) -> tuple[int, str] | None:
    """(0-based index, content) of the first non-blank line, or ``None`` for a blank text."""
    for i, line in enumerate(_lines_head(text, max_lines)):
        if line.strip():
            return i, line
    return None


def _parser_error(path: Path, exc: Exception, expected: str) -> WavetimeInputError:
    """Translate a pandas tokenizer error into the house format (its line numbers are 1-based)."""
    msg = str(exc)
    m = re.search(r"Expected (\d+) fields in line (\d+), saw (\d+)", msg)
    if m:
        return input_error(
            path,
            f"line {m.group(2)}",
            f"{m.group(3)} fields (the header/first row has {m.group(1)})",
            expected,
            reason=Reason.LAYOUT,
        )
    return input_error(
        path, "file", f"text that cannot be parsed ({msg.strip()})", expected, reason=Reason.LAYOUT
    )


def _drop_blank_rows(df: pd.DataFrame) -> pd.DataFrame:
    """Drop rows whose cells are all empty (blank lines; ``skip_blank_lines=False`` keeps them)."""
    if df.empty:
        return df
    blank = np.ones(len(df), dtype=bool)
    for col in df.columns:
        s = df[col]
        if pd.api.types.is_numeric_dtype(s):
            blank &= s.isna().to_numpy()
        else:
            blank &= (s.isna() | (s.astype(str).str.strip() == "")).to_numpy()
    return df.loc[~blank]


def _where(
    lines: np.ndarray | None,
    i: int,
    vehicle: Any = None,
    time_s: Any = None,
    column: str | None = None,
) -> str:
    """Location text: ``line 17 (vehicle 2, time_s 3.4), column 'speed_mps'``.

    A ``column`` given as ``"column 3 (follower position)"`` is used verbatim.
    """
    ctx = []
    if vehicle is not None:
        ctx.append(f"vehicle {vehicle}")
    if time_s is not None and np.isfinite(time_s):
        ctx.append(f"time_s {time_s:.6g}")
    if lines is not None and lines[i] > 0:
        out = f"line {int(lines[i])}" + (f" ({', '.join(ctx)})" if ctx else "")
    else:
        out = ", ".join(ctx) if ctx else f"row {i + 1}"
    if column is not None:
        out += f", {column}" if column.startswith("column ") else f", column '{column}'"
    return out


def _closest(name: str, candidates: Sequence[str]) -> str | None:
    """The candidate closest to ``name`` (case-insensitive first, then difflib)."""
    for c in candidates:
        if c.strip().lower() == name.lower():
            return c
    lowered = {c.lower(): c for c in candidates}
    hit = difflib.get_close_matches(name.lower(), list(lowered), n=1, cutoff=0.6)
    return lowered[hit[0]] if hit else None


def _require_columns(
    path: object, columns: Sequence[str], required: Sequence[str], what: str = ""
) -> None:
    """Raise naming the first missing required column and the closest header column."""
    present = [str(c) for c in columns]
    if len(set(present)) != len(present):
        dup = next(c for c in present if present.count(c) > 1)
        raise input_error(
            path,
            f"column '{dup}'",
            "the column name twice in the header",
            "each column name once",
            reason=Reason.LAYOUT,
        )
    extra = [c for c in present if c not in required]
    for name in required:
        if name in present:
            continue
        near = _closest(name, extra)
        hint = (
            f"no column '{name}'; closest header column '{near}' (misspelt?)"
            if near
            else f"no column '{name}'"
        )
        raise input_error(
            path,
            f"column '{name}'",
            f"{hint}; header has {present}",
            f"a column named '{name}'{what} (required: {', '.join(required)})",
            reason=Reason.MISSING_COLUMN,
        )


def _numeric(
    path: object, s: pd.Series, column: str, lines: np.ndarray | None, label: str | None = None
) -> np.ndarray:
    """Column as float64; a non-numeric cell is an error naming its line."""
    if pd.api.types.is_bool_dtype(s):
        name = label or column
        where = name if name.startswith("column ") else f"column '{name}'"
        raise input_error(path, where, "true/false values", "numbers", reason=Reason.NON_NUMERIC)
    if pd.api.types.is_numeric_dtype(s):
        return s.to_numpy(dtype=np.float64, na_value=np.nan)
    text = s.astype(str).str.strip()
    num = pd.to_numeric(text.where(s.notna() & (text != "")), errors="coerce")
    bad = np.flatnonzero((num.isna() & s.notna() & (text != "")).to_numpy())
    if bad.size:
        i = int(bad[0])
        value = s.iloc[i]
        hint = (
            " (decimal comma? use '.')" if re.fullmatch(r"[-+]?\d+,\d+", str(value).strip()) else ""
        )
        raise input_error(
            path,
            _where(lines, i, column=label or column),
            f"non-numeric value {value!r}{hint}",
            "a number",
            reason=Reason.NON_NUMERIC,
        )
    return num.to_numpy(dtype=np.float64, na_value=np.nan)


def _finite(
    path: object,
    values: np.ndarray,
    column: str,
    lines: np.ndarray | None,
    expected: str = "a finite number",
) -> None:
    """Error at the first NaN/empty or infinite cell."""
    bad = np.flatnonzero(~np.isfinite(values))
    if bad.size:
        i = int(bad[0])
        found = (
            "an empty cell or NaN" if np.isnan(values[i]) else f"an infinite value ({values[i]})"
        )
        raise input_error(
            path, _where(lines, i, column=column), found, expected, reason=Reason.EMPTY_CELL
        )


def _check_delimiter(path: Path, line: str, line_no: int, expected_sep: str, expected: str) -> None:
    """Raise if ``line`` does not split on ``expected_sep`` but does on another delimiter."""
    n_expected = len(line.split(",")) if expected_sep == "," else len(line.split())
    candidates = dict(_OTHER_DELIMITERS)
    if expected_sep == ",":
        candidates[" "] = "spaces"
    else:
        candidates[","] = "','"
    for sep, label in candidates.items():
        k = len(line.split()) if sep == " " else len(line.split(sep))
        if n_expected < 2 and k >= 2:
            raise input_error(
                path,
                f"line {line_no}",
                f"a single field {line[:80]!r}: the delimiter looks wrong (the line splits on "
                f"{label} into {k} fields)",
                expected,
                reason=Reason.LAYOUT,
            )
