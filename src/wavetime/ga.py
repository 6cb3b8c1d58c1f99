"""A real-coded genetic algorithm, vectorised over the population, with a final polish.

The paper calibrates every model with "the Genetic algorithm" (section 3.2, eq. 6: Newell's
``(tau, w)``; section 6, eq. 27-29: the stochastic model's parameters) without giving its
operators. This module fixes a standard, generic real-coded GA:

* **initialisation** uniform in the box ``bounds``;
* **selection** by tournaments of ``tournament`` individuals (lowest objective wins; ties go
  to the first drawn);
* **crossover** BLX-alpha (alpha = 0.5): with probability ``crossover_rate`` a pair of parents
  gives two children drawn uniformly, gene by gene, in the parents' interval widened by alpha
  times its length on both sides; otherwise the children are copies of the parents;
* **mutation** each gene with probability ``mutation_rate`` gets a Gaussian step of standard
  deviation ``mutation_scale x`` (bound width);
* **bounds** children are *clipped* into the box (so an optimum on a bound - frequent for
  Newell's ``w`` on the Hefei pairs - is reachable exactly);
* **elitism** the ``elite`` best individuals pass unchanged; their objective values are kept
  (not re-evaluated), so each generation costs ``pop_size - elite`` evaluations in **one**
  call of the objective on a ``(pop_size - elite, D)`` array. (For a noisy objective, fix
  its random numbers across calls - common random numbers - if elites must stay comparable.)
* **polish** (``polish_evals > 0``) the GA's best individual is refined by a bounded
  Nelder-Mead simplex search (adaptive coefficients of Gao & Han 2012, points clipped into
  the box) of at most ``polish_evals`` evaluations, started from a simplex scaled by the
  spread of the final population. A GA locates the basin cheaply but converges slowly inside
  a long curved valley such as Newell's ``(tau, w)`` valley; the simplex follows the valley.
  This is the memetic analogue of ``scipy.optimize.differential_evolution(polish=True)``.
  The polish never worsens the result (the GA's best is a vertex of the simplex).

The GA and the polish are two stages of one optimiser: ``GAResult.history`` is the GA's
best per generation, ``GAResult.fun`` the final value (``<= history[-1]``).

Non-finite objective values count as ``+inf``. The GA stops after ``generations``
generations, or earlier when (``tol > 0``) the best value improved by less than ``tol`` over
the last ``patience`` generations, or when the population **collapsed**: its spread fell to
~0, either in parameter space (every coordinate's range below ``1e-9`` of its bound width)
or in objective space (all values equal within ``1e-12`` relative, or all non-finite, e.g. a
flat objective). A collapse before the last generation is a defined, recorded outcome
(``GAResult.collapsed``), not an error: selection has nothing left to act on. The polish is
skipped after a collapse in objective space and when no finite value was found.

All random draws come from ``numpy.random.default_rng(seed)``, in a fixed order, so the same
seed gives an identical result (the polish is deterministic).
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass, fields
from typing import Any

import numpy as np
from numba import njit
from scipy.optimize import minimize

from .errors import input_error

__all__ = ["GAConfig", "GAResult", "genetic_algorithm", "nelder_mead_polish", "BLX_ALPHA"]

#: The BLX-alpha widening factor.
BLX_ALPHA = 0.5
#: Parameter-space collapse: every coordinate's range below this fraction of its bound width.
COLLAPSE_X_RTOL = 1e-9
#: Objective-space collapse: ``ptp(f) <= COLLAPSE_F_RTOL * max(1, |min f|)``.
COLLAPSE_F_RTOL = 1e-12
#: A polish run stops when every simplex vertex is within ``POLISH_XTOL`` (fraction of the
#: bound width) of the best one, or when the vertices' values agree to ``POLISH_FTOL``
#: (relative).
POLISH_XTOL = 1e-8
POLISH_FTOL = 1e-12
#: A converged polish run is restarted only if it improved the value by more than this
#: (relative).
POLISH_RESTART_FTOL = 1e-9


#: A replacement of :func:`nelder_mead_polish` on a fixed objective:
#: ``(x0, f0, step, bounds, max_evals) -> (x, f, n_evals)``.
Polish = Callable[[np.ndarray, float, np.ndarray, np.ndarray, int], tuple[np.ndarray, float, int]]


@dataclass(frozen=True)
class GAConfig:
    """Settings of :func:`genetic_algorithm`.

    The defaults are tuned on the 10 Hefei pairs (``benchmarks/bench_newell.py``): with them,
    one GA run plus polish reaches at least the eq. 6 value of
    ``scipy.optimize.differential_evolution`` at its defaults on every pair.

    Attributes
    ----------
    pop_size
        Individuals per generation (>= 2).
    generations
        Maximum number of generations after the initial population (>= 0).
    crossover_rate
        Probability that a parent pair is recombined by BLX-alpha, in [0, 1].
    mutation_rate
        Per-gene probability of a Gaussian mutation, in [0, 1].
    mutation_scale
        Standard deviation of a mutation step as a fraction of the bound width (>= 0).
    elite
        Best individuals copied unchanged to the next generation, ``0 <= elite < pop_size``.
    tournament
        Tournament size of the selection (>= 1).
    tol
        Early stop when the best value improves by less than ``tol`` over ``patience``
        generations; ``0`` disables it (elitism never worsens the best).
    patience
        Window of the ``tol`` test, in generations (>= 1).
    polish_evals
        Evaluation budget of the final Nelder-Mead polish; ``0`` disables it.
    """

    pop_size: int = 16
    generations: int = 15
    crossover_rate: float = 0.9
    mutation_rate: float = 0.2
    mutation_scale: float = 0.1
    elite: int = 2
    tournament: int = 3
    tol: float = 0.0
    patience: int = 10
    polish_evals: int = 200

    def __post_init__(self) -> None:
        where = "GAConfig"
        ints = {
            "pop_size": 2,
            "generations": 0,
            "elite": 0,
            "tournament": 1,
            "patience": 1,
            "polish_evals": 0,
        }
        for name, low in ints.items():
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < low:
                raise input_error(where, f"field '{name}'", repr(v), f"an integer >= {low}")
        if self.elite >= self.pop_size:
            raise input_error(
                where,
                "field 'elite'",
                repr(self.elite),
                f"fewer elites than pop_size = {self.pop_size}",
            )
        for name in ("crossover_rate", "mutation_rate"):
            v = getattr(self, name)
            if isinstance(v, bool) or not (isinstance(v, (int, float)) and 0.0 <= v <= 1.0):
                raise input_error(where, f"field '{name}'", repr(v), "a probability in [0, 1]")
        for name in ("mutation_scale", "tol"):
            v = getattr(self, name)
            if isinstance(v, bool) or not (
                isinstance(v, (int, float)) and math.isfinite(v) and v >= 0.0
            ):
                raise input_error(where, f"field '{name}'", repr(v), "a finite number >= 0")

    @classmethod
    def from_mapping(cls, mapping: Mapping[str, Any], where: str = "ga") -> GAConfig:
        """Build from a config mapping (e.g. ``config['newell']['ga']``).

        Parameters
        ----------
        mapping
            GA settings by field name; missing ones take the defaults.
        where
            The config key of the mapping, for the message (``"newell.ga"``).

        Raises
        ------
        WavetimeInputError
            An unknown key (with the closest field name) or a bad value.
        """
        names = sorted(f.name for f in fields(cls))
        unknown = sorted(set(mapping) - set(names))
        if unknown:
            close = difflib.get_close_matches(unknown[0], names, n=1)
            hint = f" (did you mean '{close[0]}'?)" if close else ""
            raise input_error(
                "config",
                f"key '{where}.{unknown[0]}'",
                f"an unknown GA setting{hint}",
                f"one of {names}",
            )
        return cls(**dict(mapping))


@dataclass
class GAResult:
    """Outcome of :func:`genetic_algorithm`.

    Attributes
    ----------
    x
        Best individual found, shape ``(D,)``.
    fun
        Its objective value (``inf`` if no finite value was ever seen); after the polish.
    n_evals
        Number of objective evaluations (individuals scored), polish included.
    n_generations
        GA generations completed after the initial population.
    history
        GA's best value after each generation, shape ``(n_generations + 1,)``; ``history[0]``
        is the initial population's best. Non-increasing when ``elite >= 1``.
    collapsed
        The population's spread collapsed to ~0 before the last generation (module docstring);
        the GA stopped there.
    n_polish_evals
        Evaluations spent by the polish (included in ``n_evals``).
    """

    x: np.ndarray
    fun: float
    n_evals: int
    n_generations: int
    history: np.ndarray
    collapsed: bool
    n_polish_evals: int = 0


def _check_bounds(bounds: np.ndarray) -> np.ndarray:
    b = np.asarray(bounds, dtype=float)
    where = "wavetime.ga.genetic_algorithm"
    if b.ndim != 2 or b.shape[1] != 2 or b.shape[0] < 1:
        raise input_error(where, "argument 'bounds'", f"shape {b.shape}", "shape (D, 2), D >= 1")
    bad = ~(np.isfinite(b).all(axis=1) & (b[:, 0] < b[:, 1]))
    if bad.any():
        d = int(np.flatnonzero(bad)[0])
        raise input_error(where, f"row {d} of 'bounds'", repr(b[d].tolist()), "finite low < high")
    return b


def _objective_values(objective: Callable[[np.ndarray], np.ndarray], pop: np.ndarray) -> np.ndarray:
    """``objective(pop)`` as a float array of one value per individual (shape checked)."""
    f = np.asarray(objective(pop), dtype=float)
    if f.shape != (pop.shape[0],):
        raise input_error(
            "wavetime.ga.genetic_algorithm",
            "return value of 'objective'",
            f"shape {f.shape}",
            f"shape ({pop.shape[0]},): one value per individual",
        )
    return f


def _evaluate(objective: Callable[[np.ndarray], np.ndarray], pop: np.ndarray) -> np.ndarray:
    """:func:`_objective_values`, non-finite values set to ``+inf`` (a copy)."""
    f = _objective_values(objective, pop).copy()
    f[~np.isfinite(f)] = np.inf
    return f


@njit(cache=True)
def _breed(pop, f, cand, u, z, n_child, crossover_rate, mutation_rate, sigma, lo, hi, alpha):
    """One generation's children: tournaments, BLX-alpha, Gaussian mutation, clipping.

    ``cand`` (2 * n_pair, T) are the tournament entrants, ``u`` the uniforms (per pair:
    2 * D crossover draws and one crossover decision; then n_child * D mutation decisions),
    ``z`` (n_child, D) standard normals; all drawn by the caller from its Generator.
    """
    dim = pop.shape[1]
    n_pair = cand.shape[0] // 2
    winners = np.empty(2 * n_pair, dtype=np.int64)
    for j in range(2 * n_pair):
        best = cand[j, 0]
        for t in range(1, cand.shape[1]):
            c = cand[j, t]
            if f[c] < f[best]:
                best = c
        winners[j] = best
    out = np.empty((n_child, dim))
    pos = 0
    for q in range(n_pair):
        a = winners[q]
        b = winners[n_pair + q]
        cross = u[pos + 2 * dim] < crossover_rate
        for c in range(2):
            i = 2 * q + c
            if i >= n_child:
                break
            for d in range(dim):
                x1 = pop[a, d]
                x2 = pop[b, d]
                if cross:
                    low = min(x1, x2)
                    span = abs(x1 - x2)
                    ud = u[pos + c * dim + d]
                    out[i, d] = low - alpha * span + ud * span * (1.0 + 2.0 * alpha)
                else:
                    out[i, d] = x1 if c == 0 else x2
        pos += 2 * dim + 1
    for i in range(n_child):
        for d in range(dim):
            x = out[i, d]
            if u[pos + i * dim + d] < mutation_rate:
                x += z[i, d] * sigma[d]
            out[i, d] = min(max(x, lo[d]), hi[d])
    return out


#: Codes of :func:`_survive`'s collapse test (module docstring): none, parameter space,
#: objective space.
_COLLAPSE_KINDS = ("", "x", "f")


@njit(cache=True)
def _collapse_code(pop, f, width):
    """``1`` (parameter space), ``2`` (objective space) or ``0`` (not collapsed)."""
    n, dim = pop.shape
    x_flat = True
    for d in range(dim):
        lo = pop[0, d]
        hi = pop[0, d]
        for i in range(1, n):
            lo = min(lo, pop[i, d])
            hi = max(hi, pop[i, d])
        if not hi - lo <= COLLAPSE_X_RTOL * width[d]:
            x_flat = False
    if x_flat:
        return 1
    n_fin = 0
    f_lo = np.inf
    f_hi = -np.inf
    for i in range(f.size):
        if math.isfinite(f[i]):
            n_fin += 1
            f_lo = min(f_lo, f[i])
            f_hi = max(f_hi, f[i])
    if n_fin == 0:
        return 2
    if n_fin == f.size and f_hi - f_lo <= COLLAPSE_F_RTOL * max(1.0, abs(f_lo)):
        return 2
    return 0


@njit(cache=True)
def _survive(pop, f, children, f_child, elite, width):
    """The next generation: the ``elite`` best of ``pop`` (first drawn on ties), then the
    children; returns ``(pop, f, best value, collapse code of the new population)``.

    ``f_child`` values that are not finite count as ``+inf``.
    """
    n_child, dim = children.shape
    new_pop = np.empty((elite + n_child, dim))
    new_f = np.empty(elite + n_child)
    taken = np.zeros(f.size, dtype=np.bool_)
    for e in range(elite):  # = np.argsort(f, kind="stable")[:elite]
        best = -1
        for i in range(f.size):
            if not taken[i] and (best < 0 or f[i] < f[best]):
                best = i
        taken[best] = True
        new_pop[e] = pop[best]
        new_f[e] = f[best]
    for i in range(n_child):
        new_pop[elite + i] = children[i]
        v = f_child[i]
        new_f[elite + i] = v if math.isfinite(v) else np.inf
    return new_pop, new_f, new_f.min(), _collapse_code(new_pop, new_f, width)


def _nelder_mead_run(objective, x0, f0, step, lo, hi, max_evals):
    """One bounded adaptive Nelder-Mead run by scipy; returns (x, f, n_evals, converged).

    The search runs in box-normalised coordinates u = (x - lo)/(hi - lo), so scipy's absolute
    ``xatol`` is ``POLISH_XTOL`` of the bound width on every axis; ``fatol`` is
    ``POLISH_FTOL`` relative to the start value. The first simplex is ``x0`` plus ``step``
    along each axis, towards the interior where ``x0 + step`` would leave the box.
    """
    width = hi - lo
    dim = lo.size
    simplex = np.repeat(x0[None, :], dim + 1, axis=0)
    for d in range(dim):
        h = float(step[d])
        simplex[d + 1, d] += h if x0[d] + h <= hi[d] else -h
    simplex = (np.minimum(np.maximum(simplex, lo), hi) - lo) / width
    n_evals = 0
    best = [float(f0), simplex[0].copy()]

    def one(u: np.ndarray) -> float:
        nonlocal n_evals
        if n_evals == 0 and best[0] == f0 and np.array_equal(u, simplex[0]):
            return float(f0)  # the start vertex's value is known: not re-evaluated
        if n_evals >= max_evals:
            return math.inf  # budget spent: scipy stops at maxfev, nothing more is evaluated
        n_evals += 1
        v = float(objective((lo + u * width)[None, :])[0])
        v = v if math.isfinite(v) else math.inf
        if v < best[0]:
            best[0], best[1] = v, u.copy()
        return v

    res = minimize(
        one,
        simplex[0],
        method="Nelder-Mead",
        bounds=[(0.0, 1.0)] * dim,
        options={
            "adaptive": True,
            "initial_simplex": simplex,
            "maxfev": int(max_evals) + 1,
            "xatol": POLISH_XTOL,
            "fatol": POLISH_FTOL * max(abs(float(f0)), 1e-300),
        },
    )
    x = np.minimum(np.maximum(lo + best[1] * width, lo), hi)
    return x, float(best[0]), n_evals, bool(res.status == 0)


def nelder_mead_polish(
    objective: Callable[[np.ndarray], np.ndarray],
    x0: np.ndarray,
    f0: float,
    step: np.ndarray,
    bounds: np.ndarray,
    max_evals: int,
) -> tuple[np.ndarray, float, int]:
    """Bounded Nelder-Mead refinement of ``x0`` (the GA's polish stage).

    Parameters
    ----------
    objective
        Vectorised objective ``(P, D) -> (P,)`` (called with ``P = 1`` or ``P = D``).
    x0, f0
        Start point and its known objective value.
    step
        Initial simplex edge along each axis (taken towards the box interior).
    bounds
        ``(D, 2)`` box; every trial point is clipped into it.
    max_evals
        Evaluation budget (a budget below ``D + 1`` does nothing).

    Returns
    -------
    (x, f, n_evals)
        Best vertex, its value (``<= f0``) and the evaluations spent.

    Notes
    -----
    ``scipy.optimize.minimize(method="Nelder-Mead", bounds=..., options={"adaptive": True,
    "initial_simplex": ...})``: adaptive coefficients (Gao & Han 2012), reflection 1,
    expansion ``1 + 2/D``, contraction ``3/4 - 1/(2D)``, shrink ``1 - 1/D``, trial points
    clipped into the box. A run stops when all vertices are within
    ``POLISH_XTOL`` (fraction of the bound width) of the best, when their values agree to
    ``POLISH_FTOL`` (relative), or on budget. Clipping can
    flatten the simplex against a bound and stall it short of the optimum, so a converged run
    that improved on its start is restarted from its best point with a fresh simplex of the
    initial size while budget remains, as long as the last run improved the value by more
    than ``POLISH_RESTART_FTOL`` (relative).
    """
    b = _check_bounds(bounds)
    lo, hi = b[:, 0], b[:, 1]
    dim = lo.size
    x = np.clip(np.asarray(x0, dtype=float), lo, hi)
    fx = float(f0)
    step = np.asarray(step, dtype=float)
    used = 0
    while max_evals - used >= dim + 1:
        xn, fn, n, converged = _nelder_mead_run(objective, x, fx, step, lo, hi, max_evals - used)
        used += n
        improved = fn < fx - POLISH_RESTART_FTOL * max(abs(fx), 1e-300)
        if fn < fx:
            x, fx = xn, fn
        if not (converged and improved):
            break
    return x, fx, int(used)


def genetic_algorithm(
    objective: Callable[[np.ndarray], np.ndarray],
    bounds: np.ndarray,
    config: GAConfig,
    seed: int,
    *,
    polish: Polish | None = None,
) -> GAResult:
    """Minimise ``objective`` over the box ``bounds`` with a real-coded GA (module docstring).

    Parameters
    ----------
    objective
        Vectorised objective: an ``(P, D)`` array of individuals -> ``(P,)`` values. Non-finite
        values count as ``+inf``.
    bounds
        ``(D, 2)`` array of ``[low, high]`` per parameter; every individual stays inside.
    config
        The GA settings.
    seed
        Seed of ``numpy.random.default_rng``; the same seed gives an identical result.
    polish
        ``polish(x0, f0, step, bounds, max_evals) -> (x, f, n_evals)`` replacing
        ``nelder_mead_polish(objective, ...)``: a compiled equivalent of the polish on this
        objective (same points, same result, e.g. Newell's, :mod:`wavetime.newell_kernels`);
        ``None`` -> :func:`nelder_mead_polish`.

    Returns
    -------
    GAResult
        Best individual and value, evaluation count, generations run, the GA's best-value
        history, the collapse flag and the polish's evaluation count.

    Raises
    ------
    WavetimeInputError
        Bad ``bounds`` or an objective returning the wrong shape.
    """
    b = _check_bounds(bounds)
    lo, hi = b[:, 0].copy(), b[:, 1].copy()
    width = hi - lo
    dim = b.shape[0]
    P, E = config.pop_size, config.elite
    n_child = P - E
    n_pair = (n_child + 1) // 2
    n_u = n_pair * (2 * dim + 1) + n_child * dim
    sigma = config.mutation_scale * width
    rng = np.random.default_rng(seed)

    pop = lo + rng.random((P, dim)) * width
    f = _evaluate(objective, pop)
    n_evals = P
    history = [float(f.min())]
    code = _collapse_code(pop, f, width)  # of the current population
    kind = ""
    gen = 0
    while gen < config.generations:
        if code:
            kind = _COLLAPSE_KINDS[code]
            break
        if (
            config.tol > 0
            and len(history) > config.patience
            and history[-1 - config.patience] - history[-1] < config.tol
        ):
            break
        cand = rng.integers(0, P, size=(2 * n_pair, config.tournament))
        u = rng.random(n_u)
        z = rng.standard_normal((n_child, dim))
        children = _breed(
            pop,
            f,
            cand,
            u,
            z,
            n_child,
            config.crossover_rate,
            config.mutation_rate,
            sigma,
            lo,
            hi,
            BLX_ALPHA,
        )
        f_child = _objective_values(objective, children)
        n_evals += n_child
        pop, f, f_best, code = _survive(pop, f, children, f_child, E, width)
        gen += 1
        history.append(float(f_best))

    best = int(np.argmin(f))
    x, fun = pop[best].copy(), float(f[best])
    n_polish = 0
    if config.polish_evals > 0 and math.isfinite(fun) and kind != "f":
        top = pop[np.argsort(f, kind="stable")[: max(2, P // 2)]]
        step = np.clip(np.ptp(top, axis=0), 1e-4 * width, 0.1 * width)
        if polish is None:
            x, fun, n_polish = nelder_mead_polish(objective, x, fun, step, b, config.polish_evals)
        else:
            x, fun, n_polish = polish(x, fun, step, b, config.polish_evals)
        n_evals += n_polish
    return GAResult(
        x=x,
        fun=fun,
        n_evals=int(n_evals),
        n_generations=int(gen),
        history=np.array(history),
        collapsed=bool(kind),
        n_polish_evals=int(n_polish),
    )
