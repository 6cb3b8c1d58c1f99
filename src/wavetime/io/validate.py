"""The canonical-table validator every reader ends with (:func:`validate_canonical`)."""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..errors import WavetimeInputError, input_error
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

    Returns
    -------
    pandas.DataFrame
        Exactly :data:`CANONICAL_COLUMNS`, dtypes ``str, int64, float64, float64,
        float64``, sorted by ``vehicle`` then ``time_s`` (with ``keep_pieces="all"``, by
        piece, then vehicle and ``time_s``); ``time_s = k * dt_s`` from 0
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
    lines = _source_lines(work)
    run = _check_run(work, source, lines)
    vehicle, time, position, speed = _check_numbers(work, source, lines)
    ids = np.unique(vehicle)
    _check_vehicles(ids, source, limits)
    _check_speed(speed, vehicle, time, source, lines, limits)
    t0 = float(time.min())
    per_vehicle: dict[int, _VehicleSamples] = {}
    for v in ids:
        rows = np.flatnonzero(vehicle == v)
        m = _check_vehicle_time(time, rows, int(v), t0, source, lines, limits)
        per_vehicle[int(v)] = (m, position[rows], speed[rows], rows)
    ref = _check_common_span(per_vehicle, t0, source, limits)
    pos_grid, spd_grid, line_grid, filled = _fill_grid(per_vehicle, ids, ref, lines)
    n_steps = ref[1] - ref[0] + 1
    given_cuts = _grid_cuts(cuts, vehicle, time, t0, ref, limits)
    if not split_at_jumps and given_cuts.size == 0:
        # the follower-ahead check first, as before the motion check existed
        times = np.round(np.arange(n_steps) * limits.dt_s, 9)
        _check_spacing(pos_grid, line_grid, times, run, source, limits)
    if keep_pieces not in ("longest", "all"):
        raise input_error(source, "option 'keep_pieces'", repr(keep_pieces), "'longest' or 'all'")
    pieces, split = _check_motion(
        pos_grid, spd_grid, line_grid, ids, given_cuts, source, limits, split_at_jumps, t0
    )
    if keep_pieces == "longest" or split is None:
        pieces, names = pieces[:1], [run]
    else:
        pieces = sorted(pieces)
        names = [f"{run}_t{lo}" for lo, _ in pieces]
    frames = [
        _piece_table(name, ids, (pos_grid, spd_grid, line_grid), lo, hi, source, limits)
        for name, (lo, hi) in zip(names, pieces, strict=True)
    ]
    out = frames[0] if len(frames) == 1 else pd.concat(frames, ignore_index=True)
    if keep_pieces == "all" and split is not None:
        dt = limits.dt_s
        split["kept_s"] = [[round(lo * dt, 9), round((hi - 1) * dt, 9)] for lo, hi in pieces]
        split["runs"] = names
    out.attrs["filled_samples"] = int(filled)
    if split is not None:
        out.attrs["split"] = split
    return out


def _piece_table(
    run: str,
    ids: np.ndarray,
    grids: tuple[np.ndarray, np.ndarray, np.ndarray],
    lo: int,
    hi: int,
    source: object,
    limits: ReaderLimits,
) -> pd.DataFrame:
    """The canonical table of the grid steps ``[lo, hi)`` of the (position, speed, source
    line) grids, named ``run``, its spacing checked."""
    pos, spd, line = (g[:, lo:hi] for g in grids)
    n_steps = hi - lo
    times = np.round(np.arange(n_steps) * limits.dt_s, 9)
    _check_spacing(pos, line, times, run, source, limits)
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
        )
    if not np.array_equal(ids, np.arange(1, len(ids) + 1)):
        raise input_error(
            source,
            "column 'vehicle'",
            f"vehicles {ids.tolist()}",
            f"platoon positions 1..{len(ids)} without holes "
            "(1 = leader; a follower's leader is vehicle - 1)",
        )


def _check_speed(
    speed: np.ndarray,
    vehicle: np.ndarray,
    time: np.ndarray,
    source: object,
    lines: np.ndarray | None,
    limits: ReaderLimits,
) -> None:
    """``0 <= speed <= max_speed_mps``."""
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


def _check_vehicle_time(
    time: np.ndarray,
    rows: np.ndarray,
    v: int,
    t0: float,
    source: object,
    lines: np.ndarray | None,
    limits: ReaderLimits,
) -> np.ndarray:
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
            f"time_s {t[k]:.6g} off the run's grid {t0:.6g} + k * {dt:g} s "
            f"by {t[k] - t0 - m[k] * dt:+.3g} s",
            f"all samples of all vehicles on one grid of step dt_s = {dt:g} s "
            f"(tolerance {tol:g} s)",
        )
    dm = np.diff(m)
    big = np.flatnonzero(dm * dt > limits.max_gap_s + tol)
    if big.size:
        k = int(big[0])
        raise input_error(
            source,
            at(k + 1),
            f"a gap of {dm[k] * dt:.6g} s ({int(dm[k]) - 1} missing samples) "
            f"after time_s {t[k]:.6g} ({line_of(k)})",
            f"gaps of at most max_gap_s = {limits.max_gap_s:g} s "
            "(shorter gaps are filled by linear interpolation)",
        )
    return m.astype(np.int64)


def _check_common_span(
    per_vehicle: dict[int, _VehicleSamples], t0: float, source: object, limits: ReaderLimits
) -> tuple[int, int]:
    """Every vehicle spans vehicle 1's first to last sample, at least ``min_duration_s``.

    Returns the (first, last) grid index of the run.
    """
    dt, tol = limits.dt_s, limits.dt_tol_s
    spans = {v: (int(m[0]), int(m[-1])) for v, (m, _, _, _) in per_vehicle.items()}
    ref = spans[1]
    for v, span in spans.items():
        if span != ref:
            raise input_error(
                source,
                "column 'time_s'",
                f"vehicle {v} spans time_s {span[0] * dt + t0:.6g} to {span[1] * dt + t0:.6g} s "
                f"but vehicle 1 spans {ref[0] * dt + t0:.6g} to {ref[1] * dt + t0:.6g} s",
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
    return ref


def _fill_grid(
    per_vehicle: dict[int, _VehicleSamples],
    ids: np.ndarray,
    ref: tuple[int, int],
    lines: np.ndarray | None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """Positions and speeds on the run's grid (gaps linearly interpolated), source lines.

    Returns ``(position, speed, line)`` arrays of shape ``(n_vehicles, n_steps)`` (line
    ``-1`` where filled or unknown) and the number of filled samples.
    """
    grid = np.arange(ref[0], ref[1] + 1)
    n_steps = grid.size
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
    return pos_grid, spd_grid, line_grid, filled


def _check_spacing(
    pos_grid: np.ndarray,
    line_grid: np.ndarray,
    times: np.ndarray,
    run: str,
    source: object,
    limits: ReaderLimits,
) -> None:
    """Every follower behind its leader: ``x(n-1) - x(n) > -spacing_tol_m`` (eq. 6's d_n)."""
    n_steps = pos_grid.shape[1]
    spacing = pos_grid[:-1] - pos_grid[1:]
    bad = spacing <= -limits.spacing_tol_m
    if not bad.any():
        return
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
        f"follower (vehicle {follower}) position_m {pos_grid[j + 1, k]:.6g} >= leader "
        f"(vehicle {follower - 1}) position_m {pos_grid[j, k]:.6g} "
        f"(spacing {spacing[j, k]:.3g} m; at {count} of {n_steps} samples){hint}",
        "every follower behind its leader: position_m(n) < position_m(n-1)"
        + (f" + spacing_tol_m = {limits.spacing_tol_m:g} m" if limits.spacing_tol_m else "")
        + " (vehicle 1 = leader, positions increasing in the direction of travel)",
    )


def _grid_cuts(
    cuts: np.ndarray | None,
    vehicle: np.ndarray,
    time: np.ndarray,
    t0: float,
    ref: tuple[int, int],
    limits: ReaderLimits,
) -> np.ndarray:
    """Grid steps ``k`` (cut between samples ``k`` and ``k + 1``) from per-row ``cuts``."""
    if cuts is None:
        return np.array([], dtype=np.int64)
    rows = np.flatnonzero(np.asarray(cuts, dtype=bool))
    m = np.rint((time[rows] - t0) / limits.dt_s).astype(np.int64) - ref[0]
    return np.unique(m[m > 0] - 1)


def _motion_faults(
    pos_grid: np.ndarray, spd_grid: np.ndarray, limits: ReaderLimits
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per vehicle and step: the position change, the speeds' distance, and a fault flag."""
    dx = np.diff(pos_grid, axis=1)
    expected = 0.5 * (spd_grid[:, 1:] + spd_grid[:, :-1]) * limits.dt_s
    tol = limits.dt_tol_s * 1e-3  # float noise only
    bad = (dx < -limits.max_backward_m - tol) | (
        np.abs(dx - expected) > limits.max_step_error_m + tol
    )
    return dx, expected, bad


def _motion_error(
    j: int,
    k: int,
    ids: np.ndarray,
    pos_grid: np.ndarray,
    line_grid: np.ndarray,
    dx: np.ndarray,
    expected: np.ndarray,
    source: object,
    limits: ReaderLimits,
    t0: float,
    tail: str = "",
) -> WavetimeInputError:
    """The one-line error of the fault of vehicle ``ids[j]`` between samples ``k``, ``k+1``."""
    v = int(ids[j])
    line = int(line_grid[j, k + 1])
    prev = int(line_grid[j, k])
    t = t0 + (k + 1) * limits.dt_s
    where = (f"line {line} " if line > 0 else "") + f"(vehicle {v}, time_s {t:.6g})"
    lines_txt = f" (lines {prev} -> {line})" if line > 0 and prev > 0 else ""
    move = (
        f"position_m {pos_grid[j, k]:.6g} -> {pos_grid[j, k + 1]:.6g} in one step of "
        f"{limits.dt_s:g} s{lines_txt}"
    )
    hint = (
        " (a leader change in a pair file, or a GPS jump: "
        "datasets.<name>.reader: {split_at_jumps: true} cuts the run there and keeps its "
        "longest piece; or correct the file)"
    )
    if dx[j, k] < -limits.max_backward_m:
        return input_error(
            source,
            where,
            f"a backward move of {-dx[j, k]:.3g} m ({move}){tail}",
            f"at most reader.max_backward_m = {limits.max_backward_m:g} m back per step "
            "(positions increase in the direction of travel)" + hint,
        )
    return input_error(
        source,
        where,
        f"a position jump of {dx[j, k]:+.3g} m ({move}) where the recorded speeds give "
        f"{expected[j, k]:+.3g} m{tail}",
        f"the position change within reader.max_step_error_m = {limits.max_step_error_m:g} m "
        "of the speeds' distance (v_k + v_k+1) dt / 2" + hint,
    )


def _check_motion(
    pos_grid: np.ndarray,
    spd_grid: np.ndarray,
    line_grid: np.ndarray,
    ids: np.ndarray,
    given_cuts: np.ndarray,
    source: object,
    limits: ReaderLimits,
    split_at_jumps: bool,
    t0: float,
) -> tuple[list[tuple[int, int]], dict[str, object] | None]:
    """Position against speed: backward moves and position jumps (see validate_canonical).

    Returns the grid slices ``[lo, hi)`` of the pieces of at least ``min_duration_s``, the
    longest first, the others in time order (one slice, the whole grid, when not cut), and
    the split record (None when not cut).
    """
    dx, expected, bad = _motion_faults(pos_grid, spd_grid, limits)
    bad[:, given_cuts] = False  # a given cut (a leader change) explains the jump there
    n_steps = pos_grid.shape[1]
    faults = np.flatnonzero(bad.any(axis=0))
    if faults.size and not split_at_jumps:
        k = int(faults[0])
        j = int(np.flatnonzero(bad[:, k])[0])
        raise _motion_error(j, k, ids, pos_grid, line_grid, dx, expected, source, limits, t0)
    steps = np.union1d(faults, given_cuts).astype(np.int64)
    if steps.size == 0:
        return [(0, n_steps)], None
    bounds = np.concatenate([[0], steps + 1, [n_steps]])
    lengths = np.diff(bounds)
    best = int(np.argmax(lengths))
    lo, hi = int(bounds[best]), int(bounds[best + 1])
    dt = limits.dt_s
    pieces = [round(float((n - 1) * dt), 9) for n in lengths]
    if (hi - lo - 1) * dt < limits.min_duration_s - limits.dt_tol_s:
        tail = (
            f"; cut at {steps.size} step(s), the longest piece lasts {pieces[best]:g} s"
            f" (pieces {pieces} s), shorter than min_duration_s = {limits.min_duration_s:g} s"
        )
        if faults.size:
            k = int(faults[0])
            j = int(np.flatnonzero(bad[:, k])[0])
            raise _motion_error(
                j, k, ids, pos_grid, line_grid, dx, expected, source, limits, t0, tail
            )
        raise input_error(
            source,
            "column 'time_s'",
            f"a run cut into pieces of {pieces} s",
            f"a piece of at least min_duration_s = {limits.min_duration_s:g} s "
            "(lower datasets.<name>.reader.min_duration_s to keep shorter pieces)",
        )
    split = {
        "t0_s": round(t0, 9),
        "n_cuts": int(steps.size),
        "n_jumps": int(faults.size),
        "pieces_s": pieces,
        "kept_s": [round(lo * dt, 9), round((hi - 1) * dt, 9)],
    }
    long_enough = (lengths - 1) * dt >= limits.min_duration_s - limits.dt_tol_s
    others = [
        (int(bounds[i]), int(bounds[i + 1])) for i in np.flatnonzero(long_enough) if i != best
    ]
    return [(lo, hi), *others], split
