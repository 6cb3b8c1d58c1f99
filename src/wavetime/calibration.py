"""GA calibrations of the stochastic Newell model: platoon (eq. 27) and trajectories (eq. 28-29).

Two calibrations of the six parameters of Table 3 (``vmax_mps, a_mps2, tau_s, sigma_tilde_s,
s0_m, tau_tilde_max_s``; :data:`wavetime.model.PARAM_NAMES` order) by the generic GA of
:mod:`wavetime.ga` (GA + bounded Nelder-Mead polish):

* **Platoon oscillation (section 6.1, eq. 27, Table 3, Fig. 10).** The model platoon is driven
  by the recorded leader (vehicle 1) and scored by eq. 27 on the followers' speed standard
  deviations and the platoon length (:func:`platoon_targets`, :func:`platoon_rmpse`,
  :func:`calibrate_platoon`, :func:`evaluate_platoon`).
* **Trajectories (section 6.3, eq. 28-29, Figs. 12-13).** One follower simulated behind its
  recorded leader ``R`` times; the spacing RMPSE of each run (eq. 28) averaged over the runs
  (ARMPSE, eq. 29) (:func:`trajectory_targets`, :func:`pair_trajectory_targets`,
  :func:`calibrate_trajectory`, :func:`simulate_trajectory_band`, :func:`armpse_statistics`).

Choices made where the paper is silent or ambiguous (each is tested):

* **Eq. 27 as printed**, ``RMPSE = 1/(2(N-1)) sqrt(sum_{n=2}^{N} ((s_n^sim - s_n^emp)/s_n^emp)^2)
  + 1/2 |(l^sim - l^emp)/l^emp|``: the ``1/(2(N-1))`` is outside the root (as eq. 6/28), the
  sum runs over the ``N - 1`` followers (vehicle 1, the leader, is recorded, not simulated).
* **Speed std ``sigma_vn``** is the standard deviation over *time* (``ddof = 0``) of vehicle
  ``n``'s speed over the evaluation window (the paper's 25-car runs have a leader at constant
  speed, so this is the oscillation amplitude of Fig. 10 a1-c1). Empirical: the recorded
  ``speed_mps``. Simulated: the model's speed (the speed ``(x(k tau) - x((k-1) tau))/tau`` of
  the model step containing the sample: the speed of eq. 17 and of the theorem, eq. 23-26),
  its time std computed per stochastic run and then **averaged over the runs** (the expected
  value of the statistic one empirical run gives).
* **Platoon length ``l_p``** is ``x_1(t) - x_N(t)``: from the leader's reference point to the
  last vehicle's reference point, the canonical table carrying one reference point for all
  vehicles of a run (docs/DESIGN.md; the model's positions are likewise one point per
  vehicle, spacing ``>= L_veh + s0`` at jam). It excludes the last vehicle's own length. The
  paper leaves implicit whether ``l_p`` in eq. 27 is a series or a number (Fig. 10 a2-c2 show
  series); we use its **time mean** over the window (simulated: mean over time and runs).
* **Several runs, one parameter set.** The paper calibrates one parameter set (Table 3) for
  all its platoon runs, so the objective of :func:`calibrate_platoon` is the **mean of eq. 27
  over the runs**.
* **Initial state of the model platoon.** :func:`wavetime.model.simulate_platoon` starts the
  followers at the deterministic Newell equilibrium behind the recorded leader's initial state
  (it has no option for recorded follower positions), so the first seconds are a transient:
  pass ``window=`` to :func:`platoon_targets` to score only later samples (the same window is
  applied to the empirical and the simulated statistics).
* **Trajectory initial state.** The simulated follower starts at its recorded position and
  recorded speed (clipped at 0), by default with ``tau~0`` the wave travel time implied by
  that state (``tau_tilde0="spacing"`` of :func:`wavetime.model.trajectory_armpse_population`;
  the paper computes ``tau~`` from the data, section 3, and this avoids an artificial start
  transient). Consequence: with ``sigma~ = 0`` the congested branch is ``x_{n-1}(t) -
  w tau~0`` (eq. 18) with ``w tau~0`` fixed by the data, so ``s0`` then enters only through ``w`` (the
  noise scale ``w sigma~`` and the clipping bounds) and is weakly identified by eq. 29.
  ``tau_tilde0="tau"`` starts from the model's own equilibrium ``tau~0 = tau`` instead
  (jam spacing ``L_veh + s0`` identified by the spacing).
* **What eq. 29 rewards.** The mean over runs of a per-run error is at least the error of the
  mean trajectory (Jensen), so minimising the ARMPSE tends to push ``sigma~`` to 0 unless the
  clipping of ``tau~`` turns the noise into a useful shift; on the real pairs the optimum
  often has ``sigma~`` near 0 (benchmarks/bench_calibration.py reports the values).
* **Eq. 28 as printed**, ``RMPSE_r = (1/M) sqrt(sum_{m=0}^{M} ((d - d_sim,r)/d)^2)`` over all
  ``M + 1`` samples (``1/M`` outside the root, consistent with :func:`wavetime.newell.rmspe`);
  ``ARMPSE = mean_r RMPSE_r`` (eq. 29). Values therefore shrink like ``1/sqrt(M)`` with the
  record length.
* **Common random numbers.** Within one calibration every candidate is simulated with the
  *same* standard normals (:func:`wavetime.model.standard_normals` seeded by ``seed``; shape
  ``(R, T - 1)`` per trajectory and ``(R, N - 1, T - 1)`` per platoon run, of which the model
  uses one per follower and ``tau`` step, i.e. the first ``tau_steps(...) <= T - 1`` of each
  row), so the objective is a deterministic function of the parameters and the GA compares
  candidates, not noise. The GA's own seed is ``derive_seed(seed, "trajectory-ga")`` /
  ``derive_seed(seed, "platoon-ga")``. :func:`simulate_trajectory_band` and
  :func:`evaluate_platoon` called with the calibration's ``seed`` and ``n_runs`` reuse exactly
  these normals (so they reproduce the calibrated objective value).
* **Bounds and fixed parameters.** ``bounds`` maps every name of :data:`PARAM_NAMES` to
  ``(low, high)``; ``low == high`` fixes that parameter (it is left out of the GA's search
  space). ``tau_s`` must have ``low >= dt_s`` (the model needs ``tau >= dt``; ``tau`` need not
  be a multiple of ``dt``). A candidate with ``tau~max < tau~min = L_veh tau/(L_veh + s0)``
  is infeasible and scores ``+inf`` (not repaired: a repaired candidate would be reported
  with parameters it was not simulated with).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import pandas as pd
from numba import njit

from .errors import input_error
from .ga import GAConfig, genetic_algorithm
from .meta import derive_seed
from .model import (
    PARAM_NAMES,
    Leader,
    StochasticNewellParams,
    platoon_statistics_population,
    simulate_followers_population,
    simulate_platoon,
    standard_normals,
    trajectory_armpse_population,
)

__all__ = [
    "PARAM_NAMES",
    "DEFAULT_BOUNDS",
    "DEFAULT_TRAJECTORY_GA",
    "DEFAULT_PLATOON_GA",
    "platoon_targets",
    "platoon_rmpse",
    "evaluate_platoon",
    "calibrate_platoon",
    "trajectory_targets",
    "pair_trajectory_targets",
    "trajectory_rmpse_runs",
    "calibrate_trajectory",
    "simulate_trajectory_band",
    "armpse_statistics",
]

_WHERE = "wavetime.calibration"
#: Relative tolerance on the constancy of the sampling step.
DT_RTOL = 1e-6
#: Search box used when ``bounds`` is not given (Table 3's values lie inside).
DEFAULT_BOUNDS: dict[str, tuple[float, float]] = {
    "vmax_mps": (10.0, 50.0),
    "a_mps2": (0.1, 4.0),
    "tau_s": (0.2, 3.0),
    "sigma_tilde_s": (0.0, 0.15),
    "s0_m": (0.1, 8.0),
    "tau_tilde_max_s": (0.5, 5.0),
}
#: GA settings of :func:`calibrate_trajectory` when ``ga`` is None (benchmarks/bench_calibration.py).
DEFAULT_TRAJECTORY_GA = GAConfig(pop_size=24, generations=25, polish_evals=300)
#: GA settings of :func:`calibrate_platoon` when ``ga`` is None (benchmarks/bench_calibration.py).
DEFAULT_PLATOON_GA = GAConfig(pop_size=24, generations=25, polish_evals=300)


# =========================================================================== helpers
def _check_seed(seed: Any, where: str) -> int:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise input_error(where, "argument 'seed'", repr(seed), "an integer >= 0")
    return int(seed)


def _check_count(name: str, value: Any, where: str, low: int = 1) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < low:
        raise input_error(where, f"argument '{name}'", repr(value), f"an integer >= {low}")
    return int(value)


def _check_dt_arg(dt_s: Any, data_dt_s: float, where: str) -> float:
    if (
        isinstance(dt_s, bool)
        or not isinstance(dt_s, (int, float, np.floating))
        or not math.isfinite(dt_s)
        or dt_s <= 0
    ):
        raise input_error(where, "argument 'dt_s'", repr(dt_s), "a finite step > 0")
    if abs(float(dt_s) - data_dt_s) > DT_RTOL * data_dt_s:
        raise input_error(
            where,
            "argument 'dt_s'",
            repr(dt_s),
            f"the sampling step of the targets, {data_dt_s} s (the model runs on the data's grid)",
        )
    return float(data_dt_s)


def _grid_step(time_s: np.ndarray, source: str, where: str) -> float:
    """The constant step of ``time_s`` (error naming the first off-grid sample otherwise)."""
    steps = np.diff(time_s)
    if (steps <= 0).any():
        i = int(np.flatnonzero(steps <= 0)[0]) + 1
        raise input_error(
            source,
            f"{where}sample {i} of 'time_s'",
            f"{time_s[i]} after {time_s[i - 1]}",
            "strictly increasing times",
        )
    dt = float(np.median(steps))
    bad = np.abs(steps - dt) > DT_RTOL * dt
    if bad.any():
        i = int(np.flatnonzero(bad)[0]) + 1
        raise input_error(
            source,
            f"{where}sample {i} of 'time_s'",
            f"a step of {steps[i - 1]} s",
            f"the constant step {dt} s",
        )
    return dt


def _parse_bounds(
    bounds: Mapping[str, Any] | None, dt_s: float, where: str
) -> tuple[np.ndarray, np.ndarray]:
    """``(box (6, 2), free (6,) bool)`` from a name -> (low, high) mapping."""
    if bounds is None:
        bounds = DEFAULT_BOUNDS
    if not isinstance(bounds, Mapping):
        raise input_error(
            where,
            "argument 'bounds'",
            type(bounds).__name__,
            f"a mapping of {list(PARAM_NAMES)} to (low, high)",
        )
    unknown = sorted(set(map(str, bounds)) - set(PARAM_NAMES))
    if unknown:
        raise input_error(
            where,
            f"key '{unknown[0]}' of 'bounds'",
            "an unknown parameter",
            f"one of {list(PARAM_NAMES)}",
        )
    box = np.empty((6, 2))
    for j, name in enumerate(PARAM_NAMES):
        if name not in bounds:
            raise input_error(
                where,
                "argument 'bounds'",
                f"no entry for '{name}'",
                f"(low, high) for every one of {list(PARAM_NAMES)} (low == high fixes a parameter)",
            )
        try:
            lo, hi = (float(v) for v in bounds[name])
        except (TypeError, ValueError):
            raise input_error(
                where, f"key '{name}' of 'bounds'", repr(bounds[name]), "a pair (low, high)"
            ) from None
        floor = 0.0 if name == "sigma_tilde_s" else None
        ok = math.isfinite(lo) and math.isfinite(hi) and lo <= hi
        ok = ok and (lo >= 0.0 if floor is not None else lo > 0.0)
        if not ok:
            need = ">= 0" if floor is not None else "> 0"
            raise input_error(
                where,
                f"key '{name}' of 'bounds'",
                repr(bounds[name]),
                f"finite low <= high with low {need}",
            )
        box[j] = lo, hi
    if box[2, 0] < dt_s * (1.0 - 1e-9):
        raise input_error(
            where,
            "key 'tau_s' of 'bounds'",
            f"lower bound {box[2, 0]} s",
            f"a lower bound >= the grid step dt_s = {dt_s} s (the model needs tau >= dt)",
        )
    free = box[:, 1] > box[:, 0]
    if not free.any():
        raise input_error(
            where,
            "argument 'bounds'",
            "every parameter fixed (low == high)",
            "at least one parameter with low < high",
        )
    return box, free


def _expand(pop: np.ndarray, box: np.ndarray, free: np.ndarray) -> np.ndarray:
    """Full ``(P, 6)`` parameter rows from the GA's free coordinates."""
    full = np.tile(box[:, 0], (pop.shape[0], 1))
    full[:, free] = pop
    return np.ascontiguousarray(full)


def _as_params(params: Any, l_veh_m: float, where: str) -> StochasticNewellParams:
    if isinstance(params, StochasticNewellParams):
        return params
    if isinstance(params, Mapping):
        missing = [n for n in PARAM_NAMES if n not in params]
        if missing:
            raise input_error(
                where,
                "argument 'params'",
                f"no entry for '{missing[0]}'",
                f"values for {list(PARAM_NAMES)}",
            )
        return StochasticNewellParams(*(float(params[n]) for n in PARAM_NAMES), l_veh_m=l_veh_m)
    return StochasticNewellParams.from_array(params, l_veh_m=l_veh_m)


def _params_dict(p: StochasticNewellParams) -> dict[str, float]:
    out = {n: float(v) for n, v in zip(PARAM_NAMES, p.as_array())}
    out["w_mps"] = float(p.w_mps)
    out["tau_tilde_min_s"] = float(p.tau_tilde_min_s)
    return out


def _ga_bookkeeping(res: Any, free: np.ndarray) -> dict[str, Any]:
    return {
        "n_evals": int(res.n_evals),
        "n_generations": int(res.n_generations),
        "n_polish_evals": int(res.n_polish_evals),
        "history": np.asarray(res.history, dtype=float).copy(),
        "collapsed": bool(res.collapsed),
        "free_parameters": [n for n, f in zip(PARAM_NAMES, free) if f],
    }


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
    by = {int(k): g for k, g in canon.groupby("vehicle", sort=True)}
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
    seed = _check_seed(seed, where)
    n_runs = _check_count("n_runs", n_runs, where)
    prs = _platoon_runs(runs, n_runs, seed, dt_s, where)
    p = _as_params(params, 5.0, where)
    values, prof, series, ex = _platoon_outputs(prs, p, threads)
    return {
        "objective": float(np.mean(values)),
        "rmpse_per_run": {pr.run: v for pr, v in zip(prs, values)},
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
) -> dict[str, Any]:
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
    dict
        ``params`` (:class:`~wavetime.model.StochasticNewellParams`), the six values by name
        plus ``w_mps`` and ``tau_tilde_min_s``, ``objective`` (mean eq. 27 at the optimum,
        recomputed from full trajectories), ``objective_ga`` (the GA's value from the fused
        kernel; equal to ``objective`` up to rounding), ``rmpse_per_run``, ``std_profile``,
        ``length_series``, ``simulated_example`` (as :func:`evaluate_platoon`), the GA bookkeeping ``n_evals, n_generations,
        n_polish_evals, history, collapsed, free_parameters`` and ``n_runs, seed``.
    """
    where = f"{_WHERE}.calibrate_platoon"
    seed = _check_seed(seed, where)
    n_runs = _check_count("n_runs", n_runs, where)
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
    out: dict[str, Any] = {"params": p, **_params_dict(p)}
    out.update(
        {
            "objective": float(np.mean(values)),
            "objective_ga": float(res.fun),
            "rmpse_per_run": {pr.run: v for pr, v in zip(prs, values)},
            "std_profile": prof,
            "length_series": series,
            "simulated_example": ex,
            **_ga_bookkeeping(res, free),
            "n_runs": n_runs,
            "seed": seed,
        }
    )
    return out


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
    for name, a in zip(names, arrs):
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
    f = _check_count("follower", follower, where, low=2)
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
) -> dict[str, Any]:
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
    dict
        ``params`` (:class:`~wavetime.model.StochasticNewellParams`), the six values by name
        plus ``w_mps`` and ``tau_tilde_min_s``, ``armpse`` (eq. 29 at the optimum),
        ``rmpse_runs`` ``(R,)`` (eq. 28 per run at the optimum; their mean is ``armpse``), the
        GA bookkeeping ``n_evals, n_generations, n_polish_evals, history, collapsed,
        free_parameters``, and ``n_runs, seed, n_samples``. Pass ``params``, ``n_runs`` and
        ``seed`` to :func:`simulate_trajectory_band` for Fig. 13.
    """
    where = f"{_WHERE}.calibrate_trajectory"
    _check_traj_targets(targets, where)
    seed = _check_seed(seed, where)
    n_runs = _check_count("n_runs", n_runs, where)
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
    out: dict[str, Any] = {"params": p, **_params_dict(p)}
    out.update(
        {
            "armpse": float(res.fun),
            "rmpse_runs": rmpse_runs,
            **_ga_bookkeeping(res, free),
            "n_runs": n_runs,
            "seed": seed,
            "tau_tilde0": tau_tilde0,
            "n_samples": int(xl.size),
        }
    )
    return out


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
        6 values (e.g. ``calibrate_trajectory(...)["params"]``).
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
    seed = _check_seed(seed, where)
    n_runs = _check_count("n_runs", n_runs, where)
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
