"""Wave travel time τ̃ₙ(t) and its rate ξₙ(t) (paper section 2, eq. 4-5, Fig. 1; section 3.2).

Definitions and the choices made where the paper leaves room
-------------------------------------------------------------
* **τ̃ₙ(t)** (Fig. 1, eq. 4-5) is the time the backward wave of speed ``w`` that passes through
  the follower's point ``(t, xₙ(t))`` needs to reach the leader's trajectory, i.e. the root of

      x_{n-1}(t - τ̃) = xₙ(t) + w·τ̃.

  The leader trajectory between samples is taken **linearly interpolated** and the root is
  exact on that piecewise linear curve: with ``s = t - τ̃`` the equation reads
  ``h(s) = x_{n-1}(s) + w·s = xₙ(t) + w·t``; ``h`` is piecewise linear and strictly increasing
  as long as the leader never moves backwards by ``w·dt`` or more in one step, so
  ``s = h⁻¹(xₙ(t) + w·t)`` is one ``numpy.interp`` call (exact, O(M log M)). A leader at
  standstill is fine (``h`` rises with slope ``w`` there).
* τ̃ is **NaN** (undefined) where the root falls before the first sample of the record.
* A follower at or ahead of its leader (``xₙ(t) >= x_{n-1}(t)``) would give τ̃ <= 0, which has no
  meaning in Newell's picture; it is rejected as bad input (mislabelled pair or broken
  positions), as is a leader moving backwards by ``w·dt`` or more in one step (``h`` not
  strictly increasing, the root would not be unique).
* **ξₙ(t)** = (τ̃ₙ(t) − τ̃ₙ(t − dt))/dt with the declared ``dt`` (section 3.2); NaN at the first
  defined sample and wherever either value is NaN.
* **Oscillation intervals** (section 4, "each interval includes one oscillation and the
  following stationary traffic flow"): see :func:`oscillation_intervals` for the rule. ξ is
  recomputed inside each interval so that no difference spans a boundary.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import pandas as pd

from .checks import as_finite_1d
from .errors import input_error
from .grid import constant_step

__all__ = [
    "wave_travel_time",
    "wave_travel_time_rate",
    "oscillation_intervals",
    "wave_travel_time_table",
]


def _check_time(time_s: np.ndarray, source: str) -> None:
    """At least 2 strictly increasing times (τ̃ needs no constant grid; ξ does, checked where
    it is differenced)."""
    constant_step(time_s, source=source, what="'time_s'", rtol=np.inf)


def wave_travel_time(
    time_s: np.ndarray,
    x_leader_m: np.ndarray,
    x_follower_m: np.ndarray,
    w_mps: float,
    *,
    source: str = "<trajectory>",
) -> np.ndarray:
    """Wave travel time τ̃ₙ(t) of a follower behind its leader (eq. 4-5, Fig. 1).

    Solves ``x_{n-1}(t - τ̃) = xₙ(t) + w·τ̃`` exactly on the linearly interpolated leader
    trajectory at every sample time ``t`` of the follower.

    Parameters
    ----------
    time_s
        Sample times (strictly increasing; need not be uniform), shared by both vehicles.
    x_leader_m, x_follower_m
        Positions of the leader ``n-1`` and of the follower ``n`` along the road [m], same
        reference point.
    w_mps
        Backward wave speed ``w`` > 0 (Newell's ``δ/τ``, calibrated per pair) [m/s].
    source
        Name of the data (file / run / pair) used in error messages.

    Returns
    -------
    numpy.ndarray
        τ̃ₙ(t) [s], NaN where the root falls before the first sample of the record.

    Raises
    ------
    WavetimeInputError
        On non-finite or mismatched input, ``w <= 0``, non-increasing times, a leader moving
        backwards by ``w·dt`` or more within one step (the root would not be unique; the
        message names the time), or a follower at or ahead of its leader.
    """
    t = as_finite_1d(time_s, "time_s", source)
    xl = as_finite_1d(x_leader_m, "x_leader_m", source)
    xf = as_finite_1d(x_follower_m, "x_follower_m", source)
    if not (xl.size == t.size and xf.size == t.size):
        raise input_error(
            source,
            "arguments",
            f"lengths time={t.size}, leader={xl.size}, follower={xf.size}",
            "equal lengths",
        )
    if not (np.isfinite(w_mps) and w_mps > 0):
        raise input_error(source, "argument 'w_mps'", f"{w_mps!r}", "a finite wave speed > 0")
    _check_time(t, source)
    h = xl + w_mps * t  # h(s) = x_{n-1}(s) + w s at the samples; linear in between
    dh = np.diff(h)
    bad = np.flatnonzero(dh <= 0)
    if bad.size:
        k = bad[0]
        raise input_error(
            source,
            f"leader position at t = {t[k + 1]:.6g} s (sample {k + 1})",
            f"a backward move of {xl[k] - xl[k + 1]:.6g} m in {t[k + 1] - t[k]:.6g} s",
            f"less than w·dt = {w_mps * (t[k + 1] - t[k]):.6g} m, so that the wave equation "
            "has a unique root",
        )
    ahead = np.flatnonzero(xf >= xl)
    if ahead.size:
        k = ahead[0]
        raise input_error(
            source,
            f"follower position at t = {t[k]:.6g} s (sample {k})",
            f"follower at {xf[k]:.6g} m, leader at {xl[k]:.6g} m",
            "the follower strictly behind its leader",
        )
    c = xf + w_mps * t
    s = np.interp(c, h, t)  # exact inverse of the piecewise linear h
    tau = t - s
    tau[c < h[0]] = np.nan  # root before the record starts
    return tau


def wave_travel_time_rate(tau_tilde_s: np.ndarray, dt_s: float) -> np.ndarray:
    """Rate of the wave travel time, ξₙ(t) = (τ̃ₙ(t) − τ̃ₙ(t − dt))/dt (section 3.2).

    Parameters
    ----------
    tau_tilde_s
        τ̃ₙ on a uniform grid of step ``dt_s`` (NaN where undefined).
    dt_s
        The sampling step [s] (0.1 s in the paper).

    Returns
    -------
    numpy.ndarray
        ξₙ (dimensionless, s/s), same length; NaN at the first sample, at the first defined
        sample and wherever either of the two values is NaN.
    """
    tau = np.asarray(tau_tilde_s, dtype=float)
    if tau.ndim != 1:
        raise input_error(
            "wave_travel_time_rate",
            "argument 'tau_tilde_s'",
            f"an array of shape {tau.shape}",
            "a 1-d array",
        )
    if not (np.isfinite(dt_s) and dt_s > 0):
        raise input_error(
            "wave_travel_time_rate", "argument 'dt_s'", f"{dt_s!r}", "a finite step > 0"
        )
    xi = np.full(tau.shape, np.nan)
    if tau.size > 1:
        xi[1:] = (tau[1:] - tau[:-1]) / dt_s
    return xi


def oscillation_intervals(
    time_s: np.ndarray,
    v_leader_mps: np.ndarray,
    *,
    min_drop_mps: float = 3.0,
    min_interval_s: float = 40.0,
    onset_fraction: float = 0.8,
    source: str = "<trajectory>",
) -> list[tuple[float, float]]:
    """Cut a run into intervals holding one leader oscillation each (paper section 4).

    The paper splits each round "into two intervals. Each interval includes one oscillation
    and the following stationary traffic flow" without giving a rule; this is the rule used:

    1. **Oscillations** are local minima of the leader speed whose prominence is at least
       ``min_drop_mps`` (``scipy.signal.find_peaks`` on ``-v``): the speed must recover by
       that much on *both* sides, so a dip at the very end of the record with no recovery
       (no following flow) does not count. Minima closer than ``min_interval_s`` are one
       oscillation (the most prominent is kept).
    2. The **onset** of oscillation *i* is the last sample before its minimum at which the
       leader speed is still at least ``v_min + onset_fraction·(v_peak − v_min)``, with
       ``v_peak`` the highest speed since the previous minimum (or the record start).
    3. **Boundaries** are the onsets of the 2nd, 3rd, … oscillation; so interval *i* runs from
       the onset of oscillation *i* to the onset of the next one, and holds oscillation *i*
       and the stationary flow after it. The first interval starts at the record start (it
       also holds the flow before the first oscillation) and the last ends at the record end.
       A boundary that would leave an interval shorter than ``min_interval_s`` is dropped
       (the two intervals are merged).

    Parameters
    ----------
    time_s
        Sample times, strictly increasing.
    v_leader_mps
        Leader speed at those times [m/s].
    min_drop_mps
        Minimum prominence of a speed minimum to count as an oscillation [m/s].
    min_interval_s
        Minimum separation of oscillations and minimum interval length [s].
    onset_fraction
        Fraction of the drop, in (0, 1), still to be reached at the onset (step 2).
    source
        Name of the data used in error messages.

    Returns
    -------
    list of (float, float)
        ``[(start_s, end_s), …]`` contiguous (each end is the next start), covering
        ``[time_s[0], time_s[-1]]``; a single interval when no oscillation is found.
        Assign a sample to interval *i* when ``start_i <= t < end_i`` (the last interval
        includes its end), as :func:`wave_travel_time_table` does.
    """
    t = as_finite_1d(time_s, "time_s", source)
    v = as_finite_1d(v_leader_mps, "v_leader_mps", source)
    if v.size != t.size:
        raise input_error(
            source, "arguments", f"lengths time={t.size}, speed={v.size}", "equal lengths"
        )
    _check_time(t, source)
    if not (min_drop_mps > 0 and min_interval_s >= 0 and 0 < onset_fraction < 1):
        raise input_error(
            source,
            "oscillation parameters",
            f"min_drop_mps={min_drop_mps}, min_interval_s={min_interval_s}, "
            f"onset_fraction={onset_fraction}",
            "min_drop_mps > 0, min_interval_s >= 0, 0 < onset_fraction < 1",
        )
    t0, tend = float(t[0]), float(t[-1])
    from scipy.signal import find_peaks  # lazy: scipy.signal costs ~0.6 s to import

    minima, props = find_peaks(-v, prominence=min_drop_mps)
    if minima.size == 0:
        return [(t0, tend)]
    # one oscillation per min_interval_s: keep the most prominent minimum
    order = np.argsort(-props["prominences"], kind="stable")
    kept: list[int] = []
    for j in order:
        if all(abs(t[minima[j]] - t[minima[k]]) >= min_interval_s for k in kept):
            kept.append(int(j))
    idx = np.sort(minima[kept])
    onsets: list[float] = []
    prev = 0
    for i in idx:
        v_min = v[i]
        v_peak = v[prev : i + 1].max()
        thresh = v_min + onset_fraction * (v_peak - v_min)
        above = np.flatnonzero(v[prev : i + 1] >= thresh)
        onsets.append(float(t[prev + above[-1]]))
        prev = i
    bounds = [t0]
    for b in onsets[1:]:
        if b - bounds[-1] >= min_interval_s and tend - b >= min_interval_s:
            bounds.append(b)
    bounds.append(tend)
    return [(bounds[k], bounds[k + 1]) for k in range(len(bounds) - 1)]


def wave_travel_time_table(
    time_s: np.ndarray,
    x_leader: np.ndarray,
    x_follower: np.ndarray,
    w_mps: float,
    dt_s: float,
    follower: int,
    segments: Sequence[tuple[float, float]] | None = None,
    *,
    dt_tol_s: float = 1e-3,
    source: str = "<trajectory>",
) -> pd.DataFrame:
    """τ̃ₙ and ξₙ of one leader–follower pair as a tidy table (eq. 4-5, section 3.2 and 4).

    τ̃ is computed over the whole record (its root may lie in an earlier segment: it is a
    property of the two trajectories); ξ is differenced **within** each segment, so it is
    NaN at the first sample of every segment and never spans a boundary.

    Parameters
    ----------
    time_s, x_leader, x_follower
        Shared uniform time grid [s] and positions [m] of leader and follower.
    w_mps
        Calibrated wave speed of the pair [m/s].
    dt_s
        Declared sampling step [s]; the grid must match it within ``dt_tol_s``.
    follower
        Platoon number of the follower (vehicle id in the canonical table).
    segments
        ``[(start_s, end_s), …]`` as returned by :func:`oscillation_intervals`; a sample
        belongs to segment *i* when ``start_i <= t < end_i`` (the last segment includes its
        end). Samples in no segment are dropped. ``None``: one segment 0 over the record.
    dt_tol_s
        Allowed deviation of a time step from ``dt_s`` [s].
    source
        Name of the data used in error messages.

    Returns
    -------
    pandas.DataFrame
        Columns ``time_s`` (float64), ``follower`` (int64), ``segment`` (int64),
        ``tau_tilde_s`` (float64), ``xi`` (float64), sorted by time.
    """
    t = as_finite_1d(time_s, "time_s", source)
    tau = wave_travel_time(t, x_leader, x_follower, w_mps, source=source)
    constant_step(t, source=source, what="'time_s'", dt_s=dt_s, rtol=0.0, atol=dt_tol_s)
    if segments is None:
        segments = [(float(t[0]), float(t[-1]))]
    seg = np.full(t.size, -1, dtype=np.int64)
    n_seg = len(segments)
    for i, (a, b) in enumerate(segments):
        if not b > a:
            raise input_error(source, f"segment {i}", f"({a}, {b})", "start < end")
        inside = (t >= a) & ((t < b) if i < n_seg - 1 else (t <= b))
        inside &= seg < 0  # first segment wins on overlap
        seg[inside] = i
    xi = np.full(t.size, np.nan)
    for i in range(n_seg):
        rows = np.flatnonzero(seg == i)
        if rows.size == 0:
            continue
        # segments hold contiguous samples unless they overlap; difference contiguous runs
        runs = np.split(rows, np.flatnonzero(np.diff(rows) != 1) + 1)
        for r in runs:
            xi[r] = wave_travel_time_rate(tau[r], dt_s)
    keep = seg >= 0
    return pd.DataFrame(
        {
            "time_s": t[keep],
            "follower": np.full(int(keep.sum()), int(follower), dtype=np.int64),
            "segment": seg[keep],
            "tau_tilde_s": tau[keep],
            "xi": xi[keep],
        }
    )
