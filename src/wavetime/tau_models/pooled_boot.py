"""The pooled choice across κ = 0: a parametric bootstrap of the pooled likelihood ratio.

Why not the per-series critical values
--------------------------------------
``iou`` against ``ouf`` is κ = 0, a unit root of τ̃ on the boundary of ``ouf``'s parameter
space, so LR = 2(ℓ_ouf − ℓ_iou) is not χ² (:mod:`wavetime.tau_models.critical`). For a group
the tabulated per-series values do not apply either: pooled ``iou`` profiles one drift μ per
series and ``ouf`` has none, so the null law of the summed LR moves with the number of series
(on the shipped data LR is −93 for Hefei's 10 series and −75 for Vicolungo's 20, where ``ouf``
ends at κ → 0; plain AICc, the former pooled rule, has the wrong size there).

The test
--------
B groups are simulated from the fitted pooled ``iou`` — each series with its own length,
step, adopted moving average, the pooled error variance, the pooled α and σ and its own
profiled drift μ̂ᵢ (:func:`wavetime.tau_models.pooled.drifts`): exact paths of the paper's
model (:func:`wavetime.tau_models.family.simulate_member`) on the data grid, the m-point
moving average, subsampled every step, plus white error (the recipe of the truth tests and
the critical-value generator). Where the fitted error variance is negative (a moving average
the model's span does not quite match: no white error has it) the increments are drawn
instead from their exact Gaussian law under the fit (the variogram bootstrap's
``_draw_increments``; the likelihood's own covariance). Each replicate is refitted by pooled
``iou`` and ``ouf`` exactly as the data (:func:`wavetime.tau_models.pooled.pooled_fit`,
same start grid and optimiser, no intervals), and
``p = (1 + #{LR* ≥ LR}) / (B + 1)`` (a replicate whose ``iou`` fit fails counts as
exceeding: conservative). ``ouf`` survives against ``iou`` only if p < 0.05, the level of
the per-series rule; then AICc among the survivor and ``ou``
(:func:`wavetime.tau_models.pooled.pooled_compare`).

Stopping early (Besag & Clifford 1991)
-------------------------------------
The replicates run in order and stop as soon as the decision cannot change: after
h = ⌈level·B⌉ exceedances (5 of B = 99) the full run's p = (1 + g)/(B + 1) ≥ (1 + h)/(B + 1)
> level whatever the rest give. The reported p is then Besag–Clifford's sequential p = h/l
after l replicates (a valid p-value; h/l ≥ h/B ≥ level, so the decision is the full run's),
and ``lr_boot`` says l. A group where LR is far below its null law (the
shipped data's Hefei and Vicolungo) costs h + a few replicates instead of B; a group that
rejects always runs all B.

Determinism and cost
--------------------
All B replicates of series i are drawn first, from the i-th child of
``SeedSequence(seed)`` (the pipeline's seed: ``derive_seed(config seed, "tau_pooled",
dataset)``), so the draws do not depend on where the test stops: same config, same bytes
(and the exact-increment path factors each series' covariance once). Their memory is
bounded by the budget: B × samples floats.
One replicate costs two pooled fits, ≈ 64 µs CPU per increment of the group (ZalaZone, 75
series, 12 842 samples: 0.8 s per replicate, B = 99 in ≈ 85 s). The **budget**
``max_work`` bounds B × (samples in the group): a group too large for B replicates gets
B' = ⌊max_work / samples⌋, and when B' < :data:`MIN_REPS` (no p below 0.05 is possible with
fewer than 20 replicates) the bootstrap is skipped and the choice falls back to plain AICc
among the valid fits, with ``rule`` saying so (an NGSIM-sized group of 10⁴ pieces of 30–60 s,
≈ 4·10⁵ samples, needs 4·10⁷ for B = 99: ≈ 40 min CPU; over the default budget of 5·10⁶).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .family import simulate_member
from .fit import Series
from .pooled import drifts, pooled_fit
from .results import MemberFit, PooledFit

__all__ = ["MIN_REPS", "BoundaryTest", "boundary_test", "simulate_iou_group"]

#: fewest replicates that can give p < 0.05: 1/(B + 1) < 0.05
MIN_REPS = 20


@dataclass(frozen=True)
class BoundaryTest:
    """The group's ``iou`` → ``ouf`` test: ``lr`` = 2(ℓ_ouf − ℓ_iou), its bootstrap
    ``p_value`` (NaN: not run), the replicates ``reps`` used and the ``rule`` applied."""

    lr: float
    p_value: float
    reps: int
    rule: str


def _paths(s: Series, fit: PooledFit, mu: float, reps: int, rng: np.random.Generator) -> np.ndarray:
    """``reps`` simulated τ̃ of series ``s`` under the pooled ``iou`` ``fit`` (drift ``mu``)."""
    n, (m, dt) = s.y.size, s.smooth
    if fit.noise_s < 0:  # a negative error variance: the exact law of the increments
        from .variogram import _draw_increments

        member = MemberFit(
            model="iou",
            alpha=fit.alpha,
            sigma=fit.sigma,
            noise_s=fit.noise_s,
            mu=mu,
            step_s=s.step_s,
            smoothing_s=(m - 1) * dt,
        )
        x = _draw_increments(member, n, dt, reps, rng)
        return np.concatenate([np.zeros((reps, 1)), np.cumsum(x, axis=1)], axis=1)
    if m <= 1:
        y, _ = simulate_member(
            "iou", (fit.alpha,), fit.sigma, s.step_s, n, rng, mu=mu, n_series=reps
        )
    else:
        k = int(round(s.step_s / dt))
        fine, _ = simulate_member(
            "iou", (fit.alpha,), fit.sigma, dt, (n - 1) * k + m, rng, mu=mu, n_series=reps
        )
        kern = np.full(m, 1.0 / m)
        y = np.array([np.convolve(p, kern, mode="valid")[::k] for p in fine])
    return y + fit.noise_s * rng.standard_normal(y.shape)


def simulate_iou_group(
    series: Sequence[Series], fit: PooledFit, reps: int, seed: int
) -> list[list[Series]]:
    """``reps`` groups like ``series`` drawn from the pooled ``iou`` ``fit`` (module
    docstring): ``out[r][i]`` is replicate r of series i (same step, smoothing, length).
    Series i draws all its replicates from the i-th child of ``SeedSequence(seed)``."""
    mus = drifts(series, fit)
    kids = np.random.SeedSequence(int(seed)).spawn(len(series))
    sims = [
        _paths(s, fit, float(mu), reps, np.random.default_rng(kid))
        for s, mu, kid in zip(series, mus, kids, strict=True)
    ]
    return [
        [
            Series(np.ascontiguousarray(y[r]), None, s.step_s, s.dt_s, s.smooth)
            for s, y in zip(series, sims, strict=True)
        ]
        for r in range(reps)
    ]


def _lr(iou: PooledFit, ouf: PooledFit) -> float:
    if not math.isfinite(iou.loglik):
        return math.inf
    return 2.0 * (ouf.loglik - iou.loglik) if math.isfinite(ouf.loglik) else -math.inf


def boundary_test(
    series: Sequence[Series],
    iou: PooledFit,
    ouf: PooledFit,
    *,
    reps: int,
    seed: int,
    max_work: int,
    level: float = 0.05,
) -> BoundaryTest:
    """The parametric-bootstrap test of κ = 0 for a group (module docstring).

    Parameters
    ----------
    series
        The group's prepared series (as fitted).
    iou, ouf
        The group's pooled fits of the two members.
    reps
        Replicates B (0: no bootstrap, the AICc fallback).
    seed
        Seed of the replicates' streams.
    max_work
        Budget: at most this many replicates × samples of the group.
    level
        The test's level.
    """
    lr = _lr(iou, ouf) if math.isfinite(iou.loglik) else math.nan
    n_obs = int(sum(s.y.size for s in series))
    if reps <= 0:
        return BoundaryTest(lr, math.nan, 0, "aicc (pooled_boot = 0: no bootstrap)")
    if not (math.isfinite(iou.loglik) and math.isfinite(iou.alpha) and iou.sigma > 0):
        return BoundaryTest(lr, math.nan, 0, "aicc (pooled iou not fitted: no bootstrap)")
    b = min(int(reps), int(max_work) // max(n_obs, 1))
    if b < MIN_REPS:
        return BoundaryTest(
            lr,
            math.nan,
            0,
            f"aicc (over budget: {MIN_REPS} replicates x {n_obs} samples > "
            f"pooled_boot_max_work {int(max_work)}: no bootstrap)",
        )
    stop = max(1, math.ceil(level * b - 1e-9))  # h: then h/l >= h/b >= level
    hits, used = 0, 0
    for group in simulate_iou_group(series, iou, b, seed):
        used += 1
        f0 = pooled_fit(group, "iou", intervals=False)
        f1 = pooled_fit(group, "ouf", intervals=False)
        lr_star = _lr(f0, f1)
        if not lr_star < lr:  # >= , and NaN counts as exceeding
            hits += 1
        if hits >= stop and used < b:
            return BoundaryTest(
                lr,
                hits / used,
                used,
                f"bootstrap (stopped early: {hits} of {used} replicates >= LR)",
            )
    note = f"bootstrap ({hits} of {used} replicates >= LR)"
    if b < reps:
        note += f"; B cut to {b} by pooled_boot_max_work"
    return BoundaryTest(lr, (1 + hits) / (used + 1), used, note)
