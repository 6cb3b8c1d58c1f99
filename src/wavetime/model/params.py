"""Parameters of the stochastic Newell model (eq. 17-20, Table 3)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import input_error
from ..paper_values import KMH as KMH
from ..paper_values import PAPER_FIG11, PAPER_TABLE3
from ..workflow.settings import ModelParams
from ._shared import _WHERE

#: Column order of a parameter array ``(P, 6)`` (Table 3 order).
PARAM_NAMES = ("vmax_mps", "a_mps2", "tau_s", "sigma_tilde_s", "s0_m", "tau_tilde_max_s")


# =========================================================================== parameters
@dataclass(frozen=True)
class StochasticNewellParams(ModelParams):
    """Parameters of the stochastic Newell model (eq. 17-20, Table 3): the six of Table 3
    (:class:`wavetime.workflow.settings.ModelParams`, the config's ``model.paper_table3``)
    and the vehicle length, checked.

    Attributes
    ----------
    vmax_mps
        Maximum speed ``v_max`` (m/s).
    a_mps2
        Acceleration parameter ``a`` of eq. 20 (m/s^2).
    tau_s
        Adjusting time / model step ``tau`` (s).
    sigma_tilde_s
        ``sigma~ = sigma / sqrt(2 alpha)`` (s); the std of ``eps`` is ``tau * sigma~`` (eq. A11).
    s0_m
        Jam gap ``s0`` (m).
    tau_tilde_max_s
        Upper bound ``tau~_max`` of the wave travel time (s).
    l_veh_m
        Vehicle length ``L_veh`` (m), 5 m in the paper.
    """

    l_veh_m: float = 5.0

    def __post_init__(self) -> None:
        where = f"{_WHERE}.StochasticNewellParams"
        for name in ("vmax_mps", "a_mps2", "tau_s", "s0_m", "tau_tilde_max_s", "l_veh_m"):
            v = getattr(self, name)
            if not (
                isinstance(v, (int, float, np.floating, np.integer)) and math.isfinite(v) and v > 0
            ):
                raise input_error(where, f"field '{name}'", repr(v), "a finite number > 0")
        s = self.sigma_tilde_s
        if not (
            isinstance(s, (int, float, np.floating, np.integer)) and math.isfinite(s) and s >= 0
        ):
            raise input_error(where, "field 'sigma_tilde_s'", repr(s), "a finite number >= 0")
        if self.tau_tilde_max_s < self.tau_tilde_min_s:
            raise input_error(
                where,
                "field 'tau_tilde_max_s'",
                repr(self.tau_tilde_max_s),
                f"a value >= tau_tilde_min_s = L_veh/w = {self.tau_tilde_min_s:.6g} s",
            )

    @property
    def w_mps(self) -> float:
        """Wave speed magnitude ``w = (L_veh + s0)/tau`` (m/s, section 2)."""
        return (self.l_veh_m + self.s0_m) / self.tau_s

    @property
    def tau_tilde_min_s(self) -> float:
        """Lower bound ``tau~_min = L_veh / w`` (s, eq. 19)."""
        return self.l_veh_m / self.w_mps

    @property
    def tau_tilde0_s(self) -> float:
        """Initial/equilibrium wave travel time ``tau`` clipped to ``[tau~_min, tau~_max]`` (s)."""
        return min(max(self.tau_s, self.tau_tilde_min_s), self.tau_tilde_max_s)

    @classmethod
    def from_paper_table3(cls) -> StochasticNewellParams:
        """Table 3 (:data:`wavetime.paper_values.PAPER_TABLE3`): v_max 80 km/h, a 0.5 m/s^2,
        tau 1.1 s, sigma~ 0.055 s, s0 2 m, tau~max 2.5 s."""
        return cls(**PAPER_TABLE3)

    @classmethod
    def from_paper_fig11(cls) -> StochasticNewellParams:
        """Fig. 11 caption (:data:`wavetime.paper_values.PAPER_FIG11`): as Table 3, a = 1 m/s^2."""
        return cls(**PAPER_FIG11)

    def as_array(self) -> np.ndarray:
        """``[vmax, a, tau, sigma_tilde, s0, tau_tilde_max]`` (the :data:`PARAM_NAMES` order)."""
        return np.array(
            [
                self.vmax_mps,
                self.a_mps2,
                self.tau_s,
                self.sigma_tilde_s,
                self.s0_m,
                self.tau_tilde_max_s,
            ],
            dtype=float,
        )

    @classmethod
    def from_array(cls, values: Any, l_veh_m: float = 5.0) -> StochasticNewellParams:
        """Inverse of :meth:`as_array`."""
        v = np.asarray(values, dtype=float).ravel()
        if v.size != 6:
            raise input_error(
                f"{_WHERE}.StochasticNewellParams.from_array",
                "argument 'values'",
                f"{v.size} values",
                f"6 values in the order {PARAM_NAMES}",
            )
        vmax, a, tau, sig, s0, ttmax = (float(x) for x in v)
        return cls(vmax, a, tau, sig, s0, ttmax, l_veh_m=float(l_veh_m))
