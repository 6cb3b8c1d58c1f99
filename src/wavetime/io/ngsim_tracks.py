"""NGSIM exports as they come: the track table of a file (:func:`read_ngsim_tracks`).

An export from data.transportation.gov often holds several recording *locations*
(``Location``: us-101, i-80, peachtree, lankershim) and several recording *periods* of one
location (Peachtree 12:45-13:00 and 16:00-16:15), each with its own ``Frame_ID`` and
``Vehicle_ID`` numbering. The file is split into them:

* a **location** is a value of the ``Location`` column (when the file has one);
* a **period** of a location is the set of its rows whose ``Global_Time - 100 ms *
  Frame_ID`` (the period's clock at frame 0) agree within :data:`PERIOD_TOLERANCE_MS`
  (10 s); two periods of one location differ by their start time, minutes to hours
  apart. Without a ``Global_Time`` column a location is one period.

Each (location, period) is a *group* with its own vehicle ids; with more than one group
in a file the run names carry the group's label (``{location}_p{k}``, ``k`` = 1, 2, ...
in time order; ``p{k}`` without a ``Location`` column), ``attrs["groups"]`` lists them.

Faults, each by rule (``on_bad_input``): under ``"stop"`` the first one (by line) is
refused with the house one-line message naming the file and line; under ``"exclude"``
it costs only what it touches and is counted in ``attrs["faults"]`` (by
:class:`~wavetime.errors.Reason` code):

=========================================  ================================================
fault                                      under ``exclude``
=========================================  ================================================
a truncated last line (the file does not   the line is left out
end with a newline and the line has fewer
fields than the header)
a non-numeric or empty cell in a column    the row is left out (its vehicle's trajectory
used, a non-integer id, a ``Preceding``    has a hole there, so no pair spans it)
< 0 or naming the vehicle itself, a speed
below ``-negative_speed_tol_mps`` or
above ``max_speed_mps``
conflicting duplicate (vehicle, frame)     both rows are left out
records
frames missing inside a trajectory         the trajectory is cut there
a ``Vehicle_ID`` reused for a second       the trajectory is cut there (the two are
vehicle later in the period: the record    different vehicles)
restarts more than ``max_step_error_m``
behind where it was
a position jump (one frame's move misses   the trajectory is cut there
the speeds' distance by more than
``max_step_error_m``)
a ``Preceding`` naming a vehicle with no   the pair is cut there (``leader_missing``)
record at that frame
=========================================  ================================================

Speeds in ``[-negative_speed_tol_mps, 0)`` are set to 0 and counted
(``attrs["zeroed_speeds"]``), under either policy.
"""

from __future__ import annotations

import gzip
import re
import zlib
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ..errors import Reason, WavetimeInputError, input_error
from ._shared import (
    _DEFAULT_LIMITS,
    FT_TO_M,
    LINE_COLUMN,
    NGSIM_FRAME_S,
    ReaderLimits,
    _drop_blank_rows,
    _finite,
    _gzip_error,
    _not_utf8_error,
    _numeric,
    _parser_error,
    _read_bytes,
    _where,
    _without_bom,
)
from .ngsim import (
    _NGSIM_POSITIONS,
    _NGSIM_REQUIRED,
    _columns_by_name,
    _conflict_error,
    _first_line_layout,
    _header_only,
    _too_few_fields,
    _wanted_lanes,
)

__all__ = ["read_ngsim_tracks", "PERIOD_TOLERANCE_MS"]

_TRACK_REQUIRED = {**_NGSIM_REQUIRED, "preceding": "Preceding"}
_TRACK_POSITIONS = {**_NGSIM_POSITIONS, "preceding": 14}
_HEAD_BYTES = 1 << 16
_CHUNK_ROWS = 500_000
#: rows of one location whose ``Global_Time - 100 ms * Frame_ID`` agree within this are
#: one recording period
PERIOD_TOLERANCE_MS = 10_000.0
_POLICIES = ("stop", "exclude")
_BLOCK = 1 << 20  # rows per block of the whole-table checks (bounds their temporaries)


@dataclass
class _Faults:
    """What a read under ``exclude`` left out, by reason code; the first refusal under
    ``stop`` is raised instead."""

    stop: bool
    counts: dict[str, int] = field(default_factory=dict)
    zeroed: int = 0
    #: source lines of the rows left out (a hole they open is not counted again)
    dropped: list[np.ndarray] = field(default_factory=list)
    #: ``Vehicle_ID * 2^32 + Frame_ID`` of the rows left out (a leader absent there is
    #: that row's fault, not a second one)
    dropped_keys: list[np.ndarray] = field(default_factory=list)
    #: the first row's period clock (frames): ``clock`` is stored relative to it
    clock_base: float | None = None

    def found(self, mask: np.ndarray, lines: np.ndarray, reason: Reason, error: Any) -> None:
        """Record the rows ``mask``; under ``stop`` raise ``error(i)`` of the first by line."""
        idx = np.flatnonzero(mask)
        if not idx.size:
            return
        if self.stop:
            raise error(int(idx[np.argmin(lines[idx])]))
        self.counts[reason.value] = self.counts.get(reason.value, 0) + int(idx.size)


def read_ngsim_tracks(
    path: str | Path,
    lanes: Sequence[int] | None = None,
    *,
    limits: ReaderLimits = _DEFAULT_LIMITS,
    on_bad_input: str = "stop",
) -> pd.DataFrame:
    """Read an NGSIM file as a *track table*: every vehicle with its lane and its leader.

    The sibling of :func:`wavetime.io.read_ngsim` for leader-follower pairs
    (:func:`wavetime.io.pairs_from_tracks`): the same layouts (classic CSV with header,
    data.transportation.gov CSV, headerless whitespace ``trajectories-*.txt`` where
    ``Preceding`` is column 15, i.e. index 14 of ``Vehicle_ID, Frame_ID, Total_Frames,
    Global_Time, Local_X, Local_Y, Global_X, Global_Y, v_Length, v_Width, v_Class, v_Vel,
    v_Acc, Lane_ID, Preceding, Following, Space_Headway, Time_Headway``), the same unit
    conversion (feet and ft/s to m and m/s, ``FT_TO_M = 0.3048`` exactly) and the same cell
    checks, plus ``Preceding`` (an integer ``>= 0``; 0 = no leader). ``Local_Y`` is the
    front bumper's distance along the section, increasing in the direction of travel.
    Several locations and recording periods in one file, and the faults of real exports,
    are handled by the rules of the module docstring.

    Built for files of millions of rows: the file is parsed once by the pandas C parser,
    only the columns used are kept (``usecols``), and duplicate detection is a sort,
    not a hash of all rows.

    Parameters
    ----------
    path
        The file (plain or gzip, detected by its magic bytes).
    lanes
        Keep only rows in these ``Lane_ID`` values.
    limits
        ``max_speed_mps``, ``negative_speed_tol_mps`` and ``max_step_error_m`` are used.
    on_bad_input
        ``"stop"``: the first fault is refused (one line naming the file and line).
        ``"exclude"``: each fault costs only the rows, record or stretch it touches.

    Returns
    -------
    pandas.DataFrame
        :data:`TRACK_COLUMNS` and ``_source_line`` (1-based line in the file):
        ``vehicle_id, lane, frame`` (= ``Frame_ID``, int64), ``time_s = (Frame_ID - first
        Frame_ID of the group) * 0.1``, ``position_m = Local_Y * 0.3048``, ``speed_mps =
        v_Vel * 0.3048``, ``leader_id`` (= ``Preceding``, int64, 0 = none); sorted by
        group, ``vehicle_id, frame``; exact duplicate rows dropped. With more than one
        group a ``group`` column (0, 1, ... in the order of ``attrs["groups"]``); with a
        trajectory cut where its frames are consecutive (a reused id or a jump, under
        ``exclude``) a ``piece_start`` column (True on the first row after the cut).
        ``attrs``: ``dt_s = 0.1`` (the NGSIM frame), ``source`` (the path), ``groups``
        (``[{"label", "location", "period", "first_global_time_ms", "rows"}]``),
        ``faults`` (``{reason code: count}``) and ``zeroed_speeds``.
    """
    p = Path(path)
    if on_bad_input not in _POLICIES:
        raise input_error(
            p,
            "argument 'on_bad_input'",
            repr(on_bad_input),
            "'stop' or 'exclude'",
            reason=Reason.BAD_OPTION,
        )
    faults = _Faults(stop=on_bad_input == "stop")
    expected = (
        "an NGSIM trajectory table with Vehicle_ID, Frame_ID, Local_Y, v_Vel, Lane_ID, Preceding"
    )
    c, src, locations = _read_track_table(p, expected, limits, faults)
    groups = _groups(c, locations, faults.clock_base)
    _sort(c)
    _duplicates(p, c, faults)
    cut = _record_faults(p, c, limits, faults)
    _absent_leaders(p, c, src, faults)
    if lanes is not None:
        wanted = _wanted_lanes(p, lanes, np.unique(c["lane"]), src["laneid"][1])
        keep = np.isin(c["lane"], wanted)
        for name in list(c):
            c[name] = c[name][keep]
        cut = cut[keep] if cut is not None else None
    return _track_frame(p, c, groups, cut, faults)


def _track_frame(
    p: Path,
    c: dict[str, np.ndarray],
    groups: list[dict[str, Any]],
    cut: np.ndarray | None,
    faults: _Faults,
) -> pd.DataFrame:
    """The track table of the checked arrays (see :func:`read_ngsim_tracks`)."""
    g = c["group"]
    frame0 = np.zeros(max(len(groups), 1), dtype=np.int64)
    for k in range(len(groups)):
        sel = g == k
        frame0[k] = int(c["frame"][sel].min()) if sel.any() else 0
    cols: dict[str, np.ndarray] = {
        "vehicle_id": c["vid"],
        "lane": c["lane"],
        "frame": c["frame"],
        "time_s": np.round((c["frame"] - frame0[g]) * NGSIM_FRAME_S, 9),
        "position_m": c["pos"],
        "speed_mps": c["spd"],
        "leader_id": c["leader"],
        LINE_COLUMN: c["line"],
    }
    if len(groups) > 1:
        cols["group"] = g
    if cut is not None and cut.any():
        cols["piece_start"] = cut
    out = pd.DataFrame(cols, copy=False)
    out.attrs["dt_s"] = NGSIM_FRAME_S
    out.attrs["source"] = str(p)
    out.attrs["groups"] = groups
    out.attrs["faults"] = dict(sorted(faults.counts.items()))
    out.attrs["zeroed_speeds"] = faults.zeroed
    return out


def _read_head(p: Path) -> tuple[str, bool]:
    """The first ``_HEAD_BYTES`` of the file, decoded (lossy at the cut), and whether gzip."""
    raw, gz = _read_bytes(p, _HEAD_BYTES)
    raw = _without_bom(p, raw)
    return raw.decode("utf-8", errors="replace"), gz


def _unterminated_tail(p: Path, gz: bool) -> str:
    """The file's last line when the file does not end with a newline ("" when it does)."""
    tail = b""
    try:
        if gz:
            with gzip.open(p, "rb") as fh:
                while block := fh.read(1 << 20):
                    tail = (tail + block).rsplit(b"\n", 1)[-1][-_HEAD_BYTES:]
        else:
            with open(p, "rb") as fh:
                size = fh.seek(0, 2)
                fh.seek(max(0, size - _HEAD_BYTES))
                tail = fh.read().rsplit(b"\n", 1)[-1]
    except (OSError, EOFError, zlib.error) as exc:
        raise _gzip_error(p, exc) from None
    return tail.decode("utf-8", errors="replace").rstrip("\r")


def _chunks_with_last(reader: Any) -> Iterator[tuple[pd.DataFrame, bool]]:
    """``(chunk, is_last)`` of a chunked pandas reader (one chunk of look-ahead)."""
    prev = None
    for chunk in reader:
        if prev is not None:
            yield prev, False
        prev = chunk
    if prev is not None:
        yield prev, True


def _read_track_table(
    p: Path, expected: str, limits: ReaderLimits, faults: _Faults
) -> tuple[dict[str, np.ndarray], dict[str, tuple[Any, str]], list[str] | None]:
    """Parse only the columns used, straight from the file, in chunks.

    Each chunk is checked (:func:`_track_chunk`) and converted at once, so the peak memory
    is the result plus two chunks. Returns the arrays ``vid, frame, lane, leader`` (int64),
    ``pos, spd`` (m, m/s), ``line`` (1-based source line) and, with those columns, ``clock``
    (``Global_Time / 100 ms - Frame_ID`` less the first row's, int32) and ``loc``
    (location code, int16),
    ``{role: (column key, label for messages)}`` and the location names (None without
    the column).
    """
    head, gz = _read_head(p)
    n_lead, line, tokens, headerless, sep = _first_line_layout(p, head, expected)
    extra: dict[str, Any] = {}
    if headerless:
        if len(tokens) < 15:
            raise _too_few_fields(p, n_lead, len(tokens))
        src: dict[str, tuple[Any, str]] = {
            key: (pos, f"column {pos + 1} ({_TRACK_REQUIRED[key]})")
            for key, pos in _TRACK_POSITIONS.items()
        }
        extra["globaltime"] = 3
        n_fields = len(line.split())
    else:
        names = [t.strip().strip('"') for t in (line.split(",") if sep == "," else line.split())]
        n_fields = len(names)
        by_norm, src = _columns_by_name(p, names, _TRACK_REQUIRED, expected)
        for key in ("location", "globaltime"):
            if key in by_norm:
                extra[key] = by_norm[key]
    usecols: list[Any] = [col for col, _ in src.values()] + list(extra.values())
    tail = _unterminated_tail(p, gz)
    n_tail = len(tail.split(",")) if sep == "," else len(tail.split())
    truncated = bool(tail.strip()) and n_tail < n_fields
    names_ = ["vid", "frame", "lane", "leader", "pos", "spd", "line"]
    names_ += ["clock"] if "globaltime" in extra else []
    names_ += ["loc"] if "location" in extra else []
    parts: dict[str, list[np.ndarray]] = {k: [] for k in names_}
    loc_codes: dict[str, int] = {}
    line0 = n_lead + (1 if headerless else 2)
    try:
        reader = pd.read_csv(
            p,
            sep=sep,
            header=None if headerless else 0,
            skiprows=n_lead,
            skip_blank_lines=False,
            usecols=sorted(usecols) if headerless else usecols,
            compression="gzip" if gz else None,
            encoding="utf-8-sig",
            chunksize=_CHUNK_ROWS,
            dtype={extra["location"]: str} if "location" in extra else None,
        )
        with reader:
            for chunk, last in _chunks_with_last(reader):
                lines = np.arange(len(chunk), dtype=np.int64) + line0
                line0 += len(chunk)
                if chunk.isna().to_numpy().any():
                    keep = _drop_blank_rows(chunk).index
                    chunk, lines = chunk.loc[keep].reset_index(drop=True), lines[keep]
                cut_last = n_tail if truncated and last and len(chunk) else None
                _track_chunk(
                    p,
                    chunk,
                    src,
                    extra,
                    lines,
                    limits,
                    parts,
                    faults,
                    loc_codes,
                    cut_last,
                    n_fields,
                )
    except pd.errors.ParserError as exc:
        raise _parser_error(p, exc, expected) from None
    except UnicodeDecodeError as exc:
        raise _not_utf8_error(p, exc) from None
    except (OSError, EOFError, zlib.error) as exc:
        raise _gzip_error(p, exc) from None
    if not parts["vid"] or sum(a.size for a in parts["vid"]) == 0:
        if headerless:
            raise input_error(p, "file", "no data rows", expected, reason=Reason.LAYOUT)
        raise _header_only(p, n_lead)
    out = {}
    for k in list(parts):  # concatenate one column at a time, freeing its chunks
        out[k] = np.concatenate(parts.pop(k))
    locations = sorted(loc_codes, key=loc_codes.__getitem__) if "location" in extra else None
    return out, src, locations


def _track_chunk(
    p: Path,
    chunk: pd.DataFrame,
    src: dict[str, tuple[Any, str]],
    extra: dict[str, Any],
    lines: np.ndarray,
    limits: ReaderLimits,
    parts: dict[str, list[np.ndarray]],
    faults: _Faults,
    loc_codes: dict[str, int],
    truncated_fields: int | None,
    n_fields: int,
) -> None:
    """Check one chunk's rows (each fault by rule, module docstring) and append the good
    rows' converted columns to ``parts``."""
    n = len(chunk)
    bad = np.zeros(n, dtype=bool)
    if truncated_fields is not None:
        last = np.zeros(n, dtype=bool)
        last[-1] = True

        def truncated_error(i: int) -> WavetimeInputError:
            return input_error(
                p,
                f"line {int(lines[i])}",
                f"a truncated last line ({truncated_fields} of {n_fields} fields, no final "
                "newline: the download was cut?)",
                "complete lines (download the file again; on_bad_input: exclude leaves the "
                "line out)",
                reason=Reason.TRUNCATED_LINE,
            )

        faults.found(last, lines, Reason.TRUNCATED_LINE, truncated_error)
        bad |= last
    values: dict[str, np.ndarray] = {}
    for key, (col, label) in src.items():
        v, nonnum = _coerce(chunk[col])
        _row_fault(faults, p, chunk[col], label, lines, nonnum & ~bad, Reason.NON_NUMERIC)
        bad |= nonnum
        empty = ~np.isfinite(v) & ~bad
        _row_fault(faults, p, v, label, lines, empty, Reason.EMPTY_CELL)
        bad |= empty
        values[key] = v
    if "globaltime" in extra:
        gtime, nonnum = _coerce(chunk[extra["globaltime"]])
        label = "Global_Time" if isinstance(extra["globaltime"], str) else "column 4 (Global_Time)"
        _row_fault(
            faults, p, chunk[extra["globaltime"]], label, lines, nonnum & ~bad, Reason.NON_NUMERIC
        )
        bad |= nonnum
        empty = ~np.isfinite(gtime) & ~bad
        _row_fault(faults, p, gtime, label, lines, empty, Reason.EMPTY_CELL)
        bad |= empty
    if "location" in extra:
        text = chunk[extra["location"]].astype("string").str.strip()
        empty = (text.isna() | (text == "")).to_numpy(dtype=bool) & ~bad
        _row_fault(
            faults,
            p,
            np.where(empty, np.nan, 0.0),
            str(extra["location"]),
            lines,
            empty,
            Reason.EMPTY_CELL,
        )
        bad |= empty
        codes, uniques = pd.factorize(text.fillna("").to_numpy(dtype=object))
        for name in pd.unique(uniques[np.unique(codes[~bad])]) if (~bad).any() else []:
            loc_codes.setdefault(str(name), len(loc_codes))
        to_global = np.array([loc_codes.get(str(u), 0) for u in uniques], dtype=np.int16)
        loc = to_global[codes] if to_global.size else np.zeros(n, dtype=np.int16)
    bad |= _value_faults(p, values, src, lines, limits, faults, bad)
    keep = ~bad
    if bad.any():
        faults.dropped.append(lines[bad])
        v, f = values["vehicleid"][bad], values["frameid"][bad]
        ok = np.isfinite(v) & np.isfinite(f)
        faults.dropped_keys.append(v[ok].astype(np.int64) * 2**32 + f[ok].astype(np.int64))
    parts["vid"].append(values["vehicleid"][keep].astype(np.int64))
    parts["frame"].append(values["frameid"][keep].astype(np.int64))
    parts["lane"].append(values["laneid"][keep].astype(np.int64))
    parts["leader"].append(values["preceding"][keep].astype(np.int64))
    parts["pos"].append(values["localy"][keep] * FT_TO_M)
    spd = values["vvel"][keep] * FT_TO_M
    small = spd < 0
    faults.zeroed += int(small.sum())
    spd[small] = 0.0
    parts["spd"].append(spd)
    parts["line"].append(lines[keep])
    if "globaltime" in extra:
        # the period's clock at frame 0, in frames (0.1 s) after the file's first: int32
        clock = np.rint(gtime[keep] / (NGSIM_FRAME_S * 1000.0)) - values["frameid"][keep]
        if faults.clock_base is None and clock.size:
            faults.clock_base = float(clock[0])
        parts["clock"].append((clock - (faults.clock_base or 0.0)).astype(np.int32))
    if "location" in extra:
        parts["loc"].append(loc[keep])


def _coerce(s: pd.Series) -> tuple[np.ndarray, np.ndarray]:
    """A column as float64 (NaN where empty or not a number) and its non-numeric cells."""
    if pd.api.types.is_numeric_dtype(s) and not pd.api.types.is_bool_dtype(s):
        return s.to_numpy(dtype=np.float64, na_value=np.nan), np.zeros(len(s), dtype=bool)
    text = s.astype(str).str.strip()
    present = s.notna() & (text != "")
    num = pd.to_numeric(text.where(present), errors="coerce")
    nonnum = (num.isna() & present).to_numpy(dtype=bool)
    return num.to_numpy(dtype=np.float64, na_value=np.nan), nonnum


def _row_fault(
    faults: _Faults,
    p: Path,
    values: Any,
    label: str,
    lines: np.ndarray,
    mask: np.ndarray,
    reason: Reason,
) -> None:
    """A cell fault of the rows ``mask``: the house message of the first (``_numeric`` /
    ``_finite`` on that one cell) under ``stop``, counted under ``exclude``."""

    def error(i: int) -> WavetimeInputError:
        one = lines[i : i + 1]
        try:
            if reason is Reason.NON_NUMERIC:
                _numeric(p, values.iloc[i : i + 1].reset_index(drop=True), label, one, label=label)
            else:
                _finite(p, np.asarray(values, dtype=float)[i : i + 1], label, one)
        except WavetimeInputError as exc:
            return exc
        return input_error(p, f"line {int(lines[i])}", "a bad cell", "a number", reason=reason)

    faults.found(mask, lines, reason, error)


def _value_faults(
    p: Path,
    values: dict[str, np.ndarray],
    src: dict[str, tuple[Any, str]],
    lines: np.ndarray,
    limits: ReaderLimits,
    faults: _Faults,
    bad: np.ndarray,
) -> np.ndarray:
    """Integer ids, ``Preceding`` ``>= 0`` and not the vehicle itself, speeds in range:
    the rows at fault (not already ``bad``)."""
    out = np.zeros(bad.size, dtype=bool)
    with np.errstate(invalid="ignore"):
        for key in ("vehicleid", "frameid", "laneid", "preceding"):
            v = values[key]
            m = (v != np.round(v)) & ~bad & ~out
            if key == "preceding":
                m |= (v < 0) & ~bad & ~out
            label = src[key][1]
            want = (
                "an integer vehicle id >= 0 (0 = no preceding vehicle)"
                if key == "preceding"
                else "an integer"
            )
            faults.found(
                m,
                lines,
                Reason.BAD_VALUE,
                lambda i, v=v, label=label, want=want: input_error(
                    p, _where(lines, i, column=label), f"{v[i]:g}", want, reason=Reason.BAD_VALUE
                ),
            )
            out |= m
        vid, lead = values["vehicleid"], values["preceding"]
        m = (lead == vid) & ~bad & ~out
        faults.found(
            m,
            lines,
            Reason.BAD_VALUE,
            lambda i: input_error(
                p,
                _where(lines, i, column=src["preceding"][1]),
                f"vehicle {vid[i]:g} preceded by itself",
                "the id of another vehicle, or 0",
                reason=Reason.BAD_VALUE,
            ),
        )
        out |= m
        ft = values["vvel"]
        speed = ft * FT_TO_M
        tol = limits.negative_speed_tol_mps
        label = src["vvel"][1]
        m = (speed < -tol) & ~bad & ~out
        faults.found(
            m,
            lines,
            Reason.NEGATIVE_SPEED,
            lambda i: input_error(
                p,
                _where(lines, i, column=label),
                f"a negative speed {ft[i]:g} ft/s",
                f"v_Vel >= 0 (ft/s; down to -negative_speed_tol_mps = {-tol:g} m/s is set to 0;"
                " on_bad_input: exclude leaves the row out)",
                reason=Reason.NEGATIVE_SPEED,
            ),
        )
        out |= m
        m = (speed > limits.max_speed_mps) & ~bad & ~out
        faults.found(
            m,
            lines,
            Reason.SPEED_TOO_HIGH,
            lambda i: input_error(
                p,
                _where(lines, i, column=label),
                f"{ft[i]:g} ft/s",
                f"v_Vel <= {limits.max_speed_mps / FT_TO_M:.4g} ft/s "
                f"(max_speed_mps = {limits.max_speed_mps:g} m/s)",
                reason=Reason.SPEED_TOO_HIGH,
            ),
        )
        out |= m
    return out


def _slug(name: str) -> str:
    """A location name as a run-name part: lower case, runs of other characters -> ``-``."""
    return re.sub(r"[^a-z0-9]+", "-", name.lower()).strip("-") or "location"


def _groups(
    c: dict[str, np.ndarray], locations: list[str] | None, faults_base: float | None = None
) -> list[dict[str, Any]]:
    """Assign each row its (location, period) group (``c["group"]``, module docstring);
    return the groups, ordered by location name, then start time."""
    n = c["vid"].size
    loc = c.pop("loc", np.zeros(n, dtype=np.int16))
    clock = c.pop("clock", None)  # Global_Time / 100 ms - Frame_ID, less the first row's
    tol = PERIOD_TOLERANCE_MS / (NGSIM_FRAME_S * 1000.0)
    names = locations if locations is not None else [""]
    group = np.zeros(n, dtype=np.int32)
    out: list[dict[str, Any]] = []
    for code in sorted(range(len(names)), key=lambda k: names[k]):
        sel = np.flatnonzero(loc == code)
        if not sel.size:
            continue
        if clock is not None:
            off = clock[sel]
            u = np.unique(off)
            starts = u[np.r_[True, np.diff(u) > tol]]
            period = np.searchsorted(starts, off, side="right") - 1
        else:
            starts, period = np.zeros(1), np.zeros(sel.size, dtype=np.int64)
        for k in range(len(starts)):
            rows = sel[period == k]
            group[rows] = len(out)
            g0 = None
            if clock is not None:  # the group's first Global_Time (to the 100 ms)
                t0 = int((clock[rows].astype(np.int64) + c["frame"][rows]).min())
                g0 = (t0 + (faults_base or 0.0)) * NGSIM_FRAME_S * 1000.0
            label = f"p{k + 1}" if locations is None else f"{_slug(names[code])}_p{k + 1}"
            out.append(
                {
                    "label": label,
                    "location": names[code] if locations is not None else None,
                    "period": k + 1,
                    "first_global_time_ms": None if g0 is None else int(g0),
                    "rows": int(rows.size),
                }
            )
    c["group"] = group
    return out


def _sort(c: dict[str, np.ndarray]) -> None:
    """Sort the arrays by group, vehicle, frame (then line), one column at a time."""
    g, vid, frame = c["group"], c["vid"], c["frame"]
    if vid.size > 1:
        ok = (g[1:] > g[:-1]) | (
            (g[1:] == g[:-1])
            & ((vid[1:] > vid[:-1]) | ((vid[1:] == vid[:-1]) & (frame[1:] >= frame[:-1])))
        )
        if not ok.all():
            order = np.lexsort((c["line"], frame, vid, g))
            for name in list(c):
                c[name] = c[name][order]


def _select(c: dict[str, np.ndarray], keep: np.ndarray) -> None:
    for name in list(c):
        c[name] = c[name][keep]


def _same_record(c: dict[str, np.ndarray]) -> np.ndarray:
    """``[k]``: rows ``k`` and ``k + 1`` are the same vehicle of the same group."""
    return (c["group"][1:] == c["group"][:-1]) & (c["vid"][1:] == c["vid"][:-1])


def _duplicates(p: Path, c: dict[str, np.ndarray], faults: _Faults) -> None:
    """Exact duplicate rows dropped; a (vehicle, frame) twice with other values is refused
    (``stop``) or both rows left out (``exclude``)."""
    same = _same_record(c) & (c["frame"][1:] == c["frame"][:-1])
    if not same.any():
        return
    equal = np.ones(same.size, dtype=bool)
    for name in ("lane", "leader", "pos", "spd"):
        equal &= c[name][1:] == c[name][:-1]
    conflict = same & ~equal
    if conflict.any():
        k = int(np.flatnonzero(conflict)[0])
        if faults.stop:
            err = _conflict_error(
                p, int(c["line"][k + 1]), int(c["vid"][k]), int(c["frame"][k]), int(c["line"][k])
            )
            hint = (
                " (two recording periods or locations in one file without a Global_Time or "
                "Location column to tell them apart? on_bad_input: exclude leaves both rows out)"
            )
            raise WavetimeInputError(str(err) + hint, Reason.DUPLICATE_RECORD)
    drop = np.r_[False, same & equal]
    # every row of a (vehicle, frame) with conflicting records goes
    key = np.r_[conflict, False] | np.r_[False, conflict]
    grp = np.cumsum(np.r_[True, ~same])  # one id per (group, vehicle, frame)
    bad_ids = np.unique(grp[key])
    bad = np.isin(grp, bad_ids)
    if bad.any():
        faults.counts[Reason.DUPLICATE_RECORD.value] = faults.counts.get(
            Reason.DUPLICATE_RECORD.value, 0
        ) + int(bad_ids.size)
    if bad.any():
        faults.dropped.append(c["line"][bad])
        faults.dropped_keys.append(c["vid"][bad] * 2**32 + c["frame"][bad])
    _select(c, ~(drop | bad))


def _record_faults(
    p: Path, c: dict[str, np.ndarray], limits: ReaderLimits, faults: _Faults
) -> np.ndarray | None:
    """Frames missing inside a trajectory, a reused ``Vehicle_ID`` and position jumps
    (module docstring). Returns the rows where a trajectory is cut although its frames
    are consecutive (None when there are none)."""
    n = c["vid"].size
    if n < 2:
        return None
    line, vid, frame, pos, spd = c["line"], c["vid"], c["frame"], c["pos"], c["spd"]
    found: dict[str, list[np.ndarray]] = {"reuse": [], "gap": [], "jump": []}
    for lo in range(0, n - 1, _BLOCK):  # steps k = lo .. hi-1, a block at a time (memory)
        hi = min(n - 1, lo + _BLOCK)
        sl = slice(lo, hi + 1)
        same = (c["group"][sl][1:] == c["group"][sl][:-1]) & (vid[sl][1:] == vid[sl][:-1])
        d_f = np.diff(frame[sl])
        d_x = np.diff(pos[sl])
        exp = 0.5 * (spd[sl][1:] + spd[sl][:-1]) * NGSIM_FRAME_S * d_f
        reuse_b = same & (d_x < -limits.max_step_error_m)
        found["reuse"].append(np.flatnonzero(reuse_b) + lo)
        found["gap"].append(np.flatnonzero(same & (d_f > 1) & ~reuse_b) + lo)
        bad = same & (d_f == 1) & ~reuse_b & (np.abs(d_x - exp) > limits.max_step_error_m)
        found["jump"].append(np.flatnonzero(bad) + lo)
    at = {key: np.concatenate(v) for key, v in found.items()}

    def as_mask(idx: np.ndarray) -> np.ndarray:
        out = np.zeros(n - 1, dtype=bool)
        out[idx] = True
        return out

    reuse, gap, jump = as_mask(at["reuse"]), as_mask(at["gap"]), as_mask(at["jump"])

    def step(k: int) -> tuple[int, float, float]:
        """Frames, metres and the speeds' metres of step ``k`` (rows ``k`` -> ``k + 1``)."""
        d_f = int(frame[k + 1] - frame[k])
        return (
            d_f,
            float(pos[k + 1] - pos[k]),
            0.5 * float(spd[k + 1] + spd[k]) * NGSIM_FRAME_S * d_f,
        )

    def error(kind: Reason) -> Callable[[int], WavetimeInputError]:
        def make(k: int) -> WavetimeInputError:
            d_f, d_x, exp = step(k)
            where = f"line {int(line[k + 1])} (vehicle {int(vid[k])}, frame {int(frame[k + 1])})"
            prev = f"line {int(line[k])}, frame {int(frame[k])}"
            tail = "; on_bad_input: exclude cuts the trajectory there)"
            if kind is Reason.ID_REUSED:
                return input_error(
                    p,
                    where,
                    f"vehicle {int(vid[k])} again {-d_x:.3g} m behind where its record was "
                    f"({prev}): a Vehicle_ID reused for a second vehicle",
                    "one vehicle per Vehicle_ID in a recording period (its positions "
                    f"never more than max_step_error_m = {limits.max_step_error_m:g} m back" + tail,
                    reason=kind,
                )
            if kind is Reason.FRAMES_MISSING:
                return input_error(
                    p,
                    where,
                    f"{d_f - 1} frame(s) missing inside vehicle {int(vid[k])}'s "
                    f"trajectory (its previous record: {prev})",
                    "one row per frame from a vehicle's first frame to its last (NGSIM "
                    "trajectories are not interpolated" + tail,
                    reason=kind,
                )
            return input_error(
                p,
                where,
                f"a position jump of {d_x:+.3g} m in one frame where v_Vel gives "
                f"{exp:+.3g} m ({prev})",
                f"the move within max_step_error_m = {limits.max_step_error_m:g} m of the "
                "speeds' distance (v_k + v_k+1) dt / 2" + tail,
                reason=kind,
            )

        return make

    if faults.stop:
        mask = reuse | gap | jump
        if mask.any():
            idx = np.flatnonzero(mask)
            k = int(idx[np.argmin(line[idx + 1])])
            kind = (
                Reason.ID_REUSED
                if reuse[k]
                else Reason.FRAMES_MISSING
                if gap[k]
                else Reason.POSITION_JUMP
            )
            raise error(kind)(k)
        return None
    for kind, mask in ((Reason.ID_REUSED, reuse), (Reason.POSITION_JUMP, jump)):
        faults.found(mask, line[1:], kind, error(kind))
    faults.found(
        gap & ~_explained_gaps(c, faults),
        line[1:],
        Reason.FRAMES_MISSING,
        error(Reason.FRAMES_MISSING),
    )
    cut = np.r_[False, (reuse | jump) & (np.diff(frame) == 1)]
    return cut if cut.any() else None


def _explained_gaps(c: dict[str, np.ndarray], faults: _Faults) -> np.ndarray:
    """``[k]``: a left-out row's line lies between rows ``k`` and ``k + 1`` (the hole there
    is that row's fault, already counted, not a second one)."""
    line = c["line"]
    if not faults.dropped:
        return np.zeros(max(line.size - 1, 0), dtype=bool)
    gone = np.sort(np.concatenate(faults.dropped))
    lo, hi = np.minimum(line[:-1], line[1:]), np.maximum(line[:-1], line[1:])
    return np.searchsorted(gone, hi) > np.searchsorted(gone, lo, side="right")


def _column_text(label: str) -> str:
    return label if label.startswith("column ") else f"column '{label}'"


def _absent_leaders(
    p: Path, c: dict[str, np.ndarray], src: dict[str, tuple[Any, str]], faults: _Faults
) -> None:
    """A ``Preceding`` naming a vehicle with no record at that frame (in its group):
    refused under ``stop``; under ``exclude`` the pair is cut there (counted once per
    stretch)."""
    n = c["vid"].size
    lead = c["leader"]
    has = lead != 0
    if not has.any():
        return
    g, vid, frame = c["group"], c["vid"], c["frame"]
    f0 = int(frame.min())
    span = int(frame.max()) - f0 + 1
    m = int(max(vid.max(), lead.max())) + 1
    key = (g.astype(np.int64) * m + vid) * span + (frame - f0)
    absent = np.zeros(n, dtype=bool)
    for lo in range(0, n, _BLOCK):  # a block of rows at a time (memory)
        sl = slice(lo, lo + _BLOCK)
        lkey = (g[sl].astype(np.int64) * m + lead[sl]) * span + (frame[sl] - f0)
        at = np.minimum(np.searchsorted(key, lkey), n - 1)
        absent[sl] = has[sl] & (key[at] != lkey)
    if not absent.any():
        return
    line = c["line"]
    if faults.stop:
        i = int(np.flatnonzero(absent)[np.argmin(line[absent])])
        raise input_error(
            p,
            f"line {int(line[i])} (vehicle {int(vid[i])}, frame {int(frame[i])}), "
            + _column_text(src["preceding"][1]),
            f"Preceding {int(lead[i])}, a vehicle with no record at frame {int(frame[i])}",
            "the id of a vehicle recorded at that frame, or 0 (on_bad_input: exclude cuts "
            "the pair there)",
            reason=Reason.LEADER_ABSENT,
        )
    if faults.dropped_keys:  # the leader's row was left out: counted as that row's fault
        gone = np.concatenate(faults.dropped_keys)
        absent &= ~np.isin(lead * 2**32 + frame, gone)
    starts = absent & ~np.r_[False, absent[:-1] & _same_record(c)]
    if starts.any():
        code = Reason.LEADER_ABSENT.value
        faults.counts[code] = faults.counts.get(code, 0) + int(starts.sum())
