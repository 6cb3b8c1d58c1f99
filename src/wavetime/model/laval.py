"""Laval, Toth & Zhou (2014)'s random-acceleration Newell model: parameters and estimation.

Laval, J. A., Toth, C. S., Zhou, Y. (2014). *A parsimonious model for the formation of
oscillations in car-following models.* Transp. Res. B 70, 228-238. Newell's model with its
free-flow displacement made stochastic:

    x_n(t + tau) = min( x_n(t) + xi_n(tau),  x_{n-1}(t) - delta )

where ``xi_n(tau)`` is the distance a driver covers in ``tau`` when the speed follows the
desired-acceleration process ``dv = beta (u - v) dt + sigma dW`` (mean desired acceleration
``beta (u - v)``, ``u`` the free-flow speed, ``sigma = sigma~ u sqrt(beta)``). Given the speed
``v`` at the start of the step, xi is Gaussian with (the paper's eq. 5a-5b)

    E[xi]   = u tau - (1 - e^{-beta tau}) (u - v) / beta
    Var[xi] = sigma^2 / (2 beta^3) (e^{-beta tau} (4 - e^{-beta tau}) + 2 beta tau - 3)

**Choices (documented, tested).** As in the published implementation (the PyPI package
``autopysta``, ``newell_random_acceleration``, cross-checked in tests/test_laval.py): the step
is Newell's ``tau``, ``v`` is the speed of the last step ``(x(t) - x(t - tau))/tau``, a step
never moves backwards, and ``delta`` is the pair's space shift. Here ``delta = w tau~_0``
with ``tau~_0`` the wave travel time of the recorded initial state (the same congested branch
as the deterministic Newell floor of :mod:`wavetime.prediction`), so Laval's model and the
floor differ only in the free branch. Defaults ``beta = 0.07 1/s``, ``sigma~ = 0.11`` are the
values autopysta ships for this model (taken from Laval et al. 2014).

**Estimation** (:func:`estimate_laval`): the model's own definition of xi, fitted by Gaussian
maximum likelihood of eq. 5a-5b to the recorded step displacements ``xi_k = x(t_k + tau) -
x(t_k)`` (with ``v_k`` the previous step's speed) of the steps on which the follower drove on
its free branch - in :mod:`wavetime.prediction`, those whose displacement stayed at least
``margin_m`` short of the congested bound ``x_{n-1}(t_k) - delta`` with a time headway above a
free-flow threshold (steps of drivers who are following would fit the following, not the
desired acceleration: measured on the ZalaZone platoons, the car-following steps give beta
0.01-0.03 1/s and sigma~ 0.25-0.42, and with them the model drifts tens of metres off).
The paper's own estimation text was not available to this project (only its equations,
through the published implementation); the estimator applies the model's definition of xi
to the drivers' unconstrained steps, which is what the two parameters describe. With fewer
than ``min_steps`` free steps the published values are kept and the status says so.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import input_error
from ._shared import _WHERE

#: Laval et al. (2014)'s values as shipped by autopysta (``p_newell_random_acceleration``).
LAVAL_PUBLISHED = {"beta_per_s": 0.07, "sigma_tilde": 0.11}


@dataclass(frozen=True)
class LavalParams:
    """Free-branch parameters of Laval et al. (2014).

    Attributes
    ----------
    u_mps
        Free-flow speed ``u`` (m/s).
    beta_per_s
        Inverse relaxation time ``beta`` of the desired acceleration (1/s).
    sigma_tilde
        Dimensionless noise ``sigma~``; ``sigma = sigma~ u sqrt(beta)``.
    """

    u_mps: float
    beta_per_s: float = LAVAL_PUBLISHED["beta_per_s"]
    sigma_tilde: float = LAVAL_PUBLISHED["sigma_tilde"]

    def __post_init__(self) -> None:
        where = f"{_WHERE}.LavalParams"
        for name, low in (("u_mps", 1e-9), ("beta_per_s", 1e-9), ("sigma_tilde", 0.0)):
            v = getattr(self, name)
            if not (isinstance(v, (int, float, np.floating)) and math.isfinite(v) and v >= low):
                raise input_error(where, f"field '{name}'", repr(v), f"a finite number >= {low}")

    @property
    def sigma(self) -> float:
        """``sigma = sigma~ u sqrt(beta)`` (m/s^1.5)."""
        return self.sigma_tilde * self.u_mps * math.sqrt(self.beta_per_s)

    def displacement_sd(self, tau_s: float) -> float:
        """Standard deviation of xi over one step (eq. 5b)."""
        return _xi_sd(self.beta_per_s, self.sigma, tau_s)

    def displacement_mean(self, speed_mps: Any, tau_s: float) -> np.ndarray:
        """Mean of xi over one step given the start speed (eq. 5a)."""
        return _xi_mean(self.u_mps, self.beta_per_s, np.asarray(speed_mps, dtype=float), tau_s)

    def kernel_constants(self, tau_s: float) -> np.ndarray:
        """``[u, e^{-beta tau}, beta, sd(xi)]`` for the numba kernel."""
        b = self.beta_per_s
        return np.array([self.u_mps, math.exp(-b * tau_s), b, self.displacement_sd(tau_s)])


def _xi_mean(u: float, beta: float, v: np.ndarray, tau: float) -> np.ndarray:
    return u * tau + np.expm1(-beta * tau) * (u - v) / beta


def _xi_sd(beta: float, sigma: float, tau: float) -> float:
    e = math.exp(-beta * tau)
    var = sigma**2 / (2.0 * beta**3) * (e * (4.0 - e) + 2.0 * beta * tau - 3.0)
    return math.sqrt(max(var, 0.0))


@dataclass(frozen=True)
class LavalFit:
    """Result of :func:`estimate_laval`."""

    params: LavalParams
    n_steps: int
    loglik: float
    status: str


def estimate_laval(
    xi_m: Any,
    speed_prev_mps: Any,
    tau_s: float,
    u_mps: float,
    *,
    min_steps: int = 30,
) -> LavalFit:
    """Gaussian ML of (beta, sigma~) from free-branch step displacements (eq. 5a-5b).

    Parameters
    ----------
    xi_m
        Step displacements ``x(t_k + tau) - x(t_k)`` (m) on the free branch.
    speed_prev_mps
        The speed ``v_k`` at the start of each step (the previous step's mean speed).
    tau_s
        The step ``tau`` (s).
    u_mps
        Free-flow speed ``u`` (held fixed).
    min_steps
        Fewer free steps keep the published values (status ``published: ...``).

    Returns
    -------
    LavalFit
    """
    from scipy.optimize import minimize  # lazy: scipy.optimize (~0.4 s) loads only for this fit

    xi = np.asarray(xi_m, dtype=float).ravel()
    v = np.asarray(speed_prev_mps, dtype=float).ravel()
    ok = np.isfinite(xi) & np.isfinite(v)
    xi, v = xi[ok], v[ok]
    if xi.size < min_steps:
        return LavalFit(
            LavalParams(float(u_mps)),
            int(xi.size),
            math.nan,
            f"published: {xi.size} free steps < {min_steps}",
        )

    def negll(theta: np.ndarray) -> float:
        beta, st = math.exp(theta[0]), math.exp(theta[1])
        sd = _xi_sd(beta, st * u_mps * math.sqrt(beta), tau_s)
        if not (sd > 0 and math.isfinite(sd)):
            return 1e300
        r = (xi - _xi_mean(u_mps, beta, v, tau_s)) / sd
        return float(0.5 * np.sum(r * r) + xi.size * math.log(sd))

    starts = [np.log([LAVAL_PUBLISHED["beta_per_s"], LAVAL_PUBLISHED["sigma_tilde"]])]
    starts += [np.log([b, s]) for b in (0.02, 0.3, 1.0) for s in (0.05, 0.3)]
    best = min((minimize(negll, s, method="Nelder-Mead") for s in starts), key=lambda r: r.fun)
    beta, st = (float(x) for x in np.exp(best.x))
    beta = min(max(beta, 1e-6), 1e3)
    st = min(max(st, 0.0), 1e3)
    return LavalFit(
        LavalParams(float(u_mps), beta, st),
        int(xi.size),
        float(-best.fun - 0.5 * xi.size * math.log(2 * math.pi)),
        "ok",
    )
