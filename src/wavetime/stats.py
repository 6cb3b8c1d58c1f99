"""ADF tests and the Vasicek (Ornstein-Uhlenbeck) MLE of ξₙ(t) (paper section 3.2, eq. 7-16).

What is computed, and the choices made where the paper is ambiguous or inconsistent
---------------------------------------------------------------------------------
* **Series handling.** A ξ series as produced by :mod:`wavetime.wave` starts with NaN (τ̃
  undefined, and ξ at the first defined sample). Leading and trailing NaN are stripped; any
  other non-finite value makes the series "non-finite" (a recorded outcome, not an error).
  ``n_obs`` is the number of ξ samples used (``M + 1`` in the paper's notation).
* **ADF** (section 3.2, "follows the mean reversion process"): ``statsmodels`` ``adfuller``
  (regression, maxlag and autolag as configured), cross-checked with ``arch.unitroot.ADF``
  run with the *same* lag count and trend, so both statistics come from the same regression.
  A series is mean-reverting when the statsmodels p-value is below ``alpha_level``. Constant,
  too short or non-finite series get a status and ``mean_reverting=False``, never an
  exception.
* **Vasicek closed form** (eq. 14-16): η₁ (eq. 15) is the OLS slope of ξ(m) on ξ(m−1)
  (computed from centred sums, algebraically identical to eq. 15), μ̂ and η₂ (eq. 16) as
  printed, α̂ = −log(η₁)/dt, σ̂ = sqrt(2α̂η₂/(1−η₁²)). It requires η₁ ∈ (0, 1); otherwise the
  fit is flagged ``valid=False`` with status ``"eta1 outside (0,1): <value>"`` and NaN
  estimates, to be counted by :func:`exclusion_summary`.
* **Likelihood (paper inconsistency 1).** Eq. 13 as printed is a product of *standard* normal
  densities φ(z) of the standardised residuals, without the 1/s Jacobian of each density;
  maximising it literally sends σ → ∞ (every z → 0). The likelihood used here is the proper
  Gaussian one, Π N(ξ(m); E(ξ(m)|ξ(m−1)), Var(ξ(m)|ξ(m−1))) with eq. 11-12.
* **Likelihood (paper inconsistency 2).** Eq. 13 includes the stationary initial term
  φ(√(2α)(ξ₀−μ)/σ), but the closed form eq. 14-16 is the maximiser of the *conditional*
  likelihood (m = 1..M) only; the initial term moves the optimum by O(1/M). The estimates,
  the reported ``loglik`` and the t-statistics all use the **conditional** likelihood, which is
  the one eq. 14-16 maximises exactly. :func:`vasicek_loglik` can add the initial term
  (``include_initial=True``).
* **t-statistics** (Tables 1-2, "Mean (absolute t-statistics)"): observed information = the
  **analytic** Hessian of the conditional negative log-likelihood in (α, μ, σ) at the
  estimate (chain rule through the regression parameters a = μ(1−η), b = η = e^{−α dt},
  v = σ²(1−e^{−2α dt})/(2α), including the curvature terms of that map), SE = sqrt(diag(H⁻¹)),
  t = estimate/SE. The tests check it against central finite differences.
* **Tables 1-2** (:func:`summary_table`): only valid fits enter; ``std`` is the sample
  standard deviation (ddof = 1), ``mean_abs_t`` the mean of |t| over the same fits. Series
  the ADF test did not find mean-reverting still enter, as in the paper (Table 1 has 624
  series although 618 of 624 were mean-reverting).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pandas as pd

from .errors import input_error

__all__ = [
    "adf_test",
    "vasicek_mle",
    "vasicek_loglik",
    "vasicek_hessian",
    "simulate_vasicek",
    "summary_table",
    "exclusion_summary",
    "mean_reverting_share",
]

_LOG_2PI = float(np.log(2.0 * np.pi))


def _series(xi: object, min_obs: int) -> tuple[np.ndarray, str]:
    """Strip leading/trailing NaN; return the series and ``"ok"`` or the reason it is unusable."""
    x = np.asarray(xi, dtype=float).ravel()
    keep = np.flatnonzero(~np.isnan(x))
    if keep.size == 0:
        return x[:0], f"too short: n < {min_obs}"
    x = x[keep[0] : keep[-1] + 1]
    n_bad = int(np.count_nonzero(~np.isfinite(x)))
    if n_bad:
        return x, f"non-finite: {n_bad} interior values"
    if x.size < min_obs:
        return x, f"too short: n < {min_obs}"
    if np.all(x == x[0]):
        return x, "constant series"
    return x, "ok"


# --------------------------------------------------------------------------- ADF


def adf_test(
    xi: np.ndarray,
    *,
    regression: str = "c",
    maxlag: int | None = None,
    autolag: str | None = "AIC",
    alpha_level: float = 0.05,
    min_obs: int = 50,
) -> dict[str, Any]:
    """Augmented Dickey-Fuller test of a ξₙ series (section 3.2).

    Parameters
    ----------
    xi
        The ξ series (leading/trailing NaN are stripped).
    regression
        Deterministic terms, ``"c"``, ``"ct"``, ``"ctt"`` or ``"n"`` (statsmodels names; the
        same string is passed to arch as ``trend``).
    maxlag
        Maximum (``autolag`` set) or exact (``autolag=None``) number of lagged differences;
        ``None``: statsmodels' default ``12·(n/100)^{1/4}``.
    autolag
        ``"AIC"``, ``"BIC"``, ``"t-stat"`` or ``None`` (statsmodels).
    alpha_level
        Significance level: ``mean_reverting = p_value < alpha_level``.
    min_obs
        Series shorter than this are not tested (status ``"too short: n < min_obs"``).

    Returns
    -------
    dict
        ``n_obs, adf_stat, p_value, used_lag, adf_stat_arch, p_value_arch, crit_5pct,
        mean_reverting, status``. ``status`` is ``"ok"``, ``"constant series"``,
        ``"too short: n < …"``, ``"non-finite: …"`` or ``"adf failed: …"``; when not ``"ok"``
        the numbers are NaN, ``used_lag`` is -1 and ``mean_reverting`` is False.
    """
    from arch.unitroot import ADF
    from statsmodels.tsa.stattools import adfuller

    x, status = _series(xi, min_obs)
    out: dict[str, Any] = {
        "n_obs": int(x.size),
        "adf_stat": np.nan,
        "p_value": np.nan,
        "used_lag": -1,
        "adf_stat_arch": np.nan,
        "p_value_arch": np.nan,
        "crit_5pct": np.nan,
        "mean_reverting": False,
        "status": status,
    }
    if status != "ok":
        return out
    try:
        res = adfuller(x, maxlag=maxlag, regression=regression, autolag=autolag, result_object=True)
        lag = int(res.lags)
        arch_res = ADF(x, lags=lag, trend=regression)
        stat_arch, p_arch = float(arch_res.stat), float(arch_res.pvalue)
    except (ValueError, np.linalg.LinAlgError) as exc:
        out["status"] = f"adf failed: {exc}"
        return out
    out.update(
        adf_stat=float(res.statistic),
        p_value=float(res.pvalue),
        used_lag=lag,
        adf_stat_arch=stat_arch,
        p_value_arch=p_arch,
        crit_5pct=float(res.critical_values["5%"]),
        mean_reverting=bool(res.pvalue < alpha_level),
    )
    return out


# --------------------------------------------------------------------------- Vasicek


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

    Exact at any point (not only at the optimum): with φ = (a, b, v) the regression
    parameters, ``H_θ = Jᵀ H_φ J + Σ_k (∂NLL/∂φ_k) ∇²φ_k``.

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
    q = np.exp(-2.0 * alpha * dt)
    g1 = dt * q / alpha - (1.0 - q) / (2.0 * alpha**2)
    g2 = -2.0 * dt**2 * q / alpha - 2.0 * dt * q / alpha**2 + (1.0 - q) / alpha**3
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


def vasicek_mle(xi: np.ndarray, dt_s: float, *, min_obs: int = 50) -> dict[str, Any]:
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
    dict
        ``n_obs, alpha, mu, sigma, eta1, eta2, t_alpha, t_mu, t_sigma, se_alpha, se_mu,
        se_sigma, loglik, valid, status``. ``loglik`` is the conditional log-likelihood at the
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
        "eta1": nan,
        "eta2": nan,
        "t_alpha": nan,
        "t_mu": nan,
        "t_sigma": nan,
        "se_alpha": nan,
        "se_mu": nan,
        "se_sigma": nan,
        "loglik": nan,
        "valid": False,
        "status": status,
    }
    if status != "ok":
        return out
    x0, x1 = x[:-1], x[1:]
    c0 = x0 - x0.mean()
    den = float(c0 @ c0)
    if den == 0.0:
        out["status"] = "constant series"
        return out
    eta1 = float(c0 @ (x1 - x1.mean())) / den  # eq. 15
    out["eta1"] = eta1
    if not (0.0 < eta1 < 1.0):
        out["status"] = f"eta1 outside (0,1): {eta1:.6g}"
        return out
    mu = float(np.mean(x1 - eta1 * x0)) / (1.0 - eta1)  # eq. 14
    res = x1 - eta1 * x0 - mu * (1.0 - eta1)
    eta2 = float(res @ res) / res.size  # eq. 16
    out["eta2"] = eta2
    if not eta2 > 0.0:
        out["status"] = f"eta2 not positive: {eta2:.6g}"
        return out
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
        return out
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
    return out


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


def summary_table(vasicek_df: pd.DataFrame) -> pd.DataFrame:
    """Table 1/2 layout: statistics of α, μ, σ over the valid Vasicek fits (section 3.2, 4).

    Parameters
    ----------
    vasicek_df
        One row per series with columns ``alpha, mu, sigma, t_alpha, t_mu, t_sigma, valid``
        (as returned by :func:`vasicek_mle`).

    Returns
    -------
    pandas.DataFrame
        Rows ``alpha, mu, sigma`` (column ``parameter``), columns ``sample_size`` (number of
        valid fits), ``median``, ``mean``, ``std`` (ddof = 1), ``mean_abs_t``.
    """
    need = ["alpha", "mu", "sigma", "t_alpha", "t_mu", "t_sigma", "valid"]
    missing = [c for c in need if c not in vasicek_df.columns]
    if missing:
        raise input_error("summary_table", "columns", f"missing {missing}", f"columns {need}")
    ok = vasicek_df[vasicek_df["valid"].astype(bool)]
    rows = []
    for p in ("alpha", "mu", "sigma"):
        vals = ok[p].to_numpy(dtype=float)
        tabs = np.abs(ok[f"t_{p}"].to_numpy(dtype=float))
        n = int(vals.size)
        rows.append(
            {
                "parameter": p,
                "sample_size": n,
                "median": float(np.median(vals)) if n else np.nan,
                "mean": float(np.mean(vals)) if n else np.nan,
                "std": float(np.std(vals, ddof=1)) if n > 1 else np.nan,
                "mean_abs_t": float(np.mean(tabs)) if n else np.nan,
            }
        )
    return pd.DataFrame(rows).astype({"sample_size": "int64"})


def _reason(status: str) -> str:
    """Status category: the text before the first ':' (drops values such as η₁)."""
    return str(status).split(":")[0].strip()


def exclusion_summary(adf_df: pd.DataFrame, vasicek_df: pd.DataFrame) -> pd.DataFrame:
    """Count series by outcome of the ADF test and of the Vasicek fit.

    Parameters
    ----------
    adf_df
        One row per series with ``status`` and ``mean_reverting`` (from :func:`adf_test`).
    vasicek_df
        One row per series with ``status`` and ``valid`` (from :func:`vasicek_mle`).

    Returns
    -------
    pandas.DataFrame
        Columns ``stage`` (``"adf"`` / ``"vasicek"``), ``reason``, ``n_series``,
        ``excluded_from_table``. ADF rows: ``"mean-reverting"``, ``"unit root not rejected"``
        and one row per status category of untested series; Vasicek rows: ``"valid"`` and one
        row per status category of invalid fits (``excluded_from_table`` True). A status
        category is the status text before its first ':' (e.g. ``"eta1 outside (0,1)"``).
        Rows with zero count are omitted, except ``"mean-reverting"``,
        ``"unit root not rejected"`` and ``"valid"``.
    """
    rows: list[dict[str, Any]] = []
    adf_ok = adf_df["status"] == "ok"
    mr = adf_df["mean_reverting"].astype(bool)
    rows.append(
        {
            "stage": "adf",
            "reason": "mean-reverting",
            "n_series": int((adf_ok & mr).sum()),
            "excluded_from_table": False,
        }
    )
    rows.append(
        {
            "stage": "adf",
            "reason": "unit root not rejected",
            "n_series": int((adf_ok & ~mr).sum()),
            "excluded_from_table": False,
        }
    )
    for reason, n in sorted(adf_df.loc[~adf_ok, "status"].map(_reason).value_counts().items()):
        rows.append(
            {
                "stage": "adf",
                "reason": f"not tested: {reason}",
                "n_series": int(n),
                "excluded_from_table": False,
            }
        )
    valid = vasicek_df["valid"].astype(bool)
    rows.append(
        {
            "stage": "vasicek",
            "reason": "valid",
            "n_series": int(valid.sum()),
            "excluded_from_table": False,
        }
    )
    for reason, n in sorted(vasicek_df.loc[~valid, "status"].map(_reason).value_counts().items()):
        rows.append(
            {"stage": "vasicek", "reason": reason, "n_series": int(n), "excluded_from_table": True}
        )
    return pd.DataFrame(
        rows, columns=["stage", "reason", "n_series", "excluded_from_table"]
    ).astype({"n_series": "int64", "excluded_from_table": bool})


def mean_reverting_share(adf_df: pd.DataFrame) -> dict[str, Any]:
    """Share of series the ADF test finds mean-reverting, worded as in section 3.2.

    Parameters
    ----------
    adf_df
        One row per series with a boolean ``mean_reverting`` column. Every row counts in
        ``n`` (untested series count as not mean-reverting), as "618 trajectories of total 624".

    Returns
    -------
    dict
        ``k``, ``n``, ``share`` (k/n, NaN when n = 0) and ``text``, e.g.
        ``"618 of 624, 99.04 %"`` (``"0 of 0, n/a"`` when empty).
    """
    n = int(len(adf_df))
    k = int(adf_df["mean_reverting"].astype(bool).sum()) if n else 0
    if n == 0:
        return {"k": 0, "n": 0, "share": np.nan, "text": "0 of 0, n/a"}
    share = k / n
    return {"k": k, "n": n, "share": share, "text": f"{k} of {n}, {100.0 * share:.2f} %"}
