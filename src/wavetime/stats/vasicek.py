"""The Vasicek (Ornstein-Uhlenbeck) MLE of ξ (eq. 7-16); see :mod:`wavetime.stats`."""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from ..errors import input_error
from ..results import VasicekFit
from ._shared import _LOG_2PI, _series


def _check_xi(xi: object, where: str) -> np.ndarray:
    x = np.asarray(xi, dtype=float).ravel()
    if x.size < 2 or not np.all(np.isfinite(x)):
        raise input_error(
            where,
            "argument 'xi'",
            f"{x.size} samples, {int(np.count_nonzero(~np.isfinite(x)))} non-finite",
            "at least 2 finite samples",
        )
    return x


def _regression_params(
    alpha: float, mu: float, sigma: float, dt_s: float
) -> tuple[float, float, float, float]:
    """a = μ(1−η), b = η = e^{−α dt}, v = σ² g(α) with g = (1−e^{−2α dt})/(2α) (eq. 11-12)."""
    b = float(np.exp(-alpha * dt_s))
    g = float(-np.expm1(-2.0 * alpha * dt_s) / (2.0 * alpha))
    return mu * (1.0 - b), b, sigma * sigma * g, g


# below this u = 2αΔ the closed forms of g', g'' cancel catastrophically; the Taylor series
# (12 terms, truncation error < u^12/13! < 1e-21 relative) is used instead
_SERIES_U = 0.1


def _g_derivatives(alpha: float, dt_s: float) -> tuple[float, float]:
    """dg/dα and d²g/dα² of g(α) = (1 − e^{−2αΔ})/(2α), the variance factor of eq. 12.

    With u = 2αΔ, g = Δ·φ(u), φ(u) = (1 − e^{−u})/u = Σₖ (−u)ᵏ/(k+1)!, so g' = 2Δ²φ'(u) and
    g'' = 4Δ³φ''(u). The closed forms φ' = (u e^{−u} − (1 − e^{−u}))/u² and
    φ'' = 2(1 − e^{−u})/u³ − e^{−u}/u − 2e^{−u}/u² lose all digits as u → 0 (at α = 1e-5,
    Δ = 0.1 the naive g'' had the wrong sign), so for u < 0.1 the series
    φ' = Σₖ (−1)ᵏ k u^{k−1}/(k+1)!, φ'' = Σₖ (−1)ᵏ k(k−1) u^{k−2}/(k+1)! is summed. Limits:
    g' → −Δ², g'' → 4Δ³/3 as α → 0.
    """
    u = 2.0 * alpha * dt_s
    if u < _SERIES_U:
        d1 = d2 = 0.0
        fact = 1.0  # (k+1)!
        for k in range(1, 14):
            fact *= k + 1
            sign = -1.0 if k % 2 else 1.0
            d1 += sign * k * u ** (k - 1) / fact
            if k >= 2:
                d2 += sign * k * (k - 1) * u ** (k - 2) / fact
    else:
        m = -math.expm1(-u)  # 1 − e^{−u}, exact for small u
        e = 1.0 - m
        d1 = (u * e - m) / (u * u)
        d2 = 2.0 * m / u**3 - e / u - 2.0 * e / (u * u)
    return 2.0 * dt_s**2 * d1, 4.0 * dt_s**3 * d2


def vasicek_loglik(
    params: tuple[float, float, float] | np.ndarray,
    xi: np.ndarray,
    dt_s: float,
    include_initial: bool = False,
) -> float:
    """Gaussian log-likelihood of a ξ series under the Vasicek model (eq. 7, 11-13).

    Parameters
    ----------
    params
        ``(alpha, mu, sigma)``.
    xi
        The series ξ(0..M), finite.
    dt_s
        Sampling step [s].
    include_initial
        Add the stationary initial term log N(ξ(0); μ, σ²/(2α)) of eq. 13. Default False: the
        conditional likelihood (m = 1..M), which eq. 14-16 maximise.

    Returns
    -------
    float
        The log-likelihood; ``-inf`` when α <= 0 or σ <= 0 (outside the model).

    Notes
    -----
    Eq. 13 is printed with standard-normal densities of the standardised residuals; the
    proper density includes the 1/sqrt(Var) factor of eq. 12, used here (see module doc).
    """
    alpha, mu, sigma = (float(p) for p in params)
    x = _check_xi(xi, "vasicek_loglik")
    if (
        not (np.isfinite(alpha) and np.isfinite(mu) and np.isfinite(sigma))
        or alpha <= 0
        or sigma <= 0
    ):
        return -np.inf
    a, b, v, _ = _regression_params(alpha, mu, sigma, dt_s)
    r = x[1:] - a - b * x[:-1]
    m = r.size
    ll = -0.5 * m * (_LOG_2PI + np.log(v)) - 0.5 * float(r @ r) / v
    if include_initial:
        v0 = sigma * sigma / (2.0 * alpha)
        ll += -0.5 * (_LOG_2PI + np.log(v0)) - 0.5 * (x[0] - mu) ** 2 / v0
    return float(ll)


def vasicek_hessian(
    params: tuple[float, float, float] | np.ndarray, xi: np.ndarray, dt_s: float
) -> np.ndarray:
    """Analytic Hessian of the conditional negative log-likelihood in (α, μ, σ) (eq. 11-13).

    Exact at any point, not only at the optimum, and down to α → 0 (:func:`_g_derivatives`):
    with φ = (a, b, v) the regression parameters, ``H_θ = Jᵀ H_φ J + Σ_k (∂NLL/∂φ_k) ∇²φ_k``.

    Parameters
    ----------
    params
        ``(alpha, mu, sigma)`` with α > 0, σ > 0.
    xi
        The series ξ(0..M), finite.
    dt_s
        Sampling step [s].

    Returns
    -------
    numpy.ndarray
        3 × 3 Hessian, order (α, μ, σ).
    """
    alpha, mu, sigma = (float(p) for p in params)
    x = _check_xi(xi, "vasicek_hessian")
    if not (alpha > 0 and sigma > 0):
        raise input_error(
            "vasicek_hessian", "argument 'params'", f"{tuple(params)}", "alpha > 0 and sigma > 0"
        )
    x0, x1 = x[:-1], x[1:]
    m = x0.size
    a, b, v, g = _regression_params(alpha, mu, sigma, dt_s)
    r = x1 - a - b * x0
    s_r, s_rx, s_rr = float(r.sum()), float(r @ x0), float(r @ r)
    s_x, s_xx = float(x0.sum()), float(x0 @ x0)
    # gradient and Hessian of NLL = m/2 log(2πv) + Σr²/(2v) in φ = (a, b, v)
    grad_phi = np.array([-s_r / v, -s_rx / v, m / (2 * v) - s_rr / (2 * v * v)])
    h_phi = np.array(
        [
            [m / v, s_x / v, s_r / v**2],
            [s_x / v, s_xx / v, s_rx / v**2],
            [s_r / v**2, s_rx / v**2, -m / (2 * v * v) + s_rr / v**3],
        ]
    )
    # derivatives of φ(θ)
    dt = dt_s
    g1, g2 = _g_derivatives(alpha, dt)
    jac = np.array(
        [
            [mu * dt * b, 1.0 - b, 0.0],  # a
            [-dt * b, 0.0, 0.0],  # b
            [sigma**2 * g1, 0.0, 2.0 * sigma * g],  # v
        ]
    )
    d2a = np.array([[-mu * dt**2 * b, dt * b, 0.0], [dt * b, 0.0, 0.0], [0.0, 0.0, 0.0]])
    d2b = np.array([[dt**2 * b, 0.0, 0.0], [0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    d2v = np.array(
        [[sigma**2 * g2, 0.0, 2.0 * sigma * g1], [0.0, 0.0, 0.0], [2.0 * sigma * g1, 0.0, 2.0 * g]]
    )
    return jac.T @ h_phi @ jac + grad_phi[0] * d2a + grad_phi[1] * d2b + grad_phi[2] * d2v


def vasicek_mle(xi: np.ndarray, dt_s: float, *, min_obs: int = 50) -> VasicekFit:
    """Closed-form Vasicek MLE (eq. 14-16) with t-statistics from the observed information.

    Parameters
    ----------
    xi
        The ξ series (leading/trailing NaN are stripped).
    dt_s
        Sampling step [s] (0.1 s in the paper).
    min_obs
        Series shorter than this are not fitted (status ``"too short: n < min_obs"``).

    Returns
    -------
    VasicekFit
        ``n_obs, alpha, mu, sigma, t_alpha, t_mu, t_sigma, se_alpha, se_mu, se_sigma, eta1,
        eta2, loglik, valid, status``. ``loglik`` is the conditional log-likelihood at the
        estimate. When ``valid`` is False (status ``"eta1 outside (0,1): <value>"``,
        ``"eta2 not positive: <value>"``, ``"constant series"``, ``"too short: …"``,
        ``"non-finite: …"``) the estimates, SEs, t-statistics and loglik are NaN; η₁, η₂ are
        kept where they could be computed. In the (degenerate, not seen in practice) case
        ``"observed information not positive definite"`` the closed-form estimates are kept
        but SEs and t-statistics are NaN and ``valid`` is False.

    Notes
    -----
    η₁ (eq. 15) is computed from centred sums, ``Σ(x0−x̄0)(x1−x̄1)/Σ(x0−x̄0)²``, which equals
    eq. 15 exactly and avoids cancellation. SE = sqrt(diag(H⁻¹)) with H the analytic
    Hessian of the conditional negative log-likelihood (:func:`vasicek_hessian`).
    """
    if not (np.isfinite(dt_s) and dt_s > 0):
        raise input_error("vasicek_mle", "argument 'dt_s'", f"{dt_s!r}", "a finite step > 0")
    x, status = _series(xi, max(int(min_obs), 3))
    nan = np.nan
    out: dict[str, Any] = {
        "n_obs": int(x.size),
        "alpha": nan,
        "mu": nan,
        "sigma": nan,
        "t_alpha": nan,
        "t_mu": nan,
        "t_sigma": nan,
        "se_alpha": nan,
        "se_mu": nan,
        "se_sigma": nan,
        "eta1": nan,
        "eta2": nan,
        "loglik": nan,
        "valid": False,
        "status": status,
    }
    if status != "ok":
        return VasicekFit(**out)
    x0, x1 = x[:-1], x[1:]
    c0 = x0 - x0.mean()
    den = float(c0 @ c0)
    if den == 0.0:
        out["status"] = "constant series"
        return VasicekFit(**out)
    eta1 = float(c0 @ (x1 - x1.mean())) / den  # eq. 15
    out["eta1"] = eta1
    if not (0.0 < eta1 < 1.0):
        out["status"] = f"eta1 outside (0,1): {eta1:.6g}"
        return VasicekFit(**out)
    mu = float(np.mean(x1 - eta1 * x0)) / (1.0 - eta1)  # eq. 14
    res = x1 - eta1 * x0 - mu * (1.0 - eta1)
    eta2 = float(res @ res) / res.size  # eq. 16
    out["eta2"] = eta2
    if not eta2 > 0.0:
        out["status"] = f"eta2 not positive: {eta2:.6g}"
        return VasicekFit(**out)
    alpha = -np.log(eta1) / dt_s  # eq. 14
    sigma = float(np.sqrt(2.0 * alpha * eta2 / (1.0 - eta1**2)))  # eq. 14
    theta = np.array([alpha, mu, sigma])
    hess = vasicek_hessian(theta, x, dt_s)
    try:
        var = np.diag(np.linalg.inv(hess))
    except np.linalg.LinAlgError:
        var = np.full(3, np.nan)
    if not np.all(np.isfinite(var) & (var > 0)):
        # estimates kept (they are the closed form) but not usable for t-statistics
        out.update(
            alpha=alpha, mu=mu, sigma=sigma, status="observed information not positive definite"
        )
        return VasicekFit(**out)
    se = np.sqrt(var)
    t = theta / se
    out.update(
        alpha=float(alpha),
        mu=mu,
        sigma=sigma,
        se_alpha=float(se[0]),
        se_mu=float(se[1]),
        se_sigma=float(se[2]),
        t_alpha=float(t[0]),
        t_mu=float(t[1]),
        t_sigma=float(t[2]),
        loglik=vasicek_loglik(theta, x, dt_s),
        valid=True,
        status="ok",
    )
    return VasicekFit(**out)


def simulate_vasicek(
    alpha: float,
    mu: float,
    sigma: float,
    dt_s: float,
    n: int,
    seed: int,
    x0: float | None = None,
) -> np.ndarray:
    """Simulate the Vasicek process (eq. 7) with its exact discretisation (eq. 11-12).

    ``ξ(m) = μ + (ξ(m−1) − μ)e^{−α dt} + sqrt(σ²(1−e^{−2α dt})/(2α)) Z_m``, Z_m iid N(0, 1).

    Parameters
    ----------
    alpha, mu, sigma
        Model parameters, α > 0, σ >= 0.
    dt_s
        Step [s].
    n
        Number of samples returned (ξ(0) included), n >= 1.
    seed
        Seed of ``numpy.random.default_rng``.
    x0
        ξ(0); ``None``: drawn from the stationary law N(μ, σ²/(2α)).

    Returns
    -------
    numpy.ndarray
        The n samples.
    """
    if not (alpha > 0 and sigma >= 0 and dt_s > 0 and int(n) >= 1):
        raise input_error(
            "simulate_vasicek",
            "arguments",
            f"alpha={alpha}, sigma={sigma}, dt_s={dt_s}, n={n}",
            "alpha > 0, sigma >= 0, dt_s > 0, n >= 1",
        )
    rng = np.random.default_rng(seed)
    _, b, v, _ = _regression_params(alpha, mu, sigma, dt_s)
    if x0 is None:
        x0 = mu + sigma / np.sqrt(2.0 * alpha) * rng.standard_normal()
    e = np.empty(int(n))
    e[0] = float(x0) - mu
    e[1:] = np.sqrt(v) * rng.standard_normal(int(n) - 1)
    from scipy.signal import lfilter  # lazy: scipy.signal costs ~0.6 s to import

    return mu + lfilter([1.0], [1.0, -b], e)


# --------------------------------------------------------------------------- tables
