"""The open road with a rubbernecking bottleneck (section 6.2, Fig. 11 c-d)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd
from numba import njit

from ..errors import input_error
from ._shared import _WHERE, _check_dt, _n_steps
from .params import StochasticNewellParams
from .rng import _bottleneck_draws


# =========================================================================== bottleneck
@dataclass(frozen=True, eq=False)
class BottleneckSimulation:
    """Result of :func:`simulate_bottleneck`: long-form samples every ``output_dt_s``.

    Attributes
    ----------
    vehicle_id, time_s, position_m, speed_mps, rubbernecking
        One row per (vehicle on the road, output time); ``rubbernecking`` is True while the
        vehicle brakes. Sorted by time, then vehicle id (downstream first).
    rubbernecked
        ``(n_vehicles,)`` bool: did vehicle ``id`` rubberneck at all.
    road_length_m, zone_start_m, zone_end_m
        The geometry.
    n_entered, n_exited, queue_final
        Vehicles fed at ``x = 0`` (after the initial ones), removed past ``L``, and still
        waiting in the entrance point queue at the end.
    """

    vehicle_id: np.ndarray
    time_s: np.ndarray
    position_m: np.ndarray
    speed_mps: np.ndarray
    rubbernecking: np.ndarray
    rubbernecked: np.ndarray
    road_length_m: float
    zone_start_m: float
    zone_end_m: float
    n_entered: int
    n_exited: int
    queue_final: int

    def to_frame(self) -> pd.DataFrame:
        """Long table ``vehicle_id, time_s, position_m, speed_mps, rubbernecking``.

        Sorted by vehicle, then time.
        """
        df = pd.DataFrame(
            {
                "vehicle_id": self.vehicle_id.astype(np.int64),
                "time_s": self.time_s,
                "position_m": self.position_m,
                "speed_mps": self.speed_mps,
                "rubbernecking": self.rubbernecking.astype(bool),
            }
        )
        return df.sort_values(["vehicle_id", "time_s"], kind="stable").reset_index(drop=True)


@njit(cache=True)
def _record_initial(first, last, cap, xs, vs, out_times, out):
    """Output samples at ``t = 0`` (nobody rubbernecks yet); returns ``(j_out, n_out)``."""
    o_id, o_t, o_x, o_v, o_rub = out
    j_out = 0
    n_out = 0
    while j_out < out_times.size and out_times[j_out] <= 1e-12:
        for i in range(first, last + 1):
            s = i % cap
            o_id[n_out] = i
            o_t[n_out] = out_times[j_out]
            o_x[n_out] = xs[s]
            o_v[n_out] = vs[s]
            o_rub[n_out] = False
            n_out += 1
        j_out += 1
    return j_out, n_out


@njit(cache=True)
def _record_samples(
    j_out, n_out, t0, t1, tau, lo, hi, cap, xo, xs, vs, rub_state, road_l, out_times, out
):
    """Output samples in ``(t0, t1]`` of vehicles ``lo..hi`` (on the road at ``t0``).

    Positions are linear between the nodes ``xo`` (at ``t0``) and ``xs`` (at ``t1``), the speed
    is the step's; a vehicle past ``L`` is not recorded. ``out`` = ``(o_id, o_t, o_x, o_v,
    o_rub)``. Returns the advanced ``(j_out, n_out)``.
    """
    o_id, o_t, o_x, o_v, o_rub = out
    n_ot = out_times.size
    while j_out < n_ot and out_times[j_out] <= t1 + 1e-9:
        f = (out_times[j_out] - t0) / tau
        if f > 1.0:
            f = 1.0
        for i in range(lo, hi + 1):
            s = i % cap
            xx = xo[s] + f * (xs[s] - xo[s])
            if xx > road_l:
                continue
            o_id[n_out] = i
            o_t[n_out] = out_times[j_out]
            o_x[n_out] = xx
            o_v[n_out] = vs[s]
            o_rub[n_out] = rub_state[s] == 1
            n_out += 1
        j_out += 1
    return j_out, n_out


@njit(cache=True)
def _step_road(first, last, cap, veh, xo, model, rub, rubbed, z, u):
    """One step ``tau`` of every vehicle ``first..last`` (downstream first) with rubbernecking.

    ``veh`` = ``(xs, vs, ts, rub_state, rub_rem)`` per ring slot (advanced in place; ``xo``
    receives the positions at the start of the step); ``model`` = ``(tau, vmax, a, w, eps_sd,
    ttmin, ttmax)``; ``rub`` = ``(zs, ze, p_rub, d_rub, h_rub)``, the zone ``[zs, ze]``.
    Rubbernecking states: 0 not yet in the zone, 1 braking, 2 done. ``z`` ``(cap,)``: this
    step's standard normals by slot; ``u`` ``(max_ids,)``: the rubbernecking uniforms by id.
    """
    xs, vs, ts, rub_state, rub_rem = veh
    tau, vmax, a, w, eps_sd, ttmin, ttmax = model
    zs, ze, p_rub, d_rub, h_rub = rub
    xl_old = 0.0
    for i in range(first, last + 1):
        s = i % cap
        xp = xs[s]
        vp = vs[s]
        tp = ts[s]
        xo[s] = xp
        if rub_state[s] == 1:
            dtb = tau if rub_rem[s] > tau else rub_rem[s]
            vf = vp - d_rub * dtb
            if vf < 0.0:
                vf = 0.0
            rub_rem[s] -= tau
        else:
            vf = vp + a * (1.0 - vp / vmax) * tau
            if vf > vmax:
                vf = vmax
        xn = xp + vf * tau
        if i > first:
            xc = xl_old - w * tp
            if xc < xn:
                xn = xc
        if xn < xp:
            xn = xp
        xl_old = xp
        xs[s] = xn
        vs[s] = (xn - xp) / tau
        if eps_sd != 0.0:
            tn = tp + eps_sd * z[s]
            if tn < ttmin:
                tn = ttmin
            elif tn > ttmax:
                tn = ttmax
            ts[s] = tn
        if rub_state[s] == 1 and (rub_rem[s] <= 1e-12 or xn > ze):
            rub_state[s] = 2  # h_rub over, or the front has left the zone
        elif rub_state[s] == 0 and xp < zs and xn >= zs:
            if u[i] < p_rub and xn <= ze:
                rub_state[s] = 1
                rub_rem[s] = h_rub
                rubbed[i] = True
            else:
                rub_state[s] = 2


@njit(cache=True)
def _feed_entrance(t1, q_in, entered, first, last, cap, max_ids, veh, vmax, tau, w, tt0):
    """Inflow at ``x = 0``: a point queue fed at ``q_in`` (arrival ``j`` at ``t = j / q_in``).

    The head of the queue enters while the last vehicle is at least ``v tau + w tau~0`` ahead
    (see :func:`simulate_bottleneck`). Returns ``(entered, last, queue, err)``; ``err = 1``
    when the ring of ``cap`` slots or the ``max_ids`` ids would overflow.
    """
    xs, vs, ts, rub_state, rub_rem = veh
    err = 0
    arrived = int(math.floor(t1 * q_in + 1e-9))
    queue = arrived - entered
    while queue > 0:
        t_arr = (entered + 1) / q_in
        if first > last:
            v_in = vmax
            x_in = v_in * (t1 - t_arr)
        else:
            ls = last % cap
            v_in = vs[ls]
            x_max = xs[ls] - (v_in * tau + w * tt0)
            if x_max < 0.0:
                break
            x_in = v_in * (t1 - t_arr)
            if x_in > x_max:
                x_in = x_max
        if x_in < 0.0:
            x_in = 0.0
        if last + 1 >= max_ids or last + 1 - first >= cap:
            err = 1
            break
        last += 1
        entered += 1
        queue -= 1
        s = last % cap
        xs[s] = x_in
        vs[s] = v_in
        ts[s] = tt0
        rub_state[s] = 0
        rub_rem[s] = 0.0
    return entered, last, queue, err


@njit(cache=True)
def _bottleneck_kernel(
    n_k,
    model,
    tt0,
    road_l,
    rub,
    init_x,
    q_in,
    feed,
    out_times,
    cap,
    max_ids,
    normals,
    uniforms,
    out,
    rubbed,
):
    """Step-tau open-road simulation with rubbernecking (see :func:`simulate_bottleneck`).

    ``model`` = ``(tau, vmax, a, w, eps_sd, ttmin, ttmax)``, ``rub`` = ``(zs, ze, p_rub,
    d_rub, h_rub)``, ``out`` = ``(o_id, o_t, o_x, o_v, o_rub)``. Vehicles live in a ring of ``cap``
    slots (id ``i`` in slot ``i % cap``); ids ``first..last`` are on the road.
    """
    tau, vmax = model[0], model[1]
    xs = np.empty(cap)
    vs = np.empty(cap)
    ts = np.empty(cap)
    xo = np.empty(cap)
    rub_state = np.zeros(cap, dtype=np.int64)  # 0 not yet in zone, 1 braking, 2 done
    rub_rem = np.zeros(cap)
    veh = (xs, vs, ts, rub_state, rub_rem)
    n0 = init_x.size
    first = 0
    last = n0 - 1
    for i in range(n0):
        s = i % cap
        xs[s] = init_x[i]
        vs[s] = vmax
        ts[s] = tt0
    entered = 0
    exited = 0
    queue = 0
    err = 0
    j_out, n_out = _record_initial(first, last, cap, xs, vs, out_times, out)
    for k in range(n_k):
        t0 = k * tau
        t1 = (k + 1) * tau
        _step_road(first, last, cap, veh, xo, model, rub, rubbed, normals[k], uniforms)
        j_out, n_out = _record_samples(
            j_out,
            n_out,
            t0,
            t1,
            tau,
            first,
            last,
            cap,
            xo,
            xs,
            vs,
            rub_state,
            road_l,
            out_times,
            out,
        )
        # removal past L (the most downstream vehicle first; no overtaking)
        while first <= last and xs[first % cap] > road_l:
            first += 1
            exited += 1
        if feed:
            entered, last, queue, err = _feed_entrance(
                t1, q_in, entered, first, last, cap, max_ids, veh, vmax, tau, model[3], tt0
            )
            if err:
                break
    return n_out, entered, exited, queue, last + 1, err


def simulate_bottleneck(
    params: StochasticNewellParams,
    *,
    road_length_m: float = 640.0,
    zone_start_frac: float = 0.8,
    zone_length_m: float = 100.0,
    p_rub: float,
    d_rub_mps2: float,
    h_rub_s: float,
    density_veh_per_km: float,
    duration_s: float,
    seed: int,
    dt_s: float = 0.1,
    inflow: str = "demand",
    output_dt_s: float = 0.5,
) -> BottleneckSimulation:
    """Open road with a rubbernecking bottleneck (section 6.2, Fig. 11 c-d).

    Rules (each a documented choice where the paper is silent):

    * **Road and initial state.** ``[0, L]`` filled uniformly with density ``k`` at ``v_max``:
      vehicles at ``x = j/k`` (``j = 0, 1, ...``, ``x <= L``), ``tau~0 = tau``, speed
      ``v_max``. ``1/k`` must be at least the jam spacing ``L_veh + s0``.
    * **Dynamics.** The stochastic Newell model with step ``tau`` for all vehicles (module
      doc); the most downstream vehicle has no leader (free term only). Output samples every
      ``output_dt_s`` are interpolated between the steps (speed = the step's speed).
    * **Rubbernecking.** The zone is ``[f L, f L + zone_length_m]``, ``f = zone_start_frac``
      (section 6.2: ``[0.8 L, 0.8 L + 100 m]``). When a
      vehicle's front crosses the zone start during a step (vehicles inside the zone at
      ``t = 0`` never rubberneck), it draws once ``U < p_rub``; if so, from the next step on
      and for ``h_rub`` seconds eq. 17 is replaced by the braking target ``v_free = max(0,
      v_n(t) - d_rub tau)`` (``d_rub * remaining`` in the last, partial step, so the speed
      drops by exactly ``d_rub h_rub`` if nothing else binds, never below 0), while the
      congested term of eq. 18 still applies (the ``min``). At most once per driver.
      **Zone end (a choice; the paper says rubbernecking happens "in the bottleneck
      region"):** a driver whose front leaves the zone (passes ``f L + zone_length_m``)
      during a step stops rubbernecking from the next step on, even if ``h_rub`` is not
      over, so a zone shorter than the distance covered in ``h_rub`` cuts the braking (with
      the Fig. 11c set, ``d_rub h_rub = 13.5`` m/s, a free-flowing driver brakes over about
      90-115 m); a driver that crosses the whole zone within one step does not rubberneck.
    * **Exit.** A vehicle whose front passes ``L`` is removed (the paper's rule); its follower
      then has no leader.
    * **Inflow boundary** (``inflow="demand"``, default). Vehicles arrive at ``x = 0`` at the
      initial flow ``q = k v_max`` (deterministic headway ``1/q``, continuing the initial
      lattice) into a point queue; the head of the queue enters at ``x = 0`` as soon as the
      last vehicle on the road is at least the equilibrium spacing ``v tau + w tau~0`` ahead,
      with the speed ``v`` of that vehicle (``v_max`` on an empty road) and a history of
      uniform motion at ``v``. So in free flow the feed reproduces the initial density, and
      when a jam reaches the entrance the feed is limited by what the road admits.
      ``inflow="none"``: no vehicles enter (the road drains).

    Parameters
    ----------
    params
        Model parameters (Fig. 11: :meth:`StochasticNewellParams.from_paper_fig11`).
    road_length_m, zone_start_frac, zone_length_m
        ``L``, zone start as a fraction of ``L``, zone length (paper: 640 m, 0.8, 100 m).
    p_rub, d_rub_mps2, h_rub_s
        Probability, deceleration and duration of rubbernecking (Fig. 11c: 0.05, 2.25, 6.0;
        Fig. 11d: 0.5, 0.6, 2.0).
    density_veh_per_km
        Initial density ``k`` (not printed in the paper). The free-flow capacity of the
        ``tau~ = tau`` equilibrium is ``v_max/(v_max tau + w tau) = 2546 veh/h`` (critical density
        31.8 veh/km) with the Fig. 11 parameters; below about 26 veh/km neither Fig. 11 set
        congests the road, at 29-30 veh/km (demand 2320-2400 veh/h) both do within ~300 s:
        set (c) (rare, hard braking) sheds wide moving jams (speed 0) separated by faster flow,
        set (d) (frequent, mild braking) keeps a dense congested region (3-8 m/s) upstream of
        the zone, with narrower stop-and-go stripes. 30 veh/km is the suggested value.
    duration_s
        Simulated time.
    seed
        Seed of the two numpy streams of the noise (eq. 19, one normal per step and ring
        slot) and of the rubbernecking decisions (one uniform per vehicle).
    dt_s
        Time grid of the outputs (the model itself steps by ``tau``).
    inflow
        ``"demand"`` or ``"none"`` (see above).
    output_dt_s
        Output sampling interval (a multiple of ``dt_s``).

    Returns
    -------
    BottleneckSimulation
        Long-form samples for a speed-coloured spatiotemporal diagram.
    """
    where = f"{_WHERE}.simulate_bottleneck"
    args = _bottleneck_args(
        where,
        params,
        dt_s,
        road_length_m=road_length_m,
        zone_start_frac=zone_start_frac,
        zone_length_m=zone_length_m,
        p_rub=p_rub,
        d_rub_mps2=d_rub_mps2,
        h_rub_s=h_rub_s,
        density_veh_per_km=density_veh_per_km,
        duration_s=duration_s,
        inflow=inflow,
        output_dt_s=output_dt_s,
    )
    return _run_bottleneck(params, args, seed, dt_s)


def _bottleneck_args(where: str, params: Any, dt_s: float, **kw: Any) -> dict[str, Any]:
    """The validated arguments of :func:`simulate_bottleneck` (floats; ``out_every``, ``feed``)."""
    if not isinstance(params, StochasticNewellParams):
        raise input_error(
            where, "argument 'params'", type(params).__name__, "StochasticNewellParams"
        )
    _check_dt(dt_s, params.tau_s, where)

    def _pos(name: str, allow_zero: bool = False) -> float:
        v = kw[name]
        if (
            isinstance(v, bool)
            or not isinstance(v, (int, float, np.floating, np.integer))
            or not math.isfinite(v)
            or v < 0
            or (v == 0 and not allow_zero)
        ):
            raise input_error(
                where,
                f"argument '{name}'",
                repr(v),
                "a finite number >= 0" if allow_zero else "a finite number > 0",
            )
        return float(v)

    out: dict[str, Any] = {
        "road_l": _pos("road_length_m"),
        "zl": _pos("zone_length_m"),
        "zf": _pos("zone_start_frac", True),
    }
    if out["zf"] >= 1.0:
        raise input_error(
            where, "argument 'zone_start_frac'", repr(kw["zone_start_frac"]), "a fraction in [0, 1)"
        )
    out["p"] = _pos("p_rub", True)
    if out["p"] > 1.0:
        raise input_error(where, "argument 'p_rub'", repr(kw["p_rub"]), "a probability in [0, 1]")
    out["d_rub"] = _pos("d_rub_mps2", True)
    out["h_rub"] = _pos("h_rub_s", True)
    k_dens = _pos("density_veh_per_km")
    out["k_dens"] = k_dens
    out["dur"] = _pos("duration_s")
    out_dt = _pos("output_dt_s")
    jam = params.l_veh_m + params.s0_m
    if 1000.0 / k_dens < jam - 1e-9:
        raise input_error(
            where,
            "argument 'density_veh_per_km'",
            repr(kw["density_veh_per_km"]),
            f"at most the jam density 1000/(L_veh + s0) = {1000.0 / jam:.4g} veh/km",
        )
    if kw["inflow"] not in ("demand", "none"):
        raise input_error(where, "argument 'inflow'", repr(kw["inflow"]), "'demand' or 'none'")
    out["feed"] = kw["inflow"] == "demand"
    out_every = int(round(out_dt / dt_s))
    if out_every < 1 or abs(out_every * dt_s - out_dt) > 1e-9 * max(1.0, out_dt):
        raise input_error(
            where,
            "argument 'output_dt_s'",
            repr(kw["output_dt_s"]),
            f"a positive multiple of dt_s = {dt_s}",
        )
    out["out_every"] = out_every
    return out


def _run_bottleneck(
    params: StochasticNewellParams, args: dict[str, Any], seed: int, dt_s: float
) -> BottleneckSimulation:
    """Initial lattice, output buffers and the kernel call of :func:`simulate_bottleneck`."""
    road_l, zl, k_dens, feed = args["road_l"], args["zl"], args["k_dens"], args["feed"]
    out_every = args["out_every"]
    spacing = 1000.0 / k_dens
    n_t = int(round(args["dur"] / dt_s)) + 1
    t_last = (n_t - 1) * dt_s
    n_k = _n_steps(t_last, params.tau_s)
    zs = args["zf"] * road_l
    init_x = np.arange(int(math.floor(road_l / spacing + 1e-9)), -1, -1) * spacing
    q_in = k_dens / 1000.0 * params.vmax_mps
    cap = int(road_l / params.l_veh_m) + 4
    max_ids = init_x.size + (int(q_in * n_k * params.tau_s) + 2 if feed else 0)
    out_times = np.arange(0, (n_t - 1) // out_every + 1) * (out_every * dt_s)
    rows = out_times.size * cap
    out = (
        np.empty(rows, dtype=np.int64),
        np.empty(rows),
        np.empty(rows),
        np.empty(rows),
        np.empty(rows, dtype=np.bool_),
    )
    rubbed = np.zeros(max_ids, dtype=np.bool_)
    normals, uniforms = _bottleneck_draws(seed, n_k, cap, max_ids)
    model = (
        params.tau_s,
        params.vmax_mps,
        params.a_mps2,
        params.w_mps,
        params.tau_s * params.sigma_tilde_s,
        params.tau_tilde_min_s,
        params.tau_tilde_max_s,
    )
    rub = (zs, zs + zl, args["p"], args["d_rub"], args["h_rub"])
    n_out, entered, exited, queue, n_ids, err = _bottleneck_kernel(
        n_k,
        model,
        params.tau_tilde0_s,
        road_l,
        rub,
        init_x,
        q_in,
        feed,
        out_times,
        cap,
        max_ids,
        normals,
        uniforms,
        out,
        rubbed,
    )
    if err:  # pragma: no cover - guarded by construction (spacing >= L_veh)
        raise RuntimeError("simulate_bottleneck: vehicle capacity exceeded")
    o_id, o_t, o_x, o_v, o_rub = out
    return BottleneckSimulation(
        vehicle_id=o_id[:n_out].copy(),
        time_s=o_t[:n_out].copy(),
        position_m=o_x[:n_out].copy(),
        speed_mps=o_v[:n_out].copy(),
        rubbernecking=o_rub[:n_out].copy(),
        rubbernecked=rubbed[:n_ids].copy(),
        road_length_m=road_l,
        zone_start_m=zs,
        zone_end_m=zs + zl,
        n_entered=int(entered),
        n_exited=int(exited),
        queue_final=int(queue),
    )
