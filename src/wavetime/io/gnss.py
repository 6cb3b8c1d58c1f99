"""OpenACC positions from the GNSS fixes and the Doppler speed (see :func:`read_openacc`).

The ``"path"`` method (platoon path, projection, robust fusion) and the ``"speed"``
method (speed integral with ENU initial offsets).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np
from scipy.ndimage import median_filter
from scipy.optimize import isotonic_regression

from ..errors import Reason, input_error
from ._shared import _where

if TYPE_CHECKING:
    from .openacc import _OpenACC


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
    cut_dropouts: bool = False,
) -> tuple[np.ndarray, np.ndarray]:
    """Robust arc length of vehicle ``i`` from its projected fixes and its Doppler speed.

    ``r = s_proj - I`` (projected arc length minus the trapezoidal speed integral ``I``)
    varies slowly for good GNSS fixes (Doppler bias). Fixes with no E/N, farther than
    ``_PATH_MAX_LATERAL_M`` from the path, or more than ``_PATH_OUTLIER_M`` from the
    running median of ``r`` (``_PATH_MEDIAN_S`` window) are outliers; ``r`` is linearly
    interpolated across them (so the gap is bridged by the speed integral), and the result
    ``I + r`` is made non-decreasing by isotonic regression.

    A stretch longer than ``max_position_gap_s`` without a usable fix is an error, or with
    ``cut_dropouts`` (``split_at_gaps``) left out: the second array returned marks its
    samples (True = no position there), so the run is cut around it.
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
            reason=Reason.GNSS_DROPOUT,
        )
    bounded = np.r_[-1, np.flatnonzero(inlier), n]
    dropout = np.zeros(n, dtype=bool)
    for a, b in zip(bounded[:-1], bounded[1:], strict=True):
        if b - a <= 1:
            continue
        t_a = t[a] if a >= 0 else t[0]
        t_b = t[b] if b < n else t[-1]
        if t_b - t_a > max_position_gap_s + tol:
            lo, hi = a + 1, b - 1
            if cut_dropouts:
                dropout[lo : hi + 1] = True
                continue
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
                f"position gaps of at most max_position_gap_s = {max_position_gap_s:g} s "
                "(bridged by the speed integral); select other vehicles with vehicles=, or use "
                "position_method='speed'",
                reason=Reason.GNSS_DROPOUT,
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
    if dropout.any():  # bridged only to place the fixes around it; left out below
        near = np.interp(t + _PATH_MISMATCH_WINDOW_S, t, dropout.astype(float)) > 0
        mismatch[dropout | near] = 0.0
    bad = np.flatnonzero(mismatch > max_jump_m)
    if bad.size:
        k = int(bad[0])
        k_end = min(n - 1, int(np.searchsorted(t, t[k] + _PATH_MISMATCH_WINDOW_S)))
        raise input_error(
            p,
            f"lines {lines[k]}-{lines[k_end]}, columns E{i}, N{i}, Speed{i}",
            f"a position jump: along the path vehicle {i} moves {mismatch[k]:.3g} m more or less "
            f"than its speed integral within {_PATH_MISMATCH_WINDOW_S:g} s "
            f"(from time_s {t[k]:.6g})",
            f"GNSS positions and Doppler speed agreeing to max_jump_m = {max_jump_m:g} m per "
            f"{_PATH_MISMATCH_WINDOW_S:g} s; leave the vehicle out with vehicles=, or raise "
            "max_jump_m to keep the GNSS positions as recorded",
            reason=Reason.POSITION_JUMP,
        )
    return isotonic_regression(integral + r_full, increasing=True).x, dropout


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
    cut_dropouts: bool = False,
) -> dict[int, np.ndarray]:
    """Arc length along the platoon path for each selected vehicle (see read_openacc);
    NaN where a GNSS dropout is left out (``cut_dropouts``, :func:`_fuse`)."""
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
            reason=Reason.GNSS_GEOMETRY,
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
            f"vehicle {last} never passes within {_PATH_JOIN_RADIUS_M:g} m of the leader's first "
            "position"
            if reach.size == 0
            else f"vehicle {last} starting at or ahead of the leader's first position"
        )
        raise input_error(
            p,
            f"columns E{last}, N{last}",
            found,
            "the last vehicle to drive through the leader's starting point, so the path behind "
            "the leader is known (or use position_method='speed')",
            reason=Reason.GNSS_GEOMETRY,
        )
    ext = last_pts[: reach[0]]
    ext = ext[_travel_thin(t[last_rows][: reach[0]], num[f"Speed{last}"][last_rows][: reach[0]])]
    lead_keep = _travel_thin(t[lead_rows], num[f"Speed{lead}"][lead_rows])
    V = np.vstack([ext, lead_pts[lead_keep]])
    S = np.r_[0.0, np.cumsum(np.hypot(*np.diff(V, axis=0).T))]
    S -= S[len(ext)]
    if len(V) < 2:
        raise input_error(
            p,
            f"columns E{lead}, N{lead}",
            "a path of fewer than 2 points",
            "a moving platoon",
            reason=Reason.GNSS_GEOMETRY,
        )

    coarse = _thin(V, _PATH_COARSE_M)
    if coarse[-1] != len(V) - 1:
        coarse = np.r_[coarse, len(V) - 1]
    Vc, Sc = V[coarse], S[coarse]
    positions: dict[int, np.ndarray] = {}
    dropouts: dict[int, np.ndarray] = {}
    # the previous vehicle's times and arc lengths (sel[0], the leader, sets them first)
    prev_t: np.ndarray = np.empty(0)
    prev_s: np.ndarray = np.empty(0)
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
            centre = np.asarray(np.interp(t[r_xy], prev_t, prev_s))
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
                f"vehicle {i} more than {_PATH_MAX_SPACING_M:g} m behind vehicle {i - 1} along "
                "the path",
                "car-following spacings (or use position_method='speed')",
                reason=Reason.GNSS_GEOMETRY,
            )
        s_proj = np.full(len(r_all), np.nan)
        s_proj[hx] = s_xy
        lat_full = np.full(len(r_all), np.inf)
        lat_full[hx] = lateral
        s, dropout = _fuse(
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
            cut_dropouts,
        )
        positions[i] = s
        prev_t, prev_s = t[r_all], s
        dropouts[i] = dropout
    for i, dropout in dropouts.items():
        positions[i] = np.where(dropout, np.nan, positions[i])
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
                    reason=Reason.GNSS_DROPOUT,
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
