"""Platoon calibration (section 6.1, eq. 27, Table 3, Fig. 10)."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any, cast

import numpy as np
import pandas as pd
from numba import njit

from ..checks import check_count, check_seed
from ..errors import input_error
from ..ga import GAConfig, genetic_algorithm
from ..meta import derive_seed
from ..model import (
    Leader,
    StochasticNewellParams,
    platoon_statistics_population,
    simulate_platoon,
    standard_normals,
)
from ..model._shared import DT_RTOL
from ..results import PlatoonFit
from ._shared import (
    _WHERE,
    DEFAULT_PLATOON_GA,
    _as_params,
    _check_dt_arg,
    _expand,
    _ga_bookkeeping,
    _grid_step,
    _params_dict,
    _parse_bounds,
)


# =========================================================================== eq. 27
def platoon_targets(canon: pd.DataFrame, *, window: tuple[float, float] | None = None) -> dict:
    """Empirical targets of the platoon calibration (eq. 27) from one canonical run.

    Parameters
    ----------
    canon
        Canonical table of **one** run (docs/DESIGN.md): ``run, vehicle, time_s, position_m,
        speed_mps``, vehicles ``1..N`` (1 = leader, ``N >= 2``) on one constant time grid.
    window
        ``(t_start_s, t_end_s)``: only samples with ``t_start <= t <= t_end`` enter the speed
        std and the mean platoon length (default: the whole record). The simulation always
        runs over the whole record (the model platoon starts at equilibrium, see the module
        docstring), and the same window is applied to its output.

    Returns
    -------
    dict
        ``run`` (str), ``vehicles`` (N,), ``n_vehicles`` N, ``time_s`` (T,), ``dt_s``,
        ``window_s`` (t0, t1), ``window_mask`` (T,) bool, ``position_m`` and ``speed_mps``
        (N, T), ``leader_position_m`` / ``leader_speed_mps`` (T,) (the recorded leader that
        drives the model), ``speed_std_mps`` (N,) the empirical ``sigma_vn^emp`` (time std,
        ``ddof=0``, over the window; index 0 = the leader, which eq. 27 does not use),
        ``platoon_length_m`` (T,) the series ``l_p(t) = x_1(t) - x_N(t)`` (leader's reference
        point to the last vehicle's reference point, one reference point for all vehicles)
        and ``platoon_length_mean_m`` its time mean over the window (the ``l_p^emp`` of
        eq. 27).

    Raises
    ------
    WavetimeInputError
        Missing columns, several runs, vehicles not ``1..N``, grids that differ or are not
        constant, non-finite values, a bad window, a follower with zero speed std or a
        non-positive mean platoon length (eq. 27 divides by them).
    """
    where = f"{_WHERE}.platoon_targets"
    if not isinstance(canon, pd.DataFrame):
        raise input_error(where, "argument 'canon'", type(canon).__name__, "a pandas DataFrame")
    cols = ["run", "vehicle", "time_s", "position_m", "speed_mps"]
    for c in cols:
        if c not in canon.columns:
            raise input_error(where, f"column '{c}'", "missing", f"the canonical columns {cols}")
    runs = pd.unique(canon["run"].astype(str))
    if len(runs) != 1:
        raise input_error(where, "column 'run'", f"{len(runs)} runs", "exactly one run")
    run = str(runs[0])
    src = f"run '{run}'"
    veh = np.asarray(canon["vehicle"], dtype=np.int64)
    vehicles = np.unique(veh)
    n = vehicles.size
    if n < 2 or not np.array_equal(vehicles, np.arange(1, n + 1)):
        raise input_error(
            src,
            "column 'vehicle'",
            repr(vehicles.tolist()[:10]),
            "vehicles 1..N without holes, N >= 2 (1 = leader)",
        )
    for c in ("time_s", "position_m", "speed_mps"):
        v = np.asarray(canon[c], dtype=float)
        if not np.isfinite(v).all():
            i = int(np.flatnonzero(~np.isfinite(v))[0])
            raise input_error(src, f"row {i}, column '{c}'", repr(v[i]), "a finite number")
    by = {int(cast(Any, k)): g for k, g in canon.groupby("vehicle", sort=True)}
    t = np.asarray(by[1]["time_s"], dtype=float)
    if t.size < 3:
        raise input_error(src, "vehicle 1", f"{t.size} samples", "at least 3 samples")
    dt = _grid_step(t, src, "vehicle 1, ")
    pos = np.empty((n, t.size))
    spd = np.empty((n, t.size))
    for k in range(1, n + 1):
        g = by[k]
        tk = np.asarray(g["time_s"], dtype=float)
        if tk.shape != t.shape or np.abs(tk - t).max() > DT_RTOL * dt * max(1.0, t.size):
            raise input_error(
                src,
                f"vehicle {k}, column 'time_s'",
                f"{tk.size} samples from {tk[0] if tk.size else 'none'}",
                f"the leader's grid ({t.size} samples from {t[0]} s, step {dt} s)",
            )
        pos[k - 1] = np.asarray(g["position_m"], dtype=float)
        spd[k - 1] = np.asarray(g["speed_mps"], dtype=float)
    if window is None:
        t0, t1 = float(t[0]), float(t[-1])
    else:
        try:
            t0, t1 = (float(v) for v in window)
        except (TypeError, ValueError):
            raise input_error(
                where, "argument 'window'", repr(window), "a pair (t_start_s, t_end_s)"
            ) from None
        if not (math.isfinite(t0) and math.isfinite(t1) and t0 < t1):
            raise input_error(
                where, "argument 'window'", repr(window), "finite t_start_s < t_end_s"
            )
    tol = 1e-9 * max(1.0, abs(t[-1]))
    mask = (t >= t0 - tol) & (t <= t1 + tol)
    if mask.sum() < 2:
        raise input_error(
            src,
            "argument 'window'",
            f"{int(mask.sum())} samples in [{t0}, {t1}] s",
            f"at least 2 samples of the record [{t[0]}, {t[-1]}] s",
        )
    std = spd[:, mask].std(axis=1)
    zero = np.flatnonzero(std[1:] <= 0.0)
    if zero.size:
        k = int(zero[0]) + 2
        raise input_error(
            src,
            f"vehicle {k}, column 'speed_mps'",
            "a constant speed in the window",
            "a speed that varies (eq. 27 divides by its standard deviation)",
        )
    length = pos[0] - pos[-1]
    mean_len = float(length[mask].mean())
    if not mean_len > 0:
        raise input_error(
            src,
            "column 'position_m'",
            f"mean platoon length {mean_len} m",
            f"a positive x_1 - x_{n} (leader ahead of the last vehicle)",
        )
    return {
        "run": run,
        "vehicles": vehicles,
        "n_vehicles": int(n),
        "time_s": t - t[0],
        "dt_s": dt,
        "window_s": (t0, t1),
        "window_mask": mask,
        "position_m": pos,
        "speed_mps": spd,
        "leader_position_m": pos[0].copy(),
        "leader_speed_mps": spd[0].copy(),
        "speed_std_mps": std,
        "platoon_length_m": length,
        "platoon_length_mean_m": mean_len,
    }


def platoon_rmpse(sim_std: Any, emp_std: Any, sim_length: float, emp_length: float) -> float:
    """Eq. 27 as printed: speed-std and platoon-length errors of a simulated platoon.

    ``RMPSE = 1/(2(N-1)) sqrt(sum_{n=2}^{N} ((s_n^sim - s_n^emp)/s_n^emp)^2)
    + 1/2 |(l^sim - l^emp)/l^emp|``

    Parameters
    ----------
    sim_std, emp_std
        ``(N,)`` speed standard deviations of vehicles ``1..N`` (index 0 = the leader, which
        the sum ``n = 2..N`` leaves out), simulated and empirical (m/s).
    sim_length, emp_length
        Platoon lengths ``l_p`` (m); the calibration passes their time means (module
        docstring).

    Returns
    -------
    float
        The eq. 27 value (dimensionless); ``inf`` if a simulated value is not finite.

    Raises
    ------
    WavetimeInputError
        Shapes differ or ``N < 2``; an empirical follower std or the empirical length is not
        finite and positive.
    """
    where = f"{_WHERE}.platoon_rmpse"
    s = np.asarray(sim_std, dtype=float)
    e = np.asarray(emp_std, dtype=float)
    if s.ndim != 1 or s.shape != e.shape or s.size < 2:
        raise input_error(
            where,
            "arguments 'sim_std', 'emp_std'",
            f"shapes {s.shape} and {e.shape}",
            "two 1-D arrays of the same length N >= 2 (vehicles 1..N)",
        )
    bad = ~(np.isfinite(e[1:]) & (e[1:] > 0))
    if bad.any():
        k = int(np.flatnonzero(bad)[0]) + 2
        raise input_error(
            where,
            f"vehicle {k} of 'emp_std'",
            repr(e[k - 1]),
            "a finite standard deviation > 0 (eq. 27 divides by it)",
        )
    le = float(emp_length)
    if not (math.isfinite(le) and le > 0):
        raise input_error(where, "argument 'emp_length'", repr(emp_length), "a finite length > 0")
    ls = float(sim_length)
    if not (np.isfinite(s[1:]).all() and math.isfinite(ls)):
        return math.inf
    rel = (s[1:] - e[1:]) / e[1:]
    n_f = s.size - 1
    return float(math.sqrt(float(np.dot(rel, rel))) / (2.0 * n_f) + 0.5 * abs((ls - le) / le))


_PLATOON_KEYS = (
    "run",
    "n_vehicles",
    "time_s",
    "dt_s",
    "window_mask",
    "leader_position_m",
    "speed_std_mps",
    "platoon_length_m",
    "platoon_length_mean_m",
)


@njit(cache=True)
def _window_stats(speed, position, i0, i1):
    """Mean over runs of each vehicle's time std (ddof 0) on ``[i0, i1)``; mean length there."""
    n_r, n_v, _ = speed.shape
    m = i1 - i0
    std = np.zeros(n_v)
    tot_len = 0.0
    for r in range(n_r):
        for n in range(n_v):
            acc = 0.0
            for i in range(i0, i1):
                acc += speed[r, n, i]
            mean = acc / m
            acc2 = 0.0
            for i in range(i0, i1):
                e = speed[r, n, i] - mean
                acc2 += e * e
            std[n] += math.sqrt(acc2 / m)
        for i in range(i0, i1):
            tot_len += position[r, 0, i] - position[r, n_v - 1, i]
    return std / n_r, tot_len / (n_r * m)


class _PlatoonRun:
    """One run's targets with its leader and its common random numbers."""

    def __init__(
        self, targets: Mapping[str, Any], k: int, n_runs: int, seed: int, dt_s: float, where: str
    ) -> None:
        if not isinstance(targets, Mapping):
            raise input_error(
                where, f"runs[{k}]", type(targets).__name__, "a dict returned by platoon_targets"
            )
        for key in _PLATOON_KEYS:
            if key not in targets:
                raise input_error(
                    where,
                    f"key '{key}' of runs[{k}]",
                    "missing",
                    "a dict returned by platoon_targets",
                )
        self.targets = targets
        self.run = str(targets["run"])
        self.dt = _check_dt_arg(dt_s, float(targets["dt_s"]), where)
        self.time = np.asarray(targets["time_s"], dtype=float)
        self.mask = np.asarray(targets["window_mask"], dtype=bool)
        idx = np.flatnonzero(self.mask)
        if idx.size < 2 or self.mask.shape != self.time.shape or idx[-1] - idx[0] + 1 != idx.size:
            raise input_error(
                where,
                f"key 'window_mask' of runs[{k}]",
                f"{idx.size} samples",
                "a contiguous window of >= 2 samples on the run's grid",
            )
        self.i0, self.i1 = int(idx[0]), int(idx[-1]) + 1
        self.n_f = int(targets["n_vehicles"]) - 1
        self.leader = Leader.recorded(
            self.time, np.asarray(targets["leader_position_m"], dtype=float)
        )
        self.n_t = self.time.size
        self.emp_std = np.asarray(targets["speed_std_mps"], dtype=float)
        self.emp_len = float(targets["platoon_length_mean_m"])
        self.n_runs = n_runs
        self.normals = standard_normals(
            derive_seed(seed, "platoon-normals", k), (n_runs, self.n_f, self.n_t - 1)
        )

    def simulate(self, p: StochasticNewellParams, threads: int | None):
        return simulate_platoon(
            self.leader,
            self.n_f,
            p,
            n_runs=self.n_runs,
            seed=0,
            dt_s=self.dt,
            common_normals=self.normals,
            threads=threads,
        )

    def window_statistics(self, sim: Any) -> tuple[np.ndarray, float]:
        """``(std (N,), window-mean length)``: per-run time std (ddof 0) averaged over runs."""
        return _window_stats(sim.speed_mps, sim.position_m, self.i0, self.i1)

    def statistics(self, sim: Any) -> tuple[np.ndarray, np.ndarray, float]:
        """``(std (N,), mean length series (T,), window-mean length)`` of a simulation."""
        std, mean_len = self.window_statistics(sim)
        return std, sim.platoon_length_m().mean(axis=0), mean_len

    def score_population(self, full: np.ndarray, l_veh_m: float, threads: int | None) -> np.ndarray:
        """Eq. 27 of every candidate row (P, 6), by the fused kernel (no trajectories kept).

        The simulation is cut at the window's end (the model is causal, so the samples inside
        the window are those of the full-length simulation) and scored from its start.
        """
        std, length = platoon_statistics_population(
            self.leader,
            full,
            self.normals,
            dt_s=self.dt,
            duration_s=(self.i1 - 1) * self.dt,
            t_from_s=self.i0 * self.dt,
            l_veh_m=l_veh_m,
            threads=threads,
        )
        return np.array(
            [
                platoon_rmpse(std[i], self.emp_std, length[i], self.emp_len)
                for i in range(full.shape[0])
            ]
        )


def _platoon_runs(
    runs: Sequence[Mapping[str, Any]], n_runs: int, seed: int, dt_s: float, where: str
) -> list[_PlatoonRun]:
    if isinstance(runs, Mapping) or not isinstance(runs, Sequence) or len(runs) == 0:
        raise input_error(
            where,
            "argument 'runs'",
            type(runs).__name__,
            "a non-empty sequence of platoon_targets dicts",
        )
    return [_PlatoonRun(r, k, n_runs, seed, dt_s, where) for k, r in enumerate(runs)]


def _platoon_outputs(
    prs: list[_PlatoonRun], p: StochasticNewellParams, threads: int | None
) -> tuple[list[float], pd.DataFrame, pd.DataFrame, pd.DataFrame]:
    values, profiles, series, examples = [], [], [], []
    for pr in prs:
        sim = pr.simulate(p, threads)
        std, len_series, mean_len = pr.statistics(sim)
        values.append(platoon_rmpse(std, pr.emp_std, mean_len, pr.emp_len))
        n = pr.n_f + 1
        profiles.append(
            pd.DataFrame(
                {
                    "run": pd.array([pr.run] * n, dtype="string"),
                    "vehicle": np.arange(1, n + 1, dtype=np.int64),
                    "speed_std_emp_mps": pr.emp_std,
                    "speed_std_sim_mps": std,
                }
            )
        )
        lengths = sim.platoon_length_m()
        series.append(
            pd.DataFrame(
                {
                    "run": pd.array([pr.run] * pr.n_t, dtype="string"),
                    "time_s": pr.time,
                    "in_window": pr.mask,
                    "platoon_length_emp_m": np.asarray(pr.targets["platoon_length_m"], dtype=float),
                    "platoon_length_sim_mean_m": len_series,
                    "platoon_length_sim_q05_m": np.quantile(lengths, 0.05, axis=0),
                    "platoon_length_sim_q95_m": np.quantile(lengths, 0.95, axis=0),
                }
            )
        )
        ex = pd.DataFrame(
            {
                "run": pd.array([pr.run] * (n * pr.n_t), dtype="string"),
                "vehicle": np.repeat(np.arange(1, n + 1, dtype=np.int64), pr.n_t),
                "time_s": np.tile(pr.time, n),
                "position_m": sim.position_m[0].reshape(-1),
                "speed_mps": sim.speed_mps[0].reshape(-1),
            }
        )
        examples.append(ex)
    return (
        values,
        pd.concat(profiles, ignore_index=True),
        pd.concat(series, ignore_index=True),
        pd.concat(examples, ignore_index=True),
    )


def evaluate_platoon(
    runs: Sequence[Mapping[str, Any]],
    params: Any,
    *,
    n_runs: int,
    seed: int,
    dt_s: float = 0.1,
    threads: int | None = None,
) -> dict[str, Any]:
    """Eq. 27 of one parameter set on platoon runs, with the data behind Fig. 10.

    Parameters
    ----------
    runs
        Targets from :func:`platoon_targets`, one per run.
    params
        :class:`~wavetime.model.StochasticNewellParams`, a mapping of :data:`PARAM_NAMES`, or
        6 values in that order (e.g. ``StochasticNewellParams.from_paper_table3()``).
    n_runs, seed, dt_s, threads
        As in :func:`calibrate_platoon`; the same ``seed`` and ``n_runs`` give the same common
        random numbers, so this reproduces the calibrated objective.

    Returns
    -------
    dict
        ``objective`` (mean over runs of eq. 27), ``rmpse_per_run`` ({run: eq. 27}),
        ``std_profile`` (DataFrame ``run, vehicle, speed_std_emp_mps, speed_std_sim_mps``;
        Fig. 10 a1-c1), ``length_series`` (``run, time_s, in_window, platoon_length_emp_m,
        platoon_length_sim_mean_m, platoon_length_sim_q05_m, platoon_length_sim_q95_m``;
        Fig. 10 a2-c2) and ``simulated_example`` (canonical table of stochastic run 0, for the
        spatiotemporal diagram of Fig. 10 a3-c3).
    """
    where = f"{_WHERE}.evaluate_platoon"
    seed = check_seed(seed, where)
    n_runs = check_count("n_runs", n_runs, where)
    prs = _platoon_runs(runs, n_runs, seed, dt_s, where)
    p = _as_params(params, 5.0, where)
    values, prof, series, ex = _platoon_outputs(prs, p, threads)
    return {
        "objective": float(np.mean(values)),
        "rmpse_per_run": {pr.run: v for pr, v in zip(prs, values, strict=True)},
        "std_profile": prof,
        "length_series": series,
        "simulated_example": ex,
    }


def calibrate_platoon(
    runs: Sequence[Mapping[str, Any]],
    *,
    bounds: Mapping[str, tuple[float, float]] | None = None,
    n_runs: int,
    ga: GAConfig | None = None,
    seed: int,
    dt_s: float = 0.1,
    l_veh_m: float = 5.0,
    threads: int | None = None,
) -> PlatoonFit:
    """Calibrate one parameter set on platoon runs by minimising eq. 27 (section 6.1, Table 3).

    Every candidate drives, for each run, ``N - 1`` model followers behind the recorded leader
    (vehicle 1) with :func:`wavetime.model.simulate_platoon` (followers start at the Newell
    equilibrium behind the leader's initial state: the model API has no recorded initial
    follower state) over ``n_runs`` stochastic replications; its score is eq. 27 on the mean
    per-run speed std of each follower and the mean platoon length (over the window of the
    targets), averaged over the runs (module docstring). The replications use common random
    numbers (run ``k`` of the targets: ``standard_normals(derive_seed(seed, "platoon-normals",
    k), (n_runs, N - 1, T - 1))``) shared by all candidates. The whole population is scored
    per run by one fused numba call (:func:`wavetime.model.platoon_statistics_population`,
    parallel over candidates; the simulation is cut at the window's end). The outputs at the
    optimum are recomputed from full :func:`~wavetime.model.simulate_platoon` trajectories
    (:func:`evaluate_platoon`), which reproduces the GA's value.

    Parameters
    ----------
    runs
        Targets from :func:`platoon_targets`, one per run (one parameter set for all).
    bounds
        ``{name: (low, high)}`` for every name of :data:`PARAM_NAMES` (``low == high`` fixes a
        parameter); ``None`` -> :data:`DEFAULT_BOUNDS`.
    n_runs
        Stochastic replications per candidate.
    ga
        GA settings; ``None`` -> :data:`DEFAULT_PLATOON_GA`.
    seed
        Seed of the common random numbers; the GA uses ``derive_seed(seed, "platoon-ga")``.
    dt_s
        Simulation step; must equal the targets' sampling step.
    l_veh_m
        Vehicle length ``L_veh`` (5 m in the paper).
    threads
        numba threads for the simulations (``None`` = numba's setting).

    Returns
    -------
    PlatoonFit
        ``params`` (:class:`~wavetime.model.StochasticNewellParams`), the six values by name
        plus ``w_mps`` and ``tau_tilde_min_s``, ``objective`` (mean eq. 27 at the optimum,
        recomputed from full trajectories), ``objective_ga`` (the GA's value from the fused
        kernel; equal to ``objective`` up to rounding), ``rmpse_per_run``, ``std_profile``,
        ``length_series``, ``simulated_example`` (as :func:`evaluate_platoon`), the GA
        bookkeeping ``n_evals, n_generations, n_polish_evals, history, collapsed,
        free_parameters`` and ``n_runs, seed``.
    """
    where = f"{_WHERE}.calibrate_platoon"
    seed = check_seed(seed, where)
    n_runs = check_count("n_runs", n_runs, where)
    ga = DEFAULT_PLATOON_GA if ga is None else ga
    if not isinstance(ga, GAConfig):
        raise input_error(where, "argument 'ga'", type(ga).__name__, "a wavetime.ga.GAConfig")
    prs = _platoon_runs(runs, n_runs, seed, dt_s, where)
    dt = prs[0].dt
    box, free = _parse_bounds(bounds, dt, where)
    l_veh = float(l_veh_m)

    def objective(pop: np.ndarray) -> np.ndarray:
        full = _expand(pop, box, free)
        return np.mean([pr.score_population(full, l_veh, threads) for pr in prs], axis=0)

    res = genetic_algorithm(objective, box[free], ga, derive_seed(seed, "platoon-ga"))
    if not math.isfinite(res.fun):
        raise input_error(
            where,
            "argument 'bounds'",
            "no feasible candidate found",
            "a box containing parameters with tau_tilde_max >= L_veh tau/(L_veh + s0)",
        )
    best = _expand(res.x[None, :], box, free)[0]
    p = StochasticNewellParams.from_array(best, l_veh_m=l_veh)
    values, prof, series, ex = _platoon_outputs(prs, p, threads)
    named: dict[str, Any] = {**_params_dict(p), **_ga_bookkeeping(res, free)}
    return PlatoonFit(
        params=p,
        objective=float(np.mean(values)),
        objective_ga=float(res.fun),
        rmpse_per_run={pr.run: v for pr, v in zip(prs, values, strict=True)},
        std_profile=prof,
        length_series=series,
        simulated_example=ex,
        n_runs=n_runs,
        seed=seed,
        **named,
    )
