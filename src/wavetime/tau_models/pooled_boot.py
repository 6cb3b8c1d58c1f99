"""The pooled choice across κ = 0: a parametric bootstrap of the pooled likelihood ratio.

Why a bootstrap, and which ratio
--------------------------------
``iou`` against ``ouf`` is κ = 0, a unit root of τ̃ on the boundary, where LR is not χ²; the
per-series critical values (:mod:`wavetime.tau_models.critical`) are tabulated for one series
and do not apply to a sum over a group: its null law moves with the number of series (the
Dickey–Fuller-type bias of κ̂ towards mean reversion adds up over the series instead of
averaging out). So B groups are
simulated from the fitted pooled ``iou`` and refitted, and p = (1 + #{LR* ≥ LR}) / (B + 1).

The statistic is **LR = 2(ℓ(ouf+drift) − ℓ(iou))**: ``ouf`` with the same per-series drift
μᵢ that pooled ``iou`` profiles (:func:`wavetime.tau_models.pooled.pooled_fit`,
``drift=True``), so the two are nested (κ = 0 is ``iou``) and, both profiling the same mean
columns, LR is exactly invariant to the drifts: its null law depends only on the shared α, σ
and error, which a group estimates well. The plain LR of the reported ``ouf`` (no drift)
against ``iou`` compares non-nested models: its null law is dominated by ``ouf``'s failure to
fit each series' drift, a function of μ̂ᵢ/(σ/α) that shifts by its own spread when α̂, σ̂ or
μ̂ᵢ (se ≈ (σ/α)/√T, as large as typical drifts) move, so a parametric bootstrap of it does
not have its size. Measured on 100 groups of the paper's model (8 × 300 s, ξ's mean drawn
per series with sd 0.002, B = 20: ``python -m wavetime.tau_models.pooled_boot 100 20
plain``): plain p ≤ 0.2 / 0.5 in 49 / 80 % of the groups (uniform: 20 / 50 %); the nested
statistic's size: docs/TAU_MODELS.md. The reported ``ouf`` row stays the plain stationary
member; ``ouf+drift`` is only the test's alternative.

**At the boundary LR is 0.** Under κ = 0 the nested fit often ends at κ̂ ≈ 0, where
LR has a point mass at 0 in theory and, in floating point, a jitter of ~10⁻⁵ of the
log-likelihood (``ouf``'s likelihood near a₀ → 0 is the difference of two huge terms: LR 0.07
on Vicolungo at κ̂ = 8·10⁻⁸, 0.7 on ZalaZone from one start). Left as it is, a data LR of
0.07 beat 97 of 99 replicates on Vicolungo and "rejected" κ = 0 for an ``ouf`` with κ·T =
3·10⁻⁵. So LR is set to 0 when κ̂·T < :data:`BOUNDARY_KT` (T the median record; a relaxation
time of 100 records), and clipped at 0 (the nested model contains ``iou``), for the data
and the replicates alike: ties at 0 count as LR* ≥ LR.

The replicates
--------------
Each series with its own length, step, adopted moving average and drift μ̂ᵢ (profiled at the
fit, :func:`wavetime.tau_models.pooled.drifts`; the statistic does not depend on it), the
pooled α, σ and error: exact paths of the paper's model
(:func:`wavetime.tau_models.family.simulate_member`) on the data grid, the m-point moving
average, subsampled every step, plus white error (the recipe of the truth tests and the
critical-value generator). Where the fitted error variance is negative (a moving average the
model's span does not quite match: no white error has it) the increments are drawn from
their exact Gaussian law under the fit instead (the variogram bootstrap's
``_draw_increments``, the likelihood's own covariance). Each replicate is refitted by pooled
``iou`` and ``ouf+drift`` exactly as the data (same optimiser, no intervals): ``ouf+drift``
runs Nelder-Mead from the best of its coarse grid and from the data's plain ``ouf`` optimum
and keeps the better (:func:`wavetime.tau_models.pooled.ouf_start`: the grid alone missed
that basin on ZalaZone, LR −9451). Not from ``iou``'s point at κ ≈ 0: in log a₀ the
likelihood is flat there and Nelder-Mead stays (tried: the size fell to 1 %, most LR* = 0).
A replicate whose fit fails counts as exceeding (conservative). ``ouf``
survives against ``iou`` only if p < 0.05, the level of the per-series rule; then AICc among
the survivor and ``ou`` (:func:`pooled_compare`).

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
One replicate costs two pooled fits (``iou``, ``ouf+drift``) and its simulation, ≈ 30 µs CPU
per sample of the group (ZalaZone, 75 series, 12 842 samples, all 99 replicates: 37 s; Hefei
and Vicolungo stop after 5: 3 and 2 s, the data's three fits included). The **budget**
``max_work`` bounds B × (samples in the group): a group too large for B replicates gets
B' = ⌊max_work / samples⌋, and when B' < :data:`MIN_REPS` (no p below 0.05 is possible with
fewer than 20 replicates) the test runs on a **subsample** of the group's series instead: the
series in the order of a permutation drawn from the test's seed (never from their values),
each taken while the subsample stays within ⌊max_work / B⌋ samples, then the same test with
all B replicates on that subsample (its own pooled ``iou`` and ``ouf`` fits). Under κ = 0 for
the group every subset has κ = 0 too, and a subset chosen without looking at the data keeps
the bootstrap's size; it spends power, not size, where plain AICc, the former fallback, had
the wrong size (it picks ``ouf`` for most series of the paper's model). The pooled fits and
the choice after the test stay those of the whole group; ``rule`` names the subsample
("subsample of k of N series"). An NGSIM-sized group (10⁴ pieces of 45 s, 4.5·10⁵
samples) gets ⌊5·10⁶ / 99⌋ = 50 505 samples, 1122 pieces: 252 s CPU when the test rejects
(all 99 replicates, ≈ 47 µs per replicate-sample), 29 s when it stops early
(``benchmarks/bench_pooled.py``); B = 99 on all of it would need 4.5·10⁷, ≈ 35 min.
Plain AICc is left only where not one series fits the subsample's budget, or B < 20.
Size on that path (``python -m wavetime.tau_models.pooled_boot 200 99 nested 250 45 178200``:
200 null groups of 250 series of 45 s, each tested on 40 of them): 9 of 200 rejected at 5 %,
p ≤ 0.2 in 22 %, p ≤ 0.5 in 51 %.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .family import simulate_member
from .fit import Series
from .pooled import drifts, ouf_start, pooled_fit
from .results import MemberFit, PooledFit
from .variogram import _draw_increments

__all__ = [
    "BOUNDARY_KT",
    "MAX_WORK",
    "MIN_REPS",
    "REPS",
    "BoundaryTest",
    "boundary_test",
    "null_group",
    "pooled_compare",
    "simulate_iou_group",
    "subsample",
]

#: fewest replicates that can give p < 0.05: 1/(B + 1) < 0.05
MIN_REPS = 20
#: the κ = 0 test's library defaults: replicates B, and the budget in replicates × samples
#: (config ``tau_models.pooled_boot`` / ``pooled_boot_max_work`` carry the same values)
REPS = 99
MAX_WORK = 5_000_000
#: the stream (with the test's seed) of the over-budget subsample's permutation
SUBSAMPLE_STREAM = 0x5B5
#: κ̂·T below which the nested fit is on the boundary κ = 0 and LR is 0 (module docstring)
BOUNDARY_KT = 0.01


@dataclass(frozen=True)
class BoundaryTest:
    """The group's ``iou`` → ``ouf`` test: ``lr`` = 2(ℓ_ouf − ℓ_iou), its bootstrap
    ``p_value`` (NaN: not run), the replicates ``reps`` used and the ``rule`` applied."""

    lr: float
    p_value: float
    reps: int
    rule: str


def _paths(s: Series, fit: PooledFit, mu: float, reps: int, rng: np.random.Generator) -> np.ndarray:
    """``reps`` simulated τ̃ of series ``s`` under the pooled ``iou`` ``fit``, ξ's mean ``mu``."""
    n, (m, dt) = s.y.size, s.smooth
    if fit.noise_s < 0:  # a negative error variance: the exact law of the increments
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
    docstring): ``out[r][i]`` is replicate r of series i (same step, smoothing, length; ξ's
    mean its drift μ̂ᵢ at the fit). Series i draws all its replicates from the i-th child of
    ``SeedSequence(seed)``."""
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


def _lr(iou: PooledFit, alt: PooledFit) -> float:
    """2(ℓ_alt − ℓ_iou); +inf when iou failed (counts as exceeding), −inf when alt did."""
    if not math.isfinite(iou.loglik):
        return math.inf
    return 2.0 * (alt.loglik - iou.loglik) if math.isfinite(alt.loglik) else -math.inf


def boundary_test(
    series: Sequence[Series],
    iou: PooledFit,
    ouf: PooledFit | None = None,
    *,
    reps: int,
    seed: int,
    max_work: int,
    level: float = 0.05,
    nested: bool = True,
) -> BoundaryTest:
    """The parametric-bootstrap test of κ = 0 for a group (module docstring).

    Parameters
    ----------
    series
        The group's prepared series (as fitted).
    iou, ouf
        The group's pooled ``iou`` fit (the null model the replicates are drawn from) and
        its plain ``ouf`` fit (its optimum one start of every nested fit, data and replicates;
        None: no such start).
    reps
        Replicates B (0: no bootstrap, the AICc fallback).
    seed
        Seed of the replicates' streams.
    max_work
        Budget: at most this many replicates × samples of the group.
    level
        The test's level.
    nested
        The statistic: True (the pipeline's) LR of ``ouf+drift`` over ``iou``; False the
        plain ``ouf`` over ``iou`` (kept to measure why not: module docstring).
    """
    n_obs = int(sum(s.y.size for s in series))
    nan = math.nan
    if reps <= 0:
        return BoundaryTest(nan, nan, 0, "aicc (pooled_boot = 0: no bootstrap)")
    if not (math.isfinite(iou.loglik) and math.isfinite(iou.alpha) and iou.sigma > 0):
        return BoundaryTest(nan, nan, 0, "aicc (pooled iou not fitted: no bootstrap)")
    b = min(int(reps), int(max_work) // max(n_obs, 1))
    if b < MIN_REPS:
        return _subsample_test(series, n_obs, reps, seed, max_work, level=level, nested=nested)

    warm = []
    if ouf is not None and math.isfinite(ouf.loglik) and ouf.sigma > 0 and ouf.kappa > 0:
        warm = [ouf_start(ouf)]

    dur = float(np.median([s.duration_s for s in series]))

    def stat(group: Sequence[Series], null: PooledFit) -> float:
        if not math.isfinite(null.loglik):
            return math.inf
        start = warm if nested else []
        alt = pooled_fit(group, "ouf", intervals=False, drift=nested, starts=start)
        if nested and math.isfinite(alt.loglik) and not alt.kappa * dur >= BOUNDARY_KT:
            return 0.0  # κ̂ on the boundary: the nested fit is iou's (module docstring)
        return max(_lr(null, alt), 0.0) if nested else _lr(null, alt)

    lr = stat(series, iou)
    stop = max(1, math.ceil(level * b - 1e-9))  # h: then h/l >= h/b >= level
    hits, used = 0, 0
    for group in simulate_iou_group(series, iou, b, seed):
        used += 1
        if not stat(group, pooled_fit(group, "iou", intervals=False)) < lr:  # NaN: exceeds
            hits += 1
        if hits >= stop and used < b:
            note = f"bootstrap (stopped early: {hits} of {used} replicates >= LR)"
            return BoundaryTest(lr, hits / used, used, note)
    note = f"bootstrap ({hits} of {used} replicates >= LR)"
    if b < reps:
        note += f"; B cut to {b} by pooled_boot_max_work"
    return BoundaryTest(lr, (1 + hits) / (used + 1), used, note)


def subsample(series: Sequence[Series], cap: int, seed: int) -> list[int]:
    """Indices of the series the over-budget test uses: the group's series in the order of a
    permutation drawn from ``seed`` (never from the data's values), each taken while the
    samples taken stay within ``cap``; sorted."""
    order = np.random.default_rng([int(seed), SUBSAMPLE_STREAM]).permutation(len(series))
    keep, total = [], 0
    for i in order:
        n = int(series[int(i)].y.size)
        if total + n <= cap:
            keep.append(int(i))
            total += n
    return sorted(keep)


def _subsample_test(
    series: Sequence[Series],
    n_obs: int,
    reps: int,
    seed: int,
    max_work: int,
    *,
    level: float,
    nested: bool,
) -> BoundaryTest:
    """The κ = 0 test of a group of ``n_obs`` samples over the budget, on a subsample of its
    series (module docstring): B = ``reps`` replicates of at most ``max_work // reps``
    samples; plain AICc when B < 20 or not one series fits."""
    nan = math.nan
    cap = int(max_work) // max(int(reps), 1)
    keep = subsample(series, cap, seed) if int(reps) >= MIN_REPS else []
    if not keep:
        why = f"{MIN_REPS} replicates x {n_obs} samples > pooled_boot_max_work {int(max_work)}"
        return BoundaryTest(nan, nan, 0, f"aicc (over budget: {why}: no bootstrap)")
    part = [series[i] for i in keep]
    iou, ouf = (pooled_fit(part, m, intervals=False) for m in ("iou", "ouf"))
    test = boundary_test(
        part, iou, ouf, reps=reps, seed=seed, max_work=max_work, level=level, nested=nested
    )
    head = f"subsample of {len(part)} of {len(series)} series (over budget: pooled_boot_max_work)"
    return BoundaryTest(test.lr, test.p_value, test.reps, f"{test.rule}; {head}")


def pooled_compare(
    series: Sequence[Series],
    *,
    group: str = "",
    reps: int = REPS,
    seed: int = 0,
    max_work: int = MAX_WORK,
    level: float = 0.05,
) -> list[PooledFit]:
    """:func:`pooled_fit` of ``iou``, ``ou``, ``ouf`` and the selection (module docstring).

    Parameters
    ----------
    series
        The group's prepared series.
    group
        Label of the group.
    reps, seed, max_work
        The bootstrap of the κ = 0 test (:func:`wavetime.tau_models.pooled_boot.boundary_test`):
        replicates B (0: plain AICc), the seed of their draws, the budget (replicates ×
        samples; above it fewer replicates, below 20 of them plain AICc).
    level
        The test's level (the per-series rule's 5 %).

    Returns
    -------
    list of PooledFit
        ``iou, ou, ouf``, exactly one ``selected``; each row carries the group's test
        (``lr, lr_p, lr_boot, rule``).
    """
    fits = [pooled_fit(series, m, group=group) for m in ("iou", "ou", "ouf")]
    by = {f.model: f for f in fits}
    test = boundary_test(
        series, by["iou"], by["ouf"], reps=reps, seed=seed, max_work=max_work, level=level
    )
    if math.isfinite(test.p_value):
        keep = [by["ouf" if test.p_value < level else "iou"], by["ou"]]
        pool = [f for f in keep if f.valid] or [f for f in keep if math.isfinite(f.loglik)]
        rule = test.rule + f": {'ouf' if test.p_value < level else 'iou'} kept, then AICc with ou"
    else:
        pool = [f for f in fits if f.valid] or [f for f in fits if math.isfinite(f.loglik)]
        rule = test.rule + ": AICc among the valid fits"
    win = min(pool, key=lambda f: f.aicc).model if pool else "iou"
    extra = {"lr": test.lr, "lr_p": test.p_value, "lr_boot": test.reps, "rule": rule}
    return [f.replace(selected=f.model == win, **extra) for f in fits]


#: seed of :func:`null_pvalues`' groups (the documented size measurement)
SEED = 20261222


def null_group(
    rng: np.random.Generator,
    n_series: int,
    n_obs: int,
    *,
    alpha: float = 0.5,
    sigma: float = 0.012,
    noise_s: float = 3e-4,
    mu_sd: float = 0.002,
) -> list[Series]:
    """A group of the paper's model (κ = 0) as the size measurements draw it: ``n_series``
    exact ``iou`` paths of ``n_obs`` samples at 1 s, ξ's mean N(0, ``mu_sd``²) per series,
    white error ``noise_s`` (5 mm of position ≈ 0.3 ms of τ̃), each drawn from ``rng`` in
    that order (mean, path, error)."""
    group = []
    for _ in range(int(n_series)):
        mu = mu_sd * float(rng.standard_normal())
        y, _ = simulate_member("iou", (alpha,), sigma, 1.0, n_obs, rng, mu=mu)
        y = y[0] + noise_s * rng.standard_normal(n_obs)
        group.append(Series(np.ascontiguousarray(y), None, 1.0, 1.0, (1, 1.0)))
    return group


def null_pvalues(
    n_groups: int,
    *,
    reps: int,
    n_series: int = 8,
    n_obs: int = 300,
    alpha: float = 0.5,
    sigma: float = 0.012,
    noise_s: float = 3e-4,
    mu_sd: float = 0.002,
    seed: int = SEED,
    nested: bool = True,
    max_work: int = 2**62,
) -> np.ndarray:
    """The test's p-values on ``n_groups`` groups of the paper's model (κ = 0): each of
    ``n_series`` series of ``n_obs`` samples at 1 s (exact paths, ξ's mean drawn N(0, mu_sd²)
    per series, white error ``noise_s``: 5 mm of position ≈ 0.3 ms of τ̃), fitted and tested
    as the pipeline does, within the budget ``max_work`` (unbounded by default; a budget below
    20 × the group's samples takes the over-budget subsample path). Under a test of the right
    size ``P(p < level) ≈ level``. Run as ``python -m wavetime.tau_models.pooled_boot [groups]
    [reps] [nested|plain] [series] [samples] [max_work]`` (the sizes in the docs)."""
    out = np.empty(n_groups)
    for g in range(n_groups):
        rng = np.random.default_rng([int(seed), g])
        group = null_group(
            rng, n_series, n_obs, alpha=alpha, sigma=sigma, noise_s=noise_s, mu_sd=mu_sd
        )
        iou, ouf = (pooled_fit(group, m, intervals=False) for m in ("iou", "ouf"))
        test = boundary_test(
            group, iou, ouf, reps=reps, seed=int(seed) + 1 + g, max_work=max_work, nested=nested
        )
        out[g] = test.p_value
    return out


if __name__ == "__main__":  # pragma: no cover - the documented measurement
    import sys
    import time

    args = sys.argv[1:] + ["200", "99", "nested", "8", "300", str(2**62)][len(sys.argv[1:]) :]
    groups, b, stat = int(args[0]), int(args[1]), args[2]
    n_series, n_obs, work = int(args[3]), int(args[4]), int(args[5])
    t0 = time.process_time()
    p = null_pvalues(
        groups, reps=b, nested=stat == "nested", n_series=n_series, n_obs=n_obs, max_work=work
    )
    print(
        f"{stat}: {groups} groups of {n_series} x {n_obs} samples, B = {b}, budget {work}: "
        f"rejected at 5 % {int(np.sum(p < 0.05))} "
        f"({np.mean(p < 0.05):.3f}); P(p <= 0.2) {np.mean(p <= 0.2):.3f}, "
        f"P(p <= 0.5) {np.mean(p <= 0.5):.3f}; {time.process_time() - t0:.0f} s CPU"
    )
