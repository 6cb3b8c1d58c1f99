"""Fused population evaluators (P candidates x R runs) behind the GA calibrations."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numba import njit, prange

from ..errors import input_error
from ._shared import _WHERE, SNAP_SAMPLES, _ceil_snapped, _n_steps, _numba_threads
from .kernels import _expand, _grid_map, _leader_nodes, _step_model
from .params import PARAM_NAMES
from .platoon import _as_leader


# =========================================================================== population (GA)
@njit(cache=True)
def _valid_candidate(row, dt_s, l_veh):
    vmax, a, tau, sig, s0, ttmax = row[0], row[1], row[2], row[3], row[4], row[5]
    for q in (vmax, a, tau, sig, s0, ttmax):
        if not math.isfinite(q):
            return False
    if vmax <= 0 or a <= 0 or s0 <= 0 or sig < 0 or tau < dt_s * (1.0 - SNAP_SAMPLES):
        return False
    w = (l_veh + s0) / tau
    return ttmax >= l_veh / w


@njit(cache=True)
def _candidate_setup(p_row, xl, n_t, dt_s, l_veh, x0, tt0_mode, vl0, xl_nodes):
    """Leader nodes, grid map and tau~0 of one candidate; returns (n_k, kidx, fr, tt0, w, ttmin)."""
    tau = p_row[2]
    w = (l_veh + p_row[4]) / tau
    ttmin = l_veh / w
    n_k = _n_steps((n_t - 1) * dt_s, tau)
    _leader_nodes(xl, dt_s, tau, n_k, xl_nodes)
    kidx, fr = _grid_map(n_t, dt_s, tau, n_k)
    tt0 = (xl[0] - vl0 * tau - x0) / w if tt0_mode == 0 else tau
    if tt0 < ttmin:
        tt0 = ttmin
    elif tt0 > p_row[5]:
        tt0 = p_row[5]
    return n_k, kidx, fr, tt0, w, ttmin


@njit(cache=True, parallel=True)
def _population_kernel(
    params,
    xl,
    normals,
    n_t,
    k_cap,
    dt_s,
    l_veh,
    x0,
    v0,
    tt0_mode,
    vl0,
    score,
    x_obs,
    inv_d,
    i0,
    out_x,
    out_v,
    out_armpse,
):
    """One follower behind the recorded leader ``xl`` for P candidates x R runs (prange over P).

    ``score`` False: the dt-grid positions and speeds of every run go to ``out_x, out_v``
    ``(P, R, T)`` (NaN for an invalid candidate). ``score`` True: nothing is materialised;
    ``out_armpse[p]`` is the mean over runs of eq. 28 on the samples ``i >= i0`` (``inf`` for
    an invalid candidate), with ``x_obs`` the observed positions and ``inv_d`` ``1/d``.
    """
    n_p = params.shape[0]
    n_r = normals.shape[0]
    m = n_t - i0 - 1
    for p in prange(n_p):
        if not _valid_candidate(params[p], dt_s, l_veh):
            if score:
                out_armpse[p] = np.inf
            else:
                out_x[p, :, :] = np.nan
                out_v[p, :, :] = np.nan
            continue
        xl_nodes = np.empty(k_cap + 1)
        n_k, kidx, fr, tt0, w, ttmin = _candidate_setup(
            params[p], xl, n_t, dt_s, l_veh, x0, tt0_mode, vl0, xl_nodes
        )
        x = np.empty(n_k + 1)
        v = np.empty(n_k + 1)
        tt = np.empty(n_k + 1)
        tt_out = np.empty(n_t)
        vmax, a, tau, sig, ttmax = (
            params[p, 0],
            params[p, 1],
            params[p, 2],
            params[p, 3],
            params[p, 5],
        )
        tot = 0.0
        for r in range(n_r):
            x[0] = x0
            v[0] = v0
            tt[0] = tt0
            _step_model(
                xl_nodes, x, v, tt, normals[r], n_k, vmax, a, tau, w, tau * sig, ttmin, ttmax
            )
            if not score:
                _expand(x, v, tt, kidx, fr, out_x[p, r], out_v[p, r], tt_out)
                continue
            acc = 0.0
            for i in range(i0, n_t):
                k = kidx[i]
                f = fr[i]
                xs = x[k] if f == 0.0 else x[k] + f * (x[k + 1] - x[k])
                e = (xs - x_obs[i]) * inv_d[i]
                acc += e * e
            tot += math.sqrt(acc) / m
        if score:
            out_armpse[p] = tot / n_r


def _population_inputs(
    leader_position_m: Any,
    params_array: Any,
    normals: Any,
    dt_s: float,
    x0_m: float,
    v0_mps: float,
    tau_tilde0: str,
    where: str,
):
    xl = np.ascontiguousarray(leader_position_m, dtype=float)
    if xl.ndim != 1 or xl.size < 2 or not np.isfinite(xl).all():
        raise input_error(
            where,
            "argument 'leader_position_m'",
            f"shape {xl.shape}",
            "a 1-D array of >= 2 finite positions on the dt grid",
        )
    pa = np.ascontiguousarray(params_array, dtype=float)
    if pa.ndim == 1:
        pa = pa[None, :]
    if pa.ndim != 2 or pa.shape[1] != 6:
        raise input_error(
            where,
            "argument 'params_array'",
            f"shape {pa.shape}",
            f"shape (P, 6) with columns {PARAM_NAMES}",
        )
    if not (isinstance(dt_s, (int, float, np.floating)) and math.isfinite(dt_s) and dt_s > 0):
        raise input_error(where, "argument 'dt_s'", repr(dt_s), "a finite step > 0")
    n_t = xl.size
    taus = pa[:, 2][np.isfinite(pa[:, 2]) & (pa[:, 2] >= dt_s * (1 - SNAP_SAMPLES))]
    k_cap = _n_steps((n_t - 1) * dt_s, float(taus.min())) if taus.size else 1
    z = np.ascontiguousarray(normals, dtype=float)
    if z.ndim != 2 or z.shape[0] < 1 or z.shape[1] < k_cap:
        raise input_error(
            where,
            "argument 'normals'",
            f"shape {z.shape}",
            f"shape (R, >= {k_cap}) (one normal per tau step of the smallest tau, see tau_steps)",
        )
    if not np.isfinite(z[:, :k_cap]).all():
        raise input_error(where, "argument 'normals'", "non-finite values", "finite normals")
    if not (math.isfinite(x0_m) and math.isfinite(v0_mps) and v0_mps >= 0):
        raise input_error(
            where,
            "arguments 'x0_m', 'v0_mps'",
            f"{x0_m}, {v0_mps}",
            "a finite position and a finite speed >= 0",
        )
    if tau_tilde0 not in ("spacing", "tau"):
        raise input_error(where, "argument 'tau_tilde0'", repr(tau_tilde0), "'spacing' or 'tau'")
    vl0 = float((xl[1] - xl[0]) / dt_s)
    return xl, pa, z, n_t, k_cap, vl0, (0 if tau_tilde0 == "spacing" else 1)


@njit(cache=True, parallel=True)
def _platoon_stats_kernel(
    params, xl, vlead, normals, n_t, k_cap, dt_s, l_veh, v0, gap_mode, i0, out_std, out_len
):
    """Per candidate: time-std of every vehicle's speed per run (samples >= i0), mean over runs;
    mean platoon length x_0 - x_N over those samples and runs."""
    n_p = params.shape[0]
    n_r = normals.shape[0]
    n_f = normals.shape[1]
    n_s = n_t - i0
    # the leader's own speed std (the same for every candidate and run)
    mu = 0.0
    for i in range(i0, n_t):
        mu += vlead[i]
    mu /= n_s
    var = 0.0
    for i in range(i0, n_t):
        var += (vlead[i] - mu) ** 2
    std_lead = math.sqrt(var / n_s)
    for p in prange(n_p):
        out_std[p, 0] = std_lead
        if not _valid_candidate(params[p], dt_s, l_veh):
            out_std[p, :] = np.nan
            out_len[p] = np.nan
            continue
        xa = np.empty(k_cap + 1)
        n_k, kidx, fr, tt0, w, ttmin = _candidate_setup(
            params[p], xl, n_t, dt_s, l_veh, 0.0, 1, v0, xa
        )
        xb = np.empty(n_k + 1)
        vb = np.empty(n_k + 1)
        tb = np.empty(n_k + 1)
        x_lead_nodes = xa[: n_k + 1].copy()
        vmax, a, tau, sig, ttmax = (
            params[p, 0],
            params[p, 1],
            params[p, 2],
            params[p, 3],
            params[p, 5],
        )
        if gap_mode == 0:
            gap = v0 * tau + w * tt0
            vf0 = v0
        else:
            gap = w * tt0
            vf0 = 0.0
        for n in range(1, n_f + 1):
            out_std[p, n] = 0.0
        len_acc = 0.0
        for r in range(n_r):
            xa[: n_k + 1] = x_lead_nodes
            for n in range(1, n_f + 1):
                xb[0] = xl[0] - n * gap
                vb[0] = vf0
                tb[0] = tt0
                _step_model(
                    xa, xb, vb, tb, normals[r, n - 1], n_k, vmax, a, tau, w, tau * sig, ttmin, ttmax
                )
                s1 = 0.0
                s2 = 0.0
                for i in range(i0, n_t):
                    k = kidx[i]
                    vv = vb[k] if fr[i] == 0.0 else vb[k + 1]
                    dv = vv - v0
                    s1 += dv
                    s2 += dv * dv
                m1 = s1 / n_s
                var = s2 / n_s - m1 * m1
                out_std[p, n] += math.sqrt(var if var > 0.0 else 0.0)
                xa[: n_k + 1] = xb
            for i in range(i0, n_t):
                k = kidx[i]
                f = fr[i]
                xs = xb[k] if f == 0.0 else xb[k] + f * (xb[k + 1] - xb[k])
                len_acc += xl[i] - xs
        for n in range(1, n_f + 1):
            out_std[p, n] /= n_r
        out_len[p] = len_acc / (n_r * n_s)


def platoon_statistics_population(
    leader: Any,
    params_array: np.ndarray,
    normals: np.ndarray,
    *,
    dt_s: float = 0.1,
    duration_s: float | None = None,
    initial: str = "equilibrium",
    t_from_s: float = 0.0,
    l_veh_m: float = 5.0,
    threads: int | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Speed-std profile and mean platoon length of P candidates, fused (for eq. 27).

    Every candidate simulates the same platoon as :func:`simulate_platoon` (same leader, same
    initial state, the ``R`` runs driven by the common ``normals``), without materialising the
    trajectories. For each run, the standard deviation over time (ddof 0) of each vehicle's
    speed is taken over the samples ``t >= t_from_s`` and then averaged over the runs; the
    platoon length ``x_0 - x_N`` is averaged over the same samples and runs.

    Parameters
    ----------
    leader
        As in :func:`simulate_platoon`.
    params_array
        ``(P, 6)`` candidates (:data:`PARAM_NAMES`); invalid rows give NaN.
    normals
        ``(R, N, K)`` common standard normals; ``N`` is the number of followers and ``K >=
        tau_steps(duration_s, min tau, dt_s)``. Row ``[r]`` gives the same trajectories as
        ``simulate_platoon(..., n_runs=R, common_normals=normals)``.
    dt_s, duration_s, initial, l_veh_m, threads
        As in :func:`simulate_platoon`.
    t_from_s
        Start of the evaluation window (e.g. to skip a transient).

    Returns
    -------
    tuple of numpy.ndarray
        ``speed_std_mps (P, N+1)`` (index 0 = the leader) and ``platoon_length_m (P,)``.
    """
    where = f"{_WHERE}.platoon_statistics_population"
    if initial not in ("equilibrium", "jam"):
        raise input_error(where, "argument 'initial'", repr(initial), "'equilibrium' or 'jam'")
    if not (isinstance(dt_s, (int, float, np.floating)) and math.isfinite(dt_s) and dt_s > 0):
        raise input_error(where, "argument 'dt_s'", repr(dt_s), "a finite step > 0")
    ld = _as_leader(leader, dt_s, duration_s)
    dur = ld.duration_s if duration_s is None else float(duration_s)
    if not (math.isfinite(dur) and dur > 0) or (
        ld.kind != "constant" and dur > ld.duration_s + 1e-9
    ):
        raise input_error(
            where,
            "argument 'duration_s'",
            repr(duration_s),
            "a finite duration > 0 within the leader's record",
        )
    n_t = int(round(dur / dt_s)) + 1
    xl, vl = ld.on_grid(dt_s, n_t)
    v0 = ld.speed0_mps if ld.kind == "recorded" else float(vl[0])
    pa = np.ascontiguousarray(params_array, dtype=float)
    if pa.ndim == 1:
        pa = pa[None, :]
    if pa.ndim != 2 or pa.shape[1] != 6:
        raise input_error(
            where,
            "argument 'params_array'",
            f"shape {pa.shape}",
            f"shape (P, 6) with columns {PARAM_NAMES}",
        )
    taus = pa[:, 2][np.isfinite(pa[:, 2]) & (pa[:, 2] >= dt_s * (1 - SNAP_SAMPLES))]
    k_cap = _n_steps((n_t - 1) * dt_s, float(taus.min())) if taus.size else 1
    z = np.ascontiguousarray(normals, dtype=float)
    if z.ndim != 3 or z.shape[0] < 1 or z.shape[1] < 1 or z.shape[2] < k_cap:
        raise input_error(
            where,
            "argument 'normals'",
            f"shape {z.shape}",
            f"shape (R, N, >= {k_cap}) (see tau_steps)",
        )
    if not np.isfinite(z[:, :, :k_cap]).all():
        raise input_error(where, "argument 'normals'", "non-finite values", "finite normals")
    i0 = _ceil_snapped(t_from_s / dt_s) if t_from_s > 0 else 0
    if not (0 <= i0 <= n_t - 2):
        raise input_error(
            where,
            "argument 't_from_s'",
            repr(t_from_s),
            f"a time leaving >= 2 of the {n_t} samples",
        )
    out_std = np.empty((pa.shape[0], z.shape[1] + 1))
    out_len = np.empty(pa.shape[0])
    with _numba_threads(threads):
        _platoon_stats_kernel(
            pa,
            np.ascontiguousarray(xl),
            np.ascontiguousarray(vl),
            z,
            n_t,
            k_cap,
            float(dt_s),
            float(l_veh_m),
            float(v0),
            0 if initial == "equilibrium" else 1,
            i0,
            out_std,
            out_len,
        )
    return out_std, out_len


def simulate_followers_population(
    leader_position_m: np.ndarray,
    params_array: np.ndarray,
    normals: np.ndarray,
    dt_s: float,
    x0_m: float,
    v0_mps: float,
    *,
    l_veh_m: float = 5.0,
    tau_tilde0: str = "spacing",
    return_speed: bool = False,
    threads: int | None = None,
) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """Simulate one follower behind a recorded leader for P candidates x R runs (eq. 17-20).

    Parameters
    ----------
    leader_position_m
        ``(T,)`` recorded leader positions on the ``dt_s`` grid (sampled at ``t = k tau`` by
        linear interpolation).
    params_array
        ``(P, 6)`` candidates ``[vmax, a, tau, sigma_tilde, s0, tau_tilde_max]``
        (:data:`PARAM_NAMES`); invalid rows (non-finite, ``tau < dt``, ...) give NaN.
    normals
        ``(R, K)`` standard normals shared by every candidate (common random numbers); row
        ``r`` drives run ``r``, column ``k`` is ``eps(k tau) / (tau sigma~)``. ``K`` must cover the
        smallest ``tau`` of the population: ``K >= tau_steps((T-1) dt, min tau, dt)``.
    dt_s
        Grid step (s).
    x0_m, v0_mps
        The follower's initial position and speed (the speed of the step ending at ``t = 0``).
    l_veh_m
        Vehicle length.
    tau_tilde0
        ``"spacing"``: ``tau~0 = (x_{n-1}(0) - v_{n-1}(0) tau - x0)/w`` clipped (the wave travel
        time of the initial state, ``v_{n-1}(0)`` the leader's first-step speed); ``"tau"``:
        ``tau~0 = tau`` clipped.
    return_speed
        Also return the model speeds (the speed of the step containing each sample).
    threads
        numba threads for this call.

    Returns
    -------
    numpy.ndarray or tuple
        ``(P, R, T)`` simulated follower positions (and speeds if ``return_speed``).
    """
    where = f"{_WHERE}.simulate_followers_population"
    xl, pa, z, n_t, k_cap, vl0, mode = _population_inputs(
        leader_position_m, params_array, normals, dt_s, x0_m, v0_mps, tau_tilde0, where
    )
    out_x = np.empty((pa.shape[0], z.shape[0], n_t))
    out_v = np.empty((pa.shape[0], z.shape[0], n_t))
    with _numba_threads(threads):
        _population_kernel(
            pa,
            xl,
            z,
            n_t,
            k_cap,
            float(dt_s),
            float(l_veh_m),
            float(x0_m),
            float(v0_mps),
            mode,
            vl0,
            False,
            xl,
            xl,
            0,
            out_x,
            out_v,
            np.empty(0),
        )
    return (out_x, out_v) if return_speed else out_x


def trajectory_armpse_population(
    leader_position_m: np.ndarray,
    follower_position_m: np.ndarray,
    params_array: np.ndarray,
    normals: np.ndarray,
    dt_s: float,
    *,
    x0_m: float | None = None,
    v0_mps: float | None = None,
    l_veh_m: float = 5.0,
    tau_tilde0: str = "spacing",
    eval_from_s: float = 0.0,
    threads: int | None = None,
) -> np.ndarray:
    """ARMPSE (eq. 28-29) of each candidate, fused: no ``(P, R, T)`` array is materialised.

    ``RMPSE_r = (1/M) sqrt(sum_{m=0}^{M} ((d(t_m) - d_sim(t_m))/d(t_m))^2)`` exactly as printed
    (``d = x_{n-1} - x_n`` observed, ``d_sim = x_{n-1} - x_n^sim``, ``M + 1`` samples with
    ``t_m >= eval_from_s``), and ``ARMPSE = mean_r RMPSE_r`` over the ``R`` rows of ``normals``.

    Parameters
    ----------
    leader_position_m, follower_position_m
        ``(T,)`` recorded leader and follower positions on the ``dt_s`` grid.
    params_array
        ``(P, 6)`` candidates (:data:`PARAM_NAMES`).
    normals
        ``(R, K)`` common standard normals (e.g. :func:`standard_normals`), ``K`` as in
        :func:`simulate_followers_population`.
    dt_s
        Grid step (s).
    x0_m, v0_mps
        Initial follower state; default: the recorded ``follower_position_m[0]`` and
        ``(follower_position_m[1] - follower_position_m[0]) / dt_s`` (clipped at 0).
    l_veh_m, tau_tilde0, threads
        As in :func:`simulate_followers_population`.
    eval_from_s
        Only samples with ``t >= eval_from_s`` enter the sum (default: all).

    Returns
    -------
    numpy.ndarray
        ``(P,)`` ARMPSE; ``inf`` for invalid candidates (non-finite, ``tau < dt``, ...).
    """
    where = f"{_WHERE}.trajectory_armpse_population"
    xf = np.ascontiguousarray(follower_position_m, dtype=float)
    xl_in = np.asarray(leader_position_m, dtype=float)
    if xf.shape != xl_in.shape or xf.ndim != 1 or not np.isfinite(xf).all():
        raise input_error(
            where,
            "argument 'follower_position_m'",
            f"shape {xf.shape}",
            f"finite positions of the leader's shape {xl_in.shape}",
        )
    if x0_m is None:
        x0_m = float(xf[0])
    if v0_mps is None:
        v0_mps = max(0.0, float((xf[1] - xf[0]) / dt_s)) if xf.size > 1 else 0.0
    xl, pa, z, n_t, k_cap, vl0, mode = _population_inputs(
        leader_position_m, params_array, normals, dt_s, x0_m, v0_mps, tau_tilde0, where
    )
    d = xl - xf
    if (d <= 0).any():
        i = int(np.flatnonzero(d <= 0)[0])
        raise input_error(
            where,
            f"sample {i}",
            f"spacing {d[i]} m",
            "a positive observed spacing (eq. 28 divides by it)",
        )
    i0 = _ceil_snapped(eval_from_s / dt_s) if eval_from_s > 0 else 0
    if not (0 <= i0 <= n_t - 2):
        raise input_error(
            where,
            "argument 'eval_from_s'",
            repr(eval_from_s),
            f"a time leaving >= 2 samples of the {n_t}-sample record",
        )
    out = np.empty(pa.shape[0])
    with _numba_threads(threads):
        _population_kernel(
            pa,
            xl,
            z,
            n_t,
            k_cap,
            float(dt_s),
            float(l_veh_m),
            float(x0_m),
            float(v0_mps),
            mode,
            vl0,
            True,
            xf,
            1.0 / d,
            i0,
            np.empty((0, 0, 0)),
            np.empty((0, 0, 0)),
            out,
        )
    return out
