"""Readers of raw car-following trajectories into the canonical tidy table.

Every reader ends with :func:`validate_canonical`, so every dataset reaches the science
modules in one shape (``docs/DESIGN.md``, "The canonical trajectory table"):

=============  ========  ==============================================================
column         dtype     meaning
=============  ========  ==============================================================
``run``        str       run identifier (file stem for the file-per-run formats)
``vehicle``    int64     platoon order, 1 = leader, 2 = its follower, ...
``time_s``     float64   time since the run's first sample, on a constant grid of ``dt_s``
``position_m`` float64   position along the road, one reference point for the whole run
``speed_mps``  float64   speed
=============  ========  ==============================================================

sorted by ``vehicle`` then ``time_s``; all vehicles share one time grid. The paper's data
are sampled every ``dt = 0.1 s`` (section 3.1; ``t = m dt`` below eq. 6; the finite
difference ``xi_n(t) = (tau_n(t) - tau_n(t - dt)) / dt`` of section 3.3), which is the
default :class:`ReaderLimits`; the spacing ``d_n(t) = x_{n-1}(t) - x_n(t)`` (below eq. 6)
is what the platoon order ``vehicle`` and ``position_m`` are defined for.

Formats
-------
``tidy`` (:func:`read_tidy`) — the user's own data. A comma-separated UTF-8 file (a BOM is
    accepted), one header row, one file per run::

        run,vehicle,time_s,position_m,speed_mps
        exp1,1,0.0,125.30,12.41
        exp1,1,0.1,126.54,12.43
        ...
        exp1,2,0.0,104.88,12.02

    * ``run`` — any text, the same on every row of the file;
    * ``vehicle`` — integer platoon position, ``1`` = leader, ``2`` = its follower, ... ,
      numbered ``1..N`` without holes (a follower's leader is ``vehicle - 1``);
    * ``time_s`` — seconds, any origin (it is rebased so that the run's first sample is 0),
      every vehicle sampled at ``dt_s`` on the same grid; whole missing samples are allowed
      up to ``max_gap_s`` and are filled by linear interpolation;
    * ``position_m`` — metres along the road, increasing in the direction of travel, the
      same reference point for all vehicles (so the leader has the largest position);
    * ``speed_mps`` — metres per second, ``0 <= v <= max_speed_mps``.

    Extra columns are accepted and dropped; rows may come in any vehicle order but, within
    a vehicle, in time order (time going backwards is an error, not silently sorted).
    Blank lines are ignored. The column name ``_source_line`` is reserved.
``pairs`` (:func:`read_pairs`) — the Punzo, Zheng & Montanino (2021) leader-follower
    files ``dataVehicle<ID>.txt`` (Hefei): 6 whitespace-separated columns, no header:
    frame index (units of ``dt_s``), leader position, follower position, leader speed,
    follower speed, leader length. Vehicle 1 = leader, 2 = follower;
    ``time_s = (frame - first frame) * dt_s``; ``run`` = file stem.
``openacc`` (:func:`read_openacc`) — JRC OpenACC platoon CSVs (plain or gzip): metadata
    rows, then a header starting with ``Time``; columns by name with the platoon position
    as suffix. See :func:`read_openacc` for the position construction.
NGSIM (:func:`read_ngsim`) — vehicle trajectories of a freeway section, not a platoon
    table: it returns ``vehicle_id, lane, time_s, position_m, speed_mps``.

Choices (documented here because the paper does not fix them)
--------------------------------------------------------------
* A *gap* is the step between two consecutive samples of a vehicle; a step of ``k*dt_s``
  (``k >= 2``, i.e. ``k - 1`` whole missing samples) is filled by linear interpolation of
  position and speed when ``k*dt_s <= max_gap_s``, otherwise it is an error. A *median*
  step other than ``dt_s`` (e.g. 0.2 s or 0.04 s sampling) is an error, never resampled.
* The follower-ahead check fails where ``position(n-1) - position(n) <= -spacing_tol_m``
  (with the default 0: a follower level with or ahead of its leader).
* OpenACC ``Lat/Lon`` are radians per the JRC notes; a file whose values exceed the
  radian range (``|lat| > pi/2`` or ``|lon| > pi``) is rejected as "degrees" unless the
  caller says ``latlon_unit="deg"``. The shipped ZalaZone files *do* store degrees (their
  E/N agree with Lat/Lon read as degrees to < 0.5 m), so they need ``latlon_unit="deg"``.
  Lat/Lon are checked, not used: positions come from the ENU columns.
* OpenACC ``IVS<i>`` equals the straight-line ENU distance between the antennas of i and
  i+1 minus a per-pair constant (bumper-to-bumper correction) to < 1 cm in every shipped
  file; :func:`openacc_ivs_check` therefore measures how well a position method
  reproduces the GNSS geometry. The default position method is ``"path"`` (GNSS fixes
  projected on the platoon's path, fused with the Doppler speed): its spacing tracks IVS
  to about 0.1 m (std) on the Vicolungo human runs, where integrating the speed alone
  (``"speed"``) drifts by 7-34 m (std) and even puts followers ahead of their leaders.
* The OpenACC vehicle-specification CSVs carry no vehicle lengths, so no length is read.

Every bad input raises :class:`wavetime.errors.WavetimeInputError` whose message names the
file, the line (1-based, as in a text editor) or column, what was found and what was
expected.
"""

from __future__ import annotations

import csv
import difflib
import gzip
import io
import math
import re
import zlib
from collections.abc import Sequence
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
from scipy.ndimage import median_filter
from scipy.optimize import isotonic_regression

from .errors import WavetimeInputError, input_error

__all__ = [
    "CANONICAL_COLUMNS",
    "NGSIM_COLUMNS",
    "ReaderLimits",
    "read_tidy",
    "read_pairs",
    "read_openacc",
    "openacc_metadata",
    "openacc_ivs_check",
    "read_ngsim",
    "read_trajectories",
    "validate_canonical",
]

CANONICAL_COLUMNS = ("run", "vehicle", "time_s", "position_m", "speed_mps")
NGSIM_COLUMNS = ("vehicle_id", "lane", "time_s", "position_m", "speed_mps")
#: reserved column a reader may pass to :func:`validate_canonical`: the 1-based line of
#: each row in the source file, used in error messages (dropped from the result).
LINE_COLUMN = "_source_line"

FT_TO_M = 0.3048  # international foot, exactly
NGSIM_FRAME_S = 0.1  # NGSIM frames are 1/10 s

_PAIRS_COLUMNS = (
    "frame",
    "leader position",
    "follower position",
    "leader speed",
    "follower speed",
    "leader length",
)
_OTHER_DELIMITERS = {";": "';'", "\t": "a tab", "|": "'|'"}

# OpenACC path construction (see read_openacc)
_PATH_MIN_STEP_M = 2.0  # a path vertex every this much travel (by the speed integral)
_PATH_MAX_SPACING_M = 250.0  # a follower is searched at most this far behind its leader
_PATH_AHEAD_MARGIN_M = 10.0  # ... and at most this far ahead of it
_PATH_COARSE_M = 5.0  # vertex spacing of the coarse search polyline (fine search +- this)
_PATH_MAX_LATERAL_M = 10.0  # a fix farther than this from the platoon path is an outlier
_PATH_OUTLIER_M = 3.0  # a fix farther than this from the running median of (s - I) is an outlier
_PATH_MEDIAN_S = 5.0  # running-median window for the outlier test
_PATH_MISMATCH_WINDOW_S = 1.0  # GNSS vs Doppler displacement compared over this window
_PATH_JOIN_RADIUS_M = 15.0  # the last vehicle joins the leader's track within this radius
_SPEED_OFFSET_WINDOW = 10  # samples (1 s at 10 Hz) for the speed-method initial offsets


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
    """

    dt_s: float = 0.1
    dt_tol_s: float = 1e-3
    max_speed_mps: float = 70.0
    max_gap_s: float = 1.0
    min_duration_s: float = 30.0
    min_vehicles: int = 2
    spacing_tol_m: float = 0.0

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise input_error("ReaderLimits", f"field '{f.name}'", repr(value), "a number")
            if not math.isfinite(value) or value < 0:
                raise input_error(
                    "ReaderLimits", f"field '{f.name}'", repr(value), "a finite number >= 0"
                )
        if self.dt_s <= 0:
            raise input_error("ReaderLimits", "field 'dt_s'", repr(self.dt_s), "a step > 0")
        if self.dt_tol_s >= self.dt_s / 2:
            raise input_error(
                "ReaderLimits",
                "field 'dt_tol_s'",
                repr(self.dt_tol_s),
                f"less than dt_s/2 = {self.dt_s / 2:g}",
            )
        if int(self.min_vehicles) != self.min_vehicles or self.min_vehicles < 1:
            raise input_error(
                "ReaderLimits", "field 'min_vehicles'", repr(self.min_vehicles), "an integer >= 1"
            )


_DEFAULT_LIMITS = ReaderLimits()


# ----------------------------------------------------------------------------- text helpers
def _read_text(path: str | Path) -> str:
    """Return the decoded text of ``path`` (gzip detected by its magic bytes, BOM stripped)."""
    p = Path(path)
    try:
        raw = p.read_bytes()
    except FileNotFoundError:
        raise input_error(p, "file", "no such file", "an existing trajectory file") from None
    except IsADirectoryError:
        raise input_error(p, "file", "a directory", "a trajectory file") from None
    if raw[:2] == b"\x1f\x8b":
        try:
            raw = gzip.decompress(raw)
        except (OSError, EOFError, zlib.error) as exc:
            raise input_error(
                p, "gzip stream", f"a corrupt or truncated gzip file ({exc})", "a valid gzip file"
            ) from None
    if raw[:2] in (b"\xff\xfe", b"\xfe\xff"):
        raise input_error(
            p, "line 1", "a UTF-16 byte-order mark", "UTF-8 text (a UTF-8 BOM is accepted)"
        )
    if raw.startswith(b"\xef\xbb\xbf"):
        raw = raw[3:]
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


def _run_name(path: str | Path) -> str:
    """File name without ``.gz`` and one data suffix (``.csv``, ``.txt``, ``.tsv``, ``.dat``)."""
    name = Path(path).name
    for suffix in (".gz", ".csv", ".txt", ".tsv", ".dat"):
        if name.lower().endswith(suffix):
            name = name[: -len(suffix)]
    return name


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
        )
    return input_error(path, "file", f"text that cannot be parsed ({msg.strip()})", expected)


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
            path, f"column '{dup}'", "the column name twice in the header", "each column name once"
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
        )


def _numeric(
    path: object, s: pd.Series, column: str, lines: np.ndarray | None, label: str | None = None
) -> np.ndarray:
    """Column as float64; a non-numeric cell is an error naming its line."""
    if pd.api.types.is_bool_dtype(s):
        name = label or column
        where = name if name.startswith("column ") else f"column '{name}'"
        raise input_error(path, where, "true/false values", "numbers")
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
        raise input_error(path, _where(lines, i, column=column), found, expected)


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
                f"a single field {line[:80]!r}: the delimiter looks wrong (the line splits on {label} into {k} fields)",
                expected,
            )


# ----------------------------------------------------------------------------- validator
def validate_canonical(
    df: pd.DataFrame, source: object, limits: ReaderLimits = _DEFAULT_LIMITS
) -> pd.DataFrame:
    """Check a candidate canonical table and return it sorted, gap-filled and typed.

    The single validator every reader ends with. The checks, in order: no rows; a
    required column missing or misspelt (closest name suggested); non-numeric cells;
    NaN/inf; more than one ``run`` value; vehicles not integers ``1..N`` without holes;
    fewer than ``min_vehicles`` vehicles; negative speed or speed above
    ``max_speed_mps``; per vehicle, in source order: time going backwards, duplicate
    timestamps, a median step other than ``dt_s`` (0.2 s or 0.04 s sampling), a step
    that is not a whole multiple of ``dt_s``, a time off the run's grid, a gap longer
    than ``max_gap_s``; vehicles not sharing one grid (different first/last sample); a
    run shorter than ``min_duration_s``; a follower level with or ahead of its leader.

    Parameters
    ----------
    df
        Columns :data:`CANONICAL_COLUMNS` (more are dropped). An optional integer column
        ``_source_line`` (:data:`LINE_COLUMN`) gives each row's 1-based line in the source
        file; messages then cite lines, else vehicle and ``time_s``.
    source
        The file the table came from, named in every message.
    limits
        Sampling and plausibility limits.

    Returns
    -------
    pandas.DataFrame
        Exactly :data:`CANONICAL_COLUMNS`, dtypes ``str, int64, float64, float64,
        float64``, sorted by ``vehicle`` then ``time_s``; ``time_s = k * dt_s`` from 0
        at the run's first sample (paper: ``t = m dt``, section 3.1); gaps up to
        ``max_gap_s`` linearly interpolated (their count in ``attrs["filled_samples"]``).

    Raises
    ------
    WavetimeInputError
        Naming ``source``, the line (or vehicle and time) or column, found and expected.
    """
    if not isinstance(df, pd.DataFrame):
        raise TypeError(f"validate_canonical expects a pandas DataFrame, got {type(df).__name__}")
    if len(df) == 0:
        raise input_error(source, "data", "no data rows", "one row per vehicle and time step")
    _require_columns(source, list(df.columns), CANONICAL_COLUMNS)
    work = df.reset_index(drop=True)
    lines = None
    if LINE_COLUMN in work.columns:
        lines = (
            pd.to_numeric(work[LINE_COLUMN], errors="coerce").fillna(-1).to_numpy(dtype=np.int64)
        )

    # run
    run_raw = work["run"]
    run_text = run_raw.astype(str).str.strip()
    missing_run = np.flatnonzero((run_raw.isna() | (run_text == "")).to_numpy())
    if missing_run.size:
        raise input_error(
            source,
            _where(lines, int(missing_run[0]), column="run"),
            "an empty run name",
            "a run identifier",
        )
    run_values = pd.unique(run_text)
    if len(run_values) > 1:
        i = int(np.flatnonzero((run_text != run_values[0]).to_numpy())[0])
        raise input_error(
            source,
            _where(lines, i, column="run"),
            f"a second run {run_values[1]!r} (the first rows are run {run_values[0]!r})",
            "one run per file (split the file by run)",
        )
    run = str(run_values[0])

    # numbers
    vehicle = _numeric(source, work["vehicle"], "vehicle", lines)
    _finite(source, vehicle, "vehicle", lines, "an integer platoon position (1 = leader)")
    not_int = np.flatnonzero((vehicle != np.round(vehicle)) | (vehicle < 1))
    if not_int.size:
        i = int(not_int[0])
        raise input_error(
            source,
            _where(lines, i, column="vehicle"),
            f"vehicle {vehicle[i]:g}",
            "an integer platoon position >= 1 (1 = leader)",
        )
    vehicle = vehicle.astype(np.int64)
    time = _numeric(source, work["time_s"], "time_s", lines)
    position = _numeric(source, work["position_m"], "position_m", lines)
    speed = _numeric(source, work["speed_mps"], "speed_mps", lines)
    for name, values in (("time_s", time), ("position_m", position), ("speed_mps", speed)):
        _finite(source, values, name, lines)

    # vehicles
    ids = np.unique(vehicle)
    if len(ids) < limits.min_vehicles:
        raise input_error(
            source,
            "column 'vehicle'",
            f"only {len(ids)} vehicle(s) ({', '.join(map(str, ids))})",
            f"at least min_vehicles = {limits.min_vehicles} (a leader, vehicle 1, and its follower(s))",
        )
    if not np.array_equal(ids, np.arange(1, len(ids) + 1)):
        raise input_error(
            source,
            "column 'vehicle'",
            f"vehicles {ids.tolist()}",
            f"platoon positions 1..{len(ids)} without holes (1 = leader; a follower's leader is vehicle - 1)",
        )

    # speed
    neg = np.flatnonzero(speed < 0)
    if neg.size:
        i = int(neg[0])
        raise input_error(
            source,
            _where(lines, i, vehicle[i], time[i], "speed_mps"),
            f"a negative speed {speed[i]:g} m/s",
            "speed >= 0 m/s",
        )
    fast = np.flatnonzero(speed > limits.max_speed_mps)
    if fast.size:
        i = int(fast[0])
        raise input_error(
            source,
            _where(lines, i, vehicle[i], time[i], "speed_mps"),
            f"speed {speed[i]:g} m/s",
            f"speed <= max_speed_mps = {limits.max_speed_mps:g} m/s (is it km/h or ft/s?)",
        )

    # time grid, per vehicle in source order
    dt, tol = limits.dt_s, limits.dt_tol_s
    t0 = float(time.min())
    per_vehicle: dict[int, tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]] = {}
    for v in ids:
        rows = np.flatnonzero(vehicle == v)
        t = time[rows]
        d = np.diff(t)

        def at(k: int, _rows: np.ndarray = rows, _v: int = int(v)) -> str:
            return _where(lines, int(_rows[k]), _v, time[_rows[k]], "time_s")

        def line_of(k: int, _rows: np.ndarray = rows) -> str:
            r = int(_rows[k])
            return (
                f"line {int(lines[r])}"
                if lines is not None and lines[r] > 0
                else f"time_s {time[r]:.6g}"
            )

        back = np.flatnonzero(d < -tol)
        if back.size:
            k = int(back[0])
            raise input_error(
                source,
                at(k + 1),
                f"time going backwards: {t[k + 1]:.6g} s after {t[k]:.6g} s ({line_of(k)})",
                "time_s increasing within each vehicle",
            )
        dup = np.flatnonzero(np.abs(d) <= tol)
        if dup.size:
            k = int(dup[0])
            raise input_error(
                source,
                at(k + 1),
                f"a duplicate timestamp {t[k + 1]:.6g} s (also on {line_of(k)})",
                "one sample per vehicle and time step",
            )
        if d.size:
            med = float(np.median(d))
            if abs(med - dt) > tol:
                raise input_error(
                    source,
                    f"column 'time_s', vehicle {v}",
                    f"a sampling step of {med:.6g} s (median of {d.size} steps)",
                    f"dt_s = {dt:g} s (resample the data first, or set dt_s)",
                )
            k_steps = np.rint(d / dt)
            off = np.flatnonzero(np.abs(d - k_steps * dt) > tol)
            if off.size:
                k = int(off[0])
                raise input_error(
                    source,
                    at(k + 1),
                    f"a step of {d[k]:.6g} s from time_s {t[k]:.6g} ({line_of(k)})",
                    f"a whole multiple of dt_s = {dt:g} s (tolerance dt_tol_s = {tol:g} s)",
                )
        m = np.rint((t - t0) / dt)
        off_grid = np.flatnonzero(np.abs(t - t0 - m * dt) > tol)
        if off_grid.size:
            k = int(off_grid[0])
            raise input_error(
                source,
                at(k),
                f"time_s {t[k]:.6g} off the run's grid {t0:.6g} + k * {dt:g} s by {t[k] - t0 - m[k] * dt:+.3g} s",
                f"all samples of all vehicles on one grid of step dt_s = {dt:g} s (tolerance {tol:g} s)",
            )
        dm = np.diff(m)
        big = np.flatnonzero(dm * dt > limits.max_gap_s + tol)
        if big.size:
            k = int(big[0])
            raise input_error(
                source,
                at(k + 1),
                f"a gap of {dm[k] * dt:.6g} s ({int(dm[k]) - 1} missing samples) after time_s {t[k]:.6g} ({line_of(k)})",
                f"gaps of at most max_gap_s = {limits.max_gap_s:g} s (shorter gaps are filled by linear interpolation)",
            )
        per_vehicle[int(v)] = (m.astype(np.int64), position[rows], speed[rows], rows)

    spans = {v: (int(m[0]), int(m[-1])) for v, (m, _, _, _) in per_vehicle.items()}
    ref = spans[1]
    for v, span in spans.items():
        if span != ref:
            raise input_error(
                source,
                "column 'time_s'",
                f"vehicle {v} spans time_s {span[0] * dt + t0:.6g} to {span[1] * dt + t0:.6g} s but vehicle 1 spans "
                f"{ref[0] * dt + t0:.6g} to {ref[1] * dt + t0:.6g} s",
                "all vehicles of a run on the same time grid (same first and last sample)",
            )
    n_steps = ref[1] - ref[0] + 1
    duration = (n_steps - 1) * dt
    if duration < limits.min_duration_s - tol:
        raise input_error(
            source,
            "column 'time_s'",
            f"a run of {duration:.6g} s ({n_steps} samples)",
            f"at least min_duration_s = {limits.min_duration_s:g} s",
        )

    grid = np.arange(ref[0], ref[1] + 1)
    n_veh = len(ids)
    pos_grid = np.empty((n_veh, n_steps))
    spd_grid = np.empty((n_veh, n_steps))
    line_grid = np.full((n_veh, n_steps), -1, dtype=np.int64)
    filled = 0
    for j, v in enumerate(ids):
        m, x, s, rows = per_vehicle[int(v)]
        filled += n_steps - m.size
        if m.size == n_steps:
            pos_grid[j], spd_grid[j] = x, s
        else:
            pos_grid[j] = np.interp(grid, m, x)
            spd_grid[j] = np.interp(grid, m, s)
        if lines is not None:
            line_grid[j, m - ref[0]] = lines[rows]
    times = np.round(np.arange(n_steps) * dt, 9)

    spacing = pos_grid[:-1] - pos_grid[1:]
    bad = spacing <= -limits.spacing_tol_m
    if bad.any():
        j, k = map(int, np.argwhere(bad)[0])
        follower = j + 2
        count, frac = int(bad[j].sum()), float(bad[j].mean())
        line_txt = f", line {line_grid[j + 1, k]}" if line_grid[j + 1, k] > 0 else ""
        hint = (
            " (is the platoon order reversed, or do positions decrease along the road?)"
            if frac > 0.5
            else ""
        )
        raise input_error(
            source,
            f"run '{run}', vehicles {follower - 1} -> {follower}, time_s {times[k]:.6g}{line_txt}",
            f"follower (vehicle {follower}) position_m {pos_grid[j + 1, k]:.6g} >= leader (vehicle {follower - 1}) "
            f"position_m {pos_grid[j, k]:.6g} (spacing {spacing[j, k]:.3g} m; at {count} of {n_steps} samples){hint}",
            "every follower behind its leader: position_m(n) < position_m(n-1)"
            + (f" + spacing_tol_m = {limits.spacing_tol_m:g} m" if limits.spacing_tol_m else "")
            + " (vehicle 1 = leader, positions increasing in the direction of travel)",
        )

    out = pd.DataFrame(
        {
            "run": pd.Series([run] * (n_veh * n_steps), dtype=str),
            "vehicle": np.repeat(ids, n_steps).astype(np.int64),
            "time_s": np.tile(times, n_veh),
            "position_m": pos_grid.ravel(),
            "speed_mps": spd_grid.ravel(),
        }
    )
    out.attrs["filled_samples"] = int(filled)
    return out


# ----------------------------------------------------------------------------- tidy
def read_tidy(path: str | Path, limits: ReaderLimits = _DEFAULT_LIMITS) -> pd.DataFrame:
    """Read the user's own tidy CSV (schema in the module docstring) into the canonical table.

    Parameters
    ----------
    path
        A comma-separated UTF-8 file (BOM accepted, gzip accepted) with the columns
        ``run, vehicle, time_s, position_m, speed_mps``; extra columns are dropped.
    limits
        Passed to :func:`validate_canonical`.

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
            p, f"line {n_lead + 1}", "a header row only, no data rows", "data rows below the header"
        )
    return validate_canonical(df, p, limits)


# ----------------------------------------------------------------------------- pairs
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
        The canonical table: ``run`` = file stem, vehicle 1 = leader (col 2, 4),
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
    run = _run_name(p)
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


# ----------------------------------------------------------------------------- OpenACC parsing
@dataclass
class _OpenACC:
    path: Path
    meta_rows: list[list[str]]
    data: pd.DataFrame
    lines: np.ndarray  # 1-based source line of each data row
    present: list[int]  # suffixes with a Speed<i> column, sorted


def _parse_openacc(path: str | Path) -> _OpenACC:
    """Split an OpenACC file into metadata rows and the data table (line numbers kept)."""
    p = Path(path)
    text = _read_text(p)
    if not text.strip():
        raise input_error(
            p,
            "file",
            "an empty file",
            "OpenACC metadata rows, a header starting with 'Time', data rows",
        )
    head = _lines_head(text, 12)
    header_idx = None
    for i, line in enumerate(head[:11]):
        first_field = line.split(",", 1)[0].strip().strip('"')
        if first_field == "Time":
            header_idx = i
            break
    if header_idx is None:
        for i, line in enumerate(head[:11]):
            if ";" in line and line.split(";", 1)[0].strip() == "Time":
                raise input_error(
                    p,
                    f"line {i + 1}",
                    f"a header separated by ';' ({line[:60]!r}...): the delimiter looks wrong",
                    "comma-separated columns",
                )
        raise input_error(
            p,
            "lines 1-11",
            "no header row starting with 'Time'",
            "OpenACC layout: metadata rows (Date, Vehicle_order, ...), then 'Time,Speed1,...'",
        )
    meta_rows = []
    for line in head[:header_idx]:
        fields_ = [f.strip() for f in line.split(",")]
        while fields_ and fields_[-1] == "":
            fields_.pop()
        if fields_:
            meta_rows.append(fields_)
    try:
        data = pd.read_csv(
            io.StringIO(text), skiprows=header_idx, skip_blank_lines=False, low_memory=False
        )
    except pd.errors.ParserError as exc:
        raise _parser_error(p, exc, "as many fields as the header on every data row") from None
    data.columns = [str(c).strip() for c in data.columns]
    cols = list(data.columns)
    if len(set(cols)) != len(cols):
        dup = next(c for c in cols if cols.count(c) > 1)
        raise input_error(
            p, f"line {header_idx + 1}, column '{dup}'", "the column name twice", "each column once"
        )
    lines_all = np.arange(len(data), dtype=np.int64) + header_idx + 2
    keep = _drop_blank_rows(data).index
    data = data.loc[keep].reset_index(drop=True)
    lines = lines_all[keep]
    if data.empty:
        raise input_error(
            p,
            f"line {header_idx + 1}",
            "a header row only, no data rows",
            "10 Hz data rows below the header",
        )
    present = sorted(int(m.group(1)) for c in cols if (m := re.fullmatch(r"Speed(\d+)", c)))
    if not present:
        near = _closest("Speed1", cols)
        raise input_error(
            p,
            f"line {header_idx + 1} (header)",
            "no Speed<i> column" + (f" (closest: '{near}')" if near else ""),
            "columns Speed1, Speed2, ... (one per vehicle)",
        )
    return _OpenACC(p, meta_rows, data, lines, present)


def _meta_dict(acc: _OpenACC) -> dict[str, Any]:
    """Decode the OpenACC metadata rows (keys case-insensitive)."""
    rows = {r[0].strip().lower(): r[1:] for r in acc.meta_rows}
    p = acc.path
    out: dict[str, Any] = {
        "date": None,
        "vehicle_order": [],
        "number_of_vehicles": None,
        "acc": None,
        "distance_setting": None,
    }
    date = rows.get("date")
    if date:
        try:
            d, mth, y = (int(float(x)) for x in date[:3])
            out["date"] = f"{y:04d}-{mth:02d}-{d:02d}"
        except (ValueError, TypeError):
            raise input_error(
                p, "metadata row 'Date'", repr(",".join(date)), "Date,DD,MM,YYYY"
            ) from None
    out["vehicle_order"] = [v for v in rows.get("vehicle_order", []) if v]
    nv = rows.get("number_of_vehicles")
    if nv:
        try:
            out["number_of_vehicles"] = int(float(nv[0]))
        except ValueError:
            raise input_error(
                p, "metadata row 'Number_of_vehicles'", repr(nv[0]), "an integer"
            ) from None
    acc_flag = rows.get("acc")
    if acc_flag and acc_flag[0] != "":
        try:
            out["acc"] = int(float(acc_flag[0]))
        except ValueError:
            raise input_error(
                p, "metadata row 'ACC'", repr(acc_flag[0]), "0 (human), 1 (ACC), 2 (mixed) or blank"
            ) from None
    ds = rows.get("distance_setting")
    if ds:
        out["distance_setting"] = ds[0]
    return out


def openacc_metadata(path: str | Path) -> dict[str, Any]:
    """Metadata of an OpenACC file.

    Parameters
    ----------
    path
        An OpenACC CSV (plain or gzip).

    Returns
    -------
    dict
        ``date`` (ISO ``YYYY-MM-DD`` or None), ``vehicle_order`` (list of names, leader
        first), ``number_of_vehicles`` (nominal, from the metadata), ``acc`` (0 human,
        1 ACC, 2 mixed, None blank), ``distance_setting`` (str or None), ``drivers``
        (``{suffix: "Human" | "ACC" | "mixed" | None}``, from the ``Driver<i>`` columns),
        ``vehicles_present`` (suffixes with a ``Speed<i>`` column), ``n_rows`` and
        ``duration_s`` (last minus first ``Time``).
    """
    acc = _parse_openacc(path)
    out = _meta_dict(acc)
    drivers: dict[int, str | None] = {}
    for i in acc.present:
        col = f"Driver{i}"
        if col not in acc.data.columns:
            drivers[i] = None
            continue
        values = {str(v).strip() for v in acc.data[col].dropna()} - {""}
        drivers[i] = None if not values else (values.pop() if len(values) == 1 else "mixed")
    out["drivers"] = drivers
    out["vehicles_present"] = list(acc.present)
    out["n_rows"] = int(len(acc.data))
    time = (
        pd.to_numeric(acc.data["Time"], errors="coerce")
        if "Time" in acc.data.columns
        else pd.Series(dtype=float)
    )
    out["duration_s"] = float(time.max() - time.min()) if time.notna().any() else None
    return out


def _select_vehicles(acc: _OpenACC, vehicles: Sequence[int] | None) -> list[int]:
    """The contiguous block of platoon positions to read (see :func:`read_openacc`)."""
    p, present = acc.path, acc.present
    blocks: list[list[int]] = []
    for i in present:
        if blocks and i == blocks[-1][-1] + 1:
            blocks[-1].append(i)
        else:
            blocks.append([i])
    if vehicles is None:
        if present == list(range(1, len(present) + 1)):
            return present
        missing = sorted(set(range(1, present[-1] + 1)) - set(present))
        raise input_error(
            p,
            "columns Speed<i>",
            f"vehicles {present} (no columns for vehicle(s) {missing}: a pair across the hole is not a real leader-follower pair)",
            "vehicles 1..N without holes; select a contiguous block with vehicles=, e.g. "
            + " or ".join(f"vehicles={b}" for b in blocks),
        )
    sel = [int(v) for v in vehicles]
    if not sel:
        raise input_error(
            p, "argument 'vehicles'", "an empty selection", f"a contiguous block of {present}"
        )
    unknown = [v for v in sel if v not in present]
    if unknown:
        raise input_error(
            p,
            "argument 'vehicles'",
            f"vehicle(s) {unknown} with no Speed<i> column",
            f"platoon positions among {present}",
        )
    if sel != list(range(sel[0], sel[0] + len(sel))):
        raise input_error(
            p,
            "argument 'vehicles'",
            f"{sel}",
            "consecutive platoon positions in increasing order (contiguous blocks: "
            + ", ".join(map(str, blocks))
            + ")",
        )
    return sel


def _numeric_block(acc: _OpenACC, columns: Sequence[str]) -> dict[str, np.ndarray]:
    """Numeric arrays for ``columns``; non-numeric cells and infinities are errors (NaN kept)."""
    out = {}
    for c in columns:
        values = _numeric(acc.path, acc.data[c], c, acc.lines)
        inf = np.flatnonzero(np.isinf(values))
        if inf.size:
            i = int(inf[0])
            raise input_error(
                acc.path,
                _where(acc.lines, i, column=c),
                f"an infinite value ({values[i]})",
                "a finite number or an empty cell",
            )
        out[c] = values
    return out


def _check_latlon(acc: _OpenACC, unit: str) -> None:
    """Reject Lat/Lon outside the range of ``unit`` (radians per the OpenACC notes)."""
    if unit not in ("rad", "deg"):
        raise input_error(
            acc.path, "argument 'latlon_unit'", repr(unit), "'rad' (OpenACC documentation) or 'deg'"
        )
    lat_max, lon_max = (math.pi / 2, math.pi) if unit == "rad" else (90.0, 180.0)
    for c in acc.data.columns:
        m = re.fullmatch(r"(Lat|Lon)(\d+)", c)
        if not m:
            continue
        values = _numeric(acc.path, acc.data[c], c, acc.lines)
        limit = lat_max if m.group(1) == "Lat" else lon_max
        with np.errstate(invalid="ignore"):
            over = np.flatnonzero(np.abs(values) > limit)
        if over.size:
            i = int(over[0])
            if unit == "rad":
                raise input_error(
                    acc.path,
                    _where(acc.lines, i, column=c),
                    f"{values[i]:.8g} (|{m.group(1)}| > {'pi/2' if m.group(1) == 'Lat' else 'pi'}): the latitude/longitude look like degrees",
                    "radians, as the OpenACC documentation specifies (a file known to store degrees, "
                    "like the ZalaZone campaign, is read with latlon_unit='deg')",
                )
            raise input_error(
                acc.path,
                _where(acc.lines, i, column=c),
                f"{values[i]:.8g}",
                f"degrees within +-{limit:g} (latlon_unit='deg')",
            )


def _cumtrapz(t: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Cumulative trapezoidal integral of ``v`` over ``t`` starting at 0."""
    out = np.zeros_like(v, dtype=np.float64)
    if v.size > 1:
        out[1:] = np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))
    return out


def _thin(points: np.ndarray, min_step: float) -> np.ndarray:
    """Indices of the points kept when consecutive kept points must be ``min_step`` apart."""
    keep = [0]
    last = points[0]
    for k in range(1, len(points)):
        q = points[k]
        if math.hypot(q[0] - last[0], q[1] - last[1]) >= min_step:
            keep.append(k)
            last = q
    return np.asarray(keep, dtype=np.int64)


def _travel_thin(t: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Indices of the samples where the vehicle has travelled another ``_PATH_MIN_STEP_M``.

    Distance is the speed integral, so a vehicle at standstill adds no vertex however
    much its GNSS fix jitters; the last sample is always kept. 2 m vertices keep the
    zig-zag inflation of the arc length by fix noise small (about sigma^2/step: 0.5 %
    for sigma = 0.1 m) while a chord on a 20 m hairpin radius is only 0.04 % short.
    """
    steps = np.floor(_cumtrapz(t, v) / _PATH_MIN_STEP_M)
    keep = np.r_[0, np.flatnonzero(np.diff(steps) > 0) + 1]
    if keep[-1] != len(t) - 1:
        keep = np.r_[keep, len(t) - 1]  # the path ends where the vehicle's track ends
    return keep.astype(np.int64)


def _project(
    V: np.ndarray, S: np.ndarray, P: np.ndarray, lo: np.ndarray, hi: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Project points ``P`` onto the polyline ``V`` (arc length ``S``), each within [lo, hi].

    Returns the arc length of the nearest point on the segments whose arc-length range
    meets ``[lo, hi]``, the distance to it (lateral offset) and a flag for hits on the
    lower end of the window (the true nearest point may lie farther back).
    """
    nseg = len(V) - 1
    a = np.clip(np.searchsorted(S, lo, side="right") - 1, 0, nseg - 1)
    b = np.clip(np.searchsorted(S, hi, side="left"), 0, nseg - 1)
    b = np.maximum(a, b)
    width = int((b - a).max()) + 1
    s_out = np.empty(len(P))
    lat_out = np.empty(len(P))
    edge_out = np.zeros(len(P), dtype=bool)
    chunk = max(1, 200_000 // width)
    seg = np.diff(V, axis=0)
    seg_len2 = (seg**2).sum(axis=1)
    seg_len = np.sqrt(seg_len2)
    offs = np.arange(width)
    for c0 in range(0, len(P), chunk):
        c1 = min(len(P), c0 + chunk)
        idx = a[c0:c1, None] + offs[None, :]
        valid = idx <= b[c0:c1, None]
        idx = np.minimum(idx, nseg - 1)
        A = V[idx]
        D = seg[idx]
        L2 = seg_len2[idx]
        w = P[c0:c1, None, :] - A
        t = np.clip((w * D).sum(axis=2) / np.where(L2 > 0, L2, 1.0), 0.0, 1.0)
        Q = A + t[..., None] * D
        d2 = ((P[c0:c1, None, :] - Q) ** 2).sum(axis=2)
        d2[~valid] = np.inf
        k = np.argmin(d2, axis=1)
        r = np.arange(c1 - c0)
        best = idx[r, k]
        s_out[c0:c1] = S[best] + t[r, k] * seg_len[best]
        lat_out[c0:c1] = np.sqrt(d2[r, k])
        edge_out[c0:c1] = (k == 0) & (t[r, k] == 0.0) & (a[c0:c1] > 0)
    return s_out, lat_out, edge_out


def _fuse(
    acc: _OpenACC,
    i: int,
    t: np.ndarray,
    v: np.ndarray,
    s_proj: np.ndarray,
    lateral: np.ndarray,
    lines: np.ndarray,
    max_position_gap_s: float,
    max_jump_m: float,
    dt: float,
    tol: float,
) -> np.ndarray:
    """Robust arc length of vehicle ``i`` from its projected fixes and its Doppler speed.

    ``r = s_proj - I`` (projected arc length minus the trapezoidal speed integral ``I``)
    varies slowly for good GNSS fixes (Doppler bias). Fixes with no E/N, farther than
    ``_PATH_MAX_LATERAL_M`` from the path, or more than ``_PATH_OUTLIER_M`` from the
    running median of ``r`` (``_PATH_MEDIAN_S`` window) are outliers; ``r`` is linearly
    interpolated across them (so the gap is bridged by the speed integral), and the result
    ``I + r`` is made non-decreasing by isotonic regression.
    """
    p = acc.path
    n = len(t)
    integral = _cumtrapz(t, v)
    r = s_proj - integral
    fix = np.isfinite(r) & (lateral <= _PATH_MAX_LATERAL_M)
    inlier = np.zeros(n, dtype=bool)
    window = max(3, int(round(_PATH_MEDIAN_S / dt)) | 1)
    if fix.any():
        med = median_filter(r[fix], size=window, mode="nearest")
        inlier[fix] = np.abs(r[fix] - med) <= _PATH_OUTLIER_M
    if not inlier.any():
        raise input_error(
            p,
            f"columns E{i}, N{i}",
            f"no usable position for vehicle {i}",
            "E/N fixes on the platoon path",
        )
    bounded = np.r_[-1, np.flatnonzero(inlier), n]
    for a, b in zip(bounded[:-1], bounded[1:]):
        if b - a <= 1:
            continue
        t_a = t[a] if a >= 0 else t[0]
        t_b = t[b] if b < n else t[-1]
        if t_b - t_a > max_position_gap_s + tol:
            lo, hi = a + 1, b - 1
            kinds = []
            seg = slice(lo, hi + 1)
            if (~np.isfinite(s_proj[seg])).any():
                kinds.append("no E/N")
            if (np.isfinite(s_proj[seg]) & (lateral[seg] > _PATH_MAX_LATERAL_M)).any():
                kinds.append(f"fixes more than {_PATH_MAX_LATERAL_M:g} m from the path")
            if (fix[seg]).any():
                kinds.append(
                    f"fixes off the Doppler-speed track by more than {_PATH_OUTLIER_M:g} m"
                )
            raise input_error(
                p,
                f"lines {lines[lo]}-{lines[hi]}, columns E{i}, N{i}",
                f"{t_b - t_a:.6g} s without a usable position for vehicle {i} ({'; '.join(kinds)})",
                f"position gaps of at most max_position_gap_s = {max_position_gap_s:g} s (bridged by the speed integral); "
                "select other vehicles with vehicles=, or use position_method='speed'",
            )
    # the low-frequency part from GNSS (running median of r over the inliers), the rest
    # from the speed integral
    r_in = r[inlier]
    r_smooth = (
        median_filter(r_in, size=min(window, r_in.size | 1), mode="nearest")
        if r_in.size > 2
        else r_in
    )
    r_full = np.interp(t, t[inlier], r_smooth)
    ahead = np.interp(t + _PATH_MISMATCH_WINDOW_S, t, r_full)
    mismatch = np.abs(ahead - r_full)
    mismatch[t + _PATH_MISMATCH_WINDOW_S > t[-1] + tol] = 0.0
    bad = np.flatnonzero(mismatch > max_jump_m)
    if bad.size:
        k = int(bad[0])
        k_end = min(n - 1, int(np.searchsorted(t, t[k] + _PATH_MISMATCH_WINDOW_S)))
        raise input_error(
            p,
            f"lines {lines[k]}-{lines[k_end]}, columns E{i}, N{i}, Speed{i}",
            f"a position jump: along the path vehicle {i} moves {mismatch[k]:.3g} m more or less than its speed "
            f"integral within {_PATH_MISMATCH_WINDOW_S:g} s (from time_s {t[k]:.6g})",
            f"GNSS positions and Doppler speed agreeing to max_jump_m = {max_jump_m:g} m per {_PATH_MISMATCH_WINDOW_S:g} s; "
            "leave the vehicle out with vehicles=, or raise max_jump_m to keep the GNSS positions as recorded",
        )
    return isotonic_regression(integral + r_full, increasing=True).x


def _path_positions(
    acc: _OpenACC,
    sel: list[int],
    num: dict[str, np.ndarray],
    t: np.ndarray,
    rows: dict[int, np.ndarray],
    have_xy: dict[int, np.ndarray],
    max_position_gap_s: float,
    max_jump_m: float,
    dt: float,
    tol: float,
) -> dict[int, np.ndarray]:
    """Arc length along the platoon path for each selected vehicle (see read_openacc)."""
    p = acc.path
    lead = sel[0]
    last = sel[-1]
    xy = {i: np.column_stack([num[f"E{i}"], num[f"N{i}"]]) for i in sel}

    lead_rows = rows[lead][have_xy[lead]]
    lead_pts = xy[lead][lead_rows]
    moved = np.flatnonzero(np.hypot(*(lead_pts - lead_pts[0]).T) >= 5.0)
    if moved.size == 0:
        raise input_error(
            p,
            f"columns E{lead}, N{lead}",
            "a leader that never moves 5 m from its first position",
            "a moving platoon (or use position_method='speed')",
        )
    u0 = lead_pts[moved[0]] - lead_pts[0]
    u0 /= np.hypot(*u0)
    last_rows = rows[last][have_xy[last]]
    last_pts = xy[last][last_rows]
    rel = last_pts - lead_pts[0]
    along = rel @ u0
    dist = np.hypot(rel[:, 0], rel[:, 1])
    reach = np.flatnonzero((along >= 0) & (dist <= _PATH_JOIN_RADIUS_M))
    if reach.size == 0 or reach[0] == 0:
        found = (
            f"vehicle {last} never passes within {_PATH_JOIN_RADIUS_M:g} m of the leader's first position"
            if reach.size == 0
            else f"vehicle {last} starting at or ahead of the leader's first position"
        )
        raise input_error(
            p,
            f"columns E{last}, N{last}",
            found,
            "the last vehicle to drive through the leader's starting point, so the path behind the leader is known "
            "(or use position_method='speed')",
        )
    ext = last_pts[: reach[0]]
    ext = ext[_travel_thin(t[last_rows][: reach[0]], num[f"Speed{last}"][last_rows][: reach[0]])]
    lead_keep = _travel_thin(t[lead_rows], num[f"Speed{lead}"][lead_rows])
    V = np.vstack([ext, lead_pts[lead_keep]])
    S = np.r_[0.0, np.cumsum(np.hypot(*np.diff(V, axis=0).T))]
    S -= S[len(ext)]
    if len(V) < 2:
        raise input_error(
            p, f"columns E{lead}, N{lead}", "a path of fewer than 2 points", "a moving platoon"
        )

    coarse = _thin(V, _PATH_COARSE_M)
    if coarse[-1] != len(V) - 1:
        coarse = np.r_[coarse, len(V) - 1]
    Vc, Sc = V[coarse], S[coarse]
    positions: dict[int, np.ndarray] = {}
    prev_t = prev_s = None
    for i in sel:
        r_all = rows[i]
        hx = have_xy[i]
        r_xy = r_all[hx]
        P = xy[i][r_xy]
        if i == lead:
            pos_in_keep = np.searchsorted(lead_keep, np.arange(len(lead_rows)), side="right") - 1
            centre = S[len(ext) + pos_in_keep]
            s_xy, lateral, _ = _project(V, S, P, centre - 5.0, centre + 5.0)
            edge = np.zeros(len(P), dtype=bool)
        else:
            # coarse pass on a 5 m polyline over the whole window, then a fine pass nearby
            centre = np.interp(t[r_xy], prev_t, prev_s)
            s_coarse, _, edge = _project(
                Vc, Sc, P, centre - _PATH_MAX_SPACING_M, centre + _PATH_AHEAD_MARGIN_M
            )
            s_xy, lateral, _ = _project(
                V, S, P, s_coarse - _PATH_COARSE_M, s_coarse + _PATH_COARSE_M
            )
        if edge.any():
            k = int(np.flatnonzero(edge)[0])
            raise input_error(
                p,
                _where(acc.lines, int(r_xy[k]), column=f"E{i}"),
                f"vehicle {i} more than {_PATH_MAX_SPACING_M:g} m behind vehicle {i - 1} along the path",
                "car-following spacings (or use position_method='speed')",
            )
        s_proj = np.full(len(r_all), np.nan)
        s_proj[hx] = s_xy
        lat_full = np.full(len(r_all), np.inf)
        lat_full[hx] = lateral
        s = _fuse(
            acc,
            i,
            t[r_all],
            num[f"Speed{i}"][r_all],
            s_proj,
            lat_full,
            acc.lines[r_all],
            max_position_gap_s,
            max_jump_m,
            dt,
            tol,
        )
        positions[i] = s
        prev_t, prev_s = t[r_all], s
    return positions


def _speed_positions(
    acc: _OpenACC,
    sel: list[int],
    num: dict[str, np.ndarray],
    t: np.ndarray,
    rows: dict[int, np.ndarray],
    xy_ok: dict[int, np.ndarray],
) -> dict[int, np.ndarray]:
    """Trapezoidal integral of Speed, offsets from the ENU distance to the leader ahead."""
    positions: dict[int, np.ndarray] = {}
    offset = 0.0
    prev = None
    for i in sel:
        r = rows[i]
        integral = _cumtrapz(t[r], num[f"Speed{i}"][r])
        if prev is not None:
            j = prev
            common = np.intersect1d(r[xy_ok[i][r]], rows[j][xy_ok[j][rows[j]]])[
                :_SPEED_OFFSET_WINDOW
            ]
            if common.size == 0:
                raise input_error(
                    acc.path,
                    f"columns E{i}, N{i}, E{j}, N{j}",
                    f"no row where vehicles {j} and {i} both have a position",
                    "E/N for the initial offset",
                )
            chord = np.hypot(
                num[f"E{j}"][common] - num[f"E{i}"][common],
                num[f"N{j}"][common] - num[f"N{i}"][common],
            )
            lead_pos = np.interp(t[common], t[rows[j]], positions[j])
            foll_int = np.interp(t[common], t[r], integral)
            offset = float(np.median(lead_pos - chord - foll_int))
        positions[i] = integral + offset
        prev = i
    return positions


def read_openacc(
    path: str | Path,
    limits: ReaderLimits = _DEFAULT_LIMITS,
    position_method: str = "path",
    vehicles: Sequence[int] | None = None,
    *,
    latlon_unit: str = "rad",
    max_position_gap_s: float = 5.0,
    max_jump_m: float = 10.0,
    time_window_s: Sequence[float] | None = None,
) -> pd.DataFrame:
    """Read a JRC OpenACC platoon file into the canonical table.

    Columns are found by name (their order differs between campaigns): ``Time``,
    ``Speed<i>``, ``E<i>``, ``N<i>`` are required for every selected vehicle ``i``;
    ``Lat<i>/Lon<i>``, when present, are range-checked (``latlon_unit``).
    ``time_s = Time - Time`` of the first kept row; ``run`` = file name without
    ``.csv.gz``/``.csv``; ``speed_mps`` = the recorded (Doppler) ``Speed<i>``.

    Positions (``position_method``):

    ``"path"`` (default) — arc length along the platoon's path, from the GNSS fixes:

    1. The path is the leader's own ENU track, extended backwards by the last selected
       vehicle's track up to where that vehicle passes the leader's first position (so
       the followers' early positions, behind the leader's start, lie on the path too),
       with a vertex every 2 m of travel by the speed integral (a vehicle at standstill
       adds none, however much its fix jitters); arc length 0 is the leader's first
       position.
    2. Each vehicle's (E, N) is projected onto the nearest path segment within
       ``[x_{i-1}(t) - 250 m, x_{i-1}(t) + 10 m]`` of its leader's arc length (this window
       keeps the projection on the right lap of a closed track such as the ZalaZone
       dynamic platform, and on the right leg of a hairpin).
    3. Robust fusion with the Doppler speed: ``r = s_proj - I`` (``I`` the trapezoidal
       integral of ``Speed<i>``) varies slowly for good fixes. Fixes without E/N, more
       than 10 m from the path, or more than 3 m from the 5 s running median of ``r``
       are outliers; the position is ``x = I + R`` with ``R`` the 5 s running median of
       ``r`` over the good fixes, interpolated linearly across outliers, so that short
       time scales come from the speed and long ones from GNSS, and gaps without a good
       fix are bridged by the speed integral (up to ``max_position_gap_s``). Where GNSS
       and the speed integral disagree by more than ``max_jump_m`` within 1 s (a
       position jump) it is an error.
    4. ``x`` is made non-decreasing by isotonic (least-squares monotone) regression on
       time, so GPS jitter never moves a vehicle backwards (unlike a running maximum,
       it does not ratchet up on jitter).

    The path spacing reproduces the recorded ``IVS`` (the straight-line antenna distance
    minus a constant) with a std of 0.08-0.12 m on ``JRC-VC_280219_part2``; in the
    ZalaZone hairpin the arc length exceeds the chord by up to 3 m, as it should (see
    :func:`openacc_ivs_check`). ``JRC-VC_280219_part3`` has GNSS-vs-Doppler level shifts
    of 6-77 m in all five cars between 180 and 196 s: the default ``max_jump_m`` rejects
    it; ``max_jump_m=80`` keeps the GNSS positions as recorded (IVS std 0.06-0.18 m).

    ``"speed"`` — ``x_i(t) = x_i(t0) + trapezoidal integral of Speed<i>``; ``x_1(t0) = 0``
        and ``x_i(t0)`` so that ``x_{i-1} - x_i`` equals the ENU (straight-line) distance
        between i-1 and i, as a median over the first second of common samples. Speed
        biases accumulate as spacing drift (metres over a run), which is why ``"path"`` is
        the default.

    Missing data: a row where a vehicle's Speed is empty is a missing sample of that
    vehicle (gap-filled by :func:`validate_canonical` up to ``max_gap_s``). Leading and
    trailing rows where any selected vehicle lacks data (Speed; and E/N for ``"path"``)
    are dropped, so the run starts and ends with all vehicles present.

    Vehicles: the suffix numbers are platoon positions. By default the file must hold
    vehicles ``1..N`` without holes (a vehicle missing in the middle has no columns at
    all, and the pair across the hole is not a real leader-follower pair); otherwise
    ``vehicles=`` must select a contiguous block, e.g. ``[4, 5]``, which is renumbered
    ``1, 2`` (the block's first vehicle is the leader). ``attrs["source_vehicles"]`` of
    the result keeps the suffixes.

    Parameters
    ----------
    path
        The OpenACC CSV (plain or gzip).
    limits
        Passed to :func:`validate_canonical`.
    position_method
        ``"path"`` or ``"speed"``.
    vehicles
        Contiguous platoon positions to read (default: all, which must be ``1..N``).
    latlon_unit
        ``"rad"`` (the OpenACC documentation) or ``"deg"`` (the shipped ZalaZone files).
    max_position_gap_s
        Longest stretch without a usable fix (Speed present) bridged by the speed
        integral (``"path"``).
    max_jump_m
        Largest disagreement between the GNSS displacement along the path and the speed
        integral within 1 s (``"path"``); every clean shipped file stays below 4.5 m.
    time_window_s
        ``(start, end)`` in seconds after the file's first row: read only that stretch
        (e.g. to leave out a stretch with GNSS jumps); ``time_s`` then starts at 0 at the
        first kept row.

    Returns
    -------
    pandas.DataFrame
        The canonical table.
    """
    acc = _parse_openacc(path)
    p = acc.path
    if position_method not in ("path", "speed"):
        raise input_error(
            p, "argument 'position_method'", repr(position_method), "'path' or 'speed'"
        )
    sel = _select_vehicles(acc, vehicles)
    cols = list(acc.data.columns)
    if "Time" not in cols:
        raise input_error(p, "column 'Time'", "no column 'Time'", "a column named 'Time'")
    for i in sel:
        need = [f"Speed{i}", f"E{i}", f"N{i}"]
        missing = [c for c in need if c not in cols]
        if missing:
            raise input_error(
                p,
                f"columns of vehicle {i}",
                f"Speed{i} but no column(s) {', '.join(missing)}",
                f"Speed{i}, E{i} and N{i} for every vehicle read (a vehicle without data has no columns at all)",
            )
    _check_latlon(acc, latlon_unit)
    num = _numeric_block(acc, ["Time"] + [f"{q}{i}" for i in sel for q in ("Speed", "E", "N")])
    time_all = num["Time"]
    _finite(p, time_all, "Time", acc.lines, "a time on every data row")
    step = np.diff(time_all)
    bad = np.flatnonzero(step <= limits.dt_tol_s)
    if bad.size:
        k = int(bad[0])
        if abs(step[k]) <= limits.dt_tol_s:
            what = f"a duplicate timestamp {time_all[k + 1]:.6g} s (also on line {acc.lines[k]})"
        else:
            what = (
                f"time going backwards: {time_all[k + 1]:.6g} s after {time_all[k]:.6g} s "
                f"(line {acc.lines[k]})"
            )
        raise input_error(
            p,
            _where(acc.lines, k + 1, column="Time"),
            what,
            "Time increasing from row to row",
        )

    speed_ok = {i: np.isfinite(num[f"Speed{i}"]) for i in sel}
    xy_ok = {i: np.isfinite(num[f"E{i}"]) & np.isfinite(num[f"N{i}"]) for i in sel}
    anchor = {
        i: (speed_ok[i] & xy_ok[i]) if position_method == "path" else speed_ok[i] for i in sel
    }
    all_ok = np.logical_and.reduce([anchor[i] for i in sel])
    if time_window_s is not None:
        lo, hi = (float(v) for v in time_window_s)
        if not hi > lo:
            raise input_error(
                p,
                "argument 'time_window_s'",
                f"[{lo}, {hi}]",
                "[start, end] with end > start (s after the first row)",
            )
        rel = time_all - time_all[0]
        all_ok &= (rel >= lo - 1e-9) & (rel <= hi + 1e-9)
    ok_rows = np.flatnonzero(all_ok)
    if ok_rows.size == 0:
        raise input_error(
            p,
            "data rows",
            "no row where every selected vehicle has data",
            "rows with Speed (and E, N) of all vehicles",
        )
    first, last = int(ok_rows[0]), int(ok_rows[-1])
    span = np.arange(first, last + 1)
    t = time_all - time_all[first]

    rows: dict[int, np.ndarray] = {}
    have_xy: dict[int, np.ndarray] = {}
    for i in sel:
        r = span[speed_ok[i][span]]
        rows[i] = r
        have_xy[i] = xy_ok[i][r]

    if position_method == "path":
        positions = _path_positions(
            acc,
            sel,
            num,
            t,
            rows,
            have_xy,
            max_position_gap_s,
            max_jump_m,
            limits.dt_s,
            limits.dt_tol_s,
        )
    else:
        positions = _speed_positions(acc, sel, num, t, rows, xy_ok)

    run = _run_name(p)
    parts = []
    for k, i in enumerate(sel, start=1):
        r = rows[i]
        parts.append(
            pd.DataFrame(
                {
                    "run": run,
                    "vehicle": k,
                    "time_s": t[r],
                    "position_m": positions[i],
                    "speed_mps": num[f"Speed{i}"][r],
                    LINE_COLUMN: acc.lines[r],
                }
            )
        )
    out = validate_canonical(pd.concat(parts, ignore_index=True), p, limits)
    out.attrs["source_vehicles"] = list(sel)
    out.attrs["position_method"] = position_method
    return out


def openacc_ivs_check(
    path: str | Path, df_canonical: pd.DataFrame, vehicles: Sequence[int] | None = None
) -> pd.DataFrame:
    """Compare the canonical spacing with the recorded ``IVS<i>`` of an OpenACC file.

    For each pair (leader i, follower i+1) the spacing ``d(t) = x_i(t) - x_{i+1}(t)``
    (centre-to-centre of the GNSS antennas along the path) is compared with ``IVS<i>``
    (bumper-to-bumper): their difference is about a vehicle length plus antenna offsets,
    so the statistics are of ``dev = d - IVS - median(d - IVS)``.

    Parameters
    ----------
    path
        The OpenACC file ``df_canonical`` was read from.
    df_canonical
        The canonical table of that file (e.g. :func:`read_openacc`'s result, or the same
        table read back from Parquet). Its time origin is recovered by matching vehicle
        1's ``speed_mps`` with the file's ``Speed`` column, so no attrs are needed (for a
        leader at exactly constant speed the match is ambiguous and the first is used).
    vehicles
        The file suffixes of canonical vehicles ``1..N`` (default
        ``df_canonical.attrs["source_vehicles"]`` if set, else ``1..N``).

    Returns
    -------
    pandas.DataFrame
        One row per pair: ``run, leader, follower, ivs_column, n_samples,
        median_offset_m, std_dev_m, max_abs_dev_m`` (``leader``/``follower`` canonical
        numbers). Pairs whose IVS column is absent are left out.
    """
    acc = _parse_openacc(path)
    p = acc.path
    _require_columns(p, list(df_canonical.columns), CANONICAL_COLUMNS, " in df_canonical")
    ids = sorted(int(v) for v in pd.unique(df_canonical["vehicle"]))
    if vehicles is None:
        vehicles = df_canonical.attrs.get("source_vehicles") or ids
    suffix = {k: int(s) for k, s in zip(ids, vehicles)}
    if len(suffix) != len(ids):
        raise input_error(
            p,
            "argument 'vehicles'",
            f"{list(vehicles)}",
            f"one file suffix per canonical vehicle {ids}",
        )
    wide_x = df_canonical.pivot(index="time_s", columns="vehicle", values="position_m").sort_index()
    wide_v = df_canonical.pivot(index="time_s", columns="vehicle", values="speed_mps").sort_index()
    s1 = suffix[ids[0]]
    if f"Speed{s1}" not in acc.data.columns:
        raise input_error(
            p, f"column 'Speed{s1}'", "no such column", "the file df_canonical was read from"
        )
    file_v = _numeric(p, acc.data[f"Speed{s1}"], f"Speed{s1}", acc.lines)
    can_v = wide_v[ids[0]].to_numpy()
    n_c, n_f = len(can_v), len(file_v)
    if n_c > n_f:
        raise input_error(
            p,
            "data rows",
            f"{n_f} rows, fewer than the {n_c} samples of df_canonical",
            "the file df_canonical was read from",
        )
    K = min(n_c, 300)
    win = np.lib.stride_tricks.sliding_window_view(file_v, K)[: n_f - n_c + 1]
    with np.errstate(invalid="ignore"):
        err = np.nanmedian(np.abs(win - can_v[:K]), axis=1)
    o = int(np.nanargmin(err)) if np.isfinite(err).any() else 0
    if not np.isfinite(err[o]) or err[o] > 1e-6:
        raise input_error(
            p,
            f"column 'Speed{s1}'",
            "no alignment with vehicle 1's speed_mps in df_canonical",
            "df_canonical read from this file (check vehicles=)",
        )
    rows = np.arange(o, o + n_c)
    out = []
    for k in ids[:-1]:
        col = f"IVS{suffix[k]}"
        if col not in acc.data.columns:
            continue
        ivs = _numeric(p, acc.data[col], col, acc.lines)[rows]
        spacing = (wide_x[k] - wide_x[k + 1]).to_numpy()
        diff = spacing - ivs
        ok = np.isfinite(diff)
        if not ok.any():
            continue
        med = float(np.median(diff[ok]))
        dev = diff[ok] - med
        out.append(
            {
                "run": str(df_canonical["run"].iloc[0]),
                "leader": k,
                "follower": k + 1,
                "ivs_column": col,
                "n_samples": int(ok.sum()),
                "median_offset_m": med,
                "std_dev_m": float(np.std(dev)),
                "max_abs_dev_m": float(np.max(np.abs(dev))),
            }
        )
    return pd.DataFrame(
        out,
        columns=[
            "run",
            "leader",
            "follower",
            "ivs_column",
            "n_samples",
            "median_offset_m",
            "std_dev_m",
            "max_abs_dev_m",
        ],
    )


# ----------------------------------------------------------------------------- NGSIM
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
    text = _read_text(p)
    first = _first_content_line(text)
    expected = "an NGSIM trajectory table with Vehicle_ID, Frame_ID, Local_Y, v_Vel, Lane_ID"
    if first is None:
        raise input_error(p, "file", "an empty file", expected)
    n_lead, line = first
    tokens = re.split(r"[,\s]+", line.strip())
    headerless = bool(re.fullmatch(r"[-+]?\d+(\.\d*)?", tokens[0]))
    if ";" in line and "," not in line:
        raise input_error(
            p,
            f"line {n_lead + 1}",
            f"{line[:60]!r}: the delimiter looks wrong (';')",
            "comma- or whitespace-separated columns",
        )
    sep = "," if "," in line else r"\s+"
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
    df = df.loc[keep].reset_index(drop=True)
    lines = lines_all[keep]
    if headerless:
        if df.shape[1] < 14:
            raise input_error(
                p,
                f"line {n_lead + 1}",
                f"{df.shape[1]} fields without a header",
                "the 18 classic NGSIM columns (or a header row)",
            )
        src = {
            key: (df.columns[pos], f"column {pos + 1} ({_NGSIM_REQUIRED[key]})")
            for key, pos in _NGSIM_POSITIONS.items()
        }
    else:
        if df.empty:
            raise input_error(
                p,
                f"line {n_lead + 1}",
                "a header row only, no data rows",
                "data rows below the header",
            )
        by_norm = {_norm(c): c for c in df.columns}
        src = {}
        for key, canonical in _NGSIM_REQUIRED.items():
            if key not in by_norm:
                near = _closest(canonical, [str(c) for c in df.columns])
                hint = f"; closest header column '{near}' (misspelt?)" if near else ""
                raise input_error(
                    p,
                    f"column '{canonical}'",
                    f"no such column{hint}; header has {list(map(str, df.columns))}",
                    f"a column '{canonical}' ({expected})",
                )
            src[key] = (by_norm[key], str(by_norm[key]))
        if "location" in by_norm:
            locs = pd.unique(df[by_norm["location"]].dropna().astype(str))
            if len(locs) > 1:
                raise input_error(
                    p,
                    f"column '{by_norm['location']}'",
                    f"several locations {sorted(locs)}",
                    "one location per file (filter the export first)",
                )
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
            raise input_error(p, _where(lines, i, column=src[key][1]), f"{v[i]:g}", "an integer")
    speed = values["vvel"] * FT_TO_M
    neg = np.flatnonzero(speed < 0)
    if neg.size:
        i = int(neg[0])
        raise input_error(
            p,
            _where(lines, i, column=src["vvel"][1]),
            f"a negative speed {values['vvel'][i]:g} ft/s",
            "v_Vel >= 0 (ft/s)",
        )
    fast = np.flatnonzero(speed > limits.max_speed_mps)
    if fast.size:
        i = int(fast[0])
        raise input_error(
            p,
            _where(lines, i, column=src["vvel"][1]),
            f"{values['vvel'][i]:g} ft/s",
            f"v_Vel <= {limits.max_speed_mps / FT_TO_M:.4g} ft/s (max_speed_mps = {limits.max_speed_mps:g} m/s)",
        )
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
        raise input_error(
            p,
            f"line {int(b[LINE_COLUMN])}",
            f"vehicle {int(a['vehicle_id'])} at frame {int(a['frame'])} again, with other values (first on line {int(a[LINE_COLUMN])})",
            "one row per vehicle and frame",
        )
    if lanes is not None:
        wanted = [int(x) for x in lanes]
        found = sorted(int(x) for x in pd.unique(out["lane"]))
        absent = [x for x in wanted if x not in found]
        if absent:
            raise input_error(
                p,
                f"column '{src['laneid'][1]}'",
                f"no rows in lane(s) {absent} (lanes present: {found})",
                f"rows in lanes {wanted}",
            )
        out = out.loc[out["lane"].isin(wanted)]
    frame0 = int(values["frameid"].min())
    out["time_s"] = np.round((out["frame"].to_numpy() - frame0) * NGSIM_FRAME_S, 9)
    out = out.sort_values(["vehicle_id", "time_s"], kind="stable").reset_index(drop=True)
    return out.loc[:, list(NGSIM_COLUMNS)]


# ----------------------------------------------------------------------------- dispatcher
_READERS = {"tidy": read_tidy, "pairs": read_pairs, "openacc": read_openacc}
_READER_OPTIONS = {
    "tidy": (),
    "pairs": (),
    "openacc": (
        "position_method",
        "vehicles",
        "latlon_unit",
        "max_position_gap_s",
        "max_jump_m",
        "time_window_s",
    ),
}


def read_trajectories(
    path: str | Path, fmt: str, limits: ReaderLimits = _DEFAULT_LIMITS, **options: Any
) -> pd.DataFrame:
    """Read ``path`` in format ``fmt`` ("tidy" | "pairs" | "openacc") into the canonical table.

    Parameters
    ----------
    path
        The raw file of one run.
    fmt
        The format name (config ``datasets.<name>.format``).
    limits
        Passed to the reader.
    **options
        Format options: ``openacc`` accepts ``position_method``, ``vehicles``,
        ``latlon_unit``, ``max_position_gap_s``; the others none.
    """
    if fmt not in _READERS:
        raise input_error(path, "format", repr(fmt), f"one of {sorted(_READERS)}")
    unknown = sorted(set(options) - set(_READER_OPTIONS[fmt]))
    if unknown:
        allowed = ", ".join(_READER_OPTIONS[fmt]) or "none"
        raise input_error(
            path, f"format '{fmt}' options", f"unknown option(s) {unknown}", f"options: {allowed}"
        )
    return _READERS[fmt](path, limits, **options)


def empty_canonical() -> pd.DataFrame:
    """A canonical table with no rows (the stand-in for a run rejected on input)."""
    return pd.DataFrame(
        {
            "run": pd.Series([], dtype=object),
            "vehicle": pd.Series([], dtype="int64"),
            "time_s": pd.Series([], dtype="float64"),
            "position_m": pd.Series([], dtype="float64"),
            "speed_mps": pd.Series([], dtype="float64"),
        }
    )


def read_or_reject(
    path: str | Path,
    fmt: str,
    limits: ReaderLimits = _DEFAULT_LIMITS,
    on_bad_input: str = "stop",
    **options: Any,
) -> tuple[pd.DataFrame, str | None]:
    """:func:`read_trajectories` with the pipeline's bad-input policy.

    Parameters
    ----------
    on_bad_input
        ``"stop"``: a :class:`~wavetime.errors.WavetimeInputError` propagates (the step fails
        with its one-line message). ``"exclude"``: the run is kept out of the analysis — an
        empty canonical table is returned with the message, which downstream steps carry in
        their metadata so the tables count the run as excluded, and why.

    Returns
    -------
    (table, message)
        ``message`` is None for an accepted run.
    """
    if on_bad_input not in ("stop", "exclude"):
        raise input_error(
            "config", "key 'reader.on_bad_input'", repr(on_bad_input), "'stop' or 'exclude'"
        )
    try:
        return read_trajectories(path, fmt, limits, **options), None
    except WavetimeInputError as exc:
        if on_bad_input == "stop":
            raise
        return empty_canonical(), str(exc)
