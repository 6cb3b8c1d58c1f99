"""Numba kernels of Newell's calibration: the eq. 1-3 simulation, eq. 6, and the compiled polish.

:mod:`wavetime.newell` documents the model and the choices; this module holds its compiled
parts:

* :func:`_simulate` / :func:`_score_point` / :func:`_population_kernel`: the Newell trajectory
  (eq. 1-3) on the sampling grid and eq. 6 (as printed) of one candidate or a population.
* :func:`polish_kernel`: the GA's Nelder-Mead polish (:func:`wavetime.ga.nelder_mead_polish`)
  compiled with this objective inside, on :mod:`wavetime.nelder_mead`. **Why compiled:**
  ``benchmarks/bench_newell.py`` and ``bench_spine_steps.py`` showed scipy's
  ``minimize(method="Nelder-Mead")`` calling the objective through Python at ~25 us per
  evaluation, 600 evaluations per pair: ~60 % of the ``newell`` step's CPU, for an objective
  that costs ~2 us compiled. The kernel runs scipy 1.17's ``_minimize_neldermead`` steps
  (:mod:`wavetime.nelder_mead`, ``adaptive=True``, ``bounds`` ``[0, 1]^D``,
  ``initial_simplex``, ``maxfev``, ``xatol``, ``fatol``) the way
  :func:`wavetime.ga._nelder_mead_run` calls it (box-normalised coordinates, the known start
  value not re-evaluated, the budget counted the same way, the best point ever evaluated
  returned), followed by :func:`wavetime.ga.nelder_mead_polish`'s restart rule; with D = 2
  it visits the same points and returns the same bytes as the scipy path
  (``tests/test_newell.py`` checks it against ``nelder_mead_polish``).
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from .grid import snap
from .nelder_mead import NO_MAXITER, nm_ask, nm_result, nm_state, nm_tell

#: The settings of :func:`wavetime.ga.nelder_mead_polish` the kernel reproduces (kept equal to
#: ``wavetime.ga.POLISH_*`` by ``tests/test_newell.py``).
POLISH_XTOL = 1e-8
POLISH_FTOL = 1e-12
POLISH_RESTART_FTOL = 1e-9


# --------------------------------------------------------------------------- eq. 1-3, eq. 6
@njit(cache=True)
def _lag(tau_s: float, dt_s: float) -> tuple[int, float, int]:
    """Split ``tau/dt`` into ``(k, r, start)``: ``t_i - tau`` lies between ``i-k-1`` and ``i-k``.

    ``r`` is the weight of sample ``i-k-1`` (0 when ``tau`` is a multiple of ``dt``) and
    ``start`` the first index with ``t_i >= t0 + tau``.
    """
    q = snap(tau_s / dt_s)
    k = int(math.floor(q))
    r = q - k
    start = k if r == 0.0 else k + 1
    return k, r, start


@njit(cache=True, boundscheck=False)
def _simulate(buf, x_leader, x_follower, k, r, start, delta_m, free_m):
    """Fill ``buf`` with the Newell trajectory (eq. 1-3) for lag ``(k, r)``; see module doc.

    Indices are unsigned (they are never negative: ``start >= k + (r > 0)``), which spares
    numba's negative-index wraparound in this hot loop.
    """
    n = x_leader.size
    for i in range(min(start, n)):
        buf[i] = x_follower[i]
    s = 1.0 - r
    if r == 0.0:
        for j in range(max(n - start, 0)):
            i = np.uint64(j + start)
            ik = np.uint64(j + start - k)
            a = buf[ik] + free_m
            b = x_leader[ik] - delta_m
            buf[i] = a if a < b else b
    else:
        for j in range(max(n - start, 0)):
            i = np.uint64(j + start)
            ik = np.uint64(j + start - k)
            ik1 = np.uint64(j + start - k - 1)
            a = s * buf[ik] + r * buf[ik1] + free_m
            b = s * x_leader[ik] + r * x_leader[ik1] - delta_m
            buf[i] = a if a < b else b


@njit(cache=True, boundscheck=False)
def _sum_sq_rel_error(buf, x_follower, inv_d, i0):
    """``sum_{i >= i0} ((buf_i - x_f,i) / d_i)^2`` with two interleaved accumulators."""
    n = buf.size
    acc0 = 0.0
    acc1 = 0.0
    i = i0
    while i + 1 < n:
        e0 = (buf[i] - x_follower[i]) * inv_d[i]
        e1 = (buf[i + 1] - x_follower[i + 1]) * inv_d[i + 1]
        acc0 += e0 * e0
        acc1 += e1 * e1
        i += 2
    if i < n:
        e0 = (buf[i] - x_follower[i]) * inv_d[i]
        acc0 += e0 * e0
    return acc0 + acc1


@njit(cache=True)
def _score_point(x_leader, x_follower, inv_d, dt_s, tau, w, vmax_mps, i0, buf):
    """Eq. 6 (as printed) on samples ``i >= i0`` of one candidate; ``inf`` if it is invalid."""
    if not (math.isfinite(tau) and math.isfinite(w)) or tau < dt_s * (1.0 - 1e-9):
        return np.inf
    k, r, start = _lag(tau, dt_s)
    _simulate(buf, x_leader, x_follower, k, r, start, w * tau, vmax_mps * tau)
    return math.sqrt(_sum_sq_rel_error(buf, x_follower, inv_d, i0)) / (x_leader.size - i0 - 1)


@njit(cache=True)
def _population_kernel(x_leader, x_follower, inv_d, dt_s, tau_s, w_mps, vmax_mps, i0, out):
    """Eq. 6 (as printed) on samples ``i >= i0`` for every candidate ``(tau_s[p], w_mps[p])``."""
    buf = np.empty(x_leader.size)
    for p in range(tau_s.size):
        out[p] = _score_point(
            x_leader, x_follower, inv_d, dt_s, tau_s[p], w_mps[p], vmax_mps, i0, buf
        )


# --------------------------------------------------------------------------- the polish
@njit(cache=True)
def _one(data, u, lo, width, state, best_u, u0, f0, max_evals):
    """One objective value as ``wavetime.ga._nelder_mead_run.one`` gives it to scipy.

    ``state = [n_evals, best_f]`` (floats): the known start value is not re-evaluated, the
    budget spent gives inf, the best point ever evaluated is kept in ``best_u``.
    """
    if state[0] == 0.0 and state[1] == f0 and u[0] == u0[0] and u[1] == u0[1]:
        return f0  # the start vertex's value is known
    if state[0] >= max_evals:
        return np.inf
    state[0] += 1.0
    xl, xf, inv_d, dt_s, vmax_mps, i0, buf = data
    v = _score_point(
        xl, xf, inv_d, dt_s, lo[0] + u[0] * width[0], lo[1] + u[1] * width[1], vmax_mps, i0, buf
    )
    if not math.isfinite(v):
        v = np.inf
    if v < state[1]:
        state[1] = v
        best_u[:] = u
    return v


@njit(cache=True)
def _nm_run(data, x0, f0, step, lo, hi, max_evals):
    """:func:`wavetime.ga._nelder_mead_run` compiled: ``(x, f, n_evals, converged)``; the
    Nelder-Mead steps are :mod:`wavetime.nelder_mead`'s (scipy's, adaptive)."""
    width = hi - lo
    dim = lo.size
    simplex = np.empty((dim + 1, dim))
    for j in range(dim + 1):
        simplex[j] = x0
    for d in range(dim):
        h = step[d]
        simplex[d + 1, d] += h if x0[d] + h <= hi[d] else -h
    for j in range(dim + 1):
        simplex[j] = (np.minimum(np.maximum(simplex[j], lo), hi) - lo) / width
    u0 = simplex[0].copy()
    best_u = u0.copy()
    state = np.array([0.0, f0])
    fatol = POLISH_FTOL * max(abs(f0), 1e-300)
    st = nm_state(
        simplex, np.zeros(dim), np.ones(dim), True, POLISH_XTOL, fatol, max_evals + 1, NO_MAXITER
    )
    u = np.empty(dim)
    while nm_ask(st, u):
        nm_tell(st, _one(data, u, lo, width, state, best_u, u0, f0, max_evals))
    flag = nm_result(st)[3]
    x = np.minimum(np.maximum(lo + best_u * width, lo), hi)
    return x, state[1], int(state[0]), flag == 0


@njit(cache=True)
def polish_kernel(x_leader, x_follower, inv_d, dt_s, vmax_mps, i0, x0, f0, step, lo, hi, max_evals):
    """:func:`wavetime.ga.nelder_mead_polish` of eq. 6 over ``(tau, w)``, compiled (module doc).

    Parameters
    ----------
    x_leader, x_follower, inv_d, dt_s, vmax_mps, i0
        The pair as :class:`wavetime.newell.RmspeObjective` holds it.
    x0, f0, step, lo, hi, max_evals
        As :func:`wavetime.ga.nelder_mead_polish` (``lo``/``hi`` the bounds' columns).

    Returns
    -------
    (x, f, n_evals)
        The same values as ``nelder_mead_polish`` on the same objective.
    """
    data = (x_leader, x_follower, inv_d, dt_s, vmax_mps, i0, np.empty(x_leader.size))
    dim = lo.size
    x = np.minimum(np.maximum(x0.copy(), lo), hi)
    fx = f0
    used = 0
    while max_evals - used >= dim + 1:
        xn, fn, n, converged = _nm_run(data, x, fx, step, lo, hi, max_evals - used)
        used += n
        improved = fn < fx - POLISH_RESTART_FTOL * max(abs(fx), 1e-300)
        if fn < fx:
            x, fx = xn, fn
        if not (converged and improved):
            break
    return x, fx, used
