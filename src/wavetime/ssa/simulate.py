"""The reconstructed SSA-type model: its parameters and the pair simulation (section 7).

See :mod:`wavetime.ssa` for the model's steps 1-6 and their bounds.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

import numpy as np

from ..checks import as_finite_1d
from ..errors import input_error
from ..results import SpeedAdaptationFit, SpeedAdaptationPoolFit, row
from ._shared import _lag_steps, _positive

#: Which rule set the follower's speed at each step of :func:`simulate_ssa_pair`.
BOUND_CODES: dict[int, str] = {
    0: "ssa",  # a = lambda * dv(t - tau) + zeta, unbounded
    1: "a_max",  # SSA acceleration clipped at a_max
    2: "b_max",  # SSA deceleration clipped at the comfortable b_max
    3: "vmax",  # free-flow speed bound
    4: "safety",  # safety (minimum time gap) bound
    5: "standstill",  # no reversing: speed clipped at 0
    6: "free",  # spacing above the indifference bound: free acceleration a_max (1 - v/vmax)
}


# --------------------------------------------------------------------------------------------
# model
# --------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class SSAParams:
    """Parameters of the reconstructed SSA-type model (section 7; see the module docstring).

    Attributes
    ----------
    lambda_per_s
        Speed-adaptation sensitivity :math:`\\lambda` (> 0), 1/s.
    lag_s
        Delay :math:`\\tau` of the speed difference (>= 0, a multiple of the simulation step).
    zeta_alpha_per_s, zeta_sigma
        Mean-reversion speed (1/s, > 0) and volatility (m/s^2/sqrt(s), >= 0) of the residual
        acceleration :math:`\\zeta` (OU with mean 0).
    vmax_mps
        Free-flow (maximum) speed.
    a_max_mps2, b_max_mps2
        Maximum acceleration and comfortable maximum deceleration (both > 0) bounding the SSA
        acceleration; safety braking may exceed ``b_max_mps2``.
    s_jam_m
        Minimum net gap at standstill (> 0).
    time_gap_s
        Minimum time gap of the safety bound (>= 0): net gap >= ``s_jam_m + v * time_gap_s``.
    l_veh_m
        Leader length (net gap = position difference − ``l_veh_m``), default 5 m as in section 6.
    time_gap_max_s
        Upper bound of the spacing-indifference region (> ``time_gap_s``; ``inf`` = none, the
        default): where the net gap exceeds ``s_jam_m + v * time_gap_max_s`` the follower
        accelerates at least at the free rate ``a_max (1 - v / vmax)`` (eq. 20 form).
    """

    lambda_per_s: float
    lag_s: float
    zeta_alpha_per_s: float
    zeta_sigma: float
    vmax_mps: float
    a_max_mps2: float
    b_max_mps2: float
    s_jam_m: float
    time_gap_s: float
    l_veh_m: float = 5.0
    time_gap_max_s: float = math.inf

    def __post_init__(self) -> None:
        non_negative = {"lag_s", "zeta_sigma", "time_gap_s", "l_veh_m"}
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name == "time_gap_max_s":
                try:
                    val = float(value)
                except (TypeError, ValueError):
                    val = float("nan")
                if not (val > float(self.time_gap_s)):  # inf allowed, NaN rejected
                    raise input_error(
                        "SSAParams",
                        "field 'time_gap_max_s'",
                        repr(value),
                        f"a number > time_gap_s = {self.time_gap_s} (or inf)",
                    )
                object.__setattr__(self, f.name, val)
                continue
            try:
                val = float(value)
            except (TypeError, ValueError):
                raise input_error(
                    "SSAParams", f"field '{f.name}'", repr(value), "a number"
                ) from None
            ok = np.isfinite(val) and (val >= 0 if f.name in non_negative else val > 0)
            if not ok:
                raise input_error(
                    "SSAParams",
                    f"field '{f.name}'",
                    repr(value),
                    "a finite number >= 0" if f.name in non_negative else "a finite number > 0",
                )
            object.__setattr__(self, f.name, val)

    @classmethod
    def from_fit(
        cls, fit: SpeedAdaptationFit | SpeedAdaptationPoolFit | Mapping[str, Any], **bounds: float
    ) -> SSAParams:
        """Build the parameters from a :func:`fit_speed_adaptation` (``_pairs``) result, or a
        mapping of the same names.

        ``lambda_per_s``, ``lag_s``, ``zeta_alpha_per_s`` and ``zeta_sigma`` come from
        ``fit`` (the fitted :math:`\\mu_\\zeta` is not used: the simulated OU has mean 0);
        ``bounds`` gives the other fields (``vmax_mps``, ``a_max_mps2``, ``b_max_mps2``,
        ``s_jam_m``, ``time_gap_s``, optionally ``l_veh_m``, ``time_gap_max_s``).
        """
        values = fit if isinstance(fit, Mapping) else row(fit)
        names = ("lambda_per_s", "lag_s", "zeta_alpha_per_s", "zeta_sigma")
        missing = [k for k in names if k not in values]
        if missing:
            raise input_error(
                "SSAParams.from_fit",
                "argument 'fit'",
                f"no keys {missing}",
                "the output of fit_speed_adaptation(_pairs)",
            )
        return cls(**{k: values[k] for k in names}, **bounds)


def simulate_ssa_pair(
    leader_position_m: Any,
    leader_speed_mps: Any,
    params: SSAParams,
    *,
    dt_s: float = 0.1,
    seed: int,
    x0_m: float,
    v0_mps: float,
) -> dict[str, np.ndarray]:
    """Simulate a follower behind a given leader with the reconstructed SSA-type model.

    :math:`a_n(t) = \\lambda\\,\\Delta v_n(t-\\tau) + \\zeta(t)` (section 7), :math:`\\zeta` an
    exact-discretisation OU(:math:`\\alpha_\\zeta`, 0, :math:`\\sigma_\\zeta`) (eq. 11–12), with
    the spacing, comfort, free-flow, safety and no-reversing bounds of the module docstring
    (steps 1–6).

    Parameters
    ----------
    leader_position_m, leader_speed_mps
        The leader's trajectory, shape ``(T,)``, on the simulation grid (step ``dt_s``).
    params
        Model parameters; ``params.lag_s`` must be a multiple of ``dt_s``.
    dt_s
        Simulation step in s.
    seed
        Seed of ``numpy.random.default_rng``; the same seed gives identical output.
    x0_m, v0_mps
        The follower's initial position and speed (``0 <= v0 <= vmax``, initial net gap
        ``>= s_jam_m``).

    Returns
    -------
    dict
        ``time_s`` (``m * dt_s``), ``position_m``, ``speed_mps``, ``acceleration_mps2`` (the
        acceleration applied over ``[t_m, t_{m+1})``, NaN at the last sample), ``zeta_mps2``
        (the OU residual), ``gap_m`` (net gap to the leader) and ``bound`` (int8, which rule set
        the speed ``v_m``: see :data:`BOUND_CODES`; -1 at ``m = 0``), all of shape ``(T,)``.
    """
    xl, vl, dt, k = _simulation_inputs(
        leader_position_m, leader_speed_mps, params, dt_s, x0_m, v0_mps
    )
    zeta = _ou_residual(np.random.default_rng(seed), xl.size, params, dt)
    x, v, acc, bound = _follow_leader(xl, vl, zeta, params, dt, k, float(x0_m), float(v0_mps))
    return {
        "time_s": np.arange(xl.size) * dt,
        "position_m": x,
        "speed_mps": v,
        "acceleration_mps2": acc,
        "zeta_mps2": zeta,
        "gap_m": xl - x - params.l_veh_m,
        "bound": bound,
    }


def _simulation_inputs(
    leader_position_m: Any,
    leader_speed_mps: Any,
    params: SSAParams,
    dt_s: float,
    x0_m: float,
    v0_mps: float,
) -> tuple[np.ndarray, np.ndarray, float, int]:
    """Checked inputs of :func:`simulate_ssa_pair`: leader positions, speeds, ``dt``, lag steps.

    The follower's start must be admissible: ``0 <= v0 <= vmax``, initial net gap
    ``>= s_jam_m``.
    """
    src = "simulate_ssa_pair"
    if not isinstance(params, SSAParams):
        raise input_error(src, "argument 'params'", type(params).__name__, "an SSAParams")
    xl = as_finite_1d(leader_position_m, "leader_position_m", src)
    vl = as_finite_1d(leader_speed_mps, "leader_speed_mps", src)
    if xl.size != vl.size or xl.size < 2:
        raise input_error(
            src,
            "arguments 'leader_position_m', 'leader_speed_mps'",
            f"lengths {xl.size}, {vl.size}",
            "equal lengths >= 2",
        )
    dt = _positive(dt_s, "dt_s", src)
    k = _lag_steps(params.lag_s, dt, "params.lag_s", src)
    x0 = float(x0_m)
    v0 = float(v0_mps)
    if not (np.isfinite(v0) and 0.0 <= v0 <= params.vmax_mps):
        raise input_error(
            src, "argument 'v0_mps'", repr(v0_mps), f"a speed in [0, vmax_mps = {params.vmax_mps}]"
        )
    gap0 = xl[0] - x0 - params.l_veh_m
    if not (np.isfinite(x0) and gap0 >= params.s_jam_m):
        raise input_error(
            src,
            "argument 'x0_m'",
            f"{x0_m!r} (initial net gap {gap0:.3f} m)",
            f"a net gap to the leader >= s_jam_m = {params.s_jam_m} m",
        )
    return xl, vl, dt, k


def _ou_residual(rng: np.random.Generator, n: int, params: SSAParams, dt: float) -> np.ndarray:
    """Step 1: ``n`` samples of the OU residual ζ (exact discretisation, stationary start)."""
    z = rng.standard_normal(n)
    alpha, sigma = params.zeta_alpha_per_s, params.zeta_sigma
    phi = np.exp(-alpha * dt)
    sd_step = sigma * np.sqrt((1.0 - phi * phi) / (2.0 * alpha))
    zeta = np.empty(n)
    zeta[0] = sigma / np.sqrt(2.0 * alpha) * z[0]
    for m in range(1, n):
        zeta[m] = zeta[m - 1] * phi + sd_step * z[m]
    return zeta


def _follow_leader(
    xl: np.ndarray,
    vl: np.ndarray,
    zeta: np.ndarray,
    params: SSAParams,
    dt: float,
    k: int,
    x0: float,
    v0: float,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Steps 2-6: the follower's positions, speeds, applied accelerations and bound codes."""
    n = xl.size
    lam, amax, bmax = params.lambda_per_s, params.a_max_mps2, params.b_max_mps2
    vmax, lead = params.vmax_mps, params.l_veh_m + params.s_jam_m
    denom = dt + params.time_gap_s
    tmax = params.time_gap_max_s
    has_upper = math.isfinite(tmax)
    x = np.empty(n)
    v = np.empty(n)
    acc = np.full(n, np.nan)
    bound = np.full(n, -1, dtype=np.int8)
    x[0], v[0] = x0, v0
    for m in range(n - 1):
        j = m - k if m >= k else 0
        a_ssa = lam * (vl[j] - v[j]) + zeta[m]
        code = 0
        if has_upper and xl[m] - x[m] - params.l_veh_m > params.s_jam_m + v[m] * tmax:
            a_free = amax * (1.0 - v[m] / vmax)
            if a_free > a_ssa:
                a_ssa, code = a_free, 6
        if a_ssa > amax:
            a_ssa, code = amax, 1
        elif a_ssa < -bmax:
            a_ssa, code = -bmax, 2
        v_new = v[m] + a_ssa * dt
        if v_new > vmax:
            v_new, code = vmax, 3
        v_safe = (xl[m + 1] - lead - x[m]) / denom
        if v_new > v_safe:
            v_new, code = v_safe, 4
        if v_new < 0.0:
            v_new, code = 0.0, 5
        v[m + 1] = v_new
        x[m + 1] = x[m] + v_new * dt
        acc[m] = (v_new - v[m]) / dt
        bound[m + 1] = code
    return x, v, acc, bound
