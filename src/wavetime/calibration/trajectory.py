"""Trajectory calibration (section 6.3, eq. 28-29, Figs. 12-13)."""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np
import pandas as pd

from ..checks import check_count, check_seed
from ..errors import input_error
from ..ga import GAConfig, genetic_algorithm
from ..meta import derive_seed
from ..model import (
    StochasticNewellParams,
    simulate_followers_population,
    standard_normals,
    trajectory_armpse_population,
)
from ..results import TrajectoryFit
from ._shared import (
    _WHERE,
    DEFAULT_TRAJECTORY_GA,
    _as_params,
    _check_dt_arg,
    _expand,
    _ga_bookkeeping,
    _grid_step,
    _params_dict,
    _parse_bounds,
)


# =========================================================================== eq. 28-29
def trajectory_targets(
    time_s: Any, x_leader: Any, v_leader: Any, x_follower: Any, v_follower: Any
) -> dict:
    """Targets of the trajectory calibration (eq. 28-29) for one leader-follower pair.

    Parameters
    ----------
    time_s
        ``(T,)`` sample times on a constant grid (s), ``T >= 3``.
    x_leader, v_leader
        Recorded leader positions (m) and speeds (m/s); the positions drive the model.
    x_follower, v_follower
        Recorded follower positions and speeds (same reference point as the leader's).

    Returns
    -------
    dict
        ``time_s`` (rebased to 0), ``dt_s``, ``leader_position_m``, ``leader_speed_mps``,
        ``follower_position_m``, ``follower_speed_mps``, ``spacing_m`` (``d_n = x_{n-1} -
        x_n``), ``x0_m`` and ``v0_mps`` (the simulated follower's initial state: the recorded
        position and speed, the speed clipped at 0), ``n_samples``.

    Raises
    ------
    WavetimeInputError
        Shapes differ, fewer than 3 samples, non-finite values, a non-constant grid, or a
        non-positive spacing (eq. 28 divides by it).
    """
    where = f"{_WHERE}.trajectory_targets"
    names = ("time_s", "x_leader", "v_leader", "x_follower", "v_follower")
    arrs = [
        np.asarray(a, dtype=float) for a in (time_s, x_leader, v_leader, x_follower, v_follower)
    ]
    t = arrs[0]
    if t.ndim != 1 or t.size < 3:
        raise input_error(
            where, "argument 'time_s'", f"shape {t.shape}", "a 1-D array of >= 3 samples"
        )
    for name, a in zip(names, arrs, strict=True):
        if a.shape != t.shape:
            raise input_error(where, f"argument '{name}'", f"shape {a.shape}", f"shape {t.shape}")
        if not np.isfinite(a).all():
            i = int(np.flatnonzero(~np.isfinite(a))[0])
            raise input_error(where, f"sample {i} of '{name}'", repr(a[i]), "a finite number")
    dt = _grid_step(t, where, "")
    xl, vl, xf, vf = arrs[1:]
    d = xl - xf
    if (d <= 0).any():
        i = int(np.flatnonzero(d <= 0)[0])
        raise input_error(
            where,
            f"sample {i} (time {t[i]} s)",
            f"spacing {d[i]} m",
            "a positive spacing x_leader - x_follower (eq. 28 divides by it)",
        )
    return {
        "time_s": t - t[0],
        "dt_s": dt,
        "leader_position_m": xl.copy(),
        "leader_speed_mps": vl.copy(),
        "follower_position_m": xf.copy(),
        "follower_speed_mps": vf.copy(),
        "spacing_m": d,
        "x0_m": float(xf[0]),
        "v0_mps": max(0.0, float(vf[0])),
        "n_samples": int(t.size),
    }


def pair_trajectory_targets(
    canon: pd.DataFrame, follower: int, *, window: tuple[float, float] | None = None
) -> dict:
    """:func:`trajectory_targets` of the pair ``(follower - 1, follower)`` of a canonical run.

    Parameters
    ----------
    canon
        Canonical table of one run.
    follower
        The follower's vehicle number (``>= 2``); its leader is ``follower - 1``.
    window
        Optional ``(t_start_s, t_end_s)``: only these samples (inclusive) form the pair, e.g.
        one oscillation interval of section 4 (the paper's 160 trajectories).

    Returns
    -------
    dict
        As :func:`trajectory_targets` (``time_s`` rebased to the window's start), plus ``run``,
        ``follower`` and ``t_start_s`` (the window's first sample time in the run).
    """
    where = f"{_WHERE}.pair_trajectory_targets"
    for c in ("run", "vehicle", "time_s", "position_m", "speed_mps"):
        if c not in canon.columns:
            raise input_error(where, f"column '{c}'", "missing", "the canonical columns")
    runs = pd.unique(canon["run"].astype(str))
    if len(runs) != 1:
        raise input_error(where, "column 'run'", f"{len(runs)} runs", "exactly one run")
    f = check_count("follower", follower, where, low=2)
    lead = canon[canon["vehicle"] == f - 1]
    foll = canon[canon["vehicle"] == f]
    if lead.empty or foll.empty:
        missing = f - 1 if lead.empty else f
        raise input_error(
            f"run '{runs[0]}'",
            "column 'vehicle'",
            f"no vehicle {missing}",
            f"vehicles {f - 1} and {f}",
        )
    tl = np.asarray(lead["time_s"], dtype=float)
    tf = np.asarray(foll["time_s"], dtype=float)
    if tl.shape != tf.shape or not np.allclose(tl, tf, rtol=0, atol=1e-6):
        raise input_error(
            f"run '{runs[0]}'",
            f"vehicle {f}, column 'time_s'",
            "a different grid",
            f"the grid of vehicle {f - 1}",
        )
    m = np.ones(tl.size, dtype=bool)
    if window is not None:
        try:
            t0, t1 = (float(v) for v in window)
        except (TypeError, ValueError):
            raise input_error(
                where, "argument 'window'", repr(window), "a pair (t_start_s, t_end_s)"
            ) from None
        m = (tl >= t0 - 1e-9) & (tl <= t1 + 1e-9)
        if not (t0 < t1) or m.sum() < 3:
            raise input_error(
                f"run '{runs[0]}'",
                "argument 'window'",
                f"{int(m.sum())} samples in [{t0}, {t1}] s",
                f"t_start_s < t_end_s and >= 3 samples of the record [{tl[0]}, {tl[-1]}] s",
            )
    out = trajectory_targets(
        tl[m],
        lead["position_m"].to_numpy(float)[m],
        lead["speed_mps"].to_numpy(float)[m],
        foll["position_m"].to_numpy(float)[m],
        foll["speed_mps"].to_numpy(float)[m],
    )
    out["run"] = str(runs[0])
    out["follower"] = f
    out["t_start_s"] = float(tl[m][0])
    return out


_TRAJ_KEYS = (
    "time_s",
    "dt_s",
    "leader_position_m",
    "follower_position_m",
    "follower_speed_mps",
    "spacing_m",
    "x0_m",
    "v0_mps",
)


def _check_traj_targets(targets: Any, where: str) -> None:
    if not isinstance(targets, Mapping):
        raise input_error(
            where,
            "argument 'targets'",
            type(targets).__name__,
            "a dict returned by trajectory_targets",
        )
    for key in _TRAJ_KEYS:
        if key not in targets:
            raise input_error(
                where,
                f"key '{key}' of 'targets'",
                "missing",
                "a dict returned by trajectory_targets",
            )


def _check_tau_tilde0(tau_tilde0: Any, where: str) -> str:
    if tau_tilde0 not in ("spacing", "tau"):
        raise input_error(where, "argument 'tau_tilde0'", repr(tau_tilde0), "'spacing' or 'tau'")
    return str(tau_tilde0)


def _simulate_follower(
    targets: Mapping[str, Any],
    params: StochasticNewellParams,
    normals: np.ndarray,
    dt: float,
    tau_tilde0: str,
    threads: int | None,
) -> tuple[np.ndarray, np.ndarray]:
    x, v = simulate_followers_population(
        targets["leader_position_m"],
        params.as_array()[None, :],
        normals,
        dt,
        float(targets["x0_m"]),
        float(targets["v0_mps"]),
        l_veh_m=params.l_veh_m,
        tau_tilde0=tau_tilde0,
        return_speed=True,
        threads=threads,
    )
    return x[0], v[0]


def trajectory_rmpse_runs(spacing_obs_m: Any, spacing_sim_m: Any) -> np.ndarray:
    """Eq. 28 for every run: ``RMPSE_r = (1/M) sqrt(sum_{m=0}^{M} ((d - d_sim,r)/d)^2)``.

    Parameters
    ----------
    spacing_obs_m
        ``(T,)`` observed spacing ``d_n = x_{n-1} - x_n`` (``T = M + 1`` samples), non-zero.
    spacing_sim_m
        ``(R, T)`` (or ``(T,)``) simulated spacings ``x_{n-1} - x_n^sim``.

    Returns
    -------
    numpy.ndarray
        ``(R,)`` RMPSE per run (``1/M`` outside the root, as printed). Their mean is the
        ARMPSE of eq. 29.
    """
    where = f"{_WHERE}.trajectory_rmpse_runs"
    d = np.asarray(spacing_obs_m, dtype=float)
    s = np.atleast_2d(np.asarray(spacing_sim_m, dtype=float))
    if d.ndim != 1 or d.size < 2 or s.ndim != 2 or s.shape[1] != d.size:
        raise input_error(
            where,
            "arguments 'spacing_obs_m', 'spacing_sim_m'",
            f"shapes {d.shape} and {s.shape}",
            "(T,) and (R, T) with T >= 2",
        )
    if not np.isfinite(d).all() or (d == 0).any():
        i = int(np.flatnonzero(~np.isfinite(d) | (d == 0))[0])
        raise input_error(
            where,
            f"sample {i} of 'spacing_obs_m'",
            repr(d[i]),
            "a finite non-zero spacing (eq. 28 divides by it)",
        )
    e = (d[None, :] - s) / d[None, :]
    return np.sqrt(np.sum(e * e, axis=1)) / (d.size - 1)


def calibrate_trajectory(
    targets: Mapping[str, Any],
    *,
    bounds: Mapping[str, tuple[float, float]] | None = None,
    n_runs: int = 200,
    ga: GAConfig | None = None,
    seed: int,
    dt_s: float = 0.1,
    l_veh_m: float = 5.0,
    tau_tilde0: str = "spacing",
    threads: int | None = None,
) -> TrajectoryFit:
    """Calibrate the model on one leader-follower pair by minimising the ARMPSE (eq. 28-29).

    The follower is simulated behind the recorded leader ``n_runs`` times (common random
    numbers ``standard_normals(seed, (n_runs, T - 1))`` shared by every candidate), each run
    scored by eq. 28 (as printed) and the GA minimises their mean, eq. 29. The whole
    population is scored by one fused numba call
    (:func:`wavetime.model.trajectory_armpse_population`).

    Parameters
    ----------
    targets
        From :func:`trajectory_targets` / :func:`pair_trajectory_targets`.
    bounds
        ``{name: (low, high)}`` for every name of :data:`PARAM_NAMES` (``low == high`` fixes a
        parameter); ``None`` -> :data:`DEFAULT_BOUNDS`.
    n_runs
        ``R``, the stochastic runs per candidate (paper: 200).
    ga
        GA settings; ``None`` -> :data:`DEFAULT_TRAJECTORY_GA`.
    seed
        Seed of the common random numbers; the GA uses ``derive_seed(seed, "trajectory-ga")``.
    dt_s
        Simulation step; must equal the targets' sampling step.
    l_veh_m
        Vehicle length (5 m).
    tau_tilde0
        Initial wave travel time of the simulated follower: ``"spacing"`` (default, the wave
        travel time of the recorded initial state, ``(x_{n-1}(0) - v_{n-1}(0) tau - x0)/w``
        clipped) or
        ``"tau"`` (``tau`` clipped, the model's own equilibrium; then ``s0`` is identified by
        the spacing even when ``sigma~ = 0``). See the module docstring.
    threads
        numba threads (``None`` = numba's setting).

    Returns
    -------
    TrajectoryFit
        ``params`` (:class:`~wavetime.model.StochasticNewellParams`), the six values by name
        plus ``w_mps`` and ``tau_tilde_min_s``, ``armpse`` (eq. 29 at the optimum),
        ``rmpse_runs`` ``(R,)`` (eq. 28 per run at the optimum; their mean is ``armpse``), the
        GA bookkeeping ``n_evals, n_generations, n_polish_evals, history, collapsed,
        free_parameters``, and ``n_runs, seed, n_samples``. Pass ``params``, ``n_runs`` and
        ``seed`` to :func:`simulate_trajectory_band` for Fig. 13.
    """
    where = f"{_WHERE}.calibrate_trajectory"
    _check_traj_targets(targets, where)
    seed = check_seed(seed, where)
    n_runs = check_count("n_runs", n_runs, where)
    ga = DEFAULT_TRAJECTORY_GA if ga is None else ga
    if not isinstance(ga, GAConfig):
        raise input_error(where, "argument 'ga'", type(ga).__name__, "a wavetime.ga.GAConfig")
    dt = _check_dt_arg(dt_s, float(targets["dt_s"]), where)
    tau_tilde0 = _check_tau_tilde0(tau_tilde0, where)
    box, free = _parse_bounds(bounds, dt, where)
    xl = np.ascontiguousarray(targets["leader_position_m"], dtype=float)
    xf = np.ascontiguousarray(targets["follower_position_m"], dtype=float)
    x0, v0 = float(targets["x0_m"]), float(targets["v0_mps"])
    normals = standard_normals(seed, (n_runs, xl.size - 1))
    l_veh = float(l_veh_m)

    def objective(pop: np.ndarray) -> np.ndarray:
        return trajectory_armpse_population(
            xl,
            xf,
            _expand(pop, box, free),
            normals,
            dt,
            x0_m=x0,
            v0_mps=v0,
            l_veh_m=l_veh,
            tau_tilde0=tau_tilde0,
            threads=threads,
        )

    res = genetic_algorithm(objective, box[free], ga, derive_seed(seed, "trajectory-ga"))
    if not math.isfinite(res.fun):
        raise input_error(
            where,
            "argument 'bounds'",
            "no feasible candidate found",
            "a box containing parameters with tau_tilde_max >= L_veh tau/(L_veh + s0)",
        )
    best = _expand(res.x[None, :], box, free)[0]
    p = StochasticNewellParams.from_array(best, l_veh_m=l_veh)
    x_sim, _ = _simulate_follower(targets, p, normals, dt, tau_tilde0, threads)
    rmpse_runs = trajectory_rmpse_runs(targets["spacing_m"], xl[None, :] - x_sim)
    named: dict[str, Any] = {**_params_dict(p), **_ga_bookkeeping(res, free)}
    return TrajectoryFit(
        params=p,
        armpse=float(res.fun),
        rmpse_runs=rmpse_runs,
        n_runs=n_runs,
        seed=seed,
        tau_tilde0=tau_tilde0,
        n_samples=int(xl.size),
        **named,
    )


def _quantile_label(q: float) -> str:
    pct = 100.0 * q
    if abs(pct - round(pct)) < 1e-9:
        return f"q{int(round(pct)):02d}"
    return "q" + f"{pct:g}".replace(".", "p")


def simulate_trajectory_band(
    targets: Mapping[str, Any],
    params: Any,
    n_runs: int,
    seed: int,
    dt_s: float = 0.1,
    quantiles: tuple[float, float] = (0.05, 0.95),
    *,
    l_veh_m: float = 5.0,
    tau_tilde0: str = "spacing",
    threads: int | None = None,
) -> pd.DataFrame:
    """Mean and probability band of the simulated spacing and speed of one pair (Fig. 13).

    Simulates the follower ``n_runs`` times behind the recorded leader with
    ``standard_normals(seed, (n_runs, T - 1))`` (the calibration's normals when ``seed`` and
    ``n_runs`` are those of :func:`calibrate_trajectory`).

    Parameters
    ----------
    targets
        From :func:`trajectory_targets`.
    params
        :class:`~wavetime.model.StochasticNewellParams`, a mapping of :data:`PARAM_NAMES` or
        6 values (e.g. ``calibrate_trajectory(...).params``).
    n_runs, seed, dt_s
        Runs, seed of the normals, grid step (must equal the targets' step).
    quantiles
        ``(low, high)`` probabilities of the band (paper: 5 % - 95 %); they name the columns.
    l_veh_m, tau_tilde0, threads
        Vehicle length used when ``params`` is not a StochasticNewellParams; initial wave
        travel time (as in :func:`calibrate_trajectory`; use the calibration's); numba threads.

    Returns
    -------
    pandas.DataFrame
        ``time_s, spacing_obs_m, spacing_sim_mean_m, spacing_q05_m, spacing_q95_m,
        speed_obs_mps, speed_sim_mean_mps, speed_q05_mps, speed_q95_mps`` (``q05/q95`` named
        after ``quantiles``). Simulated speed: the model's ``(x(t) - x(t - tau))/tau``.
    """
    where = f"{_WHERE}.simulate_trajectory_band"
    _check_traj_targets(targets, where)
    seed = check_seed(seed, where)
    n_runs = check_count("n_runs", n_runs, where)
    dt = _check_dt_arg(dt_s, float(targets["dt_s"]), where)
    tau_tilde0 = _check_tau_tilde0(tau_tilde0, where)
    try:
        qlo, qhi = (float(q) for q in quantiles)
    except (TypeError, ValueError):
        raise input_error(
            where, "argument 'quantiles'", repr(quantiles), "a pair (low, high)"
        ) from None
    if not (0.0 <= qlo < qhi <= 1.0):
        raise input_error(where, "argument 'quantiles'", repr(quantiles), "0 <= low < high <= 1")
    p = _as_params(params, float(l_veh_m), where)
    if p.tau_s < dt * (1.0 - 1e-9):
        raise input_error(where, "argument 'params'", f"tau_s = {p.tau_s}", f"tau_s >= dt_s = {dt}")
    xl = np.asarray(targets["leader_position_m"], dtype=float)
    normals = standard_normals(seed, (n_runs, xl.size - 1))
    x_sim, v_sim = _simulate_follower(targets, p, normals, dt, tau_tilde0, threads)
    d_sim = xl[None, :] - x_sim
    lo, hi = _quantile_label(qlo), _quantile_label(qhi)
    return pd.DataFrame(
        {
            "time_s": np.asarray(targets["time_s"], dtype=float),
            "spacing_obs_m": np.asarray(targets["spacing_m"], dtype=float),
            "spacing_sim_mean_m": d_sim.mean(axis=0),
            f"spacing_{lo}_m": np.quantile(d_sim, qlo, axis=0),
            f"spacing_{hi}_m": np.quantile(d_sim, qhi, axis=0),
            "speed_obs_mps": np.asarray(targets["follower_speed_mps"], dtype=float),
            "speed_sim_mean_mps": v_sim.mean(axis=0),
            f"speed_{lo}_mps": np.quantile(v_sim, qlo, axis=0),
            f"speed_{hi}_mps": np.quantile(v_sim, qhi, axis=0),
        }
    )


def armpse_statistics(values: Any) -> pd.DataFrame:
    """Summary statistics of the ARMPSE over trajectories (Fig. 12b).

    Parameters
    ----------
    values
        ARMPSE values (eq. 29), one per trajectory.

    Returns
    -------
    pandas.DataFrame
        One row: ``n, mean, median, std, min, max, q05, q95`` (``std`` with ``ddof = 1``,
        NaN for ``n = 1``; quantiles by linear interpolation).

    Raises
    ------
    WavetimeInputError
        No values, or a value that is not finite and ``>= 0``.
    """
    where = f"{_WHERE}.armpse_statistics"
    v = np.asarray(values, dtype=float).ravel()
    if v.size == 0:
        raise input_error(where, "argument 'values'", "no values", "at least one ARMPSE value")
    bad = ~(np.isfinite(v) & (v >= 0))
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise input_error(where, f"value {i}", repr(v[i]), "a finite ARMPSE >= 0")
    return pd.DataFrame(
        {
            "n": [int(v.size)],
            "mean": [float(v.mean())],
            "median": [float(np.median(v))],
            "std": [float(v.std(ddof=1)) if v.size > 1 else math.nan],
            "min": [float(v.min())],
            "max": [float(v.max())],
            "q05": [float(np.quantile(v, 0.05))],
            "q95": [float(np.quantile(v, 0.95))],
        }
    )
