"""ADF tests and the Vasicek (Ornstein-Uhlenbeck) MLE of ξₙ(t) (paper section 3.2, eq. 7-16).

What is computed, and the choices made where the paper is ambiguous or inconsistent
---------------------------------------------------------------------------------
* **Series handling.** A ξ series as produced by :mod:`wavetime.wave` starts with NaN (τ̃
  undefined, and ξ at the first defined sample). Leading and trailing NaN are stripped; any
  other non-finite value makes the series "non-finite" (a recorded outcome, not an error).
  ``n_obs`` is the number of ξ samples used (``M + 1`` in the paper's notation).
* **ADF** (section 3.2, "follows the mean reversion process"): ``statsmodels`` ``adfuller``
  (regression, maxlag and autolag as configured) is the one regression run. arch's ADF is
  *not* run: its p-value function (``arch.unitroot.unitroot.mackinnonp``, what
  ``arch.unitroot.ADF(x, lags=used_lag, trend=regression).pvalue`` returns) is evaluated at
  statsmodels' statistic (``adf_stat_for_p_arch``, ``p_value_arch``); arch's ADF with the same
  lag count and trend fits the same regression, so its statistic is statsmodels' (checked by
  ``tests/test_stats.py`` against arch's full ``ADF``). A series is mean-reverting when the
  statsmodels p-value is below ``alpha_level``. Constant, too short or non-finite series get
  a status and ``mean_reverting=False``, never an exception.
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

from typing import TYPE_CHECKING

from .._lazy import lazy_exports
from ..results import (
    ADFTest,
    IntegratedOUFit,
    LjungBoxTest,
    MedianInterval,
    StationarityAgreement,
    VasicekFit,
)

if TYPE_CHECKING:
    from .adequacy import ljung_box_vasicek as ljung_box_vasicek
    from .adequacy import stationarity_agreement as stationarity_agreement
    from .adf import adf_test as adf_test
    from .bootstrap import median_interval as median_interval
    from .by_interval import naive_alpha as naive_alpha
    from .by_interval import vasicek_by_interval as vasicek_by_interval
    from .integrated_ou import integrated_ou_loglik as integrated_ou_loglik
    from .integrated_ou import integrated_ou_mle as integrated_ou_mle
    from .integrated_ou import simulate_integrated_ou as simulate_integrated_ou
    from .tables import exclusion_summary as exclusion_summary
    from .tables import mean_reverting_share as mean_reverting_share
    from .tables import summary_table as summary_table
    from .vasicek import simulate_vasicek as simulate_vasicek
    from .vasicek import vasicek_hessian as vasicek_hessian
    from .vasicek import vasicek_loglik as vasicek_loglik
    from .vasicek import vasicek_mle as vasicek_mle

#: each public name's submodule, imported on first use (:mod:`wavetime._lazy`: a job that
#: calls adf_test does not import the robust fit's numba kernels); the imports above, for the
#: type checker, list the same
_EXPORTS: dict[str, tuple[str, ...]] = {
    "adequacy": (
        "ljung_box_vasicek",
        "stationarity_agreement",
    ),
    "adf": ("adf_test",),
    "bootstrap": ("median_interval",),
    "by_interval": (
        "naive_alpha",
        "vasicek_by_interval",
    ),
    "integrated_ou": (
        "integrated_ou_loglik",
        "integrated_ou_mle",
        "simulate_integrated_ou",
    ),
    "tables": (
        "exclusion_summary",
        "mean_reverting_share",
        "summary_table",
    ),
    "vasicek": (
        "simulate_vasicek",
        "vasicek_hessian",
        "vasicek_loglik",
        "vasicek_mle",
    ),
}
_LAZY, __getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
__all__ = [
    "ADFTest",
    "IntegratedOUFit",
    "LjungBoxTest",
    "MedianInterval",
    "StationarityAgreement",
    "VasicekFit",
    *_LAZY,
]
