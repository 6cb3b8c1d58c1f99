"""Newell's car-following model (eq. 1-3) and its calibration by the spacing RMPSE (eq. 6).

Newell's model (paper section 2) moves the follower ``n`` by

    x_n(t + tau) = x_n(t) + min(v_max * tau, x_{n-1}(t) - x_n(t) - delta),   delta = w * tau

(eq. 1 with the free term eq. 2 and the congested term eq. 3; the wave speed is ``-w`` with
``w = delta / tau``). Section 3.2 calibrates ``(tau, w)`` of every leader-follower pair with a
genetic algorithm minimising the spacing error of eq. 6; here the generic real-coded GA of
:mod:`wavetime.ga` (with its final Nelder-Mead polish) on a numba objective that scores a
whole population in one call.

Choices made where the paper is silent or ambiguous (each is tested):

* **Eq. 6 as printed.** ``RMPSE = (1/M) * sqrt(sum_{m=0}^{M} ((d_n - d_n^Newell) / d_n)^2)``
  with the ``1/M`` *outside* the square root, over the ``M + 1`` samples ``m = 0..M``. For
  ``N`` samples this is ``sqrt(sum e^2) / (N - 1)`` (:func:`rmspe`). It is roughly the
  conventional ``sqrt(mean e^2)`` (:func:`rmspe_conventional`) divided by ``sqrt(N)``, so the
  two have the same minimiser on a fixed set of samples, but the printed value shrinks with
  the record length: values of pairs of different lengths are not comparable. The pipeline
  uses the printed one; the conventional one is offered for comparison.
* **Simulation (eq. 1-3) on the sampling grid.** The leader's *recorded* trajectory drives the
  follower's Newell trajectory, which is built recursively on the constant ``dt`` grid: at
  ``t_i >= t0 + tau``, ``x_n(t_i) = min(x_n(t_i - tau) + v_max*tau, x_{n-1}(t_i - tau) - w*tau)``
  (eq. 1 rewritten with the ``x_n(t)`` term inside the ``min``: identical in exact arithmetic,
  and the congested branch is then exactly ``x_{n-1}(t - tau) - w*tau``). ``tau`` need not be
  a multiple of ``dt``: values at ``t_i - tau`` are linear interpolations between the two
  neighbouring grid samples, both already computed because ``tau >= dt`` is required (the
  calibration bounds enforce it). ``tau`` within ``1e-9`` samples of a multiple of ``dt`` is
  snapped to it. Before ``t0 + tau`` the Newell trajectory *is* the recorded follower (the
  initial condition; the model says nothing there).
* **Common evaluation window.** All candidates of a calibration are scored on the same samples
  ``t >= t0 + eval_start_s`` with ``eval_start_s`` = the upper ``tau`` bound, so the free
  initial part (where the Newell trajectory equals the record, error 0) never enters any
  candidate's score and candidates with a large ``tau`` are not favoured.
* **v_max is not calibrated** (the paper calibrates ``tau`` and ``w`` only). By default it is
  ``1.1 x`` the follower's maximum speed over the record, estimated from its positions as the
  largest 1-s displacement (robust to GPS jitter), so the free branch only caps unrealistic
  speeds.
* **Grid.** The sampling step ``dt`` is the median step of ``time_s``; every step must equal
  it within ``1e-6`` relative (GPS gaps are filled upstream by the readers).
* **Identifiability.** On the Hefei pairs eq. 6 has a long curved valley in ``(tau, w)``:
  what the data pin down is ``tau * (v_mean + w)`` (the spacing at the mean speed), not
  ``w`` nor ``delta = w * tau`` (see :func:`rmspe_landscape`). The spread over independent
  GA starts measures the optimiser's agreement, not this identifiability.
* **Spacing must be positive** on the evaluation window (eq. 6 divides by ``d_n``); a zero or
  negative observed spacing is an input error.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from .checks import check_pair
from .errors import input_error
from .ga import GAConfig, genetic_algorithm
from .grid import DT_RTOL as DT_RTOL
from .grid import SNAP_SAMPLES
from .meta import derive_seed
from .newell_kernels import _lag, _population_kernel, _simulate, polish_kernel
from .results import NewellFit

__all__ = [
    "rmspe",
    "rmspe_conventional",
    "newell_trajectory",
    "newell_rmspe_population",
    "spacing_errors",
    "calibrate_newell",
    "NewellFit",
    "rmspe_landscape",
    "default_vmax_mps",
    "RmspeObjective",
]


# --------------------------------------------------------------------------- eq. 6
def _error_terms(d_obs: np.ndarray, d_model: np.ndarray) -> np.ndarray:
    d_obs = np.asarray(d_obs, dtype=float)
    d_model = np.asarray(d_model, dtype=float)
    where = "wavetime.newell.rmspe"
    if d_obs.ndim != 1 or d_obs.shape != d_model.shape:
        raise input_error(
            where,
            "arguments 'd_obs', 'd_model'",
            f"shapes {d_obs.shape} and {d_model.shape}",
            "two 1-D arrays of the same length",
        )
    if d_obs.size < 2:
        raise input_error(
            where,
            "argument 'd_obs'",
            f"{d_obs.size} sample(s)",
            "at least 2 samples (eq. 6 divides by M = N - 1)",
        )
    bad = ~(np.isfinite(d_obs) & np.isfinite(d_model))
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise input_error(
            where, f"sample {i}", f"d_obs={d_obs[i]}, d_model={d_model[i]}", "finite spacings"
        )
    if (d_obs == 0).any():
        i = int(np.flatnonzero(d_obs == 0)[0])
        raise input_error(
            where,
            f"sample {i} of 'd_obs'",
            "spacing 0",
            "a non-zero observed spacing (eq. 6 divides by it)",
        )
    return (d_obs - d_model) / d_obs


def rmspe(d_obs: np.ndarray, d_model: np.ndarray) -> float:
    """Spacing RMPSE of eq. 6 **exactly as printed**: ``(1/M) sqrt(sum_{m=0}^{M} e_m^2)``.

    Parameters
    ----------
    d_obs
        Observed spacing ``d_n(m dt) = x_{n-1} - x_n`` at the ``N = M + 1`` samples, m.
    d_model
        Model spacing ``d_n^Newell(m dt) = x_{n-1} - x_n^Newell``, m.

    Returns
    -------
    float
        ``sqrt(sum(((d_obs - d_model) / d_obs)^2)) / (N - 1)`` (dimensionless). The ``1/M`` is
        outside the square root as printed in eq. 6; see :func:`rmspe_conventional`.

    Raises
    ------
    WavetimeInputError
        Shapes differ, fewer than 2 samples, non-finite values, or a zero observed spacing.
    """
    e = _error_terms(d_obs, d_model)
    return float(math.sqrt(float(np.dot(e, e))) / (e.size - 1))


def rmspe_conventional(d_obs: np.ndarray, d_model: np.ndarray) -> float:
    """Conventional RMSPE ``sqrt(mean(((d_obs - d_model) / d_obs)^2))``, for comparison with eq. 6.

    Same arguments and errors as :func:`rmspe`; it has the same minimiser on a fixed set of
    samples, but does not shrink with the record length.
    """
    e = _error_terms(d_obs, d_model)
    return float(math.sqrt(float(np.dot(e, e)) / e.size))


# --------------------------------------------------------------------------- validation
_WHERE = "wavetime.newell"
_PAIR = ("time_s", "x_leader_m", "x_follower_m")


def _checked_pair(
    time_s: Any, x_leader_m: Any, x_follower_m: Any
) -> tuple[np.ndarray, np.ndarray, np.ndarray, float]:
    """A pair of positions on a constant grid (:func:`wavetime.checks.check_pair`, >= 3 samples)."""
    return check_pair(time_s, x_leader_m, x_follower_m, names=_PAIR, source=_WHERE, min_samples=3)


def _first_eval_index(eval_start_s: float, dt: float, n: int) -> int:
    if not (math.isfinite(eval_start_s) and eval_start_s >= 0):
        raise input_error(
            _WHERE,
            "argument 'eval_start_s'",
            repr(eval_start_s),
            "a finite, non-negative time offset",
        )
    i0 = int(math.ceil(eval_start_s / dt - SNAP_SAMPLES))
    if i0 > n - 2:
        raise input_error(
            _WHERE,
            "argument 'eval_start_s'",
            f"{eval_start_s} s",
            f"at most {(n - 2) * dt} s so that eq. 6 has at least 2 samples",
        )
    return i0


def _inverse_spacing(xl: np.ndarray, xf: np.ndarray, i0: int) -> np.ndarray:
    d = xl - xf
    bad = d[i0:] <= 0
    if bad.any():
        i = int(np.flatnonzero(bad)[0]) + i0
        raise input_error(
            _WHERE,
            f"row {i}",
            f"spacing x_leader - x_follower = {d[i]!r} m",
            "a positive spacing (eq. 6 divides by it)",
        )
    inv = np.zeros_like(d)
    inv[i0:] = 1.0 / d[i0:]
    return inv


def _check_vmax(vmax_mps: float) -> float:
    v = float(vmax_mps)
    if not (math.isfinite(v) and v > 0):
        raise input_error(_WHERE, "argument 'vmax_mps'", repr(vmax_mps), "a finite speed > 0")
    return v


def default_vmax_mps(time_s: np.ndarray, x_follower_m: np.ndarray) -> float:
    """Default free-flow speed of eq. 2: ``1.1 x`` the follower's largest 1-s mean speed.

    Parameters
    ----------
    time_s, x_follower_m
        The follower's record on a constant grid.

    Returns
    -------
    float
        ``1.1 * max((x(t + L) - x(t)) / L)`` with ``L`` the whole number of samples closest to
        1 s (at least one); a lower floor of 1 m/s keeps it positive for a standing follower.
    """
    _, _, xf, dt = _checked_pair(time_s, x_follower_m, x_follower_m)
    return _vmax_of(xf, dt)


def _vmax_of(xf: np.ndarray, dt: float) -> float:
    """:func:`default_vmax_mps` of a checked record."""
    lag = max(1, min(int(round(1.0 / dt)), xf.size - 1))
    v = float(np.max((xf[lag:] - xf[:-lag]) / (lag * dt)))
    return max(1.1 * v, 1.0)


class RmspeObjective:
    """Eq. 6 (as printed) of one pair, validated once, for repeated scoring.

    The objective of :func:`calibrate_newell` and of the ``w`` profile
    (:mod:`wavetime.wave_speed`): the pair's arrays, ``1 / d_n`` on the scoring window and the
    window's first index are built once; every call then goes straight to the numba kernels
    (:mod:`wavetime.newell_kernels`).

    Parameters
    ----------
    time_s, x_leader_m, x_follower_m
        The pair on a constant grid (s, m, m).
    vmax_mps
        Free-flow speed of eq. 2 (m/s); ``None`` -> :func:`default_vmax_mps`.
    eval_start_s
        Offset of the first scored sample from ``t0`` (s).

    Raises
    ------
    WavetimeInputError
        Bad pair, bad ``vmax``, a window with fewer than 2 samples, or a non-positive observed
        spacing in the window.
    """

    __slots__ = ("t", "xl", "xf", "inv_d", "dt", "vmax", "i0", "eval_start")

    def __init__(
        self,
        time_s: Any,
        x_leader_m: Any,
        x_follower_m: Any,
        vmax_mps: float | None,
        eval_start_s: float,
    ) -> None:
        t, xl, xf, dt = _checked_pair(time_s, x_leader_m, x_follower_m)
        self._set(t, xl, xf, dt, vmax_mps, eval_start_s)

    @classmethod
    def _of_checked(
        cls,
        t: np.ndarray,
        xl: np.ndarray,
        xf: np.ndarray,
        dt: float,
        vmax_mps: float | None,
        eval_start_s: float,
    ) -> RmspeObjective:
        """The objective of arrays already checked by :func:`_checked_pair`."""
        obj = cls.__new__(cls)
        obj._set(t, xl, xf, dt, vmax_mps, eval_start_s)
        return obj

    def _set(self, t, xl, xf, dt, vmax_mps, eval_start_s) -> None:
        self.t, self.xl, self.xf, self.dt = t, xl, xf, dt
        self.vmax = _vmax_of(xf, dt) if vmax_mps is None else _check_vmax(vmax_mps)
        self.eval_start = float(eval_start_s)
        self.i0 = _first_eval_index(self.eval_start, dt, xl.size)
        self.inv_d = _inverse_spacing(xl, xf, self.i0)

    def check_tau(self, tau_s: np.ndarray) -> None:
        """Every finite candidate ``tau`` within ``[dt, eval_start_s]``, or an error naming it."""
        fin = np.isfinite(tau_s)
        lo, hi = self.dt * (1.0 - 1e-9), self.eval_start * (1.0 + 1e-12)
        bad = fin & ((tau_s < lo) | (tau_s > hi))
        if bad.any():
            p = int(np.flatnonzero(bad)[0])
            raise input_error(
                _WHERE,
                f"candidate {p} of 'tau_s'",
                f"{tau_s[p]!r} s",
                f"dt = {self.dt} s <= tau <= eval_start_s = {self.eval_start} s",
            )

    def score(self, tau_s: np.ndarray, w_mps: np.ndarray) -> np.ndarray:
        """Eq. 6 of every candidate ``(tau_s[p], w_mps[p])`` (contiguous float arrays, unchecked);
        ``inf`` where ``tau`` or ``w`` is not finite or ``tau < dt``."""
        out = np.empty(tau_s.size)
        _population_kernel(
            self.xl, self.xf, self.inv_d, self.dt, tau_s, w_mps, self.vmax, self.i0, out
        )
        return out

    def population(self, pop: np.ndarray) -> np.ndarray:
        """:meth:`score` of a ``(P, 2)`` population of ``(tau, w)`` (the GA's objective)."""
        return self.score(np.ascontiguousarray(pop[:, 0]), np.ascontiguousarray(pop[:, 1]))

    def trajectory(self, tau_s: float, w_mps: float) -> np.ndarray:
        """:func:`newell_trajectory` of the pair."""
        return _trajectory(self.xl, self.xf, self.dt, tau_s, w_mps, self.vmax)

    def errors(self, tau_s: float, w_mps: float) -> np.ndarray:
        """:func:`spacing_errors` of the pair on the scoring window."""
        xn = self.trajectory(tau_s, w_mps)
        i0 = self.i0
        return _error_terms((self.xl - self.xf)[i0:], (self.xl - xn)[i0:])

    def polish(
        self, x0: np.ndarray, f0: float, step: np.ndarray, bounds: np.ndarray, max_evals: int
    ) -> tuple[np.ndarray, float, int]:
        """:func:`wavetime.ga.nelder_mead_polish` of :meth:`population`, compiled (same result)."""
        b = np.asarray(bounds, dtype=float)
        x, f, n = polish_kernel(
            self.xl,
            self.xf,
            self.inv_d,
            self.dt,
            self.vmax,
            self.i0,
            np.asarray(x0, dtype=float),
            float(f0),
            np.asarray(step, dtype=float),
            np.ascontiguousarray(b[:, 0]),
            np.ascontiguousarray(b[:, 1]),
            int(max_evals),
        )
        return x, float(f), int(n)


# --------------------------------------------------------------------------- public API
def newell_trajectory(
    time_s: np.ndarray,
    x_leader_m: np.ndarray,
    x_follower_m: np.ndarray,
    tau_s: float,
    w_mps: float,
    vmax_mps: float,
) -> np.ndarray:
    """The follower's Newell trajectory (eq. 1-3) driven by the leader's recorded trajectory.

    Parameters
    ----------
    time_s
        Sample times on a constant grid of step ``dt`` (s).
    x_leader_m, x_follower_m
        Recorded positions of the leader ``x_{n-1}`` and of the follower ``x_n`` (m).
    tau_s
        Newell's time shift ``tau`` (s), at least ``dt``; need not be a multiple of ``dt``.
    w_mps
        Wave speed ``w`` (m/s); the space shift is ``delta = w * tau`` (eq. 3).
    vmax_mps
        Free-flow speed ``v_max`` of eq. 2 (m/s).

    Returns
    -------
    numpy.ndarray
        ``x_n^Newell`` on the grid: the recorded follower for ``t < t0 + tau`` (initial
        condition), then ``min(x_n(t - tau) + v_max tau, x_{n-1}(t - tau) - w tau)`` with values
        at ``t - tau`` linearly interpolated from already-computed samples (module docstring).

    Raises
    ------
    WavetimeInputError
        Bad shapes, non-finite values, a non-constant grid, ``tau < dt`` or a bad ``vmax``.
    """
    _, xl, xf, dt = _checked_pair(time_s, x_leader_m, x_follower_m)
    return _trajectory(xl, xf, dt, tau_s, w_mps, vmax_mps)


def _trajectory(
    xl: np.ndarray, xf: np.ndarray, dt: float, tau_s: float, w_mps: float, vmax_mps: float
) -> np.ndarray:
    """:func:`newell_trajectory` of a checked pair (``tau``, ``w`` and ``vmax`` checked here)."""
    tau = float(tau_s)
    w = float(w_mps)
    if not (math.isfinite(tau) and tau >= dt * (1.0 - 1e-9)):
        raise input_error(_WHERE, "argument 'tau_s'", repr(tau_s), f"a finite tau >= dt = {dt} s")
    if not math.isfinite(w):
        raise input_error(_WHERE, "argument 'w_mps'", repr(w_mps), "a finite wave speed")
    vmax = _check_vmax(vmax_mps)
    k, r, start = _lag(tau, dt)
    buf = np.empty_like(xl)
    _simulate(buf, xl, xf, k, r, start, w * tau, vmax * tau)
    return buf


def spacing_errors(
    time_s: np.ndarray,
    x_leader_m: np.ndarray,
    x_follower_m: np.ndarray,
    tau_s: float,
    w_mps: float,
    vmax_mps: float,
    eval_start_s: float,
) -> np.ndarray:
    """The terms ``e_m = (d_n - d_n^Newell) / d_n`` of eq. 6 on the scoring window.

    The samples are those :func:`calibrate_newell` scores, ``t >= t0 + eval_start_s``, so
    ``sqrt(sum e^2) / (N - 1)`` is the calibration's eq. 6 value (:func:`rmspe`).

    Parameters
    ----------
    time_s, x_leader_m, x_follower_m
        The pair on a constant grid (s, m, m).
    tau_s, w_mps, vmax_mps
        Newell's parameters (s, m/s, m/s).
    eval_start_s
        Start of the scoring window after the first sample (s).

    Returns
    -------
    numpy.ndarray
        One relative spacing error per sample of the window.
    """
    t, xl, xf, dt = _checked_pair(time_s, x_leader_m, x_follower_m)
    i0 = _first_eval_index(float(eval_start_s), dt, t.size)
    xn = newell_trajectory(t, xl, xf, tau_s, w_mps, vmax_mps)
    return _error_terms((xl - xf)[i0:], (xl - xn)[i0:])


def newell_rmspe_population(
    time_s: np.ndarray,
    x_leader_m: np.ndarray,
    x_follower_m: np.ndarray,
    tau_s: np.ndarray,
    w_mps: np.ndarray,
    vmax_mps: float,
    eval_start_s: float,
) -> np.ndarray:
    """Eq. 6 (as printed) of the Newell trajectory for a whole population of ``(tau, w)``.

    One numba call scores every candidate; all of them on the same samples
    ``t >= t0 + eval_start_s`` (the calibration passes the upper ``tau`` bound, so the
    initial-condition part never enters a score).

    Parameters
    ----------
    time_s, x_leader_m, x_follower_m
        The pair on a constant grid (s, m, m).
    tau_s, w_mps
        Candidate time shifts (s) and wave speeds (m/s), two 1-D arrays of the same length P.
    vmax_mps
        Free-flow speed of eq. 2 (m/s).
    eval_start_s
        Offset of the first scored sample from ``t0`` (s); every finite ``tau`` must satisfy
        ``dt <= tau <= eval_start_s``.

    Returns
    -------
    numpy.ndarray
        Shape ``(P,)``: the RMPSE of each candidate; ``inf`` where ``tau`` or ``w`` is not finite.

    Raises
    ------
    WavetimeInputError
        Bad pair, bad ``vmax``, a finite ``tau`` outside ``[dt, eval_start_s]``, a window with
        fewer than 2 samples, or a non-positive observed spacing in the window.
    """
    obj = RmspeObjective(time_s, x_leader_m, x_follower_m, _check_vmax(vmax_mps), eval_start_s)
    tau = np.ascontiguousarray(tau_s, dtype=float)
    w = np.ascontiguousarray(w_mps, dtype=float)
    if tau.ndim != 1 or w.shape != tau.shape:
        raise input_error(
            _WHERE,
            "arguments 'tau_s', 'w_mps'",
            f"shapes {tau.shape}, {w.shape}",
            "two 1-D arrays of the same length",
        )
    obj.check_tau(tau)
    return obj.score(tau, w)


def _check_bounds(name: str, b: Any) -> tuple[float, float]:
    try:
        lo, hi = (float(v) for v in b)
    except (TypeError, ValueError):
        raise input_error(_WHERE, f"argument '{name}'", repr(b), "a pair (low, high)") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise input_error(_WHERE, f"argument '{name}'", repr(b), "finite low < high")
    return lo, hi


def calibrate_newell(
    time_s: np.ndarray,
    x_leader_m: np.ndarray,
    x_follower_m: np.ndarray,
    *,
    tau_bounds_s: tuple[float, float] = (0.1, 3.0),
    w_bounds_mps: tuple[float, float] = (1.0, 10.0),
    vmax_mps: float | None = None,
    ga: GAConfig | None = None,
    seed: int,
    n_starts: int = 3,
) -> NewellFit:
    """Calibrate Newell's ``(tau, w)`` of one pair by minimising eq. 6 with the GA (section 3.2).

    Each start is one :func:`wavetime.ga.genetic_algorithm` run (GA + Nelder-Mead polish) over
    the box ``tau_bounds_s x w_bounds_mps``, every candidate scored by eq. 6 as printed on the
    common window ``t >= t0 + tau_bounds_s[1]``.

    Parameters
    ----------
    time_s, x_leader_m, x_follower_m
        The pair on a constant grid (s, m, m).
    tau_bounds_s
        Search bounds of ``tau`` (s); the lower one must be ``>= dt``. The upper one is also
        the start of the common scoring window (module docstring).
    w_bounds_mps
        Search bounds of ``w`` (m/s).
    vmax_mps
        Free-flow speed of eq. 2 (not calibrated); ``None`` -> :func:`default_vmax_mps`.
    ga
        GA settings; ``None`` -> ``GAConfig()``.
    seed
        Base seed; start ``k`` uses ``derive_seed(seed, "newell-start", k)``.
    n_starts
        Number of independent GA runs; the best is reported, the spread measures their
        disagreement (a sign of weak identifiability or of too short a search).

    Returns
    -------
    NewellFit
        ``tau_s, w_mps, delta_m = tau_s·w_mps, rmspe`` (best start), ``tau_s_spread,
        w_mps_spread, rmspe_spread`` (max - min over the starts), ``n_starts``, ``n_evals``
        (total objective evaluations), ``collapsed`` (any start ended with a collapsed
        population, see :class:`wavetime.ga.GAResult`) and ``vmax_mps`` (the value used).
    """
    ga = GAConfig() if ga is None else ga
    if int(n_starts) < 1:
        raise input_error(_WHERE, "argument 'n_starts'", repr(n_starts), "an integer >= 1")
    t_lo, t_hi = _check_bounds("tau_bounds_s", tau_bounds_s)
    w_lo, w_hi = _check_bounds("w_bounds_mps", w_bounds_mps)
    t, xl, xf, dt = _checked_pair(time_s, x_leader_m, x_follower_m)
    if t_lo < dt * (1.0 - 1e-9):
        raise input_error(
            _WHERE,
            "argument 'tau_bounds_s'",
            f"lower bound {t_lo} s",
            f"a lower bound >= the sampling step dt = {dt} s (eq. 1 needs tau >= dt)",
        )
    obj = RmspeObjective._of_checked(t, xl, xf, dt, vmax_mps, t_hi)
    vmax = obj.vmax
    bounds = np.array([[t_lo, t_hi], [w_lo, w_hi]])
    results = [
        genetic_algorithm(
            obj.population, bounds, ga, derive_seed(seed, "newell-start", k), polish=obj.polish
        )
        for k in range(int(n_starts))
    ]
    xs = np.array([r.x for r in results])
    fs = np.array([r.fun for r in results])
    best = int(np.argmin(fs))
    tau, w = float(xs[best, 0]), float(xs[best, 1])
    return NewellFit(
        tau_s=tau,
        w_mps=w,
        delta_m=tau * w,
        rmspe=float(fs[best]),
        tau_s_spread=float(np.ptp(xs[:, 0])),
        w_mps_spread=float(np.ptp(xs[:, 1])),
        rmspe_spread=float(np.ptp(fs)),
        n_starts=int(n_starts),
        n_evals=int(sum(r.n_evals for r in results)),
        collapsed=bool(any(r.collapsed for r in results)),
        vmax_mps=float(vmax),
    )


def rmspe_landscape(
    time_s: np.ndarray,
    x_leader_m: np.ndarray,
    x_follower_m: np.ndarray,
    tau_grid_s: np.ndarray,
    w_grid_mps: np.ndarray,
    vmax_mps: float,
    *,
    eval_start_s: float | None = None,
) -> np.ndarray:
    """Eq. 6 (as printed) on a ``tau x w`` grid, for the identifiability study.

    Parameters
    ----------
    time_s, x_leader_m, x_follower_m
        The pair on a constant grid (s, m, m).
    tau_grid_s, w_grid_mps
        1-D grids of ``tau`` (s, each ``>= dt``) and ``w`` (m/s).
    vmax_mps
        Free-flow speed of eq. 2 (m/s).
    eval_start_s
        Start of the common scoring window; ``None`` -> ``max(tau_grid_s)``.

    Returns
    -------
    numpy.ndarray
        Shape ``(len(tau_grid_s), len(w_grid_mps))``.
    """
    tau = np.asarray(tau_grid_s, dtype=float).ravel()
    w = np.asarray(w_grid_mps, dtype=float).ravel()
    if tau.size == 0 or w.size == 0:
        raise input_error(
            _WHERE,
            "arguments 'tau_grid_s', 'w_grid_mps'",
            f"sizes {tau.size}, {w.size}",
            "non-empty grids",
        )
    start = float(np.max(tau)) if eval_start_s is None else float(eval_start_s)
    tt, ww = np.meshgrid(tau, w, indexing="ij")
    out = newell_rmspe_population(
        time_s, x_leader_m, x_follower_m, tt.ravel(), ww.ravel(), vmax_mps, start
    )
    return out.reshape(tau.size, w.size)
