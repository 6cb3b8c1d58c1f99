"""numba kernels of the step-tau recursion (eq. 17-20) and the dt-grid expansion."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ._shared import _n_steps, _snap


# =========================================================================== kernels
def tau_steps(duration_s: float, tau_s: float, dt_s: float = 0.1) -> int:
    """Number ``K`` of model steps (of length ``tau``) that cover ``[0, duration]`` on the dt grid.

    ``K = ceil(t_last / tau)`` with ``t_last = round(duration/dt) dt`` (a ratio within 1e-9 of
    an integer is snapped); simulations draw one normal per follower and step, so
    ``common_normals``/``normals`` need at least ``K`` columns.
    """
    n_t = int(round(duration_s / dt_s)) + 1
    return _n_steps((n_t - 1) * dt_s, tau_s)


@njit(cache=True, inline="always")
def _free_flow_speed(vp: float, a: float, vmax: float, tau: float) -> float:
    """The free-flow speed after one step of tau (eq. 17, 20), capped at vmax."""
    vf = vp + a * (1.0 - vp / vmax) * tau
    return vmax if vf > vmax else vf


@njit(cache=True, inline="always")
def _newell_step(
    xp: float, xf: float, xl_node: float, w: float, tp: float, tau: float
) -> tuple[float, float]:
    """Newell's step from the free-flow candidate ``xf``: the congested bound of eq. 18, never
    backwards; returns the new position and the step's speed (the one rule of every kernel)."""
    xc = xl_node - w * tp
    xn = xf if xf < xc else xc
    if xn < xp:
        xn = xp
    return xn, (xn - xp) / tau


@njit(cache=True)
def _grid_map(n_t, dt_s, tau, k_max):
    """For each sample ``t_i = i dt``: the step ``k`` with ``k tau <= t_i < (k+1) tau`` and the
    fraction ``f = (t_i - k tau)/tau`` (a ratio within 1e-9 of an integer is snapped)."""
    kidx = np.empty(n_t, dtype=np.int64)
    fr = np.empty(n_t)
    for i in range(n_t):
        q = _snap(i * dt_s / tau)
        k = int(math.floor(q))
        f = q - k
        if k > k_max:  # cannot happen with K from _n_steps; guard the index
            k = k_max
            f = 0.0
        kidx[i] = k
        fr[i] = f
    return kidx, fr


@njit(cache=True)
def _leader_nodes(xl, dt_s, tau, n_k, out):
    """Leader positions at ``t = k tau`` (k = 0..n_k) by linear interpolation of the dt samples
    (extrapolated at the last speed beyond the record, which only the unused last node needs)."""
    n_t = xl.size
    for k in range(n_k + 1):
        q = _snap(k * tau / dt_s)
        i = int(math.floor(q))
        f = q - i
        if i >= n_t - 1:
            out[k] = xl[n_t - 1] + (q - (n_t - 1)) * (xl[n_t - 1] - xl[n_t - 2])
        elif f == 0.0:
            out[k] = xl[i]
        else:
            out[k] = (1.0 - f) * xl[i] + f * xl[i + 1]


@njit(cache=True)
def _step_model(xl_nodes, x, v, tt, z, n_k, vmax, a, tau, w, eps_sd, ttmin, ttmax):
    """Eq. 17-20 with step ``tau`` for one follower: nodes ``1..n_k`` from node 0.

    ``xl_nodes[k]`` is the leader at ``k tau``; ``x, v, tt`` hold the follower's nodes (index 0
    filled); ``eps_k = eps_sd * z[k]`` with ``eps_sd = tau sigma~`` (eq. 19, A11).
    """
    xp = x[0]
    vp = v[0]
    tp = tt[0]
    noisy = eps_sd != 0.0
    for k in range(n_k):
        xp, vp = _newell_step(
            xp, xp + _free_flow_speed(vp, a, vmax, tau) * tau, xl_nodes[k], w, tp, tau
        )
        if noisy:  # eq. 19
            tn = tp + eps_sd * z[k]
            if tn < ttmin:
                tn = ttmin
            elif tn > ttmax:
                tn = ttmax
            tp = tn
        x[k + 1] = xp
        v[k + 1] = vp
        tt[k + 1] = tp


@njit(cache=True)
def _expand(xn_, vn_, ttn_, kidx, fr, out_x, out_v, out_tt):
    """Nodes -> dt samples: positions and tau~ linear in time, speed = the step's speed."""
    for i in range(kidx.size):
        k = kidx[i]
        f = fr[i]
        if f == 0.0:
            out_x[i] = xn_[k]
            out_v[i] = vn_[k]
            out_tt[i] = ttn_[k]
        else:
            out_x[i] = xn_[k] + f * (xn_[k + 1] - xn_[k])  # exact where the vehicle stands
            out_v[i] = vn_[k + 1]
            out_tt[i] = ttn_[k] + f * (ttn_[k + 1] - ttn_[k])
