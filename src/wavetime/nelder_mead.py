"""Scipy's bounded Nelder-Mead as a compiled ask/tell state machine, for objectives that are
themselves compiled.

Why hand-written: a compiled objective called from ``scipy.optimize.minimize(method=
"Nelder-Mead")`` pays scipy's Python loop and the Python call per evaluation (~25 µs), which
measured more than the objective itself in two places: the Newell GA's polish (eq. 6, ~600
evaluations per pair: about 60 % of the ``newell`` step's CPU) and the robust OU fit (~60
evaluations per call, 13 calls per pair: two thirds of ``robust_run``'s CPU), both on
``benchmarks/bench_spine_steps.py``'s NGSIM pieces. Why ask/tell: numba cannot cache a
compiled function that takes another compiled function as an argument (the dispatcher's type
is its identity, so every process would compile again), so the optimiser does not call the
objective: the caller's compiled loop does ::

    st = nm_state(sim, lb, ub, adaptive, xatol, fatol, maxfev, maxiter)
    x = np.empty(n)
    while nm_ask(st, x):
        nm_tell(st, objective(x, ...))
    x_best, f_best, nfev, warnflag = nm_result(st)

The steps are scipy 1.17's ``_minimize_neldermead`` with ``bounds`` and ``initial_simplex``
(the simplex given here is reflected into the box and clipped as scipy does): the same
reflection, expansion, contraction and shrink arithmetic, the same clipping, vertex order by a
stable sort, NaN last (numpy's ``argsort`` is that on at most 3 values, i.e. D <= 2; on 4 or
more it uses a SIMD sort that is not stable, so with D >= 3 and tied values the order, and the
path, can differ from scipy's: the callers here have D <= 2), the same ``maxfev`` semantics (an
evaluation past ``maxfev`` ends the iteration where scipy's ``_MaxFuncCallError`` ends it) and
``maxiter``. ``tests/test_nelder_mead.py`` checks ``x``, ``fun`` and ``nfev`` against scipy bit
for bit.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["nm_ask", "nm_result", "nm_state", "nm_tell"]

# phases of the state machine (ist[0])
_INIT, _LOOP, _REFLECT, _EXPAND, _CONTRACT_OUT, _CONTRACT_IN, _SHRINK, _DONE = range(8)
#: a maxiter that never binds (scipy's np.inf)
NO_MAXITER = 2**62


@njit(cache=True)
def _lt(a, b):  # pragma: no cover - numba
    """numpy's sort order for floats: NaN after everything."""
    return a < b or (b != b and a == a)


@njit(cache=True)
def _sort(sim, fsim):  # pragma: no cover - numba
    """Vertices by ``fsim``, stable, NaN last (numpy's argsort on <= 3 values)."""
    for i in range(1, fsim.size):
        j = i
        while j > 0 and _lt(fsim[j], fsim[j - 1]):
            fsim[j], fsim[j - 1] = fsim[j - 1], fsim[j]
            for c in range(sim.shape[1]):
                sim[j, c], sim[j - 1, c] = sim[j - 1, c], sim[j, c]
            j -= 1


@njit(cache=True)
def _clip(x, lb, ub):  # pragma: no cover - numba
    for j in range(x.size):
        x[j] = min(max(x[j], lb[j]), ub[j])


@njit(cache=True)
def nm_state(sim0, lb, ub, adaptive, xatol, fatol, maxfev, maxiter):  # pragma: no cover
    """A new optimisation from the initial simplex ``sim0`` ((N+1) x N, not modified).

    Parameters
    ----------
    sim0
        Initial simplex; reflected into the box above ``ub`` and clipped (scipy's rule).
    lb, ub
        Bounds (length N).
    adaptive
        scipy's ``adaptive`` coefficients (Gao & Han 2012); else 1, 2, 0.5, 0.5.
    xatol, fatol, maxfev, maxiter
        scipy's options (``maxiter``: :data:`NO_MAXITER` for none).

    Returns
    -------
    tuple
        The state for :func:`nm_ask`, :func:`nm_tell`, :func:`nm_result`.
    """
    n1, n = sim0.shape
    sim = sim0.copy()
    for i in range(n1):
        for j in range(n):
            v = sim[i, j]
            if v > ub[j]:
                v = 2 * ub[j] - v
            sim[i, j] = min(max(v, lb[j]), ub[j])
    fsim = np.full(n1, np.inf)
    coef = np.empty(8)
    if adaptive:
        dim = float(n)
        coef[0], coef[1] = 1.0, 1 + 2 / dim
        coef[2], coef[3] = 0.75 - 1 / (2 * dim), 1 - 1 / dim
    else:
        coef[0], coef[1], coef[2], coef[3] = 1.0, 2.0, 0.5, 0.5
    coef[4], coef[5] = xatol, fatol
    coef[6] = 0.0  # f at the reflection point
    work = np.empty((3, n))  # xbar, xr, xe / xc
    # phase, k, nfev, iterations, maxfev, maxiter
    ist = np.array([_INIT, 0, 0, 1, maxfev, maxiter], dtype=np.int64)
    return sim, fsim, lb.copy(), ub.copy(), coef, work, ist


@njit(cache=True)
def _end_iteration(st, counted):  # pragma: no cover - numba
    sim, fsim, _, _, _, _, ist = st
    if counted:
        ist[3] += 1
    _sort(sim, fsim)
    ist[0] = _LOOP


@njit(cache=True)
def _request(st, src, x):  # pragma: no cover - numba
    """Ask for f(src) unless maxfev is reached (then the iteration ends, uncounted)."""
    ist = st[6]
    if ist[2] >= ist[4]:
        _end_iteration(st, False)
        return False
    ist[2] += 1
    x[:] = src
    return True


@njit(cache=True)
def nm_ask(st, x):  # pragma: no cover - numba
    """Write the next point to evaluate into ``x`` and return True; False when finished."""
    sim, fsim, lb, ub, coef, work, ist = st
    n = sim.shape[1]
    while True:
        phase = ist[0]
        if phase == _INIT:
            if ist[1] > n or ist[2] >= ist[4]:
                _sort(sim, fsim)
                ist[0] = _LOOP
                continue
            ist[2] += 1
            x[:] = sim[ist[1]]
            return True
        if phase == _LOOP:
            if not (ist[2] < ist[4] and ist[3] < ist[5]):
                ist[0] = _DONE
                return False
            conv = True
            for i in range(1, n + 1):
                for j in range(n):
                    if not abs(sim[i, j] - sim[0, j]) <= coef[4]:
                        conv = False
                if not abs(fsim[0] - fsim[i]) <= coef[5]:
                    conv = False
            if conv:
                ist[0] = _DONE
                return False
            rho = coef[0]
            for j in range(n):
                acc = sim[0, j]
                for i in range(1, n):
                    acc += sim[i, j]
                work[0, j] = acc / n
                work[1, j] = (1 + rho) * work[0, j] - rho * sim[n, j]
            _clip(work[1], lb, ub)
            ist[0] = _REFLECT
            ist[2] += 1  # the loop condition guarantees nfev < maxfev here
            x[:] = work[1]
            return True
        if _EXPAND <= phase <= _CONTRACT_IN:  # a point computed by nm_tell
            if _request(st, work[2], x):
                return True
            continue
        if phase == _SHRINK:
            k = ist[1]
            if k > n:
                _end_iteration(st, True)
                continue
            sigma = coef[3]
            for j in range(n):
                sim[k, j] = sim[0, j] + sigma * (sim[k, j] - sim[0, j])
            _clip(sim[k], lb, ub)
            if _request(st, sim[k], x):
                return True
            continue
        return False


@njit(cache=True)
def nm_tell(st, f):  # pragma: no cover - numba
    """The objective's value at the point :func:`nm_ask` gave last."""
    sim, fsim, lb, ub, coef, work, ist = st
    n = sim.shape[1]
    phase = ist[0]
    rho, chi, psi = coef[0], coef[1], coef[2]
    if phase == _INIT:
        fsim[ist[1]] = f
        ist[1] += 1
    elif phase == _REFLECT:
        coef[6] = f
        if f < fsim[0]:
            for j in range(n):
                work[2, j] = (1 + rho * chi) * work[0, j] - rho * chi * sim[n, j]
            _clip(work[2], lb, ub)
            ist[0] = _EXPAND
        elif f < fsim[n - 1]:
            sim[n] = work[1]
            fsim[n] = f
            _end_iteration(st, True)
        elif f < fsim[n]:
            for j in range(n):
                work[2, j] = (1 + psi * rho) * work[0, j] - psi * rho * sim[n, j]
            _clip(work[2], lb, ub)
            ist[0] = _CONTRACT_OUT
        else:
            for j in range(n):
                work[2, j] = (1 - psi) * work[0, j] + psi * sim[n, j]
            _clip(work[2], lb, ub)
            ist[0] = _CONTRACT_IN
    elif phase == _EXPAND:
        if f < coef[6]:
            sim[n] = work[2]
            fsim[n] = f
        else:
            sim[n] = work[1]
            fsim[n] = coef[6]
        _end_iteration(st, True)
    elif _CONTRACT_OUT <= phase <= _CONTRACT_IN:
        if (f <= coef[6]) if phase == _CONTRACT_OUT else (f < fsim[n]):
            sim[n] = work[2]
            fsim[n] = f
            _end_iteration(st, True)
        else:
            ist[0] = _SHRINK
            ist[1] = 1
    elif phase == _SHRINK:
        fsim[ist[1]] = f
        ist[1] += 1


@njit(cache=True)
def nm_result(st):  # pragma: no cover - numba
    """``(x, fun, nfev, warnflag)`` as scipy reports them (warnflag 1: maxfev, 2: maxiter)."""
    sim, fsim, _, _, _, _, ist = st
    fval = fsim[0]
    for v in fsim:
        if v != v:
            fval = v
            break
        if v < fval:
            fval = v
    flag = 1 if ist[2] >= ist[4] else (2 if ist[3] >= ist[5] else 0)
    return sim[0].copy(), fval, ist[2], flag
