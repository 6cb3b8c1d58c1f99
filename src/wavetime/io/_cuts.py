"""Where a validated run is cut, and which pieces are kept (:func:`validate_canonical`).

A run on its grid of ``n`` steps is cut

* at a *given cut* (a leader change of a pair file: the caller's ``cuts``);
* at a *motion fault* (a backward move beyond ``max_backward_m``, or a position jump, see
  :func:`_motion_faults`) when ``split_at_jumps``;
* around a *hole* (a gap longer than ``max_gap_s`` in any vehicle) when ``split_at_gaps``:
  the samples inside the hole are left out for every vehicle, the piece before ends at the
  last sample before it and the next piece starts at the first sample after it.

The pieces are the stretches between the cuts. Also here: the *stationary pair* flag of a
piece (:func:`stationary_pairs`).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from ..errors import Reason, WavetimeInputError, input_error
from ._shared import ReaderLimits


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
    labels: Sequence[int],
    pos_grid: np.ndarray,
    line_grid: np.ndarray,
    dx: np.ndarray,
    expected: np.ndarray,
    source: object,
    limits: ReaderLimits,
    t0: float,
    tail: str = "",
) -> WavetimeInputError:
    """The one-line error of the fault of vehicle ``labels[j]`` (the source file's number)
    between samples ``k`` and ``k+1``."""
    v = int(labels[j])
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
            reason=Reason.BACKWARD_MOVE,
        )
    return input_error(
        source,
        where,
        f"a position jump of {dx[j, k]:+.3g} m ({move}) where the recorded speeds give "
        f"{expected[j, k]:+.3g} m{tail}",
        f"the position change within reader.max_step_error_m = {limits.max_step_error_m:g} m "
        "of the speeds' distance (v_k + v_k+1) dt / 2" + hint,
        reason=Reason.POSITION_JUMP,
    )


def _segments(
    n_steps: int, steps: np.ndarray, holes: Sequence[tuple[int, int]]
) -> list[tuple[int, int]]:
    """The grid slices ``[lo, hi)`` between cut steps (a cut between ``s`` and ``s + 1``)
    and holes (``(a, b)``: samples ``a + 1 .. b - 1`` left out), in time order."""
    events = sorted([(int(s) + 1, int(s) + 1) for s in steps] + [(a + 1, b) for a, b in holes])
    segs, lo = [], 0
    for end, nxt in events:
        if end > lo:
            segs.append((lo, end))
        lo = max(lo, nxt)
    if n_steps > lo:
        segs.append((lo, n_steps))
    return segs


def _check_motion(
    pos_grid: np.ndarray,
    spd_grid: np.ndarray,
    line_grid: np.ndarray,
    labels: Sequence[int],
    given_cuts: np.ndarray,
    source: object,
    limits: ReaderLimits,
    split_at_jumps: bool,
    t0: float,
    holes: Sequence[tuple[int, int]] = (),
) -> tuple[list[tuple[int, int]], dict[str, object] | None]:
    """Position against speed: backward moves and position jumps (see validate_canonical).

    Returns the grid slices ``[lo, hi)`` of the pieces of at least ``min_duration_s``, the
    longest first, the others in time order (one slice, the whole grid, when not cut), and
    the split record (None when not cut). ``holes`` are the gaps cut around
    (``split_at_gaps``); no motion fault is looked for across them.
    """
    dx, expected, bad = _motion_faults(pos_grid, spd_grid, limits)
    bad[:, given_cuts] = False  # a given cut (a leader change) explains the jump there
    for a, b in holes:
        bad[:, a:b] = False  # across a hole nothing is compared
    n_steps = pos_grid.shape[1]
    faults = np.flatnonzero(bad.any(axis=0))
    if faults.size and not split_at_jumps:
        k = int(faults[0])
        j = int(np.flatnonzero(bad[:, k])[0])
        raise _motion_error(j, k, labels, pos_grid, line_grid, dx, expected, source, limits, t0)
    steps = np.union1d(faults, given_cuts).astype(np.int64)
    if steps.size == 0 and not holes:
        return [(0, n_steps)], None
    segs = _segments(n_steps, steps, holes)
    lengths = np.array([hi - lo for lo, hi in segs])
    best = int(np.argmax(lengths))
    lo, hi = segs[best]
    dt = limits.dt_s
    pieces = [round(float((n - 1) * dt), 9) for n in lengths]
    if (hi - lo - 1) * dt < limits.min_duration_s - limits.dt_tol_s:
        tail = (
            f"; cut at {steps.size + len(holes)} place(s), the longest piece lasts "
            f"{pieces[best]:g} s (pieces {pieces} s), shorter than min_duration_s = "
            f"{limits.min_duration_s:g} s"
        )
        if faults.size:
            k = int(faults[0])
            j = int(np.flatnonzero(bad[:, k])[0])
            raise _motion_error(
                j, k, labels, pos_grid, line_grid, dx, expected, source, limits, t0, tail
            )
        raise input_error(
            source,
            "column 'time_s'",
            f"a run cut into pieces of {pieces} s",
            f"a piece of at least min_duration_s = {limits.min_duration_s:g} s "
            "(lower datasets.<name>.reader.min_duration_s to keep shorter pieces)",
            reason=Reason.PIECES_TOO_SHORT,
        )
    split: dict[str, object] = {
        "t0_s": round(t0, 9),
        "n_cuts": int(steps.size + len(holes)),
        "n_jumps": int(faults.size),
        "pieces_s": pieces,
        "kept_s": [round(lo * dt, 9), round((hi - 1) * dt, 9)],
    }
    if holes:
        split["n_gaps"] = len(holes)
    long_enough = (lengths - 1) * dt >= limits.min_duration_s - limits.dt_tol_s
    others = [segs[i] for i in np.flatnonzero(long_enough) if i != best]
    return [(lo, hi), *others], split


def stationary_pairs(
    pos: np.ndarray, dt_s: float, labels: Sequence[int], limits: ReaderLimits
) -> list[dict[str, object]]:
    """The pairs of a piece whose leader hardly moves (a queue at a signal).

    A pair (leader ``j``, follower ``j + 1``) is *stationary* when its leader's mean speed
    over the piece, ``(x_j(end) - x_j(start)) / duration``, is below
    ``limits.stationary_speed_mps`` (default 1 m/s = 3.6 km/h, walking pace; e.g. a
    leader that moves 0.95 m in 34 s, 0.03 m/s). Newell's shift (eq. 1) and the wave
    travel time (eq. 4) are identified from the leader's motion; a leader standing still
    gives none, so such pairs are flagged at ingest and counted.

    Parameters
    ----------
    pos
        ``(n_vehicles, n_steps)`` positions of the piece (leader first).
    dt_s
        The grid step.
    labels
        The source file's number of each vehicle (messages and records name them).
    limits
        ``stationary_speed_mps``.

    Returns
    -------
    list of dict
        ``{"leader", "follower", "leader_travel_m", "leader_mean_speed_mps"}`` per
        stationary pair.
    """
    n_steps = pos.shape[1]
    duration = (n_steps - 1) * dt_s
    out: list[dict[str, object]] = []
    if duration <= 0:
        return out
    for j in range(pos.shape[0] - 1):
        travel = float(pos[j, -1] - pos[j, 0])
        mean = travel / duration
        if mean < limits.stationary_speed_mps:
            out.append(
                {
                    "leader": int(labels[j]),
                    "follower": int(labels[j + 1]),
                    "leader_travel_m": round(travel, 6),
                    "leader_mean_speed_mps": round(mean, 6),
                }
            )
    return out
