"""A platoon behind a recorded leader from a recorded initial state, for every tau~ law.

:func:`simulate_chain` runs followers ``1..N`` as a chain (each behind the previous *simulated*
vehicle, the first behind the recorded leader) from given initial positions and speeds, with
one of three free/congested rules (numba kernel ``_chain_kernel``, ``prange`` over runs):

* ``mode 0`` - the paper's eq. 17-20 with tau~ the bounded random walk of eq. 19 (``sigma~ = 0``
  is deterministic Newell with ``tau~`` fixed);
* ``mode 1`` - eq. 17-18 with tau~ a linear Gaussian process (:class:`TauProcess` ``iou``, ``ou``,
  ``ouf``), exact discretisation, the tau~ of eq. 18 clipped to the model's bounds;
* ``mode 2`` - Laval et al. (2014) (:mod:`wavetime.model.laval`): free branch ``x + xi``, xi
  Gaussian (eq. 5a-5b), congested branch ``x_{n-1}(t) - w tau~_0``.

:func:`wavetime.model.simulate_platoon` is this kernel from the platoon's initial state (mode 0
for the walk, mode 1 for a linear process); the time stepping, the leader's nodes, the dt-grid
expansion and the no-reversing rule are the package docstring's. Initial wave travel time
(``tau_tilde0="spacing"``): ``tau~_0 = (x_{n-1}(0) - v_{n-1}(0) tau - x_n(0))/w`` clipped, with
``x_{n-1}(0), v_{n-1}(0)`` the predecessor's given initial state (the leader's first-step
speed for follower 1), as :func:`wavetime.model.simulate_followers_population` does for one
follower.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit, prange

from ..checks import check_seed
from ..errors import input_error
from ._shared import _WHERE, _check_dt, _n_steps, _numba_threads
from .kernels import _expand, _free_flow_speed, _grid_map, _leader_nodes, _newell_step
from .laval import LavalParams
from .params import StochasticNewellParams
from .platoon import PlatoonSimulation
from .rng import standard_normals
from .tau_process import TauProcess


@njit(cache=True)
def _clip(v, lo, hi):
    if v < lo:
        return lo
    if v > hi:
        return hi
    return v


@njit(cache=True)
def _step_chain(xl_nodes, x, v, tt, z, n_k, mode, vmax, a, tau, w, ttmin, ttmax, c):
    """One follower, nodes ``1..n_k`` from node 0 (``x[0], v[0], tt[0]`` filled).

    ``c``: mode 0 ``[eps_sd]``; mode 1 ``[m, F00, F01, F10, F11, L00, L10, L11, u0_sd]``
    (``m`` NaN: this follower's ``tau~_0``; ``z[0]`` draws ``u_0``, ``z[1 + 2k], z[2 + 2k]``
    step ``k``); mode 2 ``[u, e^{-beta tau}, beta, sd(xi)]``.
    """
    xp = x[0]
    vp = v[0]
    tp = tt[0]
    y = 0.0
    u = 0.0
    m = c[0]
    if mode == 1:
        if math.isnan(m):  # no mean of its own: revert to this follower's tau~_0
            m = tp
        y = tp - m
        u = c[8] * z[0]
    for k in range(n_k):
        if mode == 2:
            xf = xp + c[0] * tau - (1.0 - c[1]) * (c[0] - vp) / c[2] + c[3] * z[k]
        else:
            xf = xp + _free_flow_speed(vp, a, vmax, tau) * tau  # eq. 17, 20
        xp, vp = _newell_step(xp, xf, xl_nodes[k], w, tp, tau)  # eq. 18
        if mode == 0:
            if c[0] != 0.0:
                tp = _clip(tp + c[0] * z[k], ttmin, ttmax)  # eq. 19
        elif mode == 1:
            z1 = z[1 + 2 * k]
            z2 = z[2 + 2 * k]
            yn = c[1] * y + c[2] * u + c[5] * z1
            u = c[3] * y + c[4] * u + c[6] * z1 + c[7] * z2
            y = yn
            tp = _clip(m + y, ttmin, ttmax)
        x[k + 1] = xp
        v[k + 1] = vp
        tt[k + 1] = tp


@njit(cache=True, parallel=True)
def _chain_kernel(
    out_x,
    out_v,
    out_tt,
    xl,
    vlead,
    xl_nodes,
    kidx,
    fr,
    n_k,
    x0s,
    v0s,
    tt0s,
    vl0,
    normals,
    mode,
    vmax,
    a,
    tau,
    w,
    ttmin,
    ttmax,
    c,
):
    """All runs (prange); ``tt0s[n]`` NaN: tau~_0 from the initial spacing (module doc)."""
    n_runs = out_x.shape[0]
    n_f = out_tt.shape[1]
    for r in prange(n_runs):
        xa = np.empty(n_k + 1)
        xb = np.empty(n_k + 1)
        vb = np.empty(n_k + 1)
        tb = np.empty(n_k + 1)
        out_x[r, 0, :] = xl
        out_v[r, 0, :] = vlead
        xa[:] = xl_nodes
        v_pred = vl0
        for n in range(1, n_f + 1):
            xb[0] = x0s[n - 1]
            vb[0] = v0s[n - 1]
            t0 = tt0s[n - 1]
            if math.isnan(t0):
                t0 = (xa[0] - v_pred * tau - x0s[n - 1]) / w
            tb[0] = _clip(t0, ttmin, ttmax)
            _step_chain(
                xa, xb, vb, tb, normals[r, n - 1], n_k, mode, vmax, a, tau, w, ttmin, ttmax, c
            )
            _expand(xb, vb, tb, kidx, fr, out_x[r, n], out_v[r, n], out_tt[r, n - 1])
            xa[:] = xb
            v_pred = v0s[n - 1]


def _mode_constants(
    params: StochasticNewellParams, process: TauProcess | None, laval: LavalParams | None
) -> tuple[int, np.ndarray]:
    """Kernel mode and its constants (a process without a mean of its own reverts to each
    follower's tau~_0)."""
    tau = params.tau_s
    if laval is not None:
        return 2, laval.kernel_constants(tau)
    if process is None or not process.linear:
        return 0, np.array([tau * params.sigma_tilde_s])
    return 1, process.kernel_constants(tau, math.nan)


def chain_normals_shape(
    n_runs: int, n_followers: int, n_steps: int, process: TauProcess | None = None
) -> tuple[int, int, int]:
    """Shape of the standard normals :func:`simulate_chain` reads (``n_steps`` model steps)."""
    if process is not None and process.linear:
        return (n_runs, n_followers, 2 * n_steps + 1)
    return (n_runs, n_followers, n_steps)


def simulate_chain(
    leader_position_m: Any,
    x0_m: Any,
    v0_mps: Any,
    params: StochasticNewellParams,
    *,
    n_runs: int,
    seed: int,
    dt_s: float = 0.1,
    process: TauProcess | None = None,
    laval: LavalParams | None = None,
    tau_tilde0_s: Any = None,
    normals: np.ndarray | None = None,
    threads: int | None = None,
) -> PlatoonSimulation:
    """Simulate ``N`` followers behind a recorded leader from a given initial state.

    Parameters
    ----------
    leader_position_m
        ``(T,)`` leader positions on the ``dt_s`` grid (vehicle 0).
    x0_m, v0_mps
        ``(N,)`` initial positions and speeds of followers ``1..N`` (same reference point).
    params
        The stochastic Newell parameters (``tau`` the step, ``w``, the bounds, eq. 17's
        ``vmax, a``; ``sigma~`` for the walk).
    n_runs, seed
        ``R`` runs; normals ``standard_normals(seed, chain_normals_shape(R, N, K, process))``.
    dt_s
        Grid step; ``tau >= dt``.
    process
        ``None`` or ``TauProcess("walk")``: the paper's eq. 19; a linear member: mode 1 (its
        ``mean_s`` NaN: tau~ reverts to each follower's own ``tau~_0``).
    laval
        Laval et al.'s free branch instead of eq. 17 (tau~ stays ``tau~_0``; ``process`` must be
        None).
    tau_tilde0_s
        ``None``: tau~_0 of each follower from its initial spacing; else ``(N,)`` values
        (clipped to the bounds).
    normals
        Optional normals of the shape above instead of the seeded ones.
    threads
        numba threads for this call.

    Returns
    -------
    PlatoonSimulation
        ``position_m, speed_mps (R, N+1, T)`` (index 0 the recorded leader), ``tau_tilde_s``.
    """
    where = f"{_WHERE}.simulate_chain"
    if not isinstance(params, StochasticNewellParams):
        raise input_error(
            where, "argument 'params'", type(params).__name__, "StochasticNewellParams"
        )
    if laval is not None and process is not None and process.linear:
        raise input_error(where, "argument 'process'", process.kind, "None with 'laval'")
    _check_dt(dt_s, params.tau_s, where)
    xl = np.ascontiguousarray(leader_position_m, dtype=float)
    if xl.ndim != 1 or xl.size < 2 or not np.isfinite(xl).all():
        raise input_error(
            where, "argument 'leader_position_m'", f"shape {xl.shape}", "a 1-D finite array, >= 2"
        )
    x0 = np.ascontiguousarray(np.atleast_1d(np.asarray(x0_m, dtype=float)))
    v0 = np.ascontiguousarray(np.atleast_1d(np.asarray(v0_mps, dtype=float)))
    if x0.ndim != 1 or x0.size < 1 or v0.shape != x0.shape:
        raise input_error(
            where, "arguments 'x0_m', 'v0_mps'", f"shapes {x0.shape}, {v0.shape}", "equal (N,)"
        )
    if not (np.isfinite(x0).all() and np.isfinite(v0).all() and (v0 >= 0).all()):
        raise input_error(
            where, "arguments 'x0_m', 'v0_mps'", "non-finite or negative", "finite, speeds >= 0"
        )
    n_f = x0.size
    if tau_tilde0_s is None:
        tt0 = np.full(n_f, np.nan)
    else:
        tt0 = np.ascontiguousarray(np.broadcast_to(np.asarray(tau_tilde0_s, float), (n_f,)))
    if isinstance(n_runs, bool) or not isinstance(n_runs, (int, np.integer)) or n_runs < 1:
        raise input_error(where, "argument 'n_runs'", repr(n_runs), "an integer >= 1")
    n_t = xl.size
    p = params
    n_k = _n_steps((n_t - 1) * dt_s, p.tau_s)
    shape = chain_normals_shape(int(n_runs), n_f, n_k, process)
    if normals is None:
        z = standard_normals(check_seed(seed, where), shape)
    else:
        z = np.ascontiguousarray(normals, dtype=float)
        if z.ndim != 3 or z.shape[:2] != shape[:2] or z.shape[2] < shape[2]:
            raise input_error(where, "argument 'normals'", f"shape {z.shape}", f"shape {shape}")
    mode, c = _mode_constants(p, process, laval)
    xl_nodes = np.empty(n_k + 1)
    _leader_nodes(xl, float(dt_s), p.tau_s, n_k, xl_nodes)
    kidx, fr = _grid_map(n_t, float(dt_s), p.tau_s, n_k)
    vl = np.empty(n_t)
    vl[1:] = np.diff(xl) / dt_s
    vl[0] = vl[1]
    out_x = np.empty((int(n_runs), n_f + 1, n_t))
    out_v = np.empty((int(n_runs), n_f + 1, n_t))
    out_tt = np.empty((int(n_runs), n_f, n_t))
    with _numba_threads(threads):
        _chain_kernel(
            out_x,
            out_v,
            out_tt,
            xl,
            vl,
            xl_nodes,
            kidx,
            fr,
            n_k,
            x0,
            v0,
            tt0,
            float(vl[0]),
            z,
            mode,
            p.vmax_mps,
            p.a_mps2,
            p.tau_s,
            p.w_mps,
            p.tau_tilde_min_s,
            p.tau_tilde_max_s,
            np.ascontiguousarray(c, dtype=float),
        )
    return PlatoonSimulation(
        time_s=np.arange(n_t) * dt_s,
        position_m=out_x,
        speed_mps=out_v,
        tau_tilde_s=out_tt,
        params=p,
        dt_s=float(dt_s),
        n_tau_steps=n_k,
    )
