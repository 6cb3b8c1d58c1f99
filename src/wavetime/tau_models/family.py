"""The continuous-time family of τ̃ models and their exact discretisation (Van Loan).

Notation (``/work/shared/notes/ouf.md``): y = τ̃ − m, u = ξ = dτ̃/dt.

* ``iou`` — the paper's model (eq. 7 integrated): ``du = −α(u − μ) dt + σ dW``, ``dy = u dt``.
  τ̃ is not stationary (κ = 0); its likelihood starts from a diffuse τ̃.
* ``ou`` — τ̃ itself an OU at rate κ, no memory in ξ: ``dy = −κ y dt + σ_τ dW``.
* ``ouf`` — CAR(2): ``dy = u dt``, ``du = −a₁ u dt − a₀ y dt + σ dW`` (a₀, a₁ > 0). Real roots
  (a₁² ≥ 4a₀): a₁ = α + κ, a₀ = ακ with κ ≤ α (τ̃ mean-reverting at κ, ξ's memory α; ctmm's
  OUF); complex roots: a damped oscillation of period 2π/√(a₀ − a₁²/4). κ → 0 is ``iou``; α → ∞
  with σ/α fixed is ``ou`` with σ_τ = σ/α.

State space (s = (y, u), observed y + ε): ``A = [[0, 1], [−a₀, −a₁]]``, ``B = [0, σ]ᵀ``,
``F = e^{AΔ}`` and ``Q = ∫₀^Δ e^{As} B Bᵀ e^{Aᵀs} ds`` from one 4 × 4 matrix exponential
(Van Loan 1978): ``M = exp([[−A, BBᵀ], [0, Aᵀ]] Δ)``, ``F = M₂₂ᵀ``, ``Q = M₂₂ᵀ M₁₂``
(:func:`transition`; ``iou`` is a₀ = 0 with the drift μ, ``ou`` the 1 × 1 case). Stationary
covariance (a₀ > 0): Var y = σ²/(2a₀a₁), Var u = σ²/(2a₁), Cov = 0 (:func:`stationary_cov`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import input_error

__all__ = [
    "MEMBERS",
    "Rates",
    "rates_from_car2",
    "drift_matrices",
    "transition",
    "stationary_cov",
    "simulate_member",
]

#: The members, in the order of the tables; the integer is the kernel's ``kind``.
MEMBERS: dict[str, int] = {"iou": 0, "ou": 1, "ouf": 2}


@dataclass(frozen=True)
class Rates:
    """The rates of a member in the paper's terms.

    Attributes
    ----------
    alpha
        ξ's mean-reversion rate α [1/s] (NaN for ``ou``); for complex ``ouf`` roots the
        damping rate a₁/2.
    kappa
        τ̃'s mean-reversion rate κ [1/s] (0 for ``iou``); for complex roots a₁/2 as well.
    period_s
        Period of the damped oscillation 2π/√(a₀ − a₁²/4) [s], NaN for real roots.
    """

    alpha: float
    kappa: float
    period_s: float


def rates_from_car2(a0: float, a1: float) -> Rates:
    """α, κ (real roots, κ ≤ α) or the damping rate and period (complex roots) of a CAR(2)."""
    z = 0.5 * a1
    nu2 = z * z - a0
    if nu2 >= 0:
        nu = math.sqrt(nu2)
        # κ = ζ − ν = a₀/(ζ + ν) without cancellation when a₀ ≪ a₁²
        return Rates(alpha=z + nu, kappa=a0 / (z + nu), period_s=math.nan)
    return Rates(alpha=z, kappa=z, period_s=2.0 * math.pi / math.sqrt(-nu2))


def drift_matrices(member: str, rates: tuple[float, ...], sigma: float) -> tuple[np.ndarray, ...]:
    """``(A, B)`` of the state (y, u) (``ou``: the 1 × 1 state y).

    Parameters
    ----------
    member
        ``"iou"`` (rates ``(α,)``), ``"ou"`` (``(κ,)``) or ``"ouf"`` (``(a₀, a₁)``).
    rates
        As above [1/s, 1/s²].
    sigma
        Diffusion (σ; σ_τ for ``ou``).
    """
    if member == "ou":
        return np.array([[-float(rates[0])]]), np.array([[float(sigma)]])
    if member == "iou":
        a0, a1 = 0.0, float(rates[0])
    elif member == "ouf":
        a0, a1 = float(rates[0]), float(rates[1])
    else:
        raise input_error("wavetime.tau_models", "argument 'member'", repr(member), str(MEMBERS))
    return np.array([[0.0, 1.0], [-a0, -a1]]), np.array([[0.0], [float(sigma)]])


def transition(
    member: str, rates: tuple[float, ...], sigma: float, step_s: float
) -> tuple[np.ndarray, np.ndarray]:
    """Exact ``(F, Q)`` over one step Δ by Van Loan's matrix exponential (module docstring)."""
    # lazy: scipy.linalg (~0.25 s) loads only when a transition is computed
    from scipy.linalg import expm

    a, b = drift_matrices(member, rates, sigma)
    k = a.shape[0]
    big = np.zeros((2 * k, 2 * k))
    big[:k, :k] = -a
    big[:k, k:] = b @ b.T
    big[k:, k:] = a.T
    m = expm(big * float(step_s))
    f = m[k:, k:].T
    q = f @ m[:k, k:]
    return f, 0.5 * (q + q.T)


def stationary_cov(member: str, rates: tuple[float, ...], sigma: float) -> np.ndarray:
    """Stationary covariance of the state (``ou``, ``ouf``); ``iou`` has none (error)."""
    s2 = float(sigma) ** 2
    if member == "ou":
        return np.array([[s2 / (2.0 * float(rates[0]))]])
    if member == "ouf":
        a0, a1 = float(rates[0]), float(rates[1])
        return np.diag([s2 / (2.0 * a0 * a1), s2 / (2.0 * a1)])
    raise input_error(
        "wavetime.tau_models.stationary_cov", "argument 'member'", repr(member), "'ou' or 'ouf'"
    )


def simulate_member(
    member: str,
    rates: tuple[float, ...],
    sigma: float,
    step_s: float,
    n: int,
    rng: np.random.Generator,
    *,
    mu: float = 0.0,
    n_series: int = 1,
) -> tuple[np.ndarray, np.ndarray]:
    """Exact draws of (y, u) every ``step_s`` (stationary start; ``iou``: y₀ = 0, ξ₀ stationary).

    Returns
    -------
    y, u
        Arrays ``(n_series, n)``; ``u`` is NaN for ``ou`` (no ξ state). ``mu`` is ξ's mean
        (``iou`` only).
    """
    f, q = transition(member, rates, sigma, step_s)
    k = f.shape[0]
    w, v = np.linalg.eigh(q)
    root = v * np.sqrt(np.clip(w, 0.0, None))
    z = np.empty((n_series, n, k))
    if member == "iou":
        sd = float(sigma) / math.sqrt(2.0 * float(rates[0]))
        z[:, 0, 0] = 0.0
        z[:, 0, 1] = sd * rng.standard_normal(n_series)
    else:
        p0 = np.linalg.cholesky(stationary_cov(member, rates, sigma))
        z[:, 0, :] = rng.standard_normal((n_series, k)) @ p0.T
    eta = rng.standard_normal((n_series, n, k)) @ root.T
    for i in range(1, n):
        z[:, i, :] = z[:, i - 1, :] @ f.T + eta[:, i, :]
    if member == "iou":  # the drift: ξ = μ + the zero-mean OU, τ̃ gains μ·t
        t = np.arange(n) * float(step_s)
        return z[:, :, 0] + float(mu) * t, z[:, :, 1] + float(mu)
    if member == "ou":
        return z[:, :, 0], np.full((n_series, n), np.nan)
    return z[:, :, 0], z[:, :, 1]
