"""wavetime.nelder_mead against scipy 1.17's bounded Nelder-Mead, bit for bit."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from numba import njit
from scipy.optimize import minimize

from wavetime.nelder_mead import NO_MAXITER, nm_ask, nm_result, nm_state, nm_tell


@njit(cache=True)
def _rosen(x):
    s = 0.0
    for i in range(x.size - 1):
        s += 100.0 * (x[i + 1] - x[i] ** 2) ** 2 + (1 - x[i]) ** 2
    if x.size == 1:
        s = (x[0] - 0.3) ** 2
    return s


@njit(cache=True)
def _steps(x):
    """A staircase: many ties, so the vertex order's stability matters."""
    s = 0.0
    for v in x:
        s += np.floor(4.0 * abs(v - 0.25))
    return s


@njit(cache=True)
def _run(kind, sim, lb, ub, adaptive, xatol, fatol, maxfev, maxiter):
    st = nm_state(sim, lb, ub, adaptive, xatol, fatol, maxfev, maxiter)
    x = np.empty(sim.shape[1])
    while nm_ask(st, x):
        nm_tell(st, _rosen(x) if kind == 0 else _steps(x))
    return nm_result(st)


def _scipy(kind, sim, lb, ub, adaptive, xatol, fatol, maxfev, maxiter):
    f = (lambda x: float(_rosen(x))) if kind == 0 else (lambda x: float(_steps(x)))
    options = {"initial_simplex": sim, "xatol": xatol, "fatol": fatol, "adaptive": adaptive}
    options["maxfev"] = maxfev
    if maxiter is not None:
        options["maxiter"] = maxiter
    bounds = list(zip(lb, ub, strict=True))
    return minimize(f, sim[0], method="Nelder-Mead", bounds=bounds, options=options)


def _simplex(rng, n, lb, ub, where):
    x0 = rng.uniform(lb, ub)
    if where == "upper":  # vertices past the upper bound: scipy's reflection
        x0 = ub - 0.01
    sim = np.vstack([x0] + [x0 + 0.3 * np.eye(n)[i] for i in range(n)])
    return sim


#: numpy's argsort (so scipy's vertex order) is stable only on <= 3 values: the staircase's
#: ties are compared up to D = 2 (the module docstring)
CASES = [
    c
    for c in itertools.product(
        (0, 1),  # objective
        (1, 2, 3),  # dimension
        (False, True),  # adaptive
        ("inside", "upper"),
        (1, 2, 3, 5, 8, 13, 30, 200),  # maxfev
        (None, 4),  # maxiter
    )
    if not (c[0] == 1 and c[1] == 3)
]


@pytest.mark.parametrize(("kind", "n", "adaptive", "where", "maxfev", "maxiter"), CASES)
def test_same_as_scipy_bit_for_bit(kind, n, adaptive, where, maxfev, maxiter):
    rng = np.random.default_rng([kind, n, maxfev, int(adaptive)])
    lb, ub = np.full(n, -1.5), np.full(n, 2.0)
    sim = _simplex(rng, n, lb, ub, where)
    ref = _scipy(kind, sim, lb, ub, adaptive, 1e-6, 1e-8, maxfev, maxiter)
    x, fun, nfev, flag = _run(
        kind, sim, lb, ub, adaptive, 1e-6, 1e-8, maxfev, NO_MAXITER if maxiter is None else maxiter
    )
    assert nfev == ref.nfev
    assert np.array_equal(x, ref.x), (x, ref.x)
    assert fun == ref.fun or (np.isnan(fun) and np.isnan(ref.fun))
    assert flag == ref.status


def test_it_minimises():
    """Not only scipy's steps: the minimum of Rosenbrock's function is found."""
    lb, ub = np.full(2, -2.0), np.full(2, 2.0)
    sim = np.array([[-1.0, 1.5], [-0.7, 1.5], [-1.0, 1.8]])
    x, fun, _, flag = _run(0, sim, lb, ub, False, 1e-10, 1e-12, 5000, NO_MAXITER)
    assert flag == 0 and fun < 1e-12 and np.allclose(x, 1.0, atol=1e-5)
