"""The platoon simulation (eq. 17-20): the leader, simulate_platoon and its result."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import pandas as pd

from ..checks import check_seed
from ..errors import input_error
from ._shared import _WHERE, _check_dt, _n_steps
from .params import StochasticNewellParams


# =========================================================================== leader
@dataclass(frozen=True, eq=False)
class Leader:
    """The platoon leader (vehicle 0): constant speed, recorded positions, or a speed profile.

    Build with :meth:`constant`, :meth:`recorded` or :meth:`profile`; :meth:`on_grid` samples
    it on the simulation grid.
    """

    kind: str
    time_s: np.ndarray = field(repr=False)
    values: np.ndarray = field(repr=False)
    speed0_mps: float = 0.0

    @classmethod
    def constant(cls, speed_mps: float, duration_s: float) -> Leader:
        """Leader at constant ``speed_mps`` from ``x = 0`` for ``duration_s`` seconds."""
        where = f"{_WHERE}.Leader.constant"
        if not (math.isfinite(speed_mps) and speed_mps >= 0):
            raise input_error(where, "argument 'speed_mps'", repr(speed_mps), "a finite speed >= 0")
        if not (math.isfinite(duration_s) and duration_s > 0):
            raise input_error(
                where, "argument 'duration_s'", repr(duration_s), "a finite duration > 0"
            )
        return cls(
            "constant",
            np.array([0.0, float(duration_s)]),
            np.array([float(speed_mps)] * 2),
            float(speed_mps),
        )

    @classmethod
    def recorded(cls, time_s: Any, position_m: Any) -> Leader:
        """Leader following recorded positions (resampled linearly onto the grid from t[0])."""
        where = f"{_WHERE}.Leader.recorded"
        t = np.asarray(time_s, dtype=float)
        x = np.asarray(position_m, dtype=float)
        if t.ndim != 1 or x.shape != t.shape or t.size < 2:
            raise input_error(
                where,
                "arguments 'time_s', 'position_m'",
                f"shapes {t.shape} and {x.shape}",
                "two 1-D arrays of >= 2 samples",
            )
        bad = ~(np.isfinite(t) & np.isfinite(x))
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise input_error(
                where, f"sample {i}", f"time {t[i]}, position {x[i]}", "finite values"
            )
        if (np.diff(t) <= 0).any():
            i = int(np.flatnonzero(np.diff(t) <= 0)[0]) + 1
            raise input_error(
                where,
                f"sample {i} of 'time_s'",
                f"{t[i]} after {t[i - 1]}",
                "strictly increasing times",
            )
        t = t - t[0]
        v0 = float((x[1] - x[0]) / (t[1] - t[0]))
        return cls("recorded", t, x.copy(), v0)

    @classmethod
    def profile(cls, time_s: Any, speed_mps: Any) -> Leader:
        """Leader driving a speed profile from ``x = 0``.

        ``speed_mps`` is an array on ``time_s`` or a callable ``f(time_s) -> speeds``; the
        speed is interpolated linearly onto the grid and integrated by the trapezoid rule.
        """
        where = f"{_WHERE}.Leader.profile"
        t = np.asarray(time_s, dtype=float)
        if t.ndim != 1 or t.size < 2 or not np.isfinite(t).all() or (np.diff(t) <= 0).any():
            raise input_error(
                where,
                "argument 'time_s'",
                f"shape {t.shape}",
                "a 1-D array of >= 2 finite, strictly increasing times",
            )
        s = np.asarray(speed_mps(t) if callable(speed_mps) else speed_mps, dtype=float)
        if s.shape != t.shape:
            raise input_error(where, "argument 'speed_mps'", f"shape {s.shape}", f"shape {t.shape}")
        bad = ~np.isfinite(s) | (s < 0)
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise input_error(
                where, f"sample {i} of 'speed_mps'", repr(s[i]), "a finite speed >= 0"
            )
        return cls("profile", t - t[0], s.copy(), float(s[0]))

    @property
    def duration_s(self) -> float:
        """Length of the leader's record (s)."""
        return float(self.time_s[-1])

    def on_grid(self, dt_s: float, n_t: int) -> tuple[np.ndarray, np.ndarray]:
        """Positions and speeds of the leader on ``t = k dt``, ``k = 0..n_t-1``."""
        t = np.arange(n_t) * dt_s
        if self.kind == "constant":
            v = np.full(n_t, self.values[0])
            return v * t, v
        if self.kind == "profile":
            v = np.interp(t, self.time_s, self.values)
            x = np.concatenate([[0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * dt_s)])
            return x, v
        x = np.interp(t, self.time_s, self.values)
        v = np.empty(n_t)
        v[1:] = np.diff(x) / dt_s
        v[0] = v[1] if n_t > 1 else self.speed0_mps
        return x, v


def _as_leader(leader: Any, dt_s: float, duration_s: float | None) -> Leader:
    where = f"{_WHERE}.simulate_platoon"
    if isinstance(leader, Leader):
        return leader
    if isinstance(leader, (int, float, np.floating, np.integer)) and not isinstance(leader, bool):
        if duration_s is None:
            raise input_error(
                where,
                "argument 'duration_s'",
                "None",
                "a duration when 'leader' is a constant speed",
            )
        return Leader.constant(float(leader), float(duration_s))
    if callable(leader):
        if duration_s is None:
            raise input_error(
                where,
                "argument 'duration_s'",
                "None",
                "a duration when 'leader' is a speed-profile callable",
            )
        t = np.arange(int(round(duration_s / dt_s)) + 1) * dt_s
        return Leader.profile(t, leader)
    arr = np.asarray(leader, dtype=float)
    if arr.ndim == 1:
        return Leader.recorded(np.arange(arr.size) * dt_s, arr)
    raise input_error(
        where,
        "argument 'leader'",
        f"{type(leader).__name__} {getattr(arr, 'shape', '')}",
        "a Leader, a constant speed (float), a 1-D array of positions on the dt grid, "
        "or a speed-profile callable",
    )


# =========================================================================== platoon
@dataclass(frozen=True, eq=False)
class PlatoonSimulation:
    """Result of :func:`simulate_platoon`; vehicle index 0 is the leader.

    Attributes
    ----------
    time_s
        ``(T,)`` time grid ``k dt``.
    position_m
        ``(R, N+1, T)`` positions.
    speed_mps
        ``(R, N+1, T)`` speeds (followers: the model's ``v = (x(t) - x(t-tau))/tau``).
    tau_tilde_s
        ``(R, N, T)`` wave travel times of the followers 1..N.
    params
        The model parameters.
    dt_s
        The grid step.
    n_tau_steps
        Number ``K`` of model steps of length ``tau`` behind the dt samples.
    """

    time_s: np.ndarray
    position_m: np.ndarray
    speed_mps: np.ndarray
    tau_tilde_s: np.ndarray
    params: StochasticNewellParams
    dt_s: float
    n_tau_steps: int = 0

    def spacing_m(self) -> np.ndarray:
        """``(R, N, T)`` spacings ``x_{n-1} - x_n`` of followers 1..N."""
        return self.position_m[:, :-1, :] - self.position_m[:, 1:, :]

    def platoon_length_m(self) -> np.ndarray:
        """``(R, T)`` platoon length ``x_0 - x_N`` (leader front to last front)."""
        return self.position_m[:, 0, :] - self.position_m[:, -1, :]

    def to_frame(self, run_prefix: str = "sim") -> pd.DataFrame:
        """The canonical trajectory table (docs/DESIGN.md).

        Columns ``run, vehicle (1 = leader), time_s, position_m, speed_mps``, sorted by run,
        vehicle, time; runs named ``{run_prefix}{r:04d}``.
        """
        r, n, t = self.position_m.shape
        runs = np.array([f"{run_prefix}{i:04d}" for i in range(r)], dtype=object)
        return pd.DataFrame(
            {
                "run": pd.array(np.repeat(runs, n * t), dtype="string"),
                "vehicle": np.tile(np.repeat(np.arange(1, n + 1, dtype=np.int64), t), r),
                "time_s": np.tile(self.time_s, r * n),
                "position_m": self.position_m.reshape(-1),
                "speed_mps": self.speed_mps.reshape(-1),
            }
        )


def simulate_platoon(
    leader: Any,
    n_followers: int,
    params: StochasticNewellParams,
    *,
    n_runs: int,
    seed: int,
    dt_s: float = 0.1,
    duration_s: float | None = None,
    initial: str = "equilibrium",
    common_normals: np.ndarray | None = None,
    threads: int | None = None,
    tau_process: Any = None,
) -> PlatoonSimulation:
    """Simulate a platoon behind a leader with the stochastic Newell model (eq. 17-20).

    Parameters
    ----------
    leader
        A :class:`Leader`; or a float (constant speed, m/s; needs ``duration_s``); a 1-D array
        of leader positions on the ``dt_s`` grid (recorded); or a callable ``f(time_s) ->
        speed_mps`` (profile; needs ``duration_s``).
    n_followers
        Number ``N >= 1`` of followers (the platoon has ``N + 1`` vehicles, 0 = leader).
    params
        Model parameters.
    n_runs
        Number ``R`` of independent runs (vectorised, ``prange`` over runs).
    seed
        Seed of the normals when ``common_normals`` is None: ``standard_normals(seed, (R, N,
        K))``, one numpy stream per run.
    dt_s
        Output/grid step (s); ``tau >= dt`` is required. The model steps by ``tau`` and the
        samples are interpolated (module doc).
    duration_s
        Simulated duration; defaults to the leader's record. ``T = round(duration/dt) + 1``.
    initial
        ``"equilibrium"`` (Newell equilibrium behind the leader: spacing ``v0 tau + w tau~0``,
        ``tau~0 = tau``, speeds ``v0``) or ``"jam"`` (spacing ``w tau~0``, at rest).
    common_normals
        Optional ``(R, N, >= K)`` standard normals used instead of the seeded ones (common
        random numbers across parameter candidates), ``K = tau_steps(duration_s, tau, dt_s)``:
        ``eps_n(k tau) = tau sigma~ common_normals[r, n-1, k]`` (eq. 19). The seeded run equals
        ``common_normals = standard_normals(seed, (R, N, K))``.
    threads
        Number of numba threads for this call (``None`` = numba's current setting).
    tau_process
        ``None`` (the paper's eq. 19) or a :class:`~wavetime.model.TauProcess`; a linear member
        (``iou``, ``ou``, ``ouf``) runs :func:`~wavetime.model.simulate_chain` from the same
        initial state (tau~_0 = the process mean, or ``tau~0`` of the params for ``iou``),
        drawing ``standard_normals(seed, chain_normals_shape(R, N, K, tau_process))``;
        ``common_normals`` must then have that shape.

    Returns
    -------
    PlatoonSimulation
        ``time_s (T,)``, ``position_m (R, N+1, T)``, ``speed_mps (R, N+1, T)``,
        ``tau_tilde_s (R, N, T)``.
    """
    where = f"{_WHERE}.simulate_platoon"
    if not isinstance(params, StochasticNewellParams):
        raise input_error(
            where, "argument 'params'", type(params).__name__, "StochasticNewellParams"
        )
    _check_dt(dt_s, params.tau_s, where)
    for name, val in (("n_followers", n_followers), ("n_runs", n_runs)):
        if isinstance(val, bool) or not isinstance(val, (int, np.integer)) or val < 1:
            raise input_error(where, f"argument '{name}'", repr(val), "an integer >= 1")
    if initial not in ("equilibrium", "jam"):
        raise input_error(where, "argument 'initial'", repr(initial), "'equilibrium' or 'jam'")
    ld = _as_leader(leader, dt_s, duration_s)
    dur = ld.duration_s if duration_s is None else float(duration_s)
    if not (math.isfinite(dur) and dur > 0):
        raise input_error(where, "argument 'duration_s'", repr(duration_s), "a finite duration > 0")
    if ld.kind != "constant" and dur > ld.duration_s + 1e-9:
        raise input_error(
            where,
            "argument 'duration_s'",
            repr(duration_s),
            f"at most the leader's record length {ld.duration_s} s",
        )
    n_t = int(round(dur / dt_s)) + 1
    if n_t < 2:
        raise input_error(
            where, "argument 'duration_s'", repr(dur), f"at least one step dt_s = {dt_s}"
        )
    n_runs = int(n_runs)
    n_f = int(n_followers)

    p = params
    n_k = _n_steps((n_t - 1) * dt_s, p.tau_s)
    check_seed(seed, _WHERE)
    if tau_process is not None and not tau_process.linear:
        tau_process = None  # the walk: the paper's eq. 19
    if common_normals is not None and tau_process is None:
        normals = np.ascontiguousarray(common_normals, dtype=float)
        if (
            normals.ndim != 3
            or normals.shape[0] != n_runs
            or normals.shape[1] != n_f
            or normals.shape[2] < n_k
        ):
            raise input_error(
                where,
                "argument 'common_normals'",
                f"shape {normals.shape}",
                f"shape ({n_runs}, {n_f}, >= {n_k}) (one normal per follower and "
                "tau step, see tau_steps)",
            )
        if not np.isfinite(normals[:, :, :n_k]).all():
            raise input_error(
                where, "argument 'common_normals'", "non-finite values", "finite normals"
            )
    return _platoon_chain(
        ld, n_f, p, n_runs, seed, dt_s, n_t, initial, common_normals, threads, tau_process
    )


def _platoon_chain(
    ld: Leader,
    n_f: int,
    p: StochasticNewellParams,
    n_runs: int,
    seed: int,
    dt_s: float,
    n_t: int,
    initial: str,
    common_normals: np.ndarray | None,
    threads: int | None,
    process: Any,
) -> PlatoonSimulation:
    """:func:`simulate_platoon` as the chain (:func:`~wavetime.model.simulate_chain`) from the
    platoon's initial state: the walk of eq. 19 (``process`` None, tau~_0 = ``tau~0`` of the
    params) or a linear tau~ process (tau~_0 = its mean, or ``tau~0`` for ``iou``)."""
    from .chain import simulate_chain  # cycle: chain imports PlatoonSimulation from this module

    xl, vl = ld.on_grid(dt_s, n_t)
    v0 = ld.speed0_mps if ld.kind == "recorded" else float(vl[0])
    mean = p.tau_tilde0_s if process is None or math.isnan(process.mean_s) else process.mean_s
    tt0 = min(max(mean, p.tau_tilde_min_s), p.tau_tilde_max_s)
    gap = v0 * p.tau_s + p.w_mps * tt0 if initial == "equilibrium" else p.w_mps * tt0
    vf0 = v0 if initial == "equilibrium" else 0.0
    sim = simulate_chain(
        xl,
        xl[0] - gap * np.arange(1, n_f + 1),
        np.full(n_f, vf0),
        p,
        n_runs=n_runs,
        seed=seed,
        dt_s=dt_s,
        process=process,
        tau_tilde0_s=np.full(n_f, tt0),
        normals=common_normals,
        threads=threads,
    )
    sim.speed_mps[:, 0, :] = vl
    return sim
