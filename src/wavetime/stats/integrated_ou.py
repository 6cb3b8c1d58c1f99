"""Processing-robust estimate of the OU parameters of ξ from τ̃ (eq. 7 integrated; eq. 4-5).

The paper fits eq. 7 to ξ = Δτ̃/dt at dt = 0.1 s with eq. 14-16. At that step ξ is dominated
by data processing (GPS noise pushes α̂ up, smoothing pulls it down, the interpolation of the
leader adds errors where it accelerates), and at a coarser step Δτ̃/Δ is a time average of
ξ whose lag-1 autocorrelation is ρ₁ = (1−E)²/(2(αΔ−1+E)), not E = e^{−αΔ} (see
:mod:`wavetime.stats.by_interval`). Here τ̃ itself is modelled.

Model
-----
ξ follows eq. 7, ``dξ = −α(ξ − μ)dt + σ dW``, and ``τ̃(t) = τ̃(0) + ∫₀ᵗ ξ ds``. τ̃ is
observed every ``Δ = step_s`` with additive white measurement error,
``y_k = τ̃(kΔ) + ε_k``, ``ε_k ~ N(0, s²)`` (``s`` = ``noise_s``). The state
``z_k = (τ̃_k, ξ_k)`` has the exact transition ``z_{k+1} = c + F z_k + η_k``,
``η_k ~ N(0, Q)``, with ``E = e^{−αΔ}``:

    F = [[1, (1−E)/α], [0, E]],     c = μ·[Δ − (1−E)/α, 1 − E],
    Q_ξξ = σ²(1−E²)/(2α),  Q_τ̃ξ = σ²(1−E)²/(2α²),
    Q_τ̃τ̃ = (σ²/α²)[Δ − 2(1−E)/α + (1−E²)/(2α)]

(the ξ row is eq. 11-12; the τ̃ row integrates eq. 8 over the step; the tests check Q
against a simulation of eq. 7 on a fine grid).

Likelihood (derivation)
-----------------------
The model is linear and Gaussian, so the exact likelihood is the product of the one-step
prediction densities given by the Kalman filter, ``log L = −½ Σ_k [log(2π f_k) + v_k²/f_k]``
with innovations ``v_k = y_k − τ̂_{k|k−1}`` and their variances ``f_k = P_{k|k−1}[0,0] + s²``.

* **Initial state.** ξ₀ is stationary, N(μ, σ²/(2α)). τ̃ is not stationary (a random
  walk in the long run), so τ̃₀ gets a diffuse prior N(·, κ), κ → ∞. After the first
  observation its posterior is N(y₀, s²), independent of ξ₀, whatever κ; the diffuse
  likelihood (de Jong 1991) is the likelihood of ``y₁ … y_{n−1}`` given ``y₀``. The filter
  therefore starts at ``z_{0|0} = (y₀, μ)``, ``P_{0|0} = diag(s², σ²/(2α))`` and sums
  ``k = 1 … n−1`` (``n_obs`` = n − 1 terms). The result does not depend on the level of τ̃,
  exactly as a likelihood of the increments would not.
* **μ in closed form.** ``P`` does not depend on μ and the state mean is affine in it, so
  ``v_k = v⁰_k − μ g_k`` with ``v⁰`` the innovations of the filter run with μ = 0 and ``g_k``
  the μ-coefficient carried alongside (``g`` starts at ``(0, 1)`` and propagates with
  ``F`` plus ``c/μ``). The log-likelihood is quadratic in μ: μ̂ = Σ v⁰g/f / Σ g²/f.
* **σ² in closed form.** Write ``s² = λσ²``. Every covariance scales with σ², so with the
  filter run at σ = 1, ``f_k = σ² f̃_k`` and σ̂² = (1/n) Σ (v⁰ − μ̂g)²/f̃. The
  concentrated log-likelihood ``ℓ_c(log α, p) = −½[n log 2π + Σ log f̃ + n log σ̂² + n]``,
  with the signed ``λ = 1e-4·Δ³·sinh(p)``, is maximised numerically (two dimensions,
  Nelder-Mead after a coarse grid, "Optimiser" below).
* **Parametrisation and intervals.** α and σ are positive and handled on the log scale,
  s² is signed (``p`` above), μ is free. The 95 % intervals of α and σ are
  ``exp(log θ̂ ± 1.96 se)`` with se from the observed information: the numerical
  Hessian (central differences) of the μ-profiled log-likelihood in
  ``(log α, log σ, p)`` (the (log α, log σ) block of its inverse does not depend on how
  the error variance is parametrised). The tests check the coverage.

Step and short-lag exclusion (why ``step_s = 1 s`` by default)
-----------------------------------------------------------
τ̃ is **subsampled** every ``step_s`` (plain subsampling, no averaging). The three
processing effects of the notes ("What processing does to the short lags") at Δ = 1 s:

* **White position noise** of std e adds white noise of std ≈ e/(v + w) to τ̃ (0.3 ms for
  5 mm at v + w ≈ 15 m/s). Subsampled at Δ ≥ 0.2 s the errors are independent samples, i.e.
  exactly the ε of the model: absorbed by ``noise_s``, no bias at any step ≥ 0.2 s.
* **A centred moving average over h** is *not* fully kept out (measured, known limitation).
  For lags τ >= h the structure function ``D(τ) = Var(τ̃(t+τ) − τ̃(t))`` of the smoothed τ̃
  is exactly ``Aτ + B + C e^{−ατ}`` again, with the same α, but ``C`` is multiplied by
  ``M = 2(cosh αh − 1)/(αh)² ≈ 1 + (αh)²/12`` and ``B`` shifted by ``−∫tri·D`` (to leading
  order the two shifts cancel in D but not in its shape). The signed error variance absorbs
  the shift of ``B`` only up to the positive-definiteness limit, not the change of ``C``.
  On 20 synthetic pairs of 300 s (α = 0.5, h = 1 s, Δ = 1 s, ``tests``) the median α̂ is
  9 % low and the median σ̂ 7.5 % low; the α intervals cover α in 95 % of the series,
  the σ intervals in 70 %. Many smoothed series end with s² at the edge of
  positive definiteness; their intervals are then conditional on s² (status says so).
* **Linear interpolation of the leader** in the τ̃ extraction errs by ≈ a·dt²/8 in position,
  i.e. < 0.1 ms in τ̃ for |a| < 1 m/s² — below the noise and slowly varying; negligible at Δ = 1 s.

No further short-lag exclusion is applied.

A moving average in the model (``smoothing_s``, derivation)
-----------------------------------------------------------
If the positions were smoothed by a centred moving average of ``m`` points on the data grid
``dt`` (``m = 2·round(h/(2 dt)) + 1``, as :mod:`wavetime.synthetic` does), then to first
order in the speed variation over the window τ̃ is smoothed by the same average,
``y_k = (1/m) Σ_ℓ τ̃(kΔ + ℓ dt) + ε_k``. Its increments ``u_k = y_{k+1} − y_k`` are
stationary Gaussian with mean μΔ and autocovariances (σ = 1, ``D(τ) = (α|τ| − 1 +
e^{−α|τ|})/α³`` the structure function of τ̃, ``C(τ) = ½[D(τ+Δ) + D(τ−Δ)] − D(τ)`` that of
unsmoothed increments)

    γ(j) = (1/m²) Σ_{|ℓ|<m} (m − |ℓ|) C(jΔ + ℓ dt)   (+ 2λ at j = 0, − λ at j = 1),

a finite sum (``_smoothed_gammas``). For τ >= Δ, C(τ) ∝ e^{−ατ}, so with the window support
``S = (m − 1) dt`` the γ(j) are geometric with ratio E from ``j = q = max(2, 1 + ⌈S/Δ⌉)`` on:
the increments are ARMA(1, q) with known coefficients. Then ``W_0 = u_0``, ``W_j = u_j −
E u_{j−1}`` (unit Jacobian) has a covariance with bandwidth q: ``Cov(W_0, W_t) = γ(t) −
Eγ(t−1)``, ``Cov(W_s, W_{s+j}) = (1+E²)γ(j) − E[γ(j+1) + γ(j−1)]``, zero beyond q. Its
banded LDLᵀ (``_band_sums``, O(n q²)) gives the exact likelihood; μ and σ² are profiled as
above (W has mean μΔ, then μΔ(1−E)). The long-run variance Σγ = Δ/α² is the same as
without smoothing (checked in the tests, with γ against a simulation, and the banded
likelihood against the Kalman filter when m = 1). ε stays white (noise added after the
smoothing; noise smoothed with the positions is white at lags >= S and tiny before).
Measured on the 20 pairs (1 s, resp. 2 s smoothing, span given): α̂ +3.5 %, σ̂ +2.1 %
(coverage 90 %, 100 %), resp. +6.9 %, +3.0 % (90 %, 95 %). Given a span on unsmoothed data
it biases α̂ up (+12 %): pass only a span that the processing actually applied.

The error variance s² is fitted **with either sign** (``signed_noise=True``): a negative s²
is what a moving average looks like at lags >= h; the filter returns ``-inf`` when the
implied covariance of the observations is not positive definite (an innovation variance
<= 0).

Unknown smoothing (``smoothing_s="auto"``, the default)
-------------------------------------------------------
Real data come with unknown processing. The fit without smoothing is compared with fits
with a moving average over each of ``_AUTO_SPANS_S`` = 0.5, 1, 1.5, 2, 3 s (same number of
parameters; started from the unsmoothed optimum); the best span is adopted only if its
log-likelihood exceeds the unsmoothed one by more than ``_AUTO_GAIN`` = 3 (a likelihood
ratio of 6 for one discrete extra parameter), else the white-error model is kept. Measured
gains on the 20 pairs: clean, 5 mm noise, α = 0.25 and 1 s smoothing all <= 1.6 (a
smoothing up to Δ is not identifiable in 300 s: the signed s² mimics it, at the cost listed
above), 2 s smoothing 19-35 (found in every pair; ignored it costs α̂ −54 %, σ̂ −42 %).
Returned: ``smoothing_s`` (support (m − 1)·dt of the adopted average, 0 for none),
``smoothing_points``, ``smoothing_gain``. Pass a number to fix the span (0: none).

Optimiser (measured)
--------------------
The log-likelihood is ``-inf`` where the implied covariance is not positive definite, and a
negative s² puts the maximum close to that edge. L-BFGS-B with finite-difference gradients
then ends its first line search "abnormally" at the start point; an earlier version accepted
that, and 9 of 20 clean synthetic series (and most smoothed ones) kept the coarse-grid α
(0.451 or 0.224): the "−7 % on clean data" measured then was this, not the model. Nelder-Mead
needs no gradient and steps back from the ``-inf`` region; on the same 20 pairs the medians are
now α −0.1 %, σ −1.8 % (clean), +2.4 %, 0.0 % (5 mm noise), +0.5 %, −0.8 % (α = 0.25). The
tests check that the returned α̂ is a local maximum of the likelihood.

The grid and scipy's bounded Nelder-Mead (``_minimize_neldermead``, the options of
``_NM_XATOL`` …; the compiled copy of its steps, :mod:`wavetime.nelder_mead`) run as one
compiled call (``_grid_nelder_mead``): on the NGSIM pieces of
``benchmarks/bench_spine_steps.py`` (30-60 s, about 60 evaluations of a likelihood on 30-60
values per call, about 13 calls per pair) scipy's Python loop and the Python wrappers of the
likelihood took two thirds of ``robust_run``'s CPU (cProfile: 10.9 of 16.7 s). The tests
check that it returns scipy's ``x``, ``fun`` and ``nfev`` bit for bit (also when ``maxfev``
stops it).

Implementation choice (measured)
--------------------------------
A hand-written Kalman filter in numba (``_kalman_sums``), because statsmodels' ``MLEModel``
with the same model (:func:`statsmodels_loglik`, kept as an independent reference the tests
compare against) measured 47 ms per likelihood evaluation on 300 observations (model set-up
included) against 7 µs here; a fit needs about a hundred evaluations. The whole fit takes
18 ms per series of 3000 samples with ``smoothing_s="auto"``, 3 ms with a fixed span
(``benchmarks/bench_ou_robust.py``; target <= 50 ms).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit

from ..errors import input_error
from ..nelder_mead import NO_MAXITER, nm_ask, nm_result, nm_state, nm_tell
from ..results import IntegratedOUFit

__all__ = [
    "integrated_ou_mle",
    "integrated_ou_loglik",
    "integrated_ou_transition",
    "simulate_integrated_ou",
    "statsmodels_loglik",
]

_WHERE = "wavetime.stats.integrated_ou_mle"
_LOG_2PI = math.log(2.0 * math.pi)
#: bounds of log α [log 1/s] used by the optimiser
_LOG_ALPHA_BOUNDS = (math.log(1e-3), math.log(50.0))
#: λ = s²/σ² = _LAMBDA_SCALE·Δ³·sinh(p), p within _P_BOUNDS
_LAMBDA_SCALE = 1e-4
_P_BOUNDS = (-30.0, 30.0)
_Z95 = 1.959963984540054
#: spans [s] tried by smoothing_s="auto", and the log-likelihood gain needed to adopt one
_AUTO_SPANS_S = (0.5, 1.0, 1.5, 2.0, 3.0)
_AUTO_GAIN = 3.0


def integrated_ou_transition(
    alpha: float, mu: float, sigma: float, step_s: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Exact transition ``(F, c, Q)`` of the state (τ̃, ξ) over one step (eq. 7-12 integrated).

    Parameters
    ----------
    alpha, mu, sigma
        OU parameters of eq. 7, α > 0, σ >= 0.
    step_s
        Step Δ [s].

    Returns
    -------
    F, c, Q
        2 × 2, 2 and 2 × 2 arrays (module docstring).
    """
    a, d = float(alpha), float(step_s)
    e = math.exp(-a * d)
    om = -math.expm1(-a * d)  # 1 − E, accurate for small αΔ
    om2 = -math.expm1(-2.0 * a * d)  # 1 − E²
    s2 = float(sigma) ** 2
    f = np.array([[1.0, om / a], [0.0, e]])
    c = float(mu) * np.array([d - om / a, om])
    q_tt = s2 / a**2 * (d - 2.0 * om / a + om2 / (2.0 * a))
    q_tx = s2 / (2.0 * a**2) * om**2
    q_xx = s2 * om2 / (2.0 * a)
    return f, c, np.array([[q_tt, q_tx], [q_tx, q_xx]])


@njit(cache=True)
def _kalman_sums(y, alpha, lam, d):  # pragma: no cover - numba
    """Filter at σ = 1, s² = λ, μ split off: (Σ log f, Σ v⁰²/f, Σ v⁰g/f, Σ g²/f)."""
    e = math.exp(-alpha * d)
    om = -math.expm1(-alpha * d)
    om2 = -math.expm1(-2.0 * alpha * d)
    f01 = om / alpha
    c0 = d - om / alpha
    c1 = om
    a2 = alpha * alpha
    # Q_ττ = (1/α²)[Δ − 2(1−E)/α + (1−E²)/(2α)]; for small αΔ it is ≈ Δ³/3 and the
    # bracket cancels: use its series when αΔ < 1e-3
    x = alpha * d
    if x < 1e-3:
        q_tt = d**3 / 3.0 * (1.0 - 0.75 * x + 0.35 * x * x)
    else:
        q_tt = (d - 2.0 * om / alpha + om2 / (2.0 * alpha)) / a2
    q_tx = om * om / (2.0 * a2)
    q_xx = om2 / (2.0 * alpha)
    # posterior at k = 0 (diffuse τ̃ observed once, stationary ξ)
    m0t = y[0]
    m0x = 0.0
    g_t = 0.0
    g_x = 1.0
    p00 = lam
    p01 = 0.0
    p11 = 1.0 / (2.0 * alpha)
    s_logf = 0.0
    s_vv = 0.0
    s_vg = 0.0
    s_gg = 0.0
    for k in range(1, y.size):
        # predict
        pm0t = m0t + f01 * m0x
        pm0x = e * m0x
        pg_t = c0 + g_t + f01 * g_x
        pg_x = c1 + e * g_x
        a00 = p00 + 2.0 * f01 * p01 + f01 * f01 * p11 + q_tt
        a01 = e * (p01 + f01 * p11) + q_tx
        a11 = e * e * p11 + q_xx
        # innovation
        fk = a00 + lam
        if not fk > 0.0:  # a negative error variance too large for this α: not a covariance
            return math.nan, math.nan, math.nan, math.nan
        v0 = y[k] - pm0t
        s_logf += math.log(fk)
        s_vv += v0 * v0 / fk
        s_vg += v0 * pg_t / fk
        s_gg += pg_t * pg_t / fk
        k0 = a00 / fk
        k1 = a01 / fk
        m0t = pm0t + k0 * v0
        m0x = pm0x + k1 * v0
        g_t = pg_t - k0 * pg_t
        g_x = pg_x - k1 * pg_t
        p00 = a00 - k0 * k0 * fk
        p01 = a01 - k0 * k1 * fk
        p11 = a11 - k1 * k1 * fk
    return s_logf, s_vv, s_vg, s_gg


@njit(cache=True)
def _struct(alpha, tau):  # pragma: no cover - numba
    """D(τ)/σ² = Var(τ̃(t+τ) − τ̃(t))/σ² = (α|τ| − 1 + e^{−α|τ|})/α³."""
    x = alpha * abs(tau)
    return (x + math.expm1(-x)) / alpha**3


@njit(cache=True)
def _smoothed_gammas(alpha, lam, d, dt, m, q):  # pragma: no cover - numba
    """γ(0 … q+1) at σ = 1 of the increments of the m-point moving average of τ̃, + white λ."""
    g = np.zeros(q + 2)
    for j in range(q + 2):
        acc = 0.0
        for ell in range(-(m - 1), m):
            tau = j * d + ell * dt
            c = 0.5 * (_struct(alpha, tau + d) + _struct(alpha, tau - d)) - _struct(alpha, tau)
            acc += (m - abs(ell)) * c
        g[j] = acc / (m * m)
    g[0] += 2.0 * lam
    g[1] -= lam
    return g


@njit(cache=True)
def _band_sums(y, alpha, g, d):  # pragma: no cover - numba
    """As :func:`_kalman_sums` for increments with autocovariances ``g`` = γ(0 … q+1), γ(j)
    geometric (ratio E) from j = q on: banded LDLᵀ of the covariance of W (docstring)."""
    q = g.size - 2
    e = math.exp(-alpha * d)
    om = -math.expm1(-alpha * d)
    n = y.size - 1
    sig0 = np.empty(q + 1)  # Cov(W_0, W_t), t = 0 … q
    sig0[0] = g[0]
    for t in range(1, q + 1):
        sig0[t] = g[t] - e * g[t - 1]
    cw = np.empty(q + 1)  # Cov(W_s, W_{s+j}), s >= 1
    for j in range(q + 1):
        gm = g[1] if j == 0 else g[j - 1]
        cw[j] = g[j] * (1.0 + e * e) - e * (g[j + 1] + gm)
    lo = np.zeros((n, q))  # lo[i, i − 1 − j] = L(i, j)
    dd = np.empty(n)
    zw = np.empty(n)
    zg = np.empty(n)
    s_logd = 0.0
    s_ww = 0.0
    s_wg = 0.0
    s_gg = 0.0
    for i in range(n):
        wi = y[i + 1] - y[i]
        gi = d
        if i > 0:
            wi -= e * (y[i] - y[i - 1])
            gi = d * om
        j0 = max(0, i - q)
        for j in range(j0, i):
            acc = sig0[i] if j == 0 else cw[i - j]
            for k in range(j0, j):
                acc -= lo[i, i - 1 - k] * lo[j, j - 1 - k] * dd[k]
            lo[i, i - 1 - j] = acc / dd[j]
        acc = g[0] if i == 0 else cw[0]
        for k in range(j0, i):
            lk = lo[i, i - 1 - k]
            acc -= lk * lk * dd[k]
            wi -= lk * zw[k]
            gi -= lk * zg[k]
        if not acc > 0.0:  # not a covariance for these parameters
            return math.nan, math.nan, math.nan, math.nan
        dd[i] = acc
        zw[i] = wi
        zg[i] = gi
        s_logd += math.log(acc)
        s_ww += wi * wi / acc
        s_wg += wi * gi / acc
        s_gg += gi * gi / acc
    return s_logd, s_ww, s_wg, s_gg


def _smoothing_arg(where: str, smoothing_s: float | str) -> tuple[bool, float]:
    """``(auto, span)`` of a ``smoothing_s`` argument: ``"auto"`` or a span >= 0 s."""
    auto = isinstance(smoothing_s, str)
    if auto and smoothing_s != "auto":
        raise input_error(where, "argument 'smoothing_s'", repr(smoothing_s), "'auto' or a span")
    span = 0.0 if auto else float(smoothing_s)
    if not (np.isfinite(span) and span >= 0):
        raise input_error(where, "argument 'smoothing_s'", repr(smoothing_s), "a span >= 0 s")
    return auto, span


def _ma_points(smoothing_s: float, dt: float) -> int:
    """Points of a centred moving average over ``smoothing_s`` on the grid ``dt`` (as in
    :mod:`wavetime.synthetic`): ``2·round(h/(2 dt)) + 1``, 1 for none."""
    return 2 * int(round(smoothing_s / (2.0 * dt))) + 1 if smoothing_s > 0 else 1


def _sums(
    y: np.ndarray, alpha: float, lam: float, d: float, smooth: tuple[int, float] = (1, 0.0)
) -> tuple[float, float, float, float]:
    """Filter sums at σ = 1; ``smooth = (m, dt)``: m-point moving average on the grid dt."""
    m, dt = smooth
    if m <= 1:
        return _kalman_sums(y, alpha, lam, d)
    q = max(2, 1 + math.ceil((m - 1) * dt / d - 1e-9))
    g = _smoothed_gammas(alpha, lam, d, dt, m, q)
    return _band_sums(y, alpha, g, d)


def _profiled(
    y: np.ndarray, alpha: float, lam: float, d: float, smooth: tuple[int, float] = (1, 0.0)
) -> tuple[float, float, float]:
    """Concentrated log-likelihood and (μ̂, σ̂²) at (α, λ)."""
    s_logf, s_vv, s_vg, s_gg = _sums(y, alpha, lam, d, smooth)
    if not math.isfinite(s_logf):
        return -math.inf, math.nan, math.nan
    n = y.size - 1
    mu = s_vg / s_gg if s_gg > 0 else 0.0
    sig2 = (s_vv - mu * s_vg) / n
    if not (sig2 > 0 and math.isfinite(sig2)):
        return -math.inf, mu, sig2
    ll = -0.5 * (n * _LOG_2PI + s_logf + n * math.log(sig2) + n)
    return ll, mu, sig2


def _loglik_mu_profiled(
    y: np.ndarray,
    log_a: float,
    log_sig: float,
    noise_var: float,
    d: float,
    smooth: tuple[int, float] = (1, 0.0),
) -> float:
    """Log-likelihood at (α, σ, s²) with μ at its closed-form maximiser (−inf if not PD)."""
    sig2 = math.exp(2.0 * log_sig)
    lam = noise_var / sig2
    s_logf, s_vv, s_vg, s_gg = _sums(y, math.exp(log_a), lam, d, smooth)
    n = y.size - 1
    if not math.isfinite(s_logf):
        return -math.inf
    q = s_vv - (s_vg * s_vg / s_gg if s_gg > 0 else 0.0)
    return -0.5 * (n * _LOG_2PI + s_logf + n * math.log(sig2) + q / sig2)


def integrated_ou_loglik(
    tau_obs_s: np.ndarray, step_s: float, alpha: float, mu: float, sigma: float, noise_s: float
) -> float:
    """Exact diffuse log-likelihood of τ̃ observations under the integrated OU model.

    Parameters
    ----------
    tau_obs_s
        τ̃ observed every ``step_s`` (finite, at least 2 values).
    step_s
        The step Δ [s].
    alpha, mu, sigma, noise_s
        Model parameters (α > 0, σ > 0, noise_s >= 0).

    Returns
    -------
    float
        ``Σ_{k>=1} log p(y_k | y_0 … y_{k−1})`` (module docstring).
    """
    y = np.ascontiguousarray(tau_obs_s, dtype=float)
    sig2 = float(sigma) ** 2
    s_logf, s_vv, s_vg, s_gg = _kalman_sums(y, float(alpha), float(noise_s) ** 2 / sig2, step_s)
    n = y.size - 1
    q = s_vv - 2.0 * mu * s_vg + mu * mu * s_gg
    return float(-0.5 * (n * _LOG_2PI + s_logf + n * math.log(sig2) + q / sig2))


def statsmodels_loglik(
    tau_obs_s: np.ndarray, step_s: float, alpha: float, mu: float, sigma: float, noise_s: float
) -> float:
    """The same log-likelihood through statsmodels' state-space framework (reference).

    ``MLEModel`` with the transition of :func:`integrated_ou_transition`, design ``[1, 0]``,
    observation variance ``noise_s²`` and a mixed initialisation (τ̃ exact-diffuse, ξ
    stationary). statsmodels' exact diffuse likelihood keeps a constant ``−½ log 2π`` for the
    diffuse period, so it equals :func:`integrated_ou_loglik` ``− ½ log 2π`` (measured to
    1e-5 with ``noise_s > 0``); used by the tests and the benchmark.
    """
    # lazy: statsmodels (~1 s) only for this cross-check of the numba filter
    from statsmodels.tsa.statespace.initialization import Initialization
    from statsmodels.tsa.statespace.mlemodel import MLEModel

    y = np.asarray(tau_obs_s, dtype=float)
    f, c, q = integrated_ou_transition(alpha, mu, sigma, step_s)
    mod = MLEModel(y, k_states=2)
    mod["design"] = np.array([[1.0, 0.0]])
    mod["obs_cov"] = np.array([[float(noise_s) ** 2]])
    mod["transition"] = f
    mod["state_intercept"] = c
    mod["selection"] = np.eye(2)
    mod["state_cov"] = q
    init = Initialization(2)
    init.set(0, "diffuse")
    init.set(1, "known", constant=[mu], stationary_cov=[[sigma**2 / (2.0 * alpha)]])
    mod.ssm.initialization = init
    return float(mod.loglike(np.array([])))


def simulate_integrated_ou(
    alpha: float,
    mu: float,
    sigma: float,
    step_s: float,
    n: int,
    seed: int | np.random.SeedSequence,
    *,
    tau0_s: float = 0.0,
) -> tuple[np.ndarray, np.ndarray]:
    """Draw (τ̃, ξ) every ``step_s`` with the exact transition (stationary ξ₀, τ̃₀ = ``tau0_s``).

    Returns
    -------
    tau, xi
        Two arrays of length ``n``.
    """
    if not (alpha > 0 and sigma >= 0 and step_s > 0 and int(n) >= 1):
        raise input_error(
            "simulate_integrated_ou",
            "arguments",
            f"alpha={alpha}, sigma={sigma}, step_s={step_s}, n={n}",
            "alpha > 0, sigma >= 0, step_s > 0, n >= 1",
        )
    rng = np.random.default_rng(seed)
    f, c, q = integrated_ou_transition(alpha, mu, sigma, step_s)
    w, v = np.linalg.eigh(q)
    root = v * np.sqrt(np.clip(w, 0.0, None))
    eta = rng.standard_normal((int(n), 2)) @ root.T
    z = np.empty((int(n), 2))
    z[0] = (tau0_s, mu + sigma / math.sqrt(2.0 * alpha) * rng.standard_normal())
    for k in range(1, int(n)):
        z[k] = c + f @ z[k - 1] + eta[k]
    return z[:, 0], z[:, 1]


def _num_hessian(fun: Any, x: np.ndarray, h: float = 1e-3) -> np.ndarray:
    k = x.size
    hess = np.empty((k, k))
    f0 = fun(x)
    for i in range(k):
        for j in range(i, k):
            if i == j:
                xp, xm = x.copy(), x.copy()
                xp[i] += h
                xm[i] -= h
                hess[i, i] = (fun(xp) - 2.0 * f0 + fun(xm)) / h**2
            else:
                pp, pm, mp, mm = (x.copy() for _ in range(4))
                pp[i] += h
                pp[j] += h
                pm[i] += h
                pm[j] -= h
                mp[i] -= h
                mp[j] += h
                mm[i] -= h
                mm[j] -= h
                hess[i, j] = hess[j, i] = (fun(pp) - fun(pm) - fun(mp) + fun(mm)) / (4 * h * h)
    return hess


def _series(tau: np.ndarray) -> tuple[np.ndarray, str]:
    keep = np.flatnonzero(~np.isnan(tau))
    if keep.size == 0:
        return tau[:0], "ok"
    x = tau[keep[0] : keep[-1] + 1]
    n_bad = int(np.count_nonzero(~np.isfinite(x)))
    return x, (f"non-finite: {n_bad} interior values" if n_bad else "ok")


def integrated_ou_mle(
    tau_tilde_s: np.ndarray,
    dt_s: float,
    *,
    step_s: float = 1.0,
    min_obs: int = 30,
    signed_noise: bool = True,
    smoothing_s: float | str = "auto",
) -> IntegratedOUFit:
    """Fit eq. 7 to ξ through τ̃ = ∫ξ observed with white error (exact Kalman likelihood).

    Parameters
    ----------
    tau_tilde_s
        τ̃ₙ(t) [s] on the uniform data grid of step ``dt_s`` (leading/trailing NaN stripped,
        as produced by :func:`wavetime.wave.wave_travel_time`).
    dt_s
        Data step [s] (0.1 s in the paper).
    step_s
        Step Δ of the model [s], a whole multiple of ``dt_s``: τ̃ is subsampled every Δ
        (samples ``0, k, 2k, …`` after the first finite one). Default 1 s (module docstring:
        it keeps white noise, a moving average up to 1 s and the interpolation error out).
    min_obs
        Fewer subsampled values than this: status ``"too short: n < min_obs"``.
    signed_noise
        Fit the error variance ``s²`` of τ̃ with either sign (default; negative means the
        data are smoother than the model at the step: a moving average, module docstring);
        ``False`` fixes ``s² = 0``.
    smoothing_s
        ``"auto"`` (default, processing unknown): detect a moving average of 0.5-3 s by
        likelihood (module docstring, "Unknown smoothing"). Or the span [s] of a centred
        moving average known to have been applied to the positions (``2·round(h/(2 dt)) +
        1`` points on the data grid, as in :mod:`wavetime.synthetic`), entered exactly in
        the likelihood; 0: none (the white-error model).

    Returns
    -------
    IntegratedOUFit
        ``alpha, mu, sigma`` (eq. 7), ``alpha_low, alpha_high, sigma_low, sigma_high`` (95 %
        intervals, log-scale Wald from the observed information), ``noise_var_s2`` (the
        error variance s² of τ̃ [s²], signed), ``noise_s`` (``sign(s²)·sqrt|s²|`` [s]),
        ``dt_s`` (the step Δ used), ``smoothing_points`` (points m of the moving average
        in the model, 1 for none), ``smoothing_s`` (its support (m − 1)·dt [s]),
        ``smoothing_gain`` (auto only: log-likelihood gain of the best span over none, else
        NaN), ``n_obs`` (number of subsampled τ̃),
        ``loglik``, ``valid``, ``status``. Unusable series never raise: ``valid`` False, NaN
        numbers and status ``"too short: …"``, ``"constant series"``, ``"non-finite: …"``,
        ``"optimizer failed: …"``, ``"alpha at bound: …"`` or ``"information not positive
        definite"`` (estimates kept, intervals NaN).

    Raises
    ------
    WavetimeInputError
        ``dt_s`` or ``step_s`` not positive and finite, ``step_s`` not a whole multiple of
        ``dt_s``, ``smoothing_s`` negative, or ``tau_tilde_s`` not 1-D.
    """
    if not (np.isfinite(dt_s) and dt_s > 0):
        raise input_error(_WHERE, "argument 'dt_s'", repr(dt_s), "a finite step > 0")
    if not (np.isfinite(step_s) and step_s > 0):
        raise input_error(_WHERE, "argument 'step_s'", repr(step_s), "a finite step > 0")
    k = int(round(step_s / dt_s))
    if k < 1 or abs(k * dt_s - step_s) > 1e-6 * step_s:
        raise input_error(
            _WHERE, "argument 'step_s'", repr(step_s), f"a whole multiple of dt_s = {dt_s} s"
        )
    tau = np.asarray(tau_tilde_s, dtype=float)
    if tau.ndim != 1:
        raise input_error(_WHERE, "argument 'tau_tilde_s'", f"shape {tau.shape}", "a 1-D array")
    auto, span = _smoothing_arg(_WHERE, smoothing_s)
    d = k * float(dt_s)
    smooth = (_ma_points(span, float(dt_s)), float(dt_s))
    x, status = _series(tau)
    y = np.ascontiguousarray(x[::k])
    nan = math.nan
    out: dict[str, Any] = {
        "alpha": nan,
        "mu": nan,
        "sigma": nan,
        "alpha_low": nan,
        "alpha_high": nan,
        "sigma_low": nan,
        "sigma_high": nan,
        "noise_s": nan,
        "noise_var_s2": nan,
        "dt_s": d,
        "smoothing_points": smooth[0],
        "smoothing_s": (smooth[0] - 1) * float(dt_s),
        "smoothing_gain": nan,
        "n_obs": int(y.size),
        "loglik": nan,
        "valid": False,
        "status": status,
    }
    if status != "ok":
        return IntegratedOUFit(**out)
    if y.size < max(int(min_obs), 4):
        out["status"] = f"too short: n < {max(int(min_obs), 4)}"
        return IntegratedOUFit(**out)
    if np.all(y == y[0]) or np.ptp(np.diff(y)) == 0.0:
        out["status"] = "constant series"
        return IntegratedOUFit(**out)

    lam0 = _LAMBDA_SCALE * d**3  # λ = λ0·sinh(p): signed, log-like on both sides of 0
    try:
        res = _maximise(y, d, smooth, signed_noise)
        if auto:
            # unknown processing: try the candidate spans, keep the best only if it beats
            # "no smoothing" by more than _AUTO_GAIN (module docstring, "Unknown smoothing")
            ll_none, best_res, best_m = -res.fun, res, smooth[0]
            for span in _AUTO_SPANS_S:
                cand = (_ma_points(span, float(dt_s)), float(dt_s))
                if cand[0] <= 1 or (cand[0] - 1) * float(dt_s) >= 0.25 * y.size * d:
                    continue
                r_c = _maximise(y, d, cand, signed_noise, start=res.x)
                if np.isfinite(r_c.fun) and -r_c.fun > -best_res.fun:
                    best_res, best_m = r_c, cand[0]
            out["smoothing_gain"] = -best_res.fun - ll_none
            if out["smoothing_gain"] > _AUTO_GAIN:
                res, smooth = best_res, (best_m, float(dt_s))
            out["smoothing_points"] = smooth[0]
            out["smoothing_s"] = (smooth[0] - 1) * float(dt_s)
    except (ValueError, FloatingPointError, ArithmeticError) as exc:
        out["status"] = f"optimizer failed: {exc}"
        return IntegratedOUFit(**out)
    if not (np.all(np.isfinite(res.x)) and np.isfinite(res.fun) and res.fun < 1e299):
        out["status"] = f"optimizer failed: {res.message}"
        return IntegratedOUFit(**out)
    log_a = float(res.x[0])
    lam = lam0 * math.sinh(float(res.x[1])) if signed_noise else 0.0
    ll, mu, sig2 = _profiled(y, math.exp(log_a), lam, d, smooth)
    alpha, sigma = math.exp(log_a), math.sqrt(sig2)
    noise_var = lam * sig2
    out.update(
        alpha=alpha,
        mu=mu,
        sigma=sigma,
        noise_s=math.copysign(math.sqrt(abs(noise_var)), noise_var),
        noise_var_s2=noise_var,
        loglik=ll,
    )
    if not res.success:
        out["status"] = f"optimizer failed: {res.message}"
        return IntegratedOUFit(**out)
    if log_a <= _LOG_ALPHA_BOUNDS[0] + 1e-6 or log_a >= _LOG_ALPHA_BOUNDS[1] - 1e-6:
        out["status"] = f"alpha at bound: {alpha:.6g}"
        return IntegratedOUFit(**out)
    # observed information in (log α, log σ, p), μ profiled; the (log α, log σ) block of
    # its inverse does not depend on how the error variance is parametrised
    log_sig = 0.5 * math.log(sig2)
    if signed_noise:
        theta = np.array([log_a, log_sig, float(res.x[1])])

        def fun(q: np.ndarray) -> float:
            return _loglik_mu_profiled(
                y, q[0], q[1], lam0 * math.sinh(q[2]) * math.exp(2 * q[1]), d, smooth
            )
    else:
        theta = np.array([log_a, log_sig])

        def fun(q: np.ndarray) -> float:
            return _loglik_mu_profiled(y, q[0], q[1], 0.0, d, smooth)

    _intervals(out, fun, theta)
    if signed_noise and not out["valid"]:
        # the error variance at the edge of positive definiteness (smooth data): intervals
        # conditional on the fitted s² (slightly too narrow), flagged in the status
        def fun2(q: np.ndarray) -> float:
            return _loglik_mu_profiled(y, q[0], q[1], noise_var, d, smooth)

        _intervals(out, fun2, theta[:2])
        if out["valid"]:
            out["status"] = "ok (intervals conditional on noise_s)"
    return IntegratedOUFit(**out)


def _maximise(
    y: np.ndarray,
    d: float,
    smooth: tuple[int, float],
    signed_noise: bool,
    start: np.ndarray | None = None,
) -> _Optimum:
    """Maximise the concentrated log-likelihood over (log α, p): coarse grid (in p only
    when ``start`` is given), then Nelder-Mead, in one compiled call (:func:`_grid_nelder_mead`).
    Returns the optimum (``fun`` = −ℓ_c)."""
    if start is None:
        la_grid = np.linspace(_LOG_ALPHA_BOUNDS[0] + 0.5, _LOG_ALPHA_BOUNDS[1] - 0.5, 15)
    else:
        la_grid = np.array([float(start[0])])
    p_grid = np.array([-4.0, -1.0, 0.0, 1.0, 4.0, 8.0]) if signed_noise else np.array([0.0])
    bounds = [_LOG_ALPHA_BOUNDS, _P_BOUNDS] if signed_noise else [_LOG_ALPHA_BOUNDS]
    lb = np.array([b[0] for b in bounds])
    ub = np.array([b[1] for b in bounds])
    x, fun, nfev, hit = _grid_nelder_mead(
        y, d, smooth[0], smooth[1], signed_noise, _LAMBDA_SCALE * d**3, la_grid, p_grid,
        lb, ub, _NM_XATOL, _NM_FATOL, _NM_MAXFEV,
    )  # fmt: skip
    message = _NM_MAXFEV_MESSAGE if hit else _NM_SUCCESS_MESSAGE
    return _Optimum(x=x, fun=np.float64(fun), nfev=int(nfev), success=not hit, message=message)


@dataclass(frozen=True)
class _Optimum:
    """What :func:`_maximise` returns (the fields of scipy's ``OptimizeResult`` used here)."""

    x: np.ndarray
    fun: np.float64
    nfev: int
    success: bool
    message: str


#: Nelder-Mead's options: those passed to scipy before it was compiled (``_grid_nelder_mead``)
_NM_XATOL, _NM_FATOL, _NM_MAXFEV = 1e-6, 1e-9, 4000
#: scipy's messages (scipy.optimize._optimize._status_message), kept in the status
_NM_SUCCESS_MESSAGE = "Optimization terminated successfully."
_NM_MAXFEV_MESSAGE = "Maximum number of function evaluations has been exceeded."


@njit(cache=True)
def _negll(y, x, lam0, signed, d, m, dt):  # pragma: no cover - numba
    """−ℓ_c at ``x`` = (log α, p) (or (log α,) without ``signed``); 1e300 where not finite.

    The arithmetic of :func:`_profiled` (its tests compare the two)."""
    lam = lam0 * math.sinh(x[1]) if signed else 0.0
    alpha = math.exp(x[0])
    if m <= 1:
        s_logf, s_vv, s_vg, s_gg = _kalman_sums(y, alpha, lam, d)
    else:
        q = max(2, 1 + math.ceil((m - 1) * dt / d - 1e-9))
        g = _smoothed_gammas(alpha, lam, d, dt, m, q)
        s_logf, s_vv, s_vg, s_gg = _band_sums(y, alpha, g, d)
    if not math.isfinite(s_logf):
        return 1e300
    n = y.size - 1
    mu = s_vg / s_gg if s_gg > 0 else 0.0
    sig2 = (s_vv - mu * s_vg) / n
    if not (sig2 > 0 and math.isfinite(sig2)):
        return 1e300
    ll = -0.5 * (n * _LOG_2PI + s_logf + n * math.log(sig2) + n)
    return -ll if math.isfinite(ll) else 1e300


@njit(cache=True)
def _grid_nelder_mead(
    y, d, m, dt, signed, lam0, la_grid, p_grid, lb, ub, xatol, fatol, maxfev
):  # pragma: no cover - numba
    """Coarse grid, then scipy's bounded Nelder-Mead on :func:`_negll` (the compiled copy of
    its steps, :mod:`wavetime.nelder_mead`): ``minimize(method="Nelder-Mead", bounds=…,
    options={"initial_simplex": …, "xatol", "fatol", "maxfev"})`` in one call.

    Compiled because scipy's Python loop cost more than the likelihood itself: measured
    on ``benchmarks/bench_spine_steps.py``'s NGSIM pieces (30-60 s, about 60 evaluations per
    call, 13 calls per pair), two thirds of ``robust_run``'s CPU were spent in
    ``_minimize_neldermead`` and the Python wrappers of the likelihood. The grid minimum is
    the first lowest ``(negll, log α, p)``, as Python's ``min`` of those tuples. The tests
    check that the result (x, fun, nfev) equals scipy's bit for bit.

    Returns
    -------
    x, fun, nfev, hit_maxfev
    """
    nd = 2 if signed else 1
    x = np.empty(nd)
    best_f, best_a, best_b = np.inf, np.inf, np.inf
    for a in la_grid:
        for b in p_grid:
            x[0] = a
            if signed:
                x[1] = b
            f = _negll(y, x, lam0, signed, d, m, dt)
            if f < best_f or (f == best_f and (a < best_a or (a == best_a and b < best_b))):
                best_f, best_a, best_b = f, a, b
    x0 = np.empty(nd)
    x0[0] = best_a
    if signed:
        x0[1] = best_b
    # the initial simplex: steps 0.3, towards the inside of the box
    sim = np.empty((nd + 1, nd))
    sim[0] = x0
    for i in range(nd):
        step = 0.3 if x0[i] + 0.3 <= ub[i] else -0.3
        for j in range(nd):
            sim[i + 1, j] = x0[j] + step * (1.0 if i == j else 0.0)
    st = nm_state(sim, lb, ub, False, xatol, fatol, maxfev, NO_MAXITER)
    while nm_ask(st, x):
        nm_tell(st, _negll(y, x, lam0, signed, d, m, dt))
    x_best, fun, nfev, flag = nm_result(st)
    return x_best, fun, nfev, flag == 1


#: the largest log-parameter whose exp() is a finite float (math.log(sys.float_info.max))
_LOG_MAX = 709.0


def _intervals(out: dict[str, Any], fun: Any, theta: np.ndarray) -> None:
    """95 % log-scale Wald intervals of α, σ (``theta[:2]`` = log α, log σ) from −∇²``fun``."""
    hess = -_num_hessian(fun, theta)
    ok = bool(np.all(np.isfinite(hess)))
    if ok:
        try:
            cov = np.linalg.inv(hess)
            ok = bool(np.all(np.isfinite(cov))) and bool(np.all(np.linalg.eigvalsh(hess) > 0))
        except np.linalg.LinAlgError:
            ok = False
    if not ok:
        out["status"] = "information not positive definite"
        return
    se_a, se_s = math.sqrt(cov[0, 0]), math.sqrt(cov[1, 1])
    # a nearly flat likelihood (e.g. a noise-free Newell pair: tau~ constant) gives standard
    # errors so large that exp() of the interval end overflows: no usable interval
    if max(theta[0] + _Z95 * se_a, theta[1] + _Z95 * se_s) > _LOG_MAX:
        out["status"] = "information near singular (interval unbounded)"
        return
    out.update(
        alpha_low=math.exp(theta[0] - _Z95 * se_a),
        alpha_high=math.exp(theta[0] + _Z95 * se_a),
        sigma_low=math.exp(theta[1] - _Z95 * se_s),
        sigma_high=math.exp(theta[1] + _Z95 * se_s),
        valid=True,
        status="ok",
    )
