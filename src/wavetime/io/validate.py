"""The canonical-table validator every reader ends with (:func:`validate_canonical`)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

from ..errors import Reason, input_error
from ._cuts import _check_motion, _grid_cuts, stationary_pairs
from ._shared import (
    _DEFAULT_LIMITS,
    CANONICAL_COLUMNS,
    LINE_COLUMN,
    ReaderLimits,
    _finite,
    _numeric,
    _require_columns,
    _where,
)


def validate_canonical(
    df: pd.DataFrame,
    source: object,
    limits: ReaderLimits = _DEFAULT_LIMITS,
    split_at_jumps: bool = False,
    cuts: np.ndarray | None = None,
    keep_pieces: str = "longest",
    *,
    split_at_gaps: bool = False,
    source_vehicles: Sequence[int] | None = None,
) -> pd.DataFrame:
    """Check a candidate canonical table and return it sorted, gap-filled and typed.

    The single validator every reader ends with. The checks, in order (one ``_check_*``
    function each): no rows; a required column missing or misspelt (closest name
    suggested); an empty or a second ``run`` value; non-numeric cells and NaN/inf
    (``vehicle`` first, then ``time_s``, ``position_m``, ``speed_mps``), a vehicle that
    is not an integer ``>= 1``; fewer than ``min_vehicles`` vehicles; vehicles not
    ``1..N`` without holes; negative speed or speed above ``max_speed_mps``; per vehicle,
    in source order: time going backwards, duplicate timestamps, a median step other than
    ``dt_s`` (0.2 s or 0.04 s sampling), a step that is not a whole multiple of ``dt_s``,
    a time off the run's grid, a gap longer than ``max_gap_s``; vehicles not sharing one
    grid (different first/last sample); a run shorter than ``min_duration_s``; a vehicle
    moving backwards by more than ``max_backward_m`` in one step, or a *position jump* (a
    position change that the recorded speeds cannot explain, by more than
    ``max_step_error_m`` in one step); a follower level with or ahead of its leader.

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
    split_at_jumps
        Instead of raising on a backward move or a position jump, cut the run there (all
        vehicles at the same step) and keep its longest piece, if it lasts at least
        ``min_duration_s``; the cut is recorded in ``attrs["split"]``. One canonical table
        holds one continuous series per pair, so the shorter pieces are left out (counted
        in ``attrs["split"]["pieces_s"]``).
    cuts
        Optional boolean array, one per input row: ``True`` cuts the run *before* that
        row's time step (e.g. the pairs reader's leader changes). Implies the split
        behaviour for those steps.
    keep_pieces
        ``"longest"`` (default): a cut run keeps its longest piece (above). ``"all"``: every
        piece of at least ``min_duration_s`` is kept as its own run, named
        ``{run}_t{k}`` with ``k`` the piece's first step on the run's grid (its first sample
        at ``k * dt_s`` after the run's); each piece's ``time_s`` starts at 0, and its
        spacing is checked on its own. A run that is not cut keeps its name. The record
        ``attrs["split"]`` then has ``kept_s`` per kept piece and the piece ``runs``.
    split_at_gaps
        Instead of raising on a gap longer than ``max_gap_s``, cut the run around it: the
        samples inside the gap are left out for every vehicle and every piece of at least
        ``min_duration_s`` is kept as its own run, named as with ``keep_pieces="all"``
        (``attrs["split"]["n_gaps"]`` counts the gaps). Vehicles that start late or end
        early are then cut to the stretch all of them share.
    source_vehicles
        The source file's number of each vehicle ``1..N`` (e.g. the OpenACC suffixes of a
        ``vehicles=`` selection): messages name the file's numbers, not the platoon
        positions.

    Returns
    -------
    pandas.DataFrame
        Exactly :data:`CANONICAL_COLUMNS`, dtypes ``str, int64, float64, float64,
        float64``, sorted by ``vehicle`` then ``time_s`` (with ``keep_pieces="all"``, by
        piece, then vehicle and ``time_s``); ``time_s = k * dt_s`` from 0
        at the run's first sample (paper: ``t = m dt``, section 3.1); gaps up to
        ``max_gap_s`` linearly interpolated (their count in ``attrs["filled_samples"]``).
        ``attrs["zeroed_speeds"]``: small negative speeds set to 0
        (``limits.negative_speed_tol_mps``); ``attrs["stationary_pairs"]``: the stationary
        pairs of each kept run (:func:`wavetime.io._cuts.stationary_pairs`).

    Raises
    ------
    WavetimeInputError
        Naming ``source``, the line (or vehicle and time) or column, found and expected.
    """
    if not isinstance(df, pd.DataFrame):
        raise TypeError(f"validate_canonical expects a pandas DataFrame, got {type(df).__name__}")
    if len(df) == 0:
        raise input_error(
            source,
            "data",
            "no data rows",
            "one row per vehicle and time step",
            reason=Reason.LAYOUT,
        )
    if keep_pieces not in ("longest", "all"):
        raise input_error(
            source,
            "option 'keep_pieces'",
            repr(keep_pieces),
            "'longest' or 'all'",
            reason=Reason.BAD_OPTION,
        )
    _require_columns(source, list(df.columns), CANONICAL_COLUMNS)
    work = df.reset_index(drop=True)
    lines = _source_lines(work)
    run = _check_run(work, source, lines)
    vehicle, time, position, speed = _check_numbers(work, source, lines)
    speed = speed.copy()  # small negative speeds are set to 0 below
    ids = np.unique(vehicle)
    _check_vehicles(ids, source, limits)
    labels = _labels(ids, source_vehicles, source)
    zeroed = _check_speed(speed, vehicle, time, source, lines, limits, labels)
    t0 = float(time.min())
    per_vehicle: dict[int, _VehicleSamples] = {}
    gaps: list[tuple[int, int]] = []
    for v in ids:
        rows = np.flatnonzero(vehicle == v)
        m, long_gaps = _check_vehicle_time(
            time, rows, labels[int(v) - 1], t0, source, lines, limits, split_at_gaps
        )
        gaps += long_gaps
        per_vehicle[int(v)] = (m, position[rows], speed[rows], rows)
    ref = _check_common_span(per_vehicle, t0, source, limits, labels, split_at_gaps)
    pos_grid, spd_grid, line_grid, present = _fill_grid(per_vehicle, ids, ref, lines)
    n_steps = ref[1] - ref[0] + 1
    holes = _holes(gaps, ref)
    given_cuts = _grid_cuts(cuts, vehicle, time, t0, ref, limits)
    if not split_at_jumps and given_cuts.size == 0 and not holes:
        # the follower-ahead check first, as before the motion check existed
        times = np.round(np.arange(n_steps) * limits.dt_s, 9)
        _check_spacing(pos_grid, line_grid, times, run, source, limits, labels)
    pieces, split = _check_motion(
        pos_grid,
        spd_grid,
        line_grid,
        labels,
        given_cuts,
        source,
        limits,
        split_at_jumps,
        t0,
        holes,
    )
    every_piece = keep_pieces == "all" or split_at_gaps
    if not every_piece or split is None:
        pieces, names = pieces[:1], [run]
    else:
        pieces = sorted(pieces)
        names = [f"{run}_t{lo}" for lo, _ in pieces]
    frames = [
        _piece_table(name, ids, (pos_grid, spd_grid, line_grid), lo, hi, source, limits, labels)
        for name, (lo, hi) in zip(names, pieces, strict=True)
    ]
    out = frames[0] if len(frames) == 1 else pd.concat(frames, ignore_index=True)
    dt = limits.dt_s
    if every_piece and split is not None:
        split["kept_s"] = [[round(lo * dt, 9), round((hi - 1) * dt, 9)] for lo, hi in pieces]
        split["runs"] = names
    out.attrs["filled_samples"] = int(sum(int((~present[:, lo:hi]).sum()) for lo, hi in pieces))
    if zeroed:
        out.attrs["zeroed_speeds"] = zeroed
    stationary = [
        {"run": name, **pair}
        for name, (lo, hi) in zip(names, pieces, strict=True)
        for pair in stationary_pairs(pos_grid[:, lo:hi], dt, labels, limits)
    ]
    if stationary:
        out.attrs["stationary_pairs"] = stationary
    if split is not None:
        out.attrs["split"] = split
    return out


def _labels(ids: np.ndarray, source_vehicles: Sequence[int] | None, source: object) -> list[int]:
    """The source file's number of each vehicle ``1..N`` (messages name these)."""
    if source_vehicles is None:
        return [int(v) for v in ids]
    labels = [int(v) for v in source_vehicles]
    if len(labels) != len(ids):
        raise input_error(
            source,
            "argument 'source_vehicles'",
            f"{labels}",
            f"one source number per vehicle 1..{len(ids)}",
            reason=Reason.BAD_OPTION,
        )
    return labels


def _holes(gaps: Sequence[tuple[int, int]], ref: tuple[int, int]) -> list[tuple[int, int]]:
    """The long gaps ``(a, b)`` (absolute grid indices of the samples around them) as
    merged holes on the run's grid (relative to ``ref[0]``), inside the run."""
    out: list[tuple[int, int]] = []
    for a, b in sorted(gaps):
        a, b = max(a, ref[0]) - ref[0], min(b, ref[1]) - ref[0]
        if b - a < 2:
            continue
        if out and a <= out[-1][1]:
            out[-1] = (out[-1][0], max(out[-1][1], b))
        else:
            out.append((a, b))
    return out


def _piece_table(
    run: str,
    ids: np.ndarray,
    grids: tuple[np.ndarray, np.ndarray, np.ndarray],
    lo: int,
    hi: int,
    source: object,
    limits: ReaderLimits,
    labels: Sequence[int],
) -> pd.DataFrame:
    """The canonical table of the grid steps ``[lo, hi)`` of the (position, speed, source
    line) grids, named ``run``, its spacing checked."""
    pos, spd, line = (g[:, lo:hi] for g in grids)
    n_steps = hi - lo
    times = np.round(np.arange(n_steps) * limits.dt_s, 9)
    _check_spacing(pos, line, times, run, source, limits, labels)
    n_veh = len(ids)
    return pd.DataFrame(
        {
            "run": pd.Series([run] * (n_veh * n_steps), dtype=str),
            "vehicle": np.repeat(ids, n_steps).astype(np.int64),
            "time_s": np.tile(times, n_veh),
            "position_m": pos.ravel(),
            "speed_mps": spd.ravel(),
        }
    )


#: one vehicle's samples: grid index ``m`` (time = t0 + m dt), position, speed, source rows
_VehicleSamples = tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]


def _source_lines(work: pd.DataFrame) -> np.ndarray | None:
    """The 1-based source line of each row (``-1`` where unknown), or None without them."""
    if LINE_COLUMN not in work.columns:
        return None
    return pd.to_numeric(work[LINE_COLUMN], errors="coerce").fillna(-1).to_numpy(dtype=np.int64)


def _check_run(work: pd.DataFrame, source: object, lines: np.ndarray | None) -> str:
    """The run's name; an empty run name or a second run is an error."""
    run_raw = work["run"]
    run_text = run_raw.astype(str).str.strip()
    missing_run = np.flatnonzero((run_raw.isna() | (run_text == "")).to_numpy())
    if missing_run.size:
        raise input_error(
            source,
            _where(lines, int(missing_run[0]), column="run"),
            "an empty run name",
            "a run identifier",
            reason=Reason.EMPTY_CELL,
        )
    run_values = pd.unique(run_text)
    if len(run_values) > 1:
        i = int(np.flatnonzero((run_text != run_values[0]).to_numpy())[0])
        raise input_error(
            source,
            _where(lines, i, column="run"),
            f"a second run {run_values[1]!r} (the first rows are run {run_values[0]!r})",
            "one run per file (split the file by run)",
            reason=Reason.LAYOUT,
        )
    return str(run_values[0])


def _check_numbers(
    work: pd.DataFrame, source: object, lines: np.ndarray | None
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``vehicle`` (int64, each >= 1), ``time_s``, ``position_m``, ``speed_mps``: all finite."""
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
            reason=Reason.BAD_VALUE,
        )
    time = _numeric(source, work["time_s"], "time_s", lines)
    position = _numeric(source, work["position_m"], "position_m", lines)
    speed = _numeric(source, work["speed_mps"], "speed_mps", lines)
    for name, values in (("time_s", time), ("position_m", position), ("speed_mps", speed)):
        _finite(source, values, name, lines)
    return vehicle.astype(np.int64), time, position, speed


def _check_vehicles(ids: np.ndarray, source: object, limits: ReaderLimits) -> None:
    """At least ``min_vehicles`` vehicles, numbered ``1..N`` without holes."""
    if len(ids) < limits.min_vehicles:
        raise input_error(
            source,
            "column 'vehicle'",
            f"only {len(ids)} vehicle(s) ({', '.join(map(str, ids))})",
            f"at least min_vehicles = {limits.min_vehicles} "
            "(a leader, vehicle 1, and its follower(s))",
            reason=Reason.TOO_FEW_VEHICLES,
        )
    if not np.array_equal(ids, np.arange(1, len(ids) + 1)):
        raise input_error(
            source,
            "column 'vehicle'",
            f"vehicles {ids.tolist()}",
            f"platoon positions 1..{len(ids)} without holes "
            "(1 = leader; a follower's leader is vehicle - 1)",
            reason=Reason.VEHICLE_MISSING,
        )


def _check_speed(
    speed: np.ndarray,
    vehicle: np.ndarray,
    time: np.ndarray,
    source: object,
    lines: np.ndarray | None,
    limits: ReaderLimits,
    labels: Sequence[int],
) -> int:
    """``-negative_speed_tol_mps <= speed <= max_speed_mps``; speeds in
    ``[-negative_speed_tol_mps, 0)`` are set to 0 in place (GNSS noise at standstill).
    Returns how many were."""
    tol = limits.negative_speed_tol_mps
    neg = np.flatnonzero(speed < -tol)
    if neg.size:
        i = int(neg[0])
        raise input_error(
            source,
            _where(lines, i, labels[int(vehicle[i]) - 1], time[i], "speed_mps"),
            f"a negative speed {speed[i]:g} m/s",
            f"speed >= 0 m/s (speeds down to -negative_speed_tol_mps = {-tol:g} m/s are "
            "GNSS noise at standstill and are set to 0)",
            reason=Reason.NEGATIVE_SPEED,
        )
    small = speed < 0
    zeroed = int(small.sum())
    speed[small] = 0.0
    fast = np.flatnonzero(speed > limits.max_speed_mps)
    if fast.size:
        i = int(fast[0])
        raise input_error(
            source,
            _where(lines, i, labels[int(vehicle[i]) - 1], time[i], "speed_mps"),
            f"speed {speed[i]:g} m/s",
            f"speed <= max_speed_mps = {limits.max_speed_mps:g} m/s (is it km/h or ft/s?)",
            reason=Reason.SPEED_TOO_HIGH,
        )
    return zeroed


def _check_vehicle_time(
    time: np.ndarray,
    rows: np.ndarray,
    v: int,
    t0: float,
    source: object,
    lines: np.ndarray | None,
    limits: ReaderLimits,
    split_at_gaps: bool = False,
) -> tuple[np.ndarray, list[tuple[int, int]]]:
    """Check one vehicle's times (rows ``rows``, in source order); return its grid index.

    In order: time going backwards, a duplicate timestamp, a median step other than
    ``dt_s``, a step that is not a whole multiple of ``dt_s``, a time off the run's grid
    ``t0 + k dt_s``, a gap longer than ``max_gap_s``. Returns ``m`` (int64) with
    ``time = t0 + m * dt_s``.
    """
    dt, tol = limits.dt_s, limits.dt_tol_s
    t = time[rows]
    d = np.diff(t)

    def at(k: int) -> str:
        return _where(lines, int(rows[k]), v, time[rows[k]], "time_s")

    def line_of(k: int) -> str:
        r = int(rows[k])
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
            reason=Reason.TIME_ORDER,
        )
    dup = np.flatnonzero(np.abs(d) <= tol)
    if dup.size:
        k = int(dup[0])
        raise input_error(
            source,
            at(k + 1),
            f"a duplicate timestamp {t[k + 1]:.6g} s (also on {line_of(k)})",
            "one sample per vehicle and time step",
            reason=Reason.TIME_ORDER,
        )
    if d.size:
        med = float(np.median(d))
        if abs(med - dt) > tol:
            raise input_error(
                source,
                f"column 'time_s', vehicle {v}",
                f"a sampling step of {med:.6g} s (median of {d.size} steps)",
                f"dt_s = {dt:g} s (resample the data first, or set dt_s)",
                reason=Reason.SAMPLING_STEP,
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
                reason=Reason.SAMPLING_STEP,
            )
    m = np.rint((t - t0) / dt)
    off_grid = np.flatnonzero(np.abs(t - t0 - m * dt) > tol)
    if off_grid.size:
        k = int(off_grid[0])
        raise input_error(
            source,
            at(k),
            f"time_s {t[k]:.6g} off the run's grid {t0:.6g} + k * {dt:g} s "
            f"by {t[k] - t0 - m[k] * dt:+.3g} s",
            f"all samples of all vehicles on one grid of step dt_s = {dt:g} s "
            f"(tolerance {tol:g} s)",
            reason=Reason.SAMPLING_STEP,
        )
    dm = np.diff(m)
    big = np.flatnonzero(dm * dt > limits.max_gap_s + tol)
    if split_at_gaps:
        gaps = [(int(m[k]), int(m[k + 1])) for k in big]
        return m.astype(np.int64), gaps
    if big.size:
        k = int(big[0])
        raise input_error(
            source,
            at(k + 1),
            f"a gap of {dm[k] * dt:.6g} s ({int(dm[k]) - 1} missing samples) "
            f"after time_s {t[k]:.6g} ({line_of(k)})",
            f"gaps of at most max_gap_s = {limits.max_gap_s:g} s "
            "(shorter gaps are filled by linear interpolation; "
            "datasets.<name>.reader: {split_at_gaps: true} cuts the run there and keeps "
            "every piece of at least min_duration_s)",
            reason=Reason.GAP_TOO_LONG,
        )
    return m.astype(np.int64), []


def _check_common_span(
    per_vehicle: dict[int, _VehicleSamples],
    t0: float,
    source: object,
    limits: ReaderLimits,
    labels: Sequence[int],
    split_at_gaps: bool = False,
) -> tuple[int, int]:
    """Every vehicle spans vehicle 1's first to last sample, at least ``min_duration_s``
    (with ``split_at_gaps``: the stretch all vehicles share).

    Returns the (first, last) grid index of the run.
    """
    dt, tol = limits.dt_s, limits.dt_tol_s
    spans = {v: (int(m[0]), int(m[-1])) for v, (m, _, _, _) in per_vehicle.items()}
    ref = spans[1]
    if split_at_gaps:
        ref = (max(s[0] for s in spans.values()), min(s[1] for s in spans.values()))
        spans = {}
    for v, span in spans.items():
        if span != ref:
            raise input_error(
                source,
                "column 'time_s'",
                f"vehicle {labels[v - 1]} spans time_s {span[0] * dt + t0:.6g} to "
                f"{span[1] * dt + t0:.6g} s but vehicle {labels[0]} spans "
                f"{ref[0] * dt + t0:.6g} to {ref[1] * dt + t0:.6g} s",
                "all vehicles of a run on the same time grid (same first and last sample)",
                reason=Reason.VEHICLE_MISSING,
            )
    n_steps = max(ref[1] - ref[0] + 1, 0)
    duration = max(n_steps - 1, 0) * dt
    if duration < limits.min_duration_s - tol:
        raise input_error(
            source,
            "column 'time_s'",
            f"a run of {duration:.6g} s ({n_steps} samples)",
            f"at least min_duration_s = {limits.min_duration_s:g} s",
            reason=Reason.RUN_TOO_SHORT,
        )
    return ref


def _fill_grid(
    per_vehicle: dict[int, _VehicleSamples],
    ids: np.ndarray,
    ref: tuple[int, int],
    lines: np.ndarray | None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Positions and speeds on the run's grid (gaps linearly interpolated), source lines.

    Returns ``(position, speed, line, present)`` arrays of shape ``(n_vehicles,
    n_steps)`` (line ``-1`` where filled or unknown; ``present`` False where filled).
    Samples outside ``ref`` are left out.
    """
    grid = np.arange(ref[0], ref[1] + 1)
    n_steps = grid.size
    n_veh = len(ids)
    pos_grid = np.empty((n_veh, n_steps))
    spd_grid = np.empty((n_veh, n_steps))
    line_grid = np.full((n_veh, n_steps), -1, dtype=np.int64)
    present = np.zeros((n_veh, n_steps), dtype=bool)
    for j, v in enumerate(ids):
        m, x, s, rows = per_vehicle[int(v)]
        inside = (m >= ref[0]) & (m <= ref[1])
        if not inside.all():
            m, x, s, rows = m[inside], x[inside], s[inside], rows[inside]
        present[j, m - ref[0]] = True
        if m.size == n_steps:
            pos_grid[j], spd_grid[j] = x, s
        else:
            pos_grid[j] = np.interp(grid, m, x)
            spd_grid[j] = np.interp(grid, m, s)
        if lines is not None:
            line_grid[j, m - ref[0]] = lines[rows]
    return pos_grid, spd_grid, line_grid, present


def _check_spacing(
    pos_grid: np.ndarray,
    line_grid: np.ndarray,
    times: np.ndarray,
    run: str,
    source: object,
    limits: ReaderLimits,
    labels: Sequence[int],
) -> None:
    """Every follower behind its leader: ``x(n-1) - x(n) > -spacing_tol_m`` (eq. 6's d_n)."""
    n_steps = pos_grid.shape[1]
    spacing = pos_grid[:-1] - pos_grid[1:]
    bad = spacing <= -limits.spacing_tol_m
    if not bad.any():
        return
    j, k = map(int, np.argwhere(bad)[0])
    follower, leader = labels[j + 1], labels[j]
    count, frac = int(bad[j].sum()), float(bad[j].mean())
    line_txt = f", line {line_grid[j + 1, k]}" if line_grid[j + 1, k] > 0 else ""
    hint = (
        " (is the platoon order reversed, or do positions decrease along the road?)"
        if frac > 0.5
        else ""
    )
    raise input_error(
        source,
        f"run '{run}', vehicles {leader} -> {follower}, time_s {times[k]:.6g}{line_txt}",
        f"follower (vehicle {follower}) position_m {pos_grid[j + 1, k]:.6g} >= leader "
        f"(vehicle {leader}) position_m {pos_grid[j, k]:.6g} "
        f"(spacing {spacing[j, k]:.3g} m; at {count} of {n_steps} samples){hint}",
        "every follower behind its leader: position_m(n) < position_m(n-1)"
        + (f" + spacing_tol_m = {limits.spacing_tol_m:g} m" if limits.spacing_tol_m else "")
        + " (vehicle 1 = leader, positions increasing in the direction of travel)",
        reason=Reason.FOLLOWER_AHEAD,
    )
