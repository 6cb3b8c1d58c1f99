"""Reader of JRC OpenACC platoon CSVs: parsing, metadata, :func:`read_openacc` and the
IVS check.
"""

from __future__ import annotations

import io
import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ..errors import Reason, input_error
from ._shared import (
    _DEFAULT_LIMITS,
    CANONICAL_COLUMNS,
    LINE_COLUMN,
    ReaderLimits,
    _closest,
    _drop_blank_rows,
    _finite,
    _lines_head,
    _numeric,
    _parser_error,
    _read_text,
    _require_columns,
    _where,
    run_name,
)
from .gnss import _path_positions, _speed_positions
from .validate import validate_canonical


# ----------------------------------------------------------------------------- parsing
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
            reason=Reason.FILE,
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
                    reason=Reason.LAYOUT,
                )
        raise input_error(
            p,
            "lines 1-11",
            "no header row starting with 'Time'",
            "OpenACC layout: metadata rows (Date, Vehicle_order, ...), then 'Time,Speed1,...'",
            reason=Reason.LAYOUT,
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
            p,
            f"line {header_idx + 1}, column '{dup}'",
            "the column name twice",
            "each column once",
            reason=Reason.LAYOUT,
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
            reason=Reason.LAYOUT,
        )
    present = sorted(int(m.group(1)) for c in cols if (m := re.fullmatch(r"Speed(\d+)", c)))
    if not present:
        near = _closest("Speed1", cols)
        raise input_error(
            p,
            f"line {header_idx + 1} (header)",
            "no Speed<i> column" + (f" (closest: '{near}')" if near else ""),
            "columns Speed1, Speed2, ... (one per vehicle)",
            reason=Reason.MISSING_COLUMN,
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
                p,
                "metadata row 'Date'",
                repr(",".join(date)),
                "Date,DD,MM,YYYY",
                reason=Reason.LAYOUT,
            ) from None
    out["vehicle_order"] = [v for v in rows.get("vehicle_order", []) if v]
    nv = rows.get("number_of_vehicles")
    if nv:
        try:
            out["number_of_vehicles"] = int(float(nv[0]))
        except ValueError:
            raise input_error(
                p,
                "metadata row 'Number_of_vehicles'",
                repr(nv[0]),
                "an integer",
                reason=Reason.LAYOUT,
            ) from None
    acc_flag = rows.get("acc")
    if acc_flag and acc_flag[0] != "":
        try:
            out["acc"] = int(float(acc_flag[0]))
        except ValueError:
            raise input_error(
                p,
                "metadata row 'ACC'",
                repr(acc_flag[0]),
                "0 (human), 1 (ACC), 2 (mixed) or blank",
                reason=Reason.LAYOUT,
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


def _select_vehicles(
    acc: _OpenACC, vehicles: Sequence[int] | None, cut_at_hole: bool = False, min_vehicles: int = 2
) -> list[int]:
    """The contiguous block of platoon positions to read (see :func:`read_openacc`).

    With ``cut_at_hole`` (``split_at_gaps``) and no ``vehicles``, a file whose vehicles
    have a hole keeps the block ahead of it (the first block of at least
    ``min_vehicles``): the pairs ahead of a missing vehicle are real pairs.
    """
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
        if cut_at_hole:
            for b in blocks:
                if len(b) >= min_vehicles:
                    return b
        missing = sorted(set(range(1, present[-1] + 1)) - set(present))
        raise input_error(
            p,
            "columns Speed<i>",
            f"vehicles {present} (no columns for vehicle(s) {missing}: a pair across the hole is "
            "not a real leader-follower pair)",
            "vehicles 1..N without holes; select a contiguous block with vehicles=, e.g. "
            + " or ".join(f"vehicles={b}" for b in blocks)
            + ", or split_at_gaps: true (keeps the pairs ahead of the hole)",
            reason=Reason.VEHICLE_MISSING,
        )
    sel = [int(v) for v in vehicles]
    if not sel:
        raise input_error(
            p,
            "argument 'vehicles'",
            "an empty selection",
            f"a contiguous block of {present}",
            reason=Reason.BAD_OPTION,
        )
    unknown = [v for v in sel if v not in present]
    if unknown:
        raise input_error(
            p,
            "argument 'vehicles'",
            f"vehicle(s) {unknown} with no Speed<i> column",
            f"platoon positions among {present}",
            reason=Reason.BAD_OPTION,
        )
    if sel != list(range(sel[0], sel[0] + len(sel))):
        raise input_error(
            p,
            "argument 'vehicles'",
            f"{sel}",
            "consecutive platoon positions in increasing order (contiguous blocks: "
            + ", ".join(map(str, blocks))
            + ")",
            reason=Reason.BAD_OPTION,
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
                reason=Reason.EMPTY_CELL,
            )
        out[c] = values
    return out


def _check_latlon(acc: _OpenACC, unit: str) -> None:
    """Reject Lat/Lon outside the range of ``unit`` (radians per the OpenACC notes)."""
    if unit not in ("rad", "deg"):
        raise input_error(
            acc.path,
            "argument 'latlon_unit'",
            repr(unit),
            "'rad' (OpenACC documentation) or 'deg'",
            reason=Reason.BAD_OPTION,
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
                    f"{values[i]:.8g} (|{m.group(1)}| > "
                    f"{'pi/2' if m.group(1) == 'Lat' else 'pi'}): the latitude/longitude look "
                    "like degrees",
                    "radians, as the OpenACC documentation specifies (a file known to store "
                    "degrees, like the ZalaZone campaign, is read with latlon_unit='deg')",
                    reason=Reason.LATLON_DEGREES,
                )
            raise input_error(
                acc.path,
                _where(acc.lines, i, column=c),
                f"{values[i]:.8g}",
                f"degrees within +-{limit:g} (latlon_unit='deg')",
                reason=Reason.BAD_VALUE,
            )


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
    split_at_jumps: bool = False,
    keep_pieces: str = "longest",
    split_at_gaps: bool = False,
) -> pd.DataFrame:
    """Read a JRC OpenACC platoon file into the canonical table.

    Columns are found by name (their order differs between campaigns): ``Time``,
    ``Speed<i>``, ``E<i>``, ``N<i>`` are required for every selected vehicle ``i``;
    ``Lat<i>/Lon<i>``, when present, are range-checked (``latlon_unit``). A GNSS file with
    ``Lat<i>/Lon<i>`` but no ``E<i>/N<i>`` columns (a receiver's latitude/longitude put in
    the OpenACC layout) is read through its local plane (:func:`_enu_from_latlon`).
    ``time_s = Time - Time`` of the first kept row; ``run`` = :func:`run_name` of
    the file (``X.csv.gz`` -> ``X``); ``speed_mps`` = the recorded (Doppler) ``Speed<i>``.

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
    split_at_jumps
        Passed to :func:`validate_canonical`: a position jump against the Doppler speed
        that passed ``max_jump_m`` cuts the run instead of stopping.
    keep_pieces
        ``"longest"`` or ``"all"``: which pieces of a cut run are kept
        (:func:`validate_canonical`).
    split_at_gaps
        A fault costs only what it touches: a gap longer than ``max_gap_s`` and a GNSS
        dropout longer than ``max_position_gap_s`` cut the run around them (every piece of
        at least ``min_duration_s`` kept as its own run, :func:`validate_canonical`); a
        vehicle missing from the file (a hole in the ``Speed<i>`` columns, or a vehicle
        without any speed) cuts the platoon there and keeps the pairs ahead of it
        (``attrs["source_vehicles"]`` says which).

    Returns
    -------
    pandas.DataFrame
        The canonical table; messages name the file's vehicle numbers (the suffixes).
    """
    acc = _parse_openacc(path)
    p = acc.path
    if position_method not in ("path", "speed"):
        raise input_error(
            p,
            "argument 'position_method'",
            repr(position_method),
            "'path' or 'speed'",
            reason=Reason.BAD_OPTION,
        )
    sel = _select_vehicles(acc, vehicles, split_at_gaps, limits.min_vehicles)
    _check_latlon(acc, latlon_unit)
    _enu_from_latlon(acc, sel, latlon_unit)
    _check_vehicle_columns(acc, sel)
    num = _numeric_block(acc, ["Time"] + [f"{q}{i}" for i in sel for q in ("Speed", "E", "N")])
    if split_at_gaps and vehicles is None:
        sel = _ahead_of_silent(sel, num, limits.min_vehicles)
    _check_time_column(acc, num["Time"], limits)
    t, rows, have_xy, xy_ok = _kept_rows(acc, sel, num, position_method, time_window_s)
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
            split_at_gaps,
        )
    else:
        positions = _speed_positions(acc, sel, num, t, rows, xy_ok)

    run = run_name(p)
    parts = []
    for k, i in enumerate(sel, start=1):
        r = rows[i]
        ok = np.isfinite(positions[i])  # False in a GNSS dropout left out (split_at_gaps)
        if not ok.all():
            r, positions[i] = r[ok], positions[i][ok]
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
    out = validate_canonical(
        pd.concat(parts, ignore_index=True),
        p,
        limits,
        split_at_jumps=split_at_jumps,
        keep_pieces=keep_pieces,
        split_at_gaps=split_at_gaps,
        source_vehicles=sel,
    )
    out.attrs["source_vehicles"] = list(sel)
    out.attrs["position_method"] = position_method
    return out


def _ahead_of_silent(sel: list[int], num: dict[str, np.ndarray], min_vehicles: int) -> list[int]:
    """The vehicles ahead of the first one without any speed (``split_at_gaps``): a
    vehicle missing from the data cuts the platoon there (at least ``min_vehicles`` kept;
    otherwise all, and the reader's message names the silent vehicle)."""
    for k, i in enumerate(sel):
        if not np.isfinite(num[f"Speed{i}"]).any():
            return sel[:k] if k >= min_vehicles else sel
    return sel


#: mean Earth radius (IUGG), m: the local plane of :func:`_enu_from_latlon`
EARTH_RADIUS_M = 6_371_008.8


def _enu_from_latlon(acc: _OpenACC, sel: list[int], unit: str) -> None:
    """A GNSS file with ``Lat<i>/Lon<i>`` but no ``E<i>/N<i>``: add the local east/north
    coordinates (m) of every selected vehicle, in place.

    The local plane is the equirectangular one about the first fix of the first selected
    vehicle ``(lat0, lon0)``: ``E = R cos(lat0) (lon - lon0)``, ``N = R (lat - lat0)``,
    ``R = 6 371 008.8 m``; over the few kilometres of a car-following run it departs from
    the ENU plane by ``(d / R)^2`` relative (< 1 mm per km), far below GNSS noise.
    ``latlon_unit`` says radians or degrees. A row without Lat/Lon has no E/N (a dropout).
    When one vehicle lacks E/N, every selected vehicle's E/N is taken from this plane, so
    all positions share one frame.
    """
    cols = set(acc.data.columns)
    need = [i for i in sel if f"E{i}" not in cols and f"N{i}" not in cols]
    if not need or not all(f"Lat{i}" in cols and f"Lon{i}" in cols for i in sel):
        return
    need = list(sel)  # one plane for all: E/N of the others are replaced too
    scale = 1.0 if unit == "rad" else np.pi / 180.0
    lat = {i: _numeric(acc.path, acc.data[f"Lat{i}"], f"Lat{i}", acc.lines) * scale for i in sel}
    lon = {i: _numeric(acc.path, acc.data[f"Lon{i}"], f"Lon{i}", acc.lines) * scale for i in sel}
    ok = np.flatnonzero(np.isfinite(lat[sel[0]]) & np.isfinite(lon[sel[0]]))
    if not ok.size:
        return  # no fix at all: the reader's dropout message names the vehicle
    lat0, lon0 = lat[sel[0]][ok[0]], lon[sel[0]][ok[0]]
    for i in need:
        acc.data[f"E{i}"] = EARTH_RADIUS_M * np.cos(lat0) * (lon[i] - lon0)
        acc.data[f"N{i}"] = EARTH_RADIUS_M * (lat[i] - lat0)


def _check_vehicle_columns(acc: _OpenACC, sel: list[int]) -> None:
    """``Time``, and ``Speed<i>, E<i>, N<i>`` of every selected vehicle, are columns."""
    p = acc.path
    cols = list(acc.data.columns)
    if "Time" not in cols:
        raise input_error(
            p,
            "column 'Time'",
            "no column 'Time'",
            "a column named 'Time'",
            reason=Reason.MISSING_COLUMN,
        )
    for i in sel:
        need = [f"Speed{i}", f"E{i}", f"N{i}"]
        missing = [c for c in need if c not in cols]
        if missing:
            raise input_error(
                p,
                f"columns of vehicle {i}",
                f"Speed{i} but no column(s) {', '.join(missing)}",
                f"Speed{i}, E{i} and N{i} (or Lat{i} and Lon{i}) for every vehicle read "
                "(a vehicle without data has no columns at all)",
                reason=Reason.MISSING_COLUMN,
            )


def _check_time_column(acc: _OpenACC, time_all: np.ndarray, limits: ReaderLimits) -> None:
    """``Time`` on every row, increasing from row to row (no duplicate, never backwards)."""
    p = acc.path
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
            reason=Reason.TIME_ORDER,
        )


def _kept_rows(
    acc: _OpenACC,
    sel: list[int],
    num: dict[str, np.ndarray],
    position_method: str,
    time_window_s: Sequence[float] | None,
) -> tuple[np.ndarray, dict[int, np.ndarray], dict[int, np.ndarray], dict[int, np.ndarray]]:
    """The stretch of rows read, and each vehicle's samples in it.

    Leading and trailing rows where a selected vehicle lacks Speed (and E/N for
    ``"path"``), or outside ``time_window_s``, are dropped. Returns ``t`` (Time minus the
    first kept row's, for every file row), ``rows[i]`` (the kept rows where vehicle ``i``
    has a Speed), ``have_xy[i]`` (which of those have E/N) and ``xy_ok[i]`` (E/N present,
    every file row).
    """
    p = acc.path
    time_all = num["Time"]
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
                reason=Reason.BAD_OPTION,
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
            reason=Reason.GNSS_DROPOUT,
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
    return t, rows, have_xy, xy_ok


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
    if len(vehicles) != len(ids):
        raise input_error(
            p,
            "argument 'vehicles'",
            f"{list(vehicles)}",
            f"one file suffix per canonical vehicle {ids}",
            reason=Reason.BAD_OPTION,
        )
    suffix = {k: int(s) for k, s in zip(ids, vehicles, strict=True)}
    wide_x = df_canonical.pivot(index="time_s", columns="vehicle", values="position_m").sort_index()
    wide_v = df_canonical.pivot(index="time_s", columns="vehicle", values="speed_mps").sort_index()
    s1 = suffix[ids[0]]
    if f"Speed{s1}" not in acc.data.columns:
        raise input_error(
            p,
            f"column 'Speed{s1}'",
            "no such column",
            "the file df_canonical was read from",
            reason=Reason.MISSING_COLUMN,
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
            reason=Reason.LAYOUT,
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
            reason=Reason.OTHER,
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
