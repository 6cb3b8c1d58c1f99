"""Reader of highD drone trajectories (``{id}_tracks.csv`` + ``{id}_tracksMeta.csv``).

highD (Krajewski et al. 2018) records German motorway sections at 25 Hz; per recording a
``{id}_tracks.csv`` (one row per vehicle and frame: ``frame, id, x, y, width, height,
xVelocity, yVelocity, ..., precedingId, followingId, ..., laneId``) and a
``{id}_tracksMeta.csv`` (one row per vehicle: ``id, width, height, initialFrame,
finalFrame, numFrames, class, drivingDirection, ...``). ``x, y`` are the upper-left corner
of the vehicle's bounding box in metres, ``x`` along the road; ``width`` is the box's
extent along ``x`` (the vehicle's length). ``drivingDirection`` 1 drives towards decreasing
``x`` (the upper lanes), 2 towards increasing ``x``.

:func:`read_highd` returns a *track table* (:data:`wavetime.io.TRACK_COLUMNS`) on the
analysis grid, ready for :func:`wavetime.io.pairs_from_tracks`:

* **Position along the travel direction** of the *front bumper* (as NGSIM's ``Local_Y``):
  ``x + width`` for direction 2, ``-x`` for direction 1 (whose front is the box's left
  edge ``x``); **speed** ``xVelocity`` for direction 2, ``-xVelocity`` for direction 1.
  Both directions thus have positions increasing along travel; vehicles of the two
  directions are never paired (they have different ``laneId``).
* **Resampling** from the original frames ``t = frame / frame_rate_hz`` (25 Hz, step
  ``h = 0.04 s``) to the grid ``t = k * dt_s`` (0.1 s by default, section 3.1), common to
  all vehicles of the recording: for every vehicle, the grid points inside its record
  ``[first frame, last frame]``; position and speed are linearly interpolated between the
  two original frames around the grid point. For a trajectory with ``|x''| <= a`` the
  position error is at most ``a h^2 / 8`` (0.4 mm for ``a = 2 m/s^2``) and a speed that
  is linear in time is reproduced exactly. Grid points that fall between two frames
  that are not consecutive (a hole in a record, absent from the published files) are
  left out, so a pair is cut there rather than bridged.
* **Leader and lane** (``precedingId``, ``laneId``) are taken at the *nearest* original
  frame, ties (a grid point exactly half-way, e.g. ``t = 0.5 s`` between frames 12 and
  13) going to the earlier frame: they are piecewise constant, never interpolated.
* ``frame`` is the grid index ``k``; ``time_s = (k - first k of the recording) * dt_s``;
  ``_source_line`` is the line of the nearest original frame in the tracks file.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ..errors import Reason, input_error
from ._shared import (
    _DEFAULT_LIMITS,
    LINE_COLUMN,
    ReaderLimits,
    _closest,
    _finite,
    _not_utf8_error,
    _numeric,
    _parser_error,
    _where,
)
from .ngsim import TRACK_COLUMNS

__all__ = ["read_highd", "HIGHD_FRAME_RATE_HZ"]

HIGHD_FRAME_RATE_HZ = 25.0
_TRACK_COLS = ("frame", "id", "x", "width", "xVelocity", "precedingId", "laneId")
_META_COLS = ("id", "drivingDirection")


def _read_csv(p: Path, required: Sequence[str], expected: str) -> tuple[pd.DataFrame, np.ndarray]:
    """The ``required`` columns of a highD CSV (named in its header) and each row's line."""
    try:
        header = pd.read_csv(p, nrows=0, encoding="utf-8-sig")
    except FileNotFoundError:
        raise input_error(p, "file", "no such file", expected, reason=Reason.FILE) from None
    except pd.errors.EmptyDataError:
        raise input_error(p, "file", "an empty file", expected, reason=Reason.FILE) from None
    except (pd.errors.ParserError, UnicodeDecodeError) as exc:
        raise input_error(
            p, "line 1", f"an unreadable header ({exc})", expected, reason=Reason.LAYOUT
        ) from None
    names = [str(c) for c in header.columns]
    for name in required:
        if name not in names:
            near = _closest(name, names)
            hint = f"; closest header column '{near}' (misspelt?)" if near else ""
            raise input_error(
                p,
                f"column '{name}'",
                f"no such column{hint}; header has {names}",
                f"a column '{name}' ({expected})",
                reason=Reason.MISSING_COLUMN,
            )
    try:
        df = pd.read_csv(p, usecols=list(required), encoding="utf-8-sig")
    except pd.errors.ParserError as exc:
        raise _parser_error(p, exc, expected) from None
    except UnicodeDecodeError as exc:
        raise _not_utf8_error(p, exc) from None
    if df.empty:
        raise input_error(
            p, "line 1", "a header row only, no data rows", expected, reason=Reason.LAYOUT
        )
    return df, np.arange(len(df), dtype=np.int64) + 2


def _numbers(
    p: Path, df: pd.DataFrame, lines: np.ndarray, integer: Sequence[str]
) -> dict[str, np.ndarray]:
    out = {}
    for col in df.columns:
        v = _numeric(p, df[col], str(col), lines)
        _finite(p, v, str(col), lines)
        if col in integer:
            bad = np.flatnonzero(v != np.round(v))
            if bad.size:
                i = int(bad[0])
                raise input_error(
                    p,
                    _where(lines, i, column=str(col)),
                    f"{v[i]:g}",
                    "an integer",
                    reason=Reason.BAD_VALUE,
                )
        out[str(col)] = v
    return out


def read_highd(
    tracks_path: str | Path,
    meta_path: str | Path | None = None,
    *,
    dt_s: float = 0.1,
    frame_rate_hz: float = HIGHD_FRAME_RATE_HZ,
    lanes: Sequence[int] | None = None,
    limits: ReaderLimits = _DEFAULT_LIMITS,
) -> pd.DataFrame:
    """Read a highD recording as a track table on the ``dt_s`` grid (module docstring).

    Parameters
    ----------
    tracks_path
        ``{id}_tracks.csv``; needs ``frame, id, x, width, xVelocity, precedingId, laneId``.
    meta_path
        ``{id}_tracksMeta.csv`` (``id, drivingDirection``); ``None`` -> the tracks file's
        name with ``_tracks`` replaced by ``_tracksMeta``.
    dt_s
        The analysis grid step (s), 0.1 s in the paper (section 3.1).
    frame_rate_hz
        The recording's frame rate (25 Hz for every highD recording, also given in
        ``{id}_recordingMeta.csv``).
    lanes
        Keep only samples in these ``laneId`` values.
    limits
        ``max_speed_mps`` is checked on the original frames.

    Returns
    -------
    pandas.DataFrame
        :data:`wavetime.io.TRACK_COLUMNS` and ``_source_line``, sorted by ``vehicle_id,
        frame``; ``attrs``: ``dt_s``, ``source`` (the tracks path), ``frame_rate_hz``.

    Raises
    ------
    WavetimeInputError
        A missing file or column, a non-numeric or non-finite cell, a non-integer id or
        frame, a (vehicle, frame) twice, a vehicle missing from the meta file, a
        ``drivingDirection`` other than 1 or 2, a speed below 0 or above ``max_speed_mps``
        along the driving direction; each naming the file, line and column.
    """
    p = Path(tracks_path)
    m = Path(meta_path) if meta_path is not None else _meta_of(p)
    dt = float(dt_s)
    fps = float(frame_rate_hz)
    if not (np.isfinite(dt) and dt > 0 and np.isfinite(fps) and fps > 0):
        raise input_error(
            p,
            "arguments",
            f"dt_s={dt_s!r}, frame_rate_hz={frame_rate_hz!r}",
            "> 0",
            reason=Reason.BAD_OPTION,
        )
    df, lines = _read_csv(p, _TRACK_COLS, "a highD tracks file")
    v = _numbers(p, df, lines, ("frame", "id", "precedingId", "laneId"))
    del df
    meta, mlines = _read_csv(m, _META_COLS, "a highD tracksMeta file")
    mv = _numbers(m, meta, mlines, _META_COLS)
    vid = v["id"].astype(np.int64)
    direction = _directions(p, m, vid, lines, mv, mlines)
    sign = np.where(direction == 1, -1.0, 1.0)
    front = np.where(direction == 1, -v["x"], v["x"] + v["width"])
    speed = sign * v["xVelocity"]
    _check_speed(p, speed, lines, limits)
    frame = v["frame"].astype(np.int64)
    order = np.lexsort((frame, vid))
    vid, frame, front, speed = vid[order], frame[order], front[order], speed[order]
    lead = v["precedingId"].astype(np.int64)[order]
    lane = v["laneId"].astype(np.int64)[order]
    lines = lines[order]
    dup = np.flatnonzero((vid[1:] == vid[:-1]) & (frame[1:] == frame[:-1]))
    if dup.size:
        i = int(dup[0])
        raise input_error(
            p,
            f"line {int(lines[i + 1])}",
            f"vehicle {int(vid[i])} at frame {int(frame[i])} again (also line {int(lines[i])})",
            "one row per vehicle and frame",
            reason=Reason.DUPLICATE_RECORD,
        )
    out = _resample(vid, frame, front, speed, lead, lane, lines, dt, fps)
    if lanes is not None:
        wanted = [int(x) for x in lanes]
        present = sorted(int(x) for x in np.unique(lane))
        absent = [x for x in wanted if x not in present]
        if absent:
            raise input_error(
                p,
                "column 'laneId'",
                f"no rows in lane(s) {absent} (lanes present: {present})",
                f"rows in lanes {wanted}",
                reason=Reason.BAD_OPTION,
            )
        out = out.loc[out["lane"].isin(wanted)].reset_index(drop=True)
    out.attrs.update(dt_s=dt, source=str(p), frame_rate_hz=fps)
    return out


def _meta_of(p: Path) -> Path:
    name = p.name
    if "_tracks" not in name:
        raise input_error(
            p,
            "file name",
            f"{name!r} without '_tracks'",
            "{id}_tracks.csv, or give meta_path",
            reason=Reason.LAYOUT,
        )
    i = name.rindex("_tracks")
    return p.with_name(name[:i] + "_tracksMeta" + name[i + len("_tracks") :])


def _directions(
    p: Path,
    m: Path,
    vid: np.ndarray,
    lines: np.ndarray,
    mv: dict[str, np.ndarray],
    mlines: np.ndarray,
) -> np.ndarray:
    """``drivingDirection`` of every tracks row, from the meta file."""
    mid = mv["id"].astype(np.int64)
    mdir = mv["drivingDirection"].astype(np.int64)
    bad = np.flatnonzero((mdir != 1) & (mdir != 2))
    if bad.size:
        i = int(bad[0])
        raise input_error(
            m,
            _where(mlines, i, column="drivingDirection"),
            f"{mdir[i]}",
            "1 or 2",
            reason=Reason.BAD_VALUE,
        )
    o = np.argsort(mid, kind="stable")
    mid_s, mdir_s = mid[o], mdir[o]
    rep = np.flatnonzero(mid_s[1:] == mid_s[:-1])
    if rep.size:
        raise input_error(
            m,
            "column 'id'",
            f"vehicle {int(mid_s[rep[0]])} twice",
            "one row per vehicle",
            reason=Reason.DUPLICATE_RECORD,
        )
    j = np.minimum(np.searchsorted(mid_s, vid), mid_s.size - 1)
    missing = np.flatnonzero(mid_s[j] != vid)
    if missing.size:
        i = int(missing[0])
        raise input_error(
            p,
            _where(lines, i, column="id"),
            f"vehicle {int(vid[i])}, absent from {m.name}",
            "every vehicle of the tracks file in its tracksMeta file",
            reason=Reason.LAYOUT,
        )
    return mdir_s[j]


def _check_speed(p: Path, speed: np.ndarray, lines: np.ndarray, limits: ReaderLimits) -> None:
    bad = np.flatnonzero((speed < 0) | (speed > limits.max_speed_mps))
    if bad.size:
        i = int(bad[0])
        raise input_error(
            p,
            _where(lines, i, column="xVelocity"),
            f"a speed of {speed[i]:g} m/s along the driving direction",
            f"0 <= speed <= max_speed_mps = {limits.max_speed_mps:g} m/s "
            "(xVelocity < 0 for drivingDirection 1, > 0 for 2)",
            reason=Reason.SPEED_TOO_HIGH,
        )


def _resample(
    vid: np.ndarray,
    frame: np.ndarray,
    front: np.ndarray,
    speed: np.ndarray,
    lead: np.ndarray,
    lane: np.ndarray,
    lines: np.ndarray,
    dt: float,
    fps: float,
) -> pd.DataFrame:
    """Linear interpolation onto ``t = k dt`` inside each record; ids at the nearest frame."""
    cols: dict[str, Any]
    if vid.size == 0:
        cols = {c: np.empty(0, np.int64) for c in ("vehicle_id", "lane", "frame", "leader_id")}
        cols.update(time_s=np.empty(0), position_m=np.empty(0), speed_mps=np.empty(0))
        cols[LINE_COLUMN] = np.empty(0, np.int64)
        return pd.DataFrame(cols).loc[:, [*_ORDER]]
    ratio = dt * fps  # original frames per grid step
    starts = np.flatnonzero(np.r_[True, vid[1:] != vid[:-1]])
    ends = np.r_[starts[1:], vid.size] - 1
    k_lo = np.ceil(np.round(frame[starts] / ratio, 9)).astype(np.int64)
    k_hi = np.floor(np.round(frame[ends] / ratio, 9)).astype(np.int64)
    n_k = np.maximum(k_hi - k_lo + 1, 0)
    veh = np.repeat(np.arange(starts.size), n_k)
    k = np.repeat(k_lo, n_k) + (np.arange(int(n_k.sum())) - np.repeat(np.cumsum(n_k) - n_k, n_k))
    fe = np.round(k * ratio, 9)  # the grid point in original frame units
    # rows sorted by (vehicle, frame): search a composite key, one vehicle after another
    span = float(frame.max() - frame.min() + 2)
    rank = np.repeat(np.arange(starts.size), ends - starts + 1)
    rkey = rank * span + (frame - frame.min())
    gkey = veh * span + (fe - frame.min())
    j = np.searchsorted(rkey, gkey, side="right") - 1  # last row with frame <= fe
    lam = np.round(fe - frame[j], 9)
    exact = lam == 0
    j1 = np.where(exact, j, np.minimum(j + 1, vid.size - 1))
    keep = exact | (frame[j1] - frame[j] == 1)
    j, j1, lam, k = j[keep], j1[keep], lam[keep], k[keep]
    pos = (1.0 - lam) * front[j] + lam * front[j1]
    spd = (1.0 - lam) * speed[j] + lam * speed[j1]
    near = np.where(lam <= 0.5, j, j1)  # nearest original frame, ties to the earlier
    k0 = int(k.min()) if k.size else 0
    out = pd.DataFrame(
        {
            "vehicle_id": vid[j],
            "lane": lane[near],
            "frame": k,
            "time_s": np.round((k - k0) * dt, 9),
            "position_m": pos,
            "speed_mps": spd,
            "leader_id": lead[near],
            LINE_COLUMN: lines[near],
        },
        copy=False,
    )
    return out.loc[:, [*_ORDER]]


_ORDER = (*TRACK_COLUMNS, LINE_COLUMN)
