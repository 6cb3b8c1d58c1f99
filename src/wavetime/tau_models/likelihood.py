"""Exact Gaussian likelihood of τ̃ sampled every Δ, with white error and moving-average smoothing.

Derivation
----------
τ̃ is observed every Δ = ``step_s`` as ``y_k = (1/m) Σ_{|ℓ|<m/2} τ̃(kΔ + ℓ dt) + ε_k`` (a
centred m-point moving average on the data grid dt, m = 1 for none, as
:func:`wavetime.stats.integrated_ou_mle` models it; ε white of variance s²). **Every member
is fitted to the increments** ``x_k = y_{k+1} − y_k`` (N = n − 1 of them): they are stationary
for all three members (``iou``'s τ̃ is not), the level m of τ̃ drops out, and the
log-likelihood of x equals that of y₁ … y_{n−1} given y₀ with a diffuse level — the diffuse
likelihood the robust fit uses for ``iou``. So the log-likelihoods of all members are of the
same data and AICc / BIC / likelihood ratios compare them (a stationary member fitted to the
levels would add log p(y₀), a different data set).

With D(τ) = Var(τ̃(t+τ) − τ̃(t)) the member's structure function (unit diffusion;
``iou``: (α|τ| − 1 + e^{−α|τ|})/α³; ``ou``: (1 − e^{−κ|τ|})/κ; ``ouf``: 2 Var y (1 − ρ(τ)),
ρ of ``ouf.md``, any roots) the increments of the unsmoothed samples have
``C(τ) = ½[D(τ+Δ) + D(τ−Δ)] − D(τ)`` and the smoothed ones

    γ(j) = (1/m²) Σ_{|ℓ|<m} (m − |ℓ|) C(jΔ + ℓ dt)   (+ 2λ at j = 0, − λ at j = 1),  λ = s²/σ².

For lags beyond the window and the error, ``j ≥ h₀ = max(2, 1 + ⌈S/Δ⌉)`` (S = (m − 1) dt),
γ(j) is a sum of exponentials z_i^j, z_i = e^{r_i Δ} the roots of the member (``iou``: e^{−αΔ},
``ou``: e^{−κΔ}, ``ouf``: e^{r₁Δ}, e^{r₂Δ}). The AR filter φ(B) with those roots,
``W_i = x_i − Σ_{a ≤ min(i, p)} φ_a x_{i−a}`` (unit Jacobian), annihilates them, so Cov(W)
is exactly banded with bandwidth q = h₀ + p − 1 — the ARMA(p, q) form of a sampled CAR(p)
(the robust fit's ``_band_sums`` is the p = 1 case). Its banded LDLᵀ gives the exact
likelihood in O(N q²) (:func:`wavetime.tau_models._kernels.band_sums`). The mean of x (``iou``:
μΔ; with the speed regressor also b Δv_k) enters by GLS and is profiled in closed form, and
σ² is profiled because every covariance scales with it:
``ℓ_c = −½[N log 2π + Σ log d + N log σ̂² + N]``.

Implementation choice (measured, ``benchmarks/bench_tau_models.py``)
------------------------------------------------------------------
statsmodels' state space (``MLEModel`` with the Van Loan F, Q; :func:`statsmodels_loglik`,
kept as an independent reference the tests compare against) takes ~2 ms per likelihood of
300 samples without model set-up and cannot express the moving average of the samples; the
banded kernel takes a few µs and is exact with smoothing. A fit needs a few hundred
evaluations and the comparison about ten fits per series, so the kernel is hand-written.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from . import _kernels
from .family import MEMBERS, stationary_cov, transition

__all__ = ["ar_filter", "bandwidth", "increment_loglik", "profiled", "statsmodels_loglik"]

_LOG_2PI = math.log(2.0 * math.pi)


def ar_filter(member: str, r: tuple[float, ...], step_s: float) -> np.ndarray:
    """φ of the AR part whose roots are e^{r_i Δ} (``r``: ``(α,)``, ``(κ,)``, ``(a₀, a₁)``)."""
    d = float(step_s)
    if member in ("iou", "ou"):
        return np.array([math.exp(-float(r[0]) * d)])
    a0, a1 = float(r[0]), float(r[1])
    z = 0.5 * a1
    nu2 = z * z - a0
    c = math.cosh(math.sqrt(nu2) * d) if nu2 >= 0 else math.cos(math.sqrt(-nu2) * d)
    return np.array([2.0 * math.exp(-z * d) * c, -math.exp(-a1 * d)])


def bandwidth(member: str, smooth: tuple[int, float], step_s: float) -> tuple[int, int]:
    """``(h₀, q)``: the first exponential lag and the bandwidth of Cov(W) (module docstring)."""
    m, dt = smooth
    s = (m - 1) * dt
    h0 = max(2, 1 + math.ceil(s / float(step_s) - 1e-9))
    p = 2 if member == "ouf" else 1
    return h0, h0 + p - 1


def _kernel_rates(member: str, r: tuple[float, ...]) -> tuple[int, float, float]:
    kind = MEMBERS[member]
    return kind, float(r[0]), float(r[1]) if member == "ouf" else 0.0


def sums(
    member: str, r: tuple[float, ...], lam: float, data: tuple[np.ndarray, np.ndarray], **kw: Any
) -> tuple[float, float, np.ndarray, np.ndarray]:
    """The banded likelihood sums at unit diffusion of ``data = (x, xmat)``
    (:func:`_kernels.band_sums`); ``kw``: ``step_s``, ``smooth`` (default no smoothing)."""
    step_s, smooth = float(kw["step_s"]), kw.get("smooth", (1, 0.0))
    kind, r1, r2 = _kernel_rates(member, r)
    h0 = bandwidth(member, smooth, step_s)[0]
    x, xmat = data
    return _kernels.sums_at(
        kind, r1, r2, float(lam), x, xmat, step_s, float(smooth[1]), int(smooth[0]), h0
    )


def _gls(s_xw: np.ndarray, s_xx: np.ndarray) -> tuple[np.ndarray, float, np.ndarray]:
    """β̂, the reduction of the residual sum c'A⁻¹c, and A⁻¹."""
    if s_xw.size == 0:
        return s_xw, 0.0, s_xx
    inv = np.linalg.inv(s_xx)
    beta = inv @ s_xw
    return beta, float(s_xw @ beta), inv


def profiled(
    member: str,
    r: tuple[float, ...],
    lam: float,
    x: np.ndarray,
    xmat: np.ndarray,
    step_s: float,
    smooth: tuple[int, float] = (1, 0.0),
) -> tuple[float, np.ndarray, float, np.ndarray]:
    """Concentrated log-likelihood, β̂, σ̂² and the GLS A⁻¹ at (rates, λ); −inf if not PD."""
    s_logd, s_ww, s_xw, s_xx = sums(member, r, lam, (x, xmat), step_s=step_s, smooth=smooth)
    n = x.size
    if not math.isfinite(s_logd):
        return -math.inf, np.full(xmat.shape[1], np.nan), math.nan, s_xx
    try:
        beta, red, inv = _gls(s_xw, s_xx)
    except np.linalg.LinAlgError:
        return -math.inf, np.full(xmat.shape[1], np.nan), math.nan, s_xx
    sig2 = (s_ww - red) / n
    if not (sig2 > 0 and math.isfinite(sig2)):
        return -math.inf, beta, sig2, inv
    return -0.5 * (n * _LOG_2PI + s_logd + n * math.log(sig2) + n), beta, sig2, inv


def increment_loglik(
    member: str,
    r: tuple[float, ...],
    sigma: float,
    noise_var_s2: float,
    x: np.ndarray,
    xmat: np.ndarray,
    step_s: float,
    smooth: tuple[int, float] = (1, 0.0),
    beta: np.ndarray | None = None,
) -> float:
    """Log-likelihood of the increments at given (rates, σ, s²), β at its GLS maximiser
    (or ``beta`` if given); −inf where the implied covariance is not positive definite."""
    sig2 = float(sigma) ** 2
    lam = float(noise_var_s2) / sig2
    s_logd, s_ww, s_xw, s_xx = sums(member, r, lam, (x, xmat), step_s=step_s, smooth=smooth)
    if not math.isfinite(s_logd):
        return -math.inf
    if beta is None:
        try:
            red = _gls(s_xw, s_xx)[1]
        except np.linalg.LinAlgError:
            return -math.inf
        rss = s_ww - red
    else:
        b = np.asarray(beta, dtype=float)
        rss = s_ww - 2.0 * float(b @ s_xw) + float(b @ s_xx @ b)
    n = x.size
    return -0.5 * (n * _LOG_2PI + s_logd + n * math.log(sig2) + rss / sig2)


def statsmodels_loglik(
    member: str, r: tuple[float, ...], sigma: float, noise_s: float, y: np.ndarray, step_s: float
) -> float:
    """Reference: the same likelihood (no smoothing, no mean) through statsmodels' state space.

    The state (level, ξ) of ``ouf``/``iou`` (``ou``: level only) with the Van Loan transition,
    design [1, 0], error variance ``noise_s²``, and an exact-diffuse **level**: the state is
    augmented by a constant level ℓ (diffuse) so that ``y_k = ℓ + τ̃_k − m + ε_k`` with the
    stationary part started at its stationary law (``iou``: τ̃₀ = 0 with the diffuse ℓ, ξ₀
    stationary at μ = 0). statsmodels keeps ``−½ log 2π`` for the diffuse period, so the result
    equals :func:`increment_loglik` ``− ½ log 2π``.
    """
    # lazy: statsmodels (~1 s) only for this cross-check of the numba filter
    from statsmodels.tsa.statespace.initialization import Initialization
    from statsmodels.tsa.statespace.mlemodel import MLEModel

    f, q = transition(member, r, sigma, step_s)
    k = f.shape[0]
    big_f = np.eye(k + 1)
    big_f[1:, 1:] = f
    big_q = np.zeros((k + 1, k + 1))
    big_q[1:, 1:] = q
    mod = MLEModel(np.asarray(y, dtype=float), k_states=k + 1)
    design = np.zeros((1, k + 1))
    design[0, :2] = 1.0
    mod["design"] = design
    mod["obs_cov"] = np.array([[float(noise_s) ** 2]])
    mod["transition"] = big_f
    mod["selection"] = np.eye(k + 1)
    mod["state_cov"] = big_q
    init = Initialization(k + 1)
    init.set(0, "diffuse")
    if member == "iou":
        init.set(1, "known", constant=[0.0], stationary_cov=[[0.0]])
        init.set(2, "known", constant=[0.0], stationary_cov=[[sigma**2 / (2.0 * r[0])]])
    else:
        init.set(
            (1, k + 1),
            "known",
            constant=np.zeros(k),
            stationary_cov=stationary_cov(member, r, sigma),
        )
    mod.ssm.initialization = init
    return float(mod.loglike(np.array([])))
