"""The process tau~ follows: the paper's bounded random walk (eq. 19) or a linear Gaussian one.

:class:`TauProcess` names the law of the wave travel time ``tau~_n(t)`` between model steps:

* ``walk`` - the paper's eq. 19 with A11: ``tau~(t+tau) = [tau~(t) + eps]``, ``eps ~ N(0, (tau
  sigma~)^2)``, clipped to ``[tau~_min, tau~_max]`` every step (``sigma~`` is the model's
  ``sigma_tilde_s``; the process here carries no parameter).
* ``ouf`` - the CAR(2) / OUF process of /work/shared/notes/ouf.md (issue 17): with ``y = tau~ -
  m`` and ``u = xi = dtau~/dt``, ``dy = u dt``, ``du = -(alpha + kappa) u dt - alpha kappa y dt
  + sigma dW``. tau~ reverts to its mean ``m`` at rate ``kappa``, its rate ``xi`` at rate
  ``alpha``; ``kappa = 0`` is the paper's continuous model (xi an OU process).
* ``iou`` - ``ouf`` with ``kappa = 0``: xi OU at rate ``alpha``, tau~ its integral (no mean).
* ``ou`` - tau~ OU at rate ``kappa`` with diffusion ``sigma_tau`` (no memory in xi).

The three linear members are simulated with their **exact discretisation** over the model step
``tau``: ``s_{k+1} = F s_k + L z_k`` with ``s = (y, u)``, ``F = exp(A tau)`` and ``L L^T = Q =
int_0^tau e^{As} B B^T e^{A^T s} ds`` by Van Loan's block exponential (ouf.md: with ``M =
exp([[-A, B B^T], [0, A^T]] tau)``, ``F = M22^T``, ``Q = M22^T M12``), computed once per
parameter set by :func:`wavetime.tau_models.family.transition`, the function issue 17's fits
use. ``ouf`` with complex roots (a damped oscillation of tau~) is given by its damping rate
and ``period_s``, as ``tau_models.parquet`` reports it. The noise is drawn from the same
numpy streams as the walk's (:func:`~wavetime.model.standard_normals`), so simulations stay
deterministic.

**Choices (documented, tested).** The bounds of eq. 19 are kept: the tau~ that enters eq. 18 is
``clip(m + y, tau~_min, tau~_max)``; the latent state ``(y, u)`` itself is not clipped (clipping
it would turn the linear process into a different, sticky one; with mean reversion the bounds
are rarely met). The start: ``y_0 = tau~_0 - m`` (tau~_0 observed or the equilibrium value),
``u_0`` drawn from its stationary law ``N(0, sigma^2 / (2 a1))`` (stationary ``u``
is uncorrelated with ``y``; for ``ou``, ``u`` carries no state and is 0).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import input_error
from ._shared import _WHERE

#: The members :class:`TauProcess` knows (``walk`` is the paper's eq. 19).
TAU_PROCESS_KINDS = ("walk", "iou", "ou", "ouf")


def _finite_ge(value: float, low: float) -> bool:
    return isinstance(value, (int, float, np.floating, np.integer)) and (
        math.isfinite(value) and value >= low
    )


@dataclass(frozen=True)
class TauProcess:
    """The law of tau~ between model steps (module docstring).

    Attributes
    ----------
    kind
        ``walk`` (eq. 19), ``iou``, ``ou`` or ``ouf``.
    alpha
        Rate of xi (1/s): ``iou`` and ``ouf``.
    kappa
        Mean-reversion rate of tau~ (1/s): ``ou`` and ``ouf`` (``kappa <= alpha`` is not
        required: the pair enters only as ``alpha + kappa`` and ``alpha kappa``).
    sigma
        Diffusion of xi's driving noise (1/sqrt(s), the paper's units): ``iou`` and ``ouf``.
    sigma_tau
        Diffusion of tau~ for ``ou`` (s/sqrt(s)).
    mean_s
        The mean ``m`` of tau~ (s) for ``ou`` and ``ouf``; NaN: the caller's default (the
        model's equilibrium ``tau``).
    period_s
        ``ouf`` with complex roots (issue 17's tables): the period of tau~'s damped
        oscillation; ``alpha = kappa`` is then the damping rate ``a1/2`` and ``a0 = a1^2/4 +
        (2 pi / period)^2``. NaN: real roots.
    """

    kind: str = "walk"
    alpha: float = math.nan
    kappa: float = math.nan
    sigma: float = math.nan
    sigma_tau: float = math.nan
    mean_s: float = math.nan
    period_s: float = math.nan

    def __post_init__(self) -> None:
        where = f"{_WHERE}.TauProcess"
        if self.kind not in TAU_PROCESS_KINDS:
            raise input_error(where, "field 'kind'", repr(self.kind), f"one of {TAU_PROCESS_KINDS}")
        need = {
            "walk": (),
            "iou": (("alpha", 1e-12), ("sigma", 0.0)),
            "ou": (("kappa", 1e-12), ("sigma_tau", 0.0)),
            "ouf": (("alpha", 1e-12), ("kappa", 1e-12), ("sigma", 0.0)),
        }[self.kind]
        for name, low in need:
            if not _finite_ge(getattr(self, name), low):
                raise input_error(
                    where,
                    f"field '{name}'",
                    repr(getattr(self, name)),
                    f"a finite number {'> 0' if low > 0 else '>= 0'} for kind '{self.kind}'",
                )
        if not (
            math.isnan(self.period_s) or (self.kind == "ouf" and _finite_ge(self.period_s, 1e-9))
        ):
            raise input_error(
                where, "field 'period_s'", repr(self.period_s), "NaN, or a period > 0 for 'ouf'"
            )
        if not (math.isnan(self.mean_s) or _finite_ge(self.mean_s, 0.0)):
            raise input_error(
                where, "field 'mean_s'", repr(self.mean_s), "NaN or a finite time >= 0"
            )

    @property
    def linear(self) -> bool:
        """True for the linear Gaussian members (``iou``, ``ou``, ``ouf``)."""
        return self.kind != "walk"

    def car2(self) -> tuple[float, float]:
        """``(a0, a1)`` of ``du = -a1 u dt - a0 y dt + sigma dW`` (``iou``: ``a0 = 0``)."""
        if self.kind == "iou":
            return 0.0, self.alpha
        a1 = self.alpha + self.kappa
        if math.isnan(self.period_s):
            return self.alpha * self.kappa, a1
        return 0.25 * a1 * a1 + (2.0 * math.pi / self.period_s) ** 2, a1

    def transition(self, step_s: float) -> tuple[np.ndarray, np.ndarray]:
        """Exact ``F`` and ``Q`` of the state ``(y, u)`` over ``step_s``.

        Van Loan's block exponential (ouf.md), computed by
        :func:`wavetime.tau_models.family.transition` (issue 17's fits use the same one);
        ``ou``'s scalar state is embedded with ``u = 0``.

        Returns
        -------
        tuple of numpy.ndarray
            ``F`` (2 x 2) and ``Q`` (2 x 2, symmetric, positive semi-definite).
        """
        if self.kind == "walk":
            raise input_error(
                f"{_WHERE}.TauProcess.transition", "field 'kind'", "'walk'", "a linear member"
            )
        # lazy: wavetime.tau_models loads only for a linear law
        from ..tau_models.family import transition as _van_loan

        if self.kind == "ou":
            f1, q1 = _van_loan("ou", (self.kappa,), self.sigma_tau, step_s)
            f, q = np.zeros((2, 2)), np.zeros((2, 2))
            f[0, 0], q[0, 0] = f1[0, 0], q1[0, 0]
            return f, q
        a0, a1 = self.car2()
        if self.kind == "iou":
            return _van_loan("iou", (a1,), self.sigma, step_s)
        return _van_loan("ouf", (a0, a1), self.sigma, step_s)

    def rate_sd(self) -> float:
        """Stationary standard deviation of ``u = xi``: ``sigma / sqrt(2 (alpha + kappa))``."""
        if self.kind in ("walk", "ou"):
            return 0.0
        return self.sigma / math.sqrt(2.0 * self.car2()[1])

    def tau_sd_s(self) -> float:
        """Stationary standard deviation of tau~ (s); ``inf`` for ``walk`` and ``iou``."""
        if self.kind == "ou":
            return self.sigma_tau / math.sqrt(2.0 * self.kappa)
        if self.kind == "ouf":
            a0, a1 = self.car2()
            return self.sigma / math.sqrt(2.0 * a0 * a1)
        return math.inf

    def kernel_constants(self, step_s: float, mean_s: float) -> np.ndarray:
        """``[m, F00, F01, F10, F11, L00, L10, L11, u0_sd]`` for the numba kernels.

        ``L`` is the lower Cholesky factor of ``Q`` (the ``(1, 1)`` element may be 0, e.g. for
        ``ou``), ``m`` the mean (``mean_s`` when this process has none of its own).
        """
        f, q = self.transition(step_s)
        l00 = math.sqrt(max(q[0, 0], 0.0))
        l10 = q[1, 0] / l00 if l00 > 0 else 0.0
        l11 = math.sqrt(max(q[1, 1] - l10 * l10, 0.0))
        m = mean_s if math.isnan(self.mean_s) else self.mean_s
        return np.array(
            [m, f[0, 0], f[0, 1], f[1, 0], f[1, 1], l00, l10, l11, self.rate_sd()], dtype=float
        )

    def normals_per_step(self) -> int:
        """Standard normals the kernels read per model step (plus one at the start if linear)."""
        return 2 if self.linear else 1
