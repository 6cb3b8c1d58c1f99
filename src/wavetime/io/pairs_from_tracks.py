"""Leader-follower pairs and platoons cut from a track table (NGSIM, highD).

A *track table* (:data:`wavetime.io.TRACK_COLUMNS`, from :func:`wavetime.io.read_ngsim_tracks`
or :func:`wavetime.io.read_highd`) holds every vehicle of a road section, each sample with
its lane and its leader (``leader_id``, 0 = none), on one grid ``time = frame * dt_s``. The
paper's analyses need leader-follower pairs on a common grid (section 3.1; the spacing
``d_n(t) = x_{n-1}(t) - x_n(t)`` below eq. 6), so the table is cut into *pieces*:

* A **pair piece** is a maximal run of consecutive frames of one follower where its
  ``leader_id`` is the same non-zero vehicle, the leader has a sample at that frame and both
  are in the same lane. The piece ends at the first frame where that fails: the follower's
  record ends or has a gap, the follower changes lane, its leader changes (a cut-in, or the
  leader changed lane out and the next vehicle ahead becomes the leader), its leader is
  gone (``leader_id`` 0) or has no sample, or the leader is in another lane.
* A **platoon piece** (:func:`platoons_from_tracks`) of ``K >= 3`` vehicles is a maximal run
  of consecutive frames where ``v_K`` follows ``v_{K-1}``, which follows ``v_{K-2}``, ... ,
  which follows ``v_1``, every link a valid pair at that frame, the same vehicles throughout.
* Pieces shorter than ``min_duration_s`` (``(n_samples - 1) * dt_s``) are dropped and counted;
  so are *stationary* pieces (a leader whose mean speed over the piece is below
  ``stationary_speed_mps``, a queue at a signal: no wave for eq. 4 to travel).

Each kept piece becomes one canonical run (``run, vehicle, time_s, position_m, speed_mps``,
vehicle 1 = the leader, ``time_s`` from 0 on the piece's grid), named deterministically
``{stem}_f{follower}_l{leader}_t{start_frame}`` (pairs) or
``{stem}_p{v1}-{v2}-...-{vK}_t{start_frame}`` (platoons), ``stem`` =
:func:`wavetime.io.run_name` of the source file. Nothing is interpolated: a gap cuts.

Checks (the equivalents of :func:`wavetime.io.validate_canonical` for these pieces, done at
once for all pieces): finite positions and speeds, ``0 <= speed <= max_speed_mps``, a
(vehicle, frame) at most once, and in every kept piece every follower behind its leader
(``x_leader - x_follower > -spacing_tol_m``). A failure raises the house one-line
:class:`wavetime.errors.WavetimeInputError` naming the file, the line (``_source_line``)
and the vehicles.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from ..errors import Reason, input_error
from ._shared import _DEFAULT_LIMITS, CANONICAL_COLUMNS, LINE_COLUMN, ReaderLimits, run_name
from .ngsim import TRACK_COLUMNS

__all__ = ["TrackPieces", "pairs_from_tracks", "platoons_from_tracks"]

#: why a pair piece ended (the follower's next row, see the module docstring)
END_REASONS = (
    "end_of_record",
    "gap",
    "lane_change",
    "leader_change",
    "leader_gone",
    "leader_missing",
    "leader_other_lane",
)


@dataclass(frozen=True)
class _PieceRows:
    """Where the kept pieces' canonical rows come from: no copy of them is held.

    ``pos``, ``spd`` are the track table's sorted positions and speeds, ``mat`` the row
    matrix of every chain (leader first), ``first`` and ``n`` each kept piece's first
    position in ``mat`` and its number of samples.
    """

    k: int
    dt_s: float
    pos: np.ndarray
    spd: np.ndarray
    mat: np.ndarray
    first: np.ndarray
    n: np.ndarray

    def columns(self, i: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``vehicle, time_s, position_m, speed_mps`` of kept piece ``i``, vehicle-major."""
        a, n = int(self.first[i]), int(self.n[i])
        rows = self.mat[a : a + n].T.ravel()  # the leader's n rows, then the next vehicle's
        grid = np.round(np.arange(n) * self.dt_s, 9)
        veh = np.repeat(np.arange(1, self.k + 1, dtype=np.int64), n)
        return veh, np.tile(grid, self.k), self.pos[rows], self.spd[rows]


@dataclass(frozen=True)
class TrackPieces:
    """Pieces cut from a track table.

    Attributes
    ----------
    pieces
        One row per piece, kept or not: ``run, vehicles`` (ids, leader first, ``-``-joined),
        ``leader_id, follower_id`` (the first and last vehicle), ``lane, start_frame,
        end_frame, n_samples, duration_s, kept, stationary`` (a piece long enough whose
        leader's mean speed is below ``limits.stationary_speed_mps``, a queue at a signal:
        not kept, as it carries no wave for eq. 4; ``stationary_speed_mps = 0`` keeps it),
        ``table_start, table_rows`` (the piece's rows in :attr:`table`; -1, 0 if dropped),
        ``group`` (the period/location label, for a track file of several) and for pairs
        ``ended_by`` (one of :data:`END_REASONS`).
    summary
        ``pieces, kept, dropped_short, samples_kept`` and, for pairs,
        ``ended_by_<reason>`` for every reason (all pieces); where not zero,
        ``stationary`` (stationary pieces left out), ``faults`` (``{reason code: n}`` left out
        under ``exclude``), ``zeroed_speeds``, and ``groups`` (``[{"label", "location",
        "period", "first_global_time_ms", "kept"}]``) for a file of several periods or
        locations.

    Notes
    -----
    The canonical rows are gathered from the track arrays when asked for, one piece at a
    time (:meth:`run_table`, :meth:`runs`) or all at once (:attr:`table`): a file of 10^4
    pairs makes ~10^7 canonical rows (each leader's rows repeated for its follower), which
    the ingest (:func:`wavetime.pipeline.batch.split_file`) never holds at once; measured
    by ``benchmarks/bench_ngsim.py`` (peak RSS).
    """

    pieces: pd.DataFrame
    _rows: _PieceRows = field(repr=False, compare=False)
    summary: dict[str, Any] = field(default_factory=dict)

    @cached_property
    def table(self) -> pd.DataFrame:
        """The canonical long table of all kept pieces (:data:`wavetime.io.CANONICAL_COLUMNS`),
        one run per piece, each sorted by ``vehicle`` then ``time_s``; runs in the order of
        the :attr:`pieces` rows (last vehicle's id, then start frame). ``run`` is a
        categorical of ``str`` (:meth:`run_table` gives one run with a plain ``str``
        column). Built on first use and kept."""
        rows, k = self._rows, self._rows.k
        n_out = int((k * rows.n).sum())
        pos, spd, tim = np.empty(n_out), np.empty(n_out), np.empty(n_out)
        veh = np.empty(n_out, np.int64)
        o = 0
        for i in range(rows.n.size):  # one block of k * n rows per kept piece
            m = k * int(rows.n[i])
            veh[o : o + m], tim[o : o + m], pos[o : o + m], spd[o : o + m] = rows.columns(i)
            o += m
        names = self.pieces.loc[self.pieces["kept"], "run"].to_numpy(object)
        # a categorical ``run`` (codes, not 10^7 strings: the table of 10^4 pieces stays small)
        codes = np.repeat(np.arange(rows.n.size, dtype=np.int32), k * rows.n)
        run_col = pd.Categorical.from_codes(codes, categories=pd.Index(names, dtype=str))
        del codes
        return pd.DataFrame(
            dict(zip(CANONICAL_COLUMNS, (run_col, veh, tim, pos, spd), strict=True)), copy=False
        )

    @cached_property
    def _kept_index(self) -> dict[str, int]:
        kept = self.pieces.loc[self.pieces["kept"], "run"]
        return {str(r): i for i, r in enumerate(kept)}

    def run_table(self, run: str) -> pd.DataFrame:
        """The canonical table of one kept piece, ``run`` as ``str`` (as from
        :func:`wavetime.io.validate_canonical`), index from 0; the same values as the
        piece's rows of :attr:`table`."""
        i = self._kept_index.get(run)
        if i is None:
            raise KeyError(f"no kept piece named {run!r}")
        veh, tim, pos, spd = self._rows.columns(i)
        return pd.DataFrame(  # the columns of CANONICAL_COLUMNS, in its order
            {
                "run": pd.Series([run] * veh.size, dtype=str),
                "vehicle": veh,
                "time_s": tim,
                "position_m": pos,
                "speed_mps": spd,
            },
            copy=False,
        )

    def runs(self) -> Iterator[tuple[str, pd.DataFrame]]:
        """``(run, canonical table)`` of every kept piece, in :attr:`pieces` order."""
        for run in self._kept_index:
            yield run, self.run_table(run)


class _Tracks:
    """The track table as sorted numpy arrays, with each row's leader row (``-1``: none)."""

    def __init__(self, tracks: pd.DataFrame, source: object, dt_s: float, limits: ReaderLimits):
        if not isinstance(tracks, pd.DataFrame):
            raise TypeError(f"expected a pandas DataFrame, got {type(tracks).__name__}")
        missing = [c for c in TRACK_COLUMNS if c not in tracks.columns and c != "time_s"]
        if missing:
            raise input_error(
                source,
                f"column '{missing[0]}'",
                f"no such column; the table has {list(map(str, tracks.columns))}",
                f"a track table with {', '.join(TRACK_COLUMNS)}",
                reason=Reason.MISSING_COLUMN,
            )
        t_dt = tracks.attrs.get("dt_s")
        if t_dt is not None and abs(float(t_dt) - dt_s) > limits.dt_tol_s:
            raise input_error(
                source,
                "argument 'dt_s'",
                f"dt_s = {dt_s:g} s for a track table sampled every {float(t_dt):g} s",
                f"dt_s = {float(t_dt):g} s (the track table's attrs['dt_s'])",
                reason=Reason.BAD_OPTION,
            )
        self.source = source
        vid = tracks["vehicle_id"].to_numpy(np.int64)
        frame = tracks["frame"].to_numpy(np.int64)
        leader = tracks["leader_id"].to_numpy(np.int64)
        # several recording periods or locations (read_ngsim_tracks' ``group``): each its own
        # vehicle ids, told apart inside by ``group * id_base + id``
        labels = [str(g["label"]) for g in tracks.attrs.get("groups") or []]
        self.id_base = 0
        self.labels: list[str] = []
        if "group" in tracks.columns and len(labels) > 1:
            group = tracks["group"].to_numpy(np.int64)
            self.id_base = int(max(vid.max(initial=0), leader.max(initial=0))) + 1
            self.labels = labels
            vid = group * self.id_base + vid
            leader = np.where(leader != 0, group * self.id_base + leader, 0)
        if LINE_COLUMN in tracks.columns:
            line = tracks[LINE_COLUMN].to_numpy(np.int64)
        else:
            line = np.full(len(tracks), -1, dtype=np.int64)
        order = None
        if len(vid) > 1:
            sorted_ok = (vid[1:] > vid[:-1]) | ((vid[1:] == vid[:-1]) & (frame[1:] >= frame[:-1]))
            if not sorted_ok.all():
                order = np.lexsort((frame, vid))
        cols: dict[str, np.ndarray] = {}
        for name, dtype in (
            ("lane", np.int64),
            ("position_m", np.float64),
            ("speed_mps", np.float64),
        ):
            cols[name] = tracks[name].to_numpy(dtype)
        cols["leader_id"] = leader
        if "piece_start" in tracks.columns:
            cols["piece_start"] = tracks["piece_start"].to_numpy(bool)
        if order is not None:
            vid, frame, line = vid[order], frame[order], line[order]
            cols = {k: v[order] for k, v in cols.items()}
        self.vid, self.frame, self.line = vid, frame, line
        self.lane, self.leader = cols["lane"], cols["leader_id"]
        self.pos, self.spd = cols["position_m"], cols["speed_mps"]
        self.brk = cols.get("piece_start")
        self._check_values(limits)
        self.lrow, self.state = self._link()

    def source_id(self, v: Any) -> Any:
        """The file's ``Vehicle_ID`` of internal id(s) ``v``."""
        return v % self.id_base if self.id_base else v

    def group_label(self, v: int) -> str:
        """The recording period/location of internal id ``v`` ("" for a one-group file)."""
        return self.labels[int(v) // self.id_base] if self.id_base else ""

    def where(self, i: int) -> str:
        line = int(self.line[i])
        g = self.group_label(int(self.vid[i]))
        ctx = f"vehicle {int(self.source_id(self.vid[i]))}, frame {int(self.frame[i])}" + (
            f", {g}" if g else ""
        )
        return f"line {line} ({ctx})" if line > 0 else ctx

    def _check_values(self, limits: ReaderLimits) -> None:
        for name, v in (("position_m", self.pos), ("speed_mps", self.spd)):
            bad = np.flatnonzero(~np.isfinite(v))
            if bad.size:
                i = int(bad[0])
                raise input_error(
                    self.source,
                    f"{self.where(i)}, {name}",
                    f"{v[i]}",
                    "a finite number",
                    reason=Reason.EMPTY_CELL,
                )
        bad = np.flatnonzero((self.spd < 0) | (self.spd > limits.max_speed_mps))
        if bad.size:
            i = int(bad[0])
            raise input_error(
                self.source,
                f"{self.where(i)}, speed",
                f"speed {self.spd[i]:g} m/s",
                f"0 <= speed <= max_speed_mps = {limits.max_speed_mps:g} m/s",
                reason=Reason.SPEED_TOO_HIGH,
            )
        dup = np.flatnonzero((self.vid[1:] == self.vid[:-1]) & (self.frame[1:] == self.frame[:-1]))
        if dup.size:
            i = int(dup[0]) + 1
            raise input_error(
                self.source,
                self.where(i),
                "a second sample",
                "one row per vehicle and frame",
                reason=Reason.DUPLICATE_RECORD,
            )

    def _link(self) -> tuple[np.ndarray, np.ndarray]:
        """Each row's leader row (``-1`` where none) and state (0 = valid pair, see below).

        States: 0 valid, 1 no leader (``leader_id`` 0), 2 leader without a sample at that
        frame, 3 leader in another lane.
        """
        n = self.vid.size
        if n == 0:
            return np.empty(0, np.int64), np.empty(0, np.int8)
        f0 = int(self.frame.min())
        span = int(self.frame.max()) - f0 + 1
        key = self.vid * span  # in place from here on: few full-length temporaries
        key += self.frame
        key -= f0
        lkey = self.leader * span
        lkey += self.frame
        lkey -= f0
        lrow = np.searchsorted(key, lkey)
        np.minimum(lrow, n - 1, out=lrow)
        found = key[lrow] == lkey
        del key, lkey
        found &= self.leader != 0
        state = np.full(n, 2, dtype=np.int8)
        state[self.leader == 0] = 1
        state[found] = np.where(self.lane[lrow[found]] == self.lane[found], 0, 3)
        lrow[state != 0] = -1
        # row indices fit in int32 for any file below 2^31 rows: half the memory
        return (lrow.astype(np.int32) if n < 2**31 else lrow), state


def _runs(tr: _Tracks, mat: np.ndarray) -> np.ndarray:
    """Split the chains ``mat`` (rows of the chain's vehicles, leader first) into runs.

    A run continues while the chain's vehicles and the last vehicle's lane stay the same
    and the frames are consecutive. Returns the start position of each run in ``mat``.
    """
    if mat.shape[0] == 0:
        return np.empty(0, np.int64)
    r0, r1 = mat[:-1, -1], mat[1:, -1]
    cont = (tr.frame[r1] == tr.frame[r0] + 1) & (tr.lane[r1] == tr.lane[r0])
    for j in range(mat.shape[1]):
        cont &= tr.vid[mat[1:, j]] == tr.vid[mat[:-1, j]]
        if tr.brk is not None:  # a trajectory cut where its frames are consecutive
            cont &= ~tr.brk[mat[1:, j]]
    return np.flatnonzero(np.r_[True, ~cont])


def _chains(tr: _Tracks, k: int) -> np.ndarray:
    """The row matrix (leader first) of every chain of ``k`` vehicles, by its last row."""
    rows = np.flatnonzero(tr.state == 0)
    chain = [rows.astype(tr.lrow.dtype), tr.lrow[rows]]
    for _ in range(k - 2):
        up = tr.lrow[chain[-1]]
        ok = up >= 0
        chain = [c[ok] for c in chain] + [up[ok]]
    if not chain[0].size:
        return np.empty((0, k), np.int64)
    return np.column_stack(chain[::-1])


def _build(
    tr: _Tracks,
    k: int,
    dt_s: float,
    min_duration_s: float,
    limits: ReaderLimits,
    name: Any,
    exclude: bool = False,
) -> tuple[_PieceRows, pd.DataFrame, np.ndarray, int]:
    """Cut, filter and check; returns the kept pieces' rows, the pieces, each piece's
    last row and (under ``exclude``) the stretches left out with a follower ahead of its
    leader."""
    mat = _chains(tr, k)
    tr.lrow = np.empty(0, tr.lrow.dtype)  # no longer needed; free it before the output
    n_ahead = 0
    if exclude:
        mat, n_ahead = _drop_ahead(tr, mat, limits)
    rows = mat[:, -1]
    starts = _runs(tr, mat)
    n_pieces = starts.size
    ends = np.r_[starts[1:], rows.size] - 1
    n_samp = ends - starts + 1
    duration = np.round((n_samp - 1) * dt_s, 9)
    kept = duration >= min_duration_s - limits.dt_tol_s
    start_frame = tr.frame[rows[starts]]
    internal = tr.vid[mat[starts]]
    mem_first = tr.source_id(internal)
    groups = [tr.group_label(int(m[0])) for m in internal]
    names = np.array(
        [name(m, int(f), g) for m, f, g in zip(mem_first, start_frame, groups, strict=True)],
        object,
    )
    travel = tr.pos[mat[ends, :-1]] - tr.pos[mat[starts, :-1]]  # each leader's, per piece
    with np.errstate(divide="ignore", invalid="ignore"):
        mean = travel / np.maximum(duration, 1e-12)[:, None]
    # a queue at a signal carries no wave (eq. 4): left out like a short piece, counted
    stationary = kept & (mean < limits.stationary_speed_mps).any(axis=1)
    kept &= ~stationary
    pieces = pd.DataFrame(
        {
            "run": names,
            "vehicles": ["-".join(map(str, m)) for m in mem_first],
            "leader_id": mem_first[:, 0] if n_pieces else np.empty(0, np.int64),
            "follower_id": mem_first[:, -1] if n_pieces else np.empty(0, np.int64),
            "lane": tr.lane[rows[starts]],
            "start_frame": start_frame,
            "end_frame": tr.frame[rows[ends]],
            "n_samples": n_samp,
            "duration_s": duration,
            "kept": kept,
            "stationary": stationary,
        }
    )
    if tr.labels:
        pieces.insert(1, "group", groups)
    kept_idx = np.flatnonzero(kept)
    for p in kept_idx:  # one slice per kept piece (not per frame)
        _check_spacing(tr, mat[starts[p] : ends[p] + 1], limits)
    n_k = n_samp[kept_idx]
    t_start = np.full(n_pieces, -1, dtype=np.int64)
    t_rows = np.zeros(n_pieces, dtype=np.int64)
    t_rows[kept_idx] = k * n_k
    t_start[kept_idx] = np.cumsum(k * n_k) - k * n_k
    pieces["table_start"], pieces["table_rows"] = t_start, t_rows
    rows_of = _PieceRows(k, dt_s, tr.pos, tr.spd, mat, starts[kept_idx], n_k)
    return rows_of, pieces, rows[ends], n_ahead


def _drop_ahead(tr: _Tracks, mat: np.ndarray, limits: ReaderLimits) -> tuple[np.ndarray, int]:
    """Under ``exclude``: leave out the chain rows where a follower is level with or ahead
    of its leader (the piece is cut there); returns the rows kept and the number of
    stretches left out."""
    bad = np.zeros(mat.shape[0], dtype=bool)
    for j in range(1, mat.shape[1]):
        bad |= tr.pos[mat[:, j - 1]] - tr.pos[mat[:, j]] <= -limits.spacing_tol_m
    if not bad.any():
        return mat, 0
    n_stretches = int((bad & ~np.r_[False, bad[:-1]]).sum())
    return mat[~bad], n_stretches


def _check_spacing(tr: _Tracks, kmat: np.ndarray, limits: ReaderLimits) -> None:
    """Every follower behind its leader in a piece's rows ``kmat`` (eq. 6's ``d_n > 0``)."""
    for j in range(1, kmat.shape[1]):
        lead, fol = kmat[:, j - 1], kmat[:, j]
        gap = tr.pos[lead] - tr.pos[fol]
        bad = np.flatnonzero(gap <= -limits.spacing_tol_m)
        if bad.size:
            i = int(bad[0])
            f, ld = int(fol[i]), int(lead[i])
            raise input_error(
                tr.source,
                tr.where(f),
                f"follower {int(tr.source_id(tr.vid[f]))} at position_m {tr.pos[f]:.6g} level "
                f"with or ahead of its leader {int(tr.source_id(tr.vid[ld]))} at {tr.pos[ld]:.6g} "
                f"(spacing {gap[i]:.3g} m; leader's line {int(tr.line[ld])})",
                "every follower behind its leader (positions increasing along the road)",
                reason=Reason.FOLLOWER_AHEAD,
            )


def _prepare(
    tracks: pd.DataFrame,
    dt_s: float | None,
    min_duration_s: float | None,
    source: str | Path | None,
    limits: ReaderLimits,
) -> tuple[_Tracks, float, float, str]:
    src = source if source is not None else tracks.attrs.get("source", "track table")
    dt = float(tracks.attrs.get("dt_s", limits.dt_s)) if dt_s is None else float(dt_s)
    if not (np.isfinite(dt) and dt > 0):
        raise input_error(
            src, "argument 'dt_s'", repr(dt_s), "a step > 0 s", reason=Reason.BAD_OPTION
        )
    min_d = limits.min_duration_s if min_duration_s is None else float(min_duration_s)
    if not (np.isfinite(min_d) and min_d >= 0):
        raise input_error(
            src,
            "argument 'min_duration_s'",
            repr(min_duration_s),
            "a number >= 0",
            reason=Reason.BAD_OPTION,
        )
    return _Tracks(tracks, src, dt, limits), dt, min_d, run_name(str(src))


def pairs_from_tracks(
    tracks: pd.DataFrame,
    *,
    dt_s: float | None = None,
    min_duration_s: float | None = None,
    source: str | Path | None = None,
    limits: ReaderLimits = _DEFAULT_LIMITS,
    on_bad_input: str = "stop",
) -> TrackPieces:
    """Cut a track table into leader-follower pair pieces (module docstring).

    Vectorised over all vehicles and frames (sorting and ``searchsorted``; no Python loop
    per frame or per pair except for the run names).

    Parameters
    ----------
    tracks
        A track table (:data:`wavetime.io.TRACK_COLUMNS`; ``time_s`` is not used, the grid
        is ``frame``; an optional ``_source_line`` column is cited in messages).
    dt_s
        The grid step (s); ``None`` -> ``tracks.attrs["dt_s"]`` (else ``limits.dt_s``). A
        value other than ``attrs["dt_s"]`` is an error (the readers resample, this does not).
    min_duration_s
        Pieces shorter than this (``(n_samples - 1) * dt_s``) are dropped and counted;
        ``None`` -> ``limits.min_duration_s`` (the config's ``reader.min_duration_s``).
    source
        The file named in messages and whose :func:`wavetime.io.run_name` prefixes the run
        names; ``None`` -> ``tracks.attrs["source"]``.
    limits
        ``max_speed_mps``, ``spacing_tol_m``, ``dt_tol_s`` and ``stationary_speed_mps``
        are used.
    on_bad_input
        ``"stop"``: a follower level with or ahead of its leader in a kept piece is an
        error; ``"exclude"``: those frames are left out (the piece is cut there) and
        counted (``summary["faults"]``). The track file's own faults are the reader's
        (:func:`wavetime.io.read_ngsim_tracks`).

    Returns
    -------
    TrackPieces
        ``table`` (canonical, vehicle 1 = leader, 2 = follower), ``pieces`` (with
        ``ended_by``) and ``summary``.
    """
    tr, dt, min_d, stem = _prepare(tracks, dt_s, min_duration_s, source, limits)
    exclude = _policy(on_bad_input, tr.source)

    def name(m: np.ndarray, f: int, group: str) -> str:
        return f"{_prefix(stem, group)}_f{int(m[1])}_l{int(m[0])}_t{f}"

    rows, pieces, last, n_ahead = _build(tr, 2, dt, min_d, limits, name, exclude)
    pieces["ended_by"] = _end_reasons(tr, last)
    summary = _summary(pieces, tracks, n_ahead)
    counts = pieces["ended_by"].value_counts()
    for reason in END_REASONS:
        summary[f"ended_by_{reason}"] = int(counts.get(reason, 0))
    return TrackPieces(pieces, rows, summary)


def _prefix(stem: str, group: str) -> str:
    """The run-name prefix: the file's stem, and its period/location when it has several."""
    return f"{stem}_{group}" if group else stem


def _policy(on_bad_input: str, source: object) -> bool:
    """Whether ``on_bad_input`` is ``"exclude"`` (``"stop"`` otherwise; else an error)."""
    if on_bad_input not in ("stop", "exclude"):
        raise input_error(
            source,
            "argument 'on_bad_input'",
            repr(on_bad_input),
            "'stop' or 'exclude'",
            reason=Reason.BAD_OPTION,
        )
    return on_bad_input == "exclude"


def _end_reasons(tr: _Tracks, last: np.ndarray) -> np.ndarray:
    """Why each pair piece ended, from the follower's next row (:data:`END_REASONS`)."""
    n = tr.vid.size
    nxt = np.minimum(last + 1, n - 1)
    reason = np.full(last.size, "leader_change", dtype=object)
    same_leader = tr.leader[nxt] == tr.leader[last]
    reason[same_leader & (tr.state[nxt] == 3)] = "leader_other_lane"
    reason[same_leader & (tr.state[nxt] == 2)] = "leader_missing"
    reason[tr.leader[nxt] == 0] = "leader_gone"
    reason[tr.lane[nxt] != tr.lane[last]] = "lane_change"
    reason[tr.frame[nxt] != tr.frame[last] + 1] = "gap"
    reason[(last + 1 >= n) | (tr.vid[nxt] != tr.vid[last])] = "end_of_record"
    return reason


def _summary(pieces: pd.DataFrame, tracks: pd.DataFrame, n_ahead: int) -> dict[str, Any]:
    """The pieces' counts, the stationary ones, and what the read left out (the track
    table's ``attrs``: ``faults``, ``zeroed_speeds``, ``groups``)."""
    kept = int(pieces["kept"].sum())
    out: dict[str, Any] = {
        "pieces": len(pieces),
        "kept": kept,
        "dropped_short": len(pieces) - kept - int(pieces["stationary"].sum()),
        "samples_kept": int(pieces["table_rows"].sum()),
    }
    stationary = int(pieces["stationary"].sum())
    if stationary:
        out["stationary"] = stationary
    faults = dict(tracks.attrs.get("faults") or {})
    if n_ahead:
        code = Reason.FOLLOWER_AHEAD.value
        faults[code] = faults.get(code, 0) + n_ahead
    if faults:
        out["faults"] = dict(sorted(faults.items()))
    if tracks.attrs.get("zeroed_speeds"):
        out["zeroed_speeds"] = int(tracks.attrs["zeroed_speeds"])
    groups = tracks.attrs.get("groups") or []
    if len(groups) > 1:
        by = pieces.loc[pieces["kept"], "group"].value_counts()
        out["groups"] = [
            {
                "label": g["label"],
                "location": g["location"],
                "period": g["period"],
                "first_global_time_ms": g["first_global_time_ms"],
                "kept": int(by.get(g["label"], 0)),
            }
            for g in groups
        ]
    return out


def platoons_from_tracks(
    tracks: pd.DataFrame,
    *,
    n_vehicles: int = 3,
    dt_s: float | None = None,
    min_duration_s: float | None = None,
    source: str | Path | None = None,
    limits: ReaderLimits = _DEFAULT_LIMITS,
    on_bad_input: str = "stop",
) -> TrackPieces:
    """Cut a track table into platoon pieces of ``n_vehicles`` chained vehicles.

    A platoon ``v1 -> v2 -> ... -> vK`` at a frame: every ``v_{j+1}`` forms a valid pair
    with ``v_j`` (same rules as :func:`pairs_from_tracks`). A piece is a maximal run of
    consecutive frames with the same vehicles; a longer chain yields every ``K``-vehicle
    sub-chain (so platoons may overlap). Parameters as :func:`pairs_from_tracks`.

    Parameters
    ----------
    n_vehicles
        ``K >= 3``, the platoon's size (2 would be :func:`pairs_from_tracks`).

    Returns
    -------
    TrackPieces
        ``table`` with vehicles ``1..K`` per run (1 = the platoon's leader), ``pieces``
        (no ``ended_by``), ``summary``.
    """
    if isinstance(n_vehicles, bool) or int(n_vehicles) != n_vehicles or n_vehicles < 3:
        raise input_error(
            "platoons_from_tracks",
            "argument 'n_vehicles'",
            repr(n_vehicles),
            "an integer >= 3",
            reason=Reason.BAD_OPTION,
        )
    tr, dt, min_d, stem = _prepare(tracks, dt_s, min_duration_s, source, limits)
    exclude = _policy(on_bad_input, tr.source)

    def name(m: np.ndarray, f: int, group: str) -> str:
        return f"{_prefix(stem, group)}_p{'-'.join(str(int(v)) for v in m)}_t{f}"

    rows, pieces, _, n_ahead = _build(tr, int(n_vehicles), dt, min_d, limits, name, exclude)
    return TrackPieces(pieces, rows, _summary(pieces, tracks, n_ahead))
