"""Tests of the real-coded genetic algorithm (wavetime.ga)."""

from __future__ import annotations

import numpy as np
import pytest

from wavetime.errors import WavetimeInputError
from wavetime.ga import GAConfig, genetic_algorithm, nelder_mead_polish


def sphere(center):
    c = np.asarray(center, dtype=float)
    return lambda X: ((X - c) ** 2).sum(axis=1)


def rosenbrock(shift):
    s = np.asarray(shift, dtype=float)

    def f(X):
        Y = X - s + 1.0  # minimum 0 at X = shift
        return (100.0 * (Y[:, 1:] - Y[:, :-1] ** 2) ** 2 + (1.0 - Y[:, :-1]) ** 2).sum(axis=1)

    return f


class Recorder:
    """Wrap an objective, keeping every population it was called with."""

    def __init__(self, f):
        self.f = f
        self.calls: list[np.ndarray] = []

    def __call__(self, X):
        self.calls.append(np.array(X, copy=True))
        return self.f(X)


@pytest.mark.parametrize(
    "dim, cfg",
    [
        (2, GAConfig()),  # the defaults are tuned for 2-D Newell
        (6, GAConfig(pop_size=40, generations=40, polish_evals=1500)),
    ],
)
def test_sphere_minimum_found(dim, cfg):
    rng = np.random.default_rng(1)
    c = rng.uniform(-3, 3, dim)
    bounds = np.tile([-5.0, 5.0], (dim, 1))
    res = genetic_algorithm(sphere(c), bounds, cfg, seed=3)
    np.testing.assert_allclose(res.x, c, atol=1e-4)
    assert res.fun < 1e-8
    # the reported value is the objective at the reported point
    assert res.fun == pytest.approx(float(sphere(c)(res.x[None, :])[0]), abs=1e-15)
    assert res.history.shape == (res.n_generations + 1,) and res.fun <= res.history[-1]


def test_ga_alone_converges_without_polish():
    c = np.array([1.3, -0.7])
    bounds = np.array([[-5.0, 5.0], [-5.0, 5.0]])
    res = genetic_algorithm(
        sphere(c), bounds, GAConfig(pop_size=40, generations=60, polish_evals=0), seed=11
    )
    assert res.n_polish_evals == 0
    np.testing.assert_allclose(res.x, c, atol=2e-2)
    # the GA itself made progress: last best far below the initial population's best
    assert res.history[-1] < 1e-2 * res.history[0]


@pytest.mark.parametrize("dim", [2, 4, 6])
def test_shifted_rosenbrock_minimum_found(dim):
    shift = np.linspace(0.5, -0.5, dim)
    bounds = np.tile([-2.0, 2.0], (dim, 1))
    cfg = GAConfig(pop_size=40, generations=60, polish_evals=3000)
    res = genetic_algorithm(rosenbrock(shift), bounds, cfg, seed=5)
    np.testing.assert_allclose(res.x, shift, atol=1e-3)
    assert res.fun < 1e-6


def test_same_seed_identical_different_seed_different():
    f = rosenbrock([0.2, -0.3, 0.1])
    bounds = np.tile([-2.0, 2.0], (3, 1))
    cfg = GAConfig(pop_size=20, generations=10, polish_evals=0)
    a = genetic_algorithm(f, bounds, cfg, seed=7)
    b = genetic_algorithm(f, bounds, cfg, seed=7)
    c = genetic_algorithm(f, bounds, cfg, seed=8)
    np.testing.assert_array_equal(a.x, b.x)
    np.testing.assert_array_equal(a.history, b.history)
    assert a.fun == b.fun and a.n_evals == b.n_evals
    assert not np.array_equal(a.history, c.history)
    assert not np.array_equal(a.x, c.x)


def test_bounds_respected_and_bound_optimum_reached_exactly():
    # the unconstrained minimum (3, -4) lies outside the box: the optimum is the corner
    rec = Recorder(sphere([3.0, -4.0]))
    bounds = np.array([[-1.0, 2.0], [-2.0, 1.0]])
    res = genetic_algorithm(rec, bounds, GAConfig(), seed=2)
    allx = np.concatenate(rec.calls)
    assert (allx >= bounds[:, 0]).all() and (allx <= bounds[:, 1]).all()
    np.testing.assert_array_equal(res.x, [2.0, -2.0])  # clipping reaches the bound exactly


def test_population_is_scored_in_one_call_per_generation_and_evals_counted():
    rec = Recorder(sphere([0.5, 0.5]))
    cfg = GAConfig(pop_size=12, generations=7, elite=3, polish_evals=0)
    res = genetic_algorithm(rec, np.array([[0.0, 1.0], [0.0, 1.0]]), cfg, seed=0)
    shapes = [c.shape for c in rec.calls]
    assert shapes == [(12, 2)] + [(9, 2)] * 7
    assert res.n_evals == sum(s[0] for s in shapes) == 12 + 7 * 9
    assert res.n_generations == 7 and res.history.shape == (8,)
    assert (np.diff(res.history) <= 0).all()  # elitism: the best never worsens


def test_polish_evals_counted_and_never_worse():
    rec = Recorder(rosenbrock([0.0, 0.0]))
    cfg = GAConfig(pop_size=10, generations=3, polish_evals=150)
    res = genetic_algorithm(rec, np.tile([-2.0, 2.0], (2, 1)), cfg, seed=4)
    assert 0 < res.n_polish_evals <= 150
    assert res.n_evals == sum(c.shape[0] for c in rec.calls)
    assert res.fun <= res.history[-1]


def test_collapse_flag_on_flat_objective():
    rec = Recorder(lambda X: np.zeros(X.shape[0]))
    res = genetic_algorithm(rec, np.array([[0.0, 1.0]]), GAConfig(generations=30), seed=1)
    assert res.collapsed
    assert res.n_generations == 0  # nothing to select on: stops at once
    assert res.n_polish_evals == 0  # and the polish is skipped
    assert res.fun == 0.0 and len(rec.calls) == 1


def test_all_nonfinite_objective_is_a_collapse_with_inf():
    res = genetic_algorithm(
        lambda X: np.full(X.shape[0], np.nan), np.array([[0.0, 1.0]]), GAConfig(), seed=1
    )
    assert res.collapsed and res.fun == np.inf


def test_parameter_space_collapse_without_variation_operators():
    # no crossover, no mutation: tournaments copy the best until the population is clones
    cfg = GAConfig(
        pop_size=8, generations=200, crossover_rate=0.0, mutation_rate=0.0, polish_evals=0
    )
    rec = Recorder(sphere([0.3]))
    res = genetic_algorithm(rec, np.array([[0.0, 1.0]]), cfg, seed=9)
    assert res.collapsed and res.n_generations < 200
    initial = rec.calls[0][:, 0]
    assert res.x[0] in initial  # a clone of an initial individual
    assert res.x[0] == initial[np.argmin(np.abs(initial - 0.3))]


def test_no_collapse_on_ordinary_run():
    res = genetic_algorithm(sphere([0.1, 0.2]), np.tile([-1.0, 1.0], (2, 1)), GAConfig(), seed=0)
    assert not res.collapsed and res.n_generations == GAConfig().generations


def test_nonfinite_values_count_as_inf():
    def f(X):
        out = ((X - 0.5) ** 2).sum(axis=1)
        out[X[:, 0] < 0.0] = np.nan  # a NaN half that does not hold the minimum (0.5)
        return out

    def g(X):
        out = ((X + 0.5) ** 2).sum(axis=1)
        out[X[:, 0] < 0.0] = np.nan  # the true minimum (-0.5) is in the NaN half
        return out

    res = genetic_algorithm(g, np.array([[-1.0, 1.0]]), GAConfig(), seed=3)
    assert np.isfinite(res.fun)
    assert res.x[0] == pytest.approx(0.0, abs=1e-6)  # best finite point: the NaN edge
    res_f = genetic_algorithm(f, np.array([[-1.0, 1.0]]), GAConfig(), seed=3)
    assert res_f.x[0] == pytest.approx(0.5, abs=1e-6)


def test_tol_early_stop():
    cfg = GAConfig(generations=500, tol=1e-3, patience=5, polish_evals=0)
    res = genetic_algorithm(sphere([0.0, 0.0]), np.tile([-1.0, 1.0], (2, 1)), cfg, seed=0)
    assert res.n_generations < 500
    h = res.history
    assert h[-1 - cfg.patience] - h[-1] < cfg.tol


def test_nelder_mead_polish_follows_a_curved_valley():
    f = rosenbrock([0.0, 0.0])
    x, fx, n = nelder_mead_polish(
        f,
        np.array([-1.0, 1.5]),
        float(f(np.array([[-1.0, 1.5]]))[0]),
        np.array([0.1, 0.1]),
        np.tile([-2.0, 2.0], (2, 1)),
        2000,
    )
    np.testing.assert_allclose(x, [0.0, 0.0], atol=1e-4)
    assert n <= 2000 and fx < 1e-8


@pytest.mark.parametrize(
    "kwargs",
    [
        dict(elite=40),
        dict(pop_size=1),
        dict(mutation_rate=1.5),
        dict(mutation_scale=-0.1),
        dict(tournament=0),
        dict(polish_evals=-1),
        dict(generations=2.5),
    ],
)
def test_bad_config_raises(kwargs):
    with pytest.raises(WavetimeInputError, match="GAConfig"):
        GAConfig(**kwargs)


def test_from_mapping():
    assert GAConfig.from_mapping({"pop_size": 30}).pop_size == 30
    with pytest.raises(WavetimeInputError, match="ga.popsize"):
        GAConfig.from_mapping({"popsize": 30})


def test_the_pipeline_builds_its_ga_with_the_friendly_errors():
    """calibrate_run used GAConfig(**ga): a misspelt key was a bare TypeError traceback."""
    from wavetime.pipeline import newell_calibration_kwargs

    kw = dict(tau_bounds_s=(0.1, 3.0), w_bounds_mps=(3, 8), vmax_mps=None, n_starts=1, seed=0)
    assert newell_calibration_kwargs(**kw, ga={"pop_size": 12})["ga"].pop_size == 12
    with pytest.raises(
        WavetimeInputError, match=r"key 'newell.ga.popsize'.*did you mean 'pop_size'"
    ):
        newell_calibration_kwargs(**kw, ga={"popsize": 12})


@pytest.mark.parametrize(
    "bounds", [np.array([0.0, 1.0]), np.array([[1.0, 0.0]]), np.array([[0.0, np.inf]])]
)
def test_bad_bounds_raise(bounds):
    with pytest.raises(WavetimeInputError, match="bounds"):
        genetic_algorithm(sphere([0.0]), bounds, GAConfig(), seed=0)


def test_objective_with_wrong_shape_raises():
    with pytest.raises(WavetimeInputError, match="objective"):
        genetic_algorithm(lambda X: X, np.array([[0.0, 1.0], [0.0, 1.0]]), GAConfig(), seed=0)


def _collapse_kind_numpy(pop, f, width):
    """The collapse test written with numpy (the GA's definition, module docstring)."""
    from wavetime.ga import COLLAPSE_F_RTOL, COLLAPSE_X_RTOL

    if (np.ptp(pop, axis=0) <= COLLAPSE_X_RTOL * width).all():
        return "x"
    fin = np.isfinite(f)
    if not fin.any():
        return "f"
    if fin.all() and float(np.ptp(f)) <= COLLAPSE_F_RTOL * max(1.0, abs(float(f.min()))):
        return "f"
    return ""


def test_survival_step_equals_stable_argsort_elitism_and_numpy_collapse_test():
    """The compiled generation step keeps the ``elite`` best by a stable sort (first drawn on
    ties), appends the children (non-finite -> inf) and tests the collapse as numpy would."""
    from wavetime.ga import _COLLAPSE_KINDS, _survive

    rng = np.random.default_rng(4)
    width = np.array([2.0, 5.0])
    for trial in range(400):
        P, E = 16, int(rng.integers(0, 4))
        pop = rng.uniform(0, 1, (P, 2)) * width
        f = rng.choice([0.5, 1.0, 1.0, 2.0, np.inf], P) if trial % 2 else rng.random(P)
        children = rng.uniform(0, 1, (P - E, 2)) * width
        if trial % 5 == 0:
            children[:] = children[0]  # a population collapsed in parameter space
            pop[:E] = children[0]
        f_child = rng.choice([0.25, 1.0, np.nan, -np.inf, np.inf], P - E)
        if trial % 7 == 0:
            f_child[:] = 3.0
            f[:] = 3.0  # collapsed in objective space
        new_pop, new_f, best, code = _survive(pop, f, children, f_child, E, width)
        idx = np.argsort(f, kind="stable")[:E]
        ref_f = np.concatenate([f[idx], np.where(np.isfinite(f_child), f_child, np.inf)])
        assert new_pop.tobytes() == np.concatenate([pop[idx], children]).tobytes()
        assert new_f.tobytes() == ref_f.tobytes() and best == ref_f.min()
        assert _COLLAPSE_KINDS[code] == _collapse_kind_numpy(new_pop, new_f, width)
