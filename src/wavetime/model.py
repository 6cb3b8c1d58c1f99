"""The stochastic Newell model (paper section 5, eq. 17-26 and the Appendix) and its simulations.

The model (eq. 17-20, with eq. A10-A11 of the Appendix) moves follower ``n`` behind ``n-1``:

    v_free   = min(v_max, v_n(t) + a (1 - v_n(t)/v_max) tau)                    (eq. 17, 20)
    x_n(t+tau) = min(x_n(t) + v_free tau,  x_{n-1}(t) - w tau~_n(t))             (eq. 18)
    tau~_n(t+tau) = [tau~_n(t) + eps_n(t)] clipped to [tau~_min, tau~_max]       (eq. 19)
    eps_n ~ N(0, (tau sigma~)^2),  sigma~ = sigma / sqrt(2 alpha)                (eq. A11)

with ``w = (L_veh + s0)/tau``, ``tau~_min = L_veh/w`` and ``L_veh = 5 m``. Simulations are
vectorised over independent runs in numba kernels (``prange`` over runs or candidates).

Choices made where the paper is silent, ambiguous or inconsistent (each is tested):

* **eps is a standard deviation.** Eq. 19's text says "variance sigma_eps = tau sigma~", but
  eq. A11 derives ``sigma_eps = tau sigma / sqrt(2 alpha) = tau sigma~`` as the *standard
  deviation* of ``eps`` (and the theorem's eq. 25 squares it as such). We use
  ``std(eps over one tau) = tau * sigma_tilde_s``.
* **Time stepping: eq. 17-19 exactly, on the tau grid; 0.1 s output by interpolation.** The
  model is iterated with its own step ``tau`` on the nodes ``t = k tau`` (k = 0..K, the first
  node at the first sample), one ``eps`` per follower and step. The leader is read at the
  nodes (linear interpolation of its dt samples). Between two nodes a vehicle moves at the
  constant speed of the step (the speed ``v_n(t+tau) = (x_n(t+tau) - x_n(t))/tau`` the model
  carries), so the dt samples are the linear interpolation of the nodes, and ``tau~`` is
  interpolated linearly too. ``tau`` need not be a multiple of ``dt`` (every output is then
  still continuous in ``tau``, which the GA calibrations rely on); ``tau >= dt`` is required.
  *Rejected alternative (measured):* updating every ``dt`` from the tau-delayed state
  (``x(t) = min(x(t-tau) + v_free tau, x_{n-1}(t-tau) - w tau~(t-tau))``) is also exact on
  the tau grid, but it splits each trajectory into ``tau/dt`` interleaved chains that nothing
  couples in free flow: behind a stop-and-go leader the chains drift apart by up to tens of
  metres (0.1 s positions stepping back by 65 m), and imposing ``x(t) >= x(t-dt)`` turns that
  into staircase trajectories (7 m jumps, then standing still). Integrating the free term with
  step ``dt`` instead would change eq. 17 and filter the noise.
* **Speed is the model's v.** ``speed_mps`` of a follower is the speed of the model step that
  contains the sample, ``v_n = (x_n(k tau) - x_n((k-1) tau))/tau`` for ``(k-1) tau < t <= k
  tau`` - the speed of eq. 17 and of the theorem (eq. 23). When ``tau/dt`` is an integer this
  *equals* the finite difference ``(x(t) - x(t-dt))/dt``. The leader's speed is the given one
  (constant or profile) or, for a recorded leader, the backward difference
  ``(x(t) - x(t-dt))/dt`` (forward difference at the first sample).
* **eps_n per step.** ``eps_n(k tau) = tau sigma~ z`` with ``z ~ N(0, 1)`` (eq. 19 with A11),
  clipped to ``[tau~_min, tau~_max]`` every step.
* **No reversing.** ``x_n(t+tau) >= x_n(t)`` is imposed at every step (the paper does not say
  what happens when eq. 18 would move a vehicle back, which the random ``tau~`` allows behind a
  stopped leader). Together with ``tau~ >= tau~_min`` and a leader that never reverses, the
  spacing stays ``>= L_veh`` at every sample, nodes and interpolated samples alike.
* **Initial state ("equilibrium").** Every follower starts at the deterministic Newell
  equilibrium behind its leader: spacing ``v0 tau + w tau~0`` with ``tau~0 = tau`` (clipped to
  ``[tau~_min, tau~_max]``) and speed ``v0`` = the leader's initial speed. A recorded leader
  at standstill therefore gets followers at jam spacing ``w tau~0 = L_veh + s0``.
  ``initial="jam"`` starts every follower at jam spacing and at rest whatever the leader does.
* **Theorem (eq. 25-26) - paper inconsistency.** Eq. 25 carries the factor ``w/tau`` from
  eq. 23 (``Var = (w/tau)^2 n (sigma_eps)^2``) but then writes ``= n (sigma_eps)^2`` and eq. 26
  ``STD = sqrt(n) sigma_eps``, dropping it (eq. 26 is not even a speed). The physically right
  form, implemented in :func:`speed_std_theory`, is ``STD(v_n) = sqrt(n) (w/tau) tau sigma~ =
  sqrt(n) w sigma~``. It is exact while every follower stays on the congested branch.
* **Trajectory calibration (eq. 28-29).** ``RMPSE_r = (1/M) sqrt(sum_{m=0}^{M} ((d - d_sim)/
  d)^2)`` exactly as printed (``1/M`` outside the root, ``M + 1`` samples) and ARMPSE its mean
  over the ``R`` runs, all candidates sharing the same standard normals (common random
  numbers). The simulated follower starts at the recorded ``x0, v0``; by default its ``tau~0``
  is the wave travel time implied by that state, ``(x_{n-1}(0) - v_{n-1}(0) tau - x0)/w``
  clipped (so a
  follower that is in equilibrium starts on its congested branch).
* **Rubbernecking bottleneck (section 6.2).** See :func:`simulate_bottleneck` for the braking
  rule, the removal at ``L`` and the inflow boundary (point queue fed at the initial flow).

Random numbers: each run gets its own xoshiro256++ stream, seeded from
``numpy.random.default_rng(seed)``; normals come from a 256-layer Ziggurat (Marsaglia & Tsang
2000, numpy's variant on 52-bit mantissas) inside numba. Results are therefore independent of
the number of threads. ``common_normals`` replaces them by caller-given normals.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Any

import numba
import numpy as np
import pandas as pd
from numba import njit, prange

from .errors import input_error

__all__ = [
    "StochasticNewellParams",
    "Leader",
    "PlatoonSimulation",
    "BottleneckSimulation",
    "simulate_platoon",
    "speed_std_theory",
    "simulate_bottleneck",
    "simulate_followers_population",
    "trajectory_armpse_population",
    "platoon_statistics_population",
    "standard_normals",
    "tau_steps",
    "PARAM_NAMES",
]

_WHERE = "wavetime.model"
#: Column order of a parameter array ``(P, 6)`` (Table 3 order).
PARAM_NAMES = ("vmax_mps", "a_mps2", "tau_s", "sigma_tilde_s", "s0_m", "tau_tilde_max_s")
#: A ``tau / dt`` this close to an integer is snapped to it.
SNAP_SAMPLES = 1e-9
KMH = 1.0 / 3.6


# =========================================================================== parameters
@dataclass(frozen=True)
class StochasticNewellParams:
    """Parameters of the stochastic Newell model (eq. 17-20, Table 3).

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

    vmax_mps: float
    a_mps2: float
    tau_s: float
    sigma_tilde_s: float
    s0_m: float
    tau_tilde_max_s: float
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
        """Table 3: v_max 80 km/h, a 0.5 m/s^2, tau 1.1 s, sigma~ 0.055 s, s0 2 m, tau~_max 2.5 s."""
        return cls(80.0 * KMH, 0.5, 1.1, 0.055, 2.0, 2.5)

    @classmethod
    def from_paper_fig11(cls) -> StochasticNewellParams:
        """Fig. 11 caption: as Table 3 but a = 1.0 m/s^2."""
        return cls(80.0 * KMH, 1.0, 1.1, 0.055, 2.0, 2.5)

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
        return cls(*(float(x) for x in v), l_veh_m=float(l_veh_m))


# =========================================================================== RNG (numba)
_U64 = np.uint64
_S17 = _U64(17)
_S23 = _U64(23)
_S41 = _U64(41)
_S45 = _U64(45)
_S19 = _U64(19)
_S8 = _U64(8)
_S1 = _U64(1)
_S11 = _U64(11)
_M255 = _U64(255)
_M1 = _U64(1)
_M52 = _U64(0x000FFFFFFFFFFFFF)
_TWO_M53 = 1.0 / 9007199254740992.0

_ZIG_R = 3.6541528853610088
_ZIG_INV_R = 1.0 / _ZIG_R


def _ziggurat_tables() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """256-layer normal Ziggurat tables (Marsaglia & Tsang 2000 setup, 52-bit mantissa)."""
    m1 = 2.0**52
    dn = _ZIG_R
    tn = dn
    vn = 4.92867323399e-3
    ki = np.zeros(256, dtype=np.uint64)
    wi = np.zeros(256)
    fi = np.zeros(256)
    q = vn / math.exp(-0.5 * dn * dn)
    ki[0] = np.uint64((dn / q) * m1)
    ki[1] = 0
    wi[0] = q / m1
    wi[255] = dn / m1
    fi[0] = 1.0
    fi[255] = math.exp(-0.5 * dn * dn)
    for i in range(254, 0, -1):
        dn = math.sqrt(-2.0 * math.log(vn / dn + math.exp(-0.5 * dn * dn)))
        ki[i + 1] = np.uint64((dn / tn) * m1)
        tn = dn
        fi[i] = math.exp(-0.5 * dn * dn)
        wi[i] = dn / m1
    return ki, wi, fi


_KI, _WI, _FI = _ziggurat_tables()


@njit(cache=True)
def _rotl(x, k):
    return (x << k) | (x >> (_U64(64) - k))


@njit(cache=True)
def _next_u64(s0, s1, s2, s3):
    """One xoshiro256++ output and the advanced state."""
    r = _rotl(s0 + s3, _S23) + s0
    t = s1 << _S17
    s2 ^= s0
    s3 ^= s1
    s1 ^= s2
    s0 ^= s3
    s2 ^= t
    s3 = _rotl(s3, _S45)
    return r, s0, s1, s2, s3


@njit(cache=True)
def _fill_normals(state, out, ki, wi, fi):
    """Fill ``out`` with N(0,1) draws from the xoshiro256++ ``state`` (advanced in place).

    256-layer Ziggurat (Marsaglia & Tsang 2000, numpy's variant on 52-bit mantissas). The
    generator step is written out inline: factoring it into a tuple-returning helper made the
    loop 2-3x slower in numba.
    """
    s0 = state[0]
    s1 = state[1]
    s2 = state[2]
    s3 = state[3]
    for i in range(out.size):
        while True:
            r = _rotl(s0 + s3, _S23) + s0
            t = s1 << _S17
            s2 ^= s0
            s3 ^= s1
            s1 ^= s2
            s0 ^= s3
            s2 ^= t
            s3 = _rotl(s3, _S45)
            idx = r & _M255
            r = r >> _S8
            sign = r & _M1
            rabs = (r >> _S1) & _M52
            x = float(np.int64(rabs)) * wi[idx]
            if sign:
                x = -x
            if rabs < ki[idx]:
                out[i] = x
                break
            if idx == 0:
                # tail beyond r (Marsaglia 1964)
                while True:
                    r1 = _rotl(s0 + s3, _S23) + s0
                    t = s1 << _S17
                    s2 ^= s0
                    s3 ^= s1
                    s1 ^= s2
                    s0 ^= s3
                    s2 ^= t
                    s3 = _rotl(s3, _S45)
                    r2 = _rotl(s0 + s3, _S23) + s0
                    t = s1 << _S17
                    s2 ^= s0
                    s3 ^= s1
                    s1 ^= s2
                    s0 ^= s3
                    s2 ^= t
                    s3 = _rotl(s3, _S45)
                    xx = -_ZIG_INV_R * math.log1p(-float(np.int64(r1 >> _S11)) * _TWO_M53)
                    yy = -math.log1p(-float(np.int64(r2 >> _S11)) * _TWO_M53)
                    if yy + yy > xx * xx:
                        break
                x = _ZIG_R + xx
                if (rabs >> _S8) & _M1:
                    x = -x
                out[i] = x
                break
            r1 = _rotl(s0 + s3, _S23) + s0
            t = s1 << _S17
            s2 ^= s0
            s3 ^= s1
            s1 ^= s2
            s0 ^= s3
            s2 ^= t
            s3 = _rotl(s3, _S45)
            u = float(np.int64(r1 >> _S11)) * _TWO_M53
            if (fi[idx - _M1] - fi[idx]) * u + fi[idx] < math.exp(-0.5 * x * x):
                out[i] = x
                break
    state[0] = s0
    state[1] = s1
    state[2] = s2
    state[3] = s3


@njit(cache=True)
def _uniform(state):
    """One U[0,1) draw from the xoshiro256++ ``state`` (advanced in place)."""
    r, s0, s1, s2, s3 = _next_u64(state[0], state[1], state[2], state[3])
    state[0] = s0
    state[1] = s1
    state[2] = s2
    state[3] = s3
    return float(np.int64(r >> _S11)) * _TWO_M53


def _rng_states(seed: int, n: int) -> np.ndarray:
    """``n`` independent xoshiro256++ states (n, 4) drawn from ``default_rng(seed)``."""
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise input_error(_WHERE, "argument 'seed'", repr(seed), "an integer >= 0")
    rng = np.random.default_rng(int(seed))
    st = rng.integers(0, np.iinfo(np.uint64).max, size=(n, 4), dtype=np.uint64, endpoint=True)
    st[:, 0] |= np.uint64(1)  # never the all-zero state
    return st


def standard_normals(seed: int, shape: tuple[int, ...]) -> np.ndarray:
    """Standard normals from the model's generator (Ziggurat on xoshiro256++), one stream per row.

    Useful as ``common_normals``/``normals`` (common random numbers) for the calibrations: the
    first axis indexes streams (runs), each filled sequentially, so ``standard_normals(s, (R, K))``
    row ``r`` is the same whatever ``R``.

    Parameters
    ----------
    seed
        Seed of ``numpy.random.default_rng`` that seeds the streams.
    shape
        Output shape; ``shape[0]`` streams of ``prod(shape[1:])`` draws each.

    Returns
    -------
    numpy.ndarray
        float64 array of ``shape``.
    """
    shape = tuple(int(s) for s in shape)
    if len(shape) < 1 or any(s < 0 for s in shape):
        raise input_error(
            _WHERE, "argument 'shape'", repr(shape), "a non-empty tuple of sizes >= 0"
        )
    st = _rng_states(seed, max(shape[0], 1))
    out = np.empty((shape[0], int(np.prod(shape[1:], dtype=np.int64))))
    _fill_rows(st, out, _KI, _WI, _FI)
    return out.reshape(shape)


@njit(cache=True, parallel=True)
def _fill_rows(states, out, ki, wi, fi):
    for r in prange(out.shape[0]):
        _fill_normals(states[r], out[r], ki, wi, fi)


@contextmanager
def _numba_threads(threads: int | None) -> Iterator[None]:
    """Run the enclosed numba kernels with ``threads`` threads (``None`` = numba's current)."""
    if threads is None:
        yield
        return
    if (
        isinstance(threads, bool)
        or not isinstance(threads, (int, np.integer))
        or not (1 <= threads <= numba.config.NUMBA_NUM_THREADS)
    ):
        raise input_error(
            _WHERE,
            "argument 'threads'",
            repr(threads),
            f"an integer in [1, {numba.config.NUMBA_NUM_THREADS}]",
        )
    old = numba.get_num_threads()
    numba.set_num_threads(int(threads))
    try:
        yield
    finally:
        numba.set_num_threads(old)


# =========================================================================== kernels
def tau_steps(duration_s: float, tau_s: float, dt_s: float = 0.1) -> int:
    """Number ``K`` of model steps (of length ``tau``) that cover ``[0, duration]`` on the dt grid.

    ``K = ceil(t_last / tau)`` with ``t_last = round(duration/dt) dt`` (a ratio within 1e-9 of
    an integer is snapped); simulations draw one normal per follower and step, so
    ``common_normals``/``normals`` need at least ``K`` columns.
    """
    n_t = int(round(duration_s / dt_s)) + 1
    return _n_steps((n_t - 1) * dt_s, tau_s)


def _n_steps(t_last: float, tau: float) -> int:
    q = t_last / tau
    rq = math.floor(q + 0.5)
    if abs(q - rq) < SNAP_SAMPLES:
        return int(rq)
    return int(math.ceil(q))


@njit(cache=True)
def _grid_map(n_t, dt_s, tau, k_max):
    """For each sample ``t_i = i dt``: the step ``k`` with ``k tau <= t_i < (k+1) tau`` and the
    fraction ``f = (t_i - k tau)/tau`` (a ratio within 1e-9 of an integer is snapped)."""
    kidx = np.empty(n_t, dtype=np.int64)
    fr = np.empty(n_t)
    for i in range(n_t):
        q = i * dt_s / tau
        rq = math.floor(q + 0.5)
        if abs(q - rq) < SNAP_SAMPLES:
            q = rq
        k = int(math.floor(q))
        f = q - k
        if k > k_max:  # cannot happen with K from _n_steps; guard the index
            k = k_max
            f = 0.0
        kidx[i] = k
        fr[i] = f
    return kidx, fr


@njit(cache=True)
def _sample_nodes(xs, kidx, fr, out):
    """Linear interpolation of node values ``xs[k]`` at the samples (``kidx``, ``fr``)."""
    for i in range(kidx.size):
        k = kidx[i]
        f = fr[i]
        if f == 0.0:
            out[i] = xs[k]
        else:
            out[i] = xs[k] + f * (xs[k + 1] - xs[k])


@njit(cache=True)
def _leader_nodes(xl, dt_s, tau, n_k, out):
    """Leader positions at ``t = k tau`` (k = 0..n_k) by linear interpolation of the dt samples
    (extrapolated at the last speed beyond the record, which only the unused last node needs)."""
    n_t = xl.size
    for k in range(n_k + 1):
        q = k * tau / dt_s
        rq = math.floor(q + 0.5)
        if abs(q - rq) < SNAP_SAMPLES:
            q = rq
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
        vf = vp + a * (1.0 - vp / vmax) * tau  # eq. 17, 20
        if vf > vmax:
            vf = vmax
        xf = xp + vf * tau
        xc = xl_nodes[k] - w * tp  # eq. 18
        xn = xf if xf < xc else xc
        if xn < xp:  # never backwards
            xn = xp
        vp = (xn - xp) / tau
        xp = xn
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


@njit(cache=True, parallel=True)
def _platoon_kernel(
    out_x,
    out_v,
    out_tt,
    xl,
    vlead,
    xl_nodes,
    kidx,
    fr,
    n_k,
    gap,
    vf0,
    tt0,
    states,
    normals,
    use_common,
    vmax,
    a,
    tau,
    w,
    eps_sd,
    ttmin,
    ttmax,
    ki,
    wi,
    fi,
):
    """All runs (prange): vehicle-major step-tau recursion, then expansion onto the dt grid."""
    n_runs = out_x.shape[0]
    n_f = out_tt.shape[1]
    for r in prange(n_runs):
        z = np.empty(n_k)
        xa = np.empty(n_k + 1)
        xb = np.empty(n_k + 1)
        vb = np.empty(n_k + 1)
        tb = np.empty(n_k + 1)
        out_x[r, 0, :] = xl
        out_v[r, 0, :] = vlead
        xa[:] = xl_nodes
        for n in range(1, n_f + 1):
            xb[0] = xl_nodes[0] - n * gap
            vb[0] = vf0
            tb[0] = tt0
            if use_common:
                zz = normals[r, n - 1]
            else:
                if eps_sd != 0.0:
                    _fill_normals(states[r], z, ki, wi, fi)
                zz = z
            _step_model(xa, xb, vb, tb, zz, n_k, vmax, a, tau, w, eps_sd, ttmin, ttmax)
            _expand(xb, vb, tb, kidx, fr, out_x[r, n], out_v[r, n], out_tt[r, n - 1])
            xa[:] = xb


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
        """Leader following recorded positions (resampled linearly onto the grid from ``time_s[0]``)."""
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
        """The canonical trajectory table (docs/DESIGN.md): ``run, vehicle (1 = leader), time_s,
        position_m, speed_mps``, sorted by run, vehicle, time; runs named ``{run_prefix}{r:04d}``."""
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


def _check_dt(dt_s: float, tau_s: float, where: str) -> None:
    if not (isinstance(dt_s, (int, float, np.floating)) and math.isfinite(dt_s) and dt_s > 0):
        raise input_error(where, "argument 'dt_s'", repr(dt_s), "a finite step > 0")
    if tau_s < dt_s * (1.0 - SNAP_SAMPLES):
        raise input_error(where, "field 'tau_s'", repr(tau_s), f"tau >= dt_s = {dt_s}")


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
        Seed of ``numpy.random.default_rng``, which seeds one generator stream per run.
    dt_s
        Output/grid step (s); ``tau >= dt`` is required. The model steps by ``tau`` and the
        samples are interpolated (module doc).
    duration_s
        Simulated duration; defaults to the leader's record. ``T = round(duration/dt) + 1``.
    initial
        ``"equilibrium"`` (Newell equilibrium behind the leader: spacing ``v0 tau + w tau~0``,
        ``tau~0 = tau``, speeds ``v0``) or ``"jam"`` (spacing ``w tau~0``, at rest).
    common_normals
        Optional ``(R, N, >= K)`` standard normals used instead of the generator (common
        random numbers across parameter candidates), ``K = tau_steps(duration_s, tau, dt_s)``:
        ``eps_n(k tau) = tau sigma~ common_normals[r, n-1, k]`` (eq. 19). The seeded run equals
        ``common_normals = standard_normals(seed, (R, N, K))``.
    threads
        Number of numba threads for this call (``None`` = numba's current setting).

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
    normals = np.zeros((1, 1, 1))
    use_common = common_normals is not None
    if use_common:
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

    xl, vl = ld.on_grid(dt_s, n_t)
    v0 = ld.speed0_mps if ld.kind == "recorded" else float(vl[0])
    tt0 = p.tau_tilde0_s
    if initial == "equilibrium":
        gap = v0 * p.tau_s + p.w_mps * tt0
        vf0 = v0
    else:
        gap = p.w_mps * tt0
        vf0 = 0.0
    xl = np.ascontiguousarray(xl)
    xl_nodes = np.empty(n_k + 1)
    _leader_nodes(xl, float(dt_s), p.tau_s, n_k, xl_nodes)
    kidx, fr = _grid_map(n_t, float(dt_s), p.tau_s, n_k)
    out_x = np.empty((n_runs, n_f + 1, n_t))
    out_v = np.empty((n_runs, n_f + 1, n_t))
    out_tt = np.empty((n_runs, n_f, n_t))
    states = _rng_states(seed, n_runs)
    with _numba_threads(threads):
        _platoon_kernel(
            out_x,
            out_v,
            out_tt,
            xl,
            np.ascontiguousarray(vl),
            xl_nodes,
            kidx,
            fr,
            n_k,
            float(gap),
            float(vf0),
            float(tt0),
            states,
            normals,
            use_common,
            p.vmax_mps,
            p.a_mps2,
            p.tau_s,
            p.w_mps,
            p.tau_s * p.sigma_tilde_s,
            p.tau_tilde_min_s,
            p.tau_tilde_max_s,
            _KI,
            _WI,
            _FI,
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


def speed_std_theory(n: Any, params: StochasticNewellParams) -> np.ndarray:
    """Speed standard deviation of follower ``n`` behind a constant-speed leader (theorem, eq. 23-26).

    Implements ``STD(v_n) = sqrt(n) (w/tau) sigma_eps = sqrt(n) w sigma~`` with ``sigma_eps =
    tau sigma~`` (eq. A11). **Paper inconsistency:** eq. 25 carries the factor ``w/tau`` of
    eq. 23, ``Var(v_n) = (w/tau)^2 n sigma_eps^2``, but prints ``= n sigma_eps^2`` and eq. 26
    ``STD = sqrt(n) sigma_eps``, which drops it (and is not even in m/s); the form with the
    factor is the one that follows from eq. 23 and that the simulations obey.

    Parameters
    ----------
    n
        Follower number(s) ``n >= 0`` (0 = the leader, std 0).
    params
        Model parameters (uses ``w`` and ``sigma~``).

    Returns
    -------
    numpy.ndarray
        ``sqrt(n) * w * sigma~`` in m/s, same shape as ``n``.
    """
    arr = np.asarray(n, dtype=float)
    if not np.isfinite(arr).all() or (arr < 0).any():
        raise input_error(
            f"{_WHERE}.speed_std_theory", "argument 'n'", repr(n), "finite follower numbers >= 0"
        )
    return np.sqrt(arr) * params.w_mps * params.sigma_tilde_s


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
    q = (n_t - 1) * dt_s / tau
    rq = math.floor(q + 0.5)
    n_k = int(rq) if abs(q - rq) < SNAP_SAMPLES else int(math.ceil(q))
    _leader_nodes(xl, dt_s, tau, n_k, xl_nodes)
    kidx, fr = _grid_map(n_t, dt_s, tau, n_k)
    if tt0_mode == 0:
        tt0 = (xl[0] - vl0 * tau - x0) / w
    else:
        tt0 = tau
    if tt0 < ttmin:
        tt0 = ttmin
    elif tt0 > p_row[5]:
        tt0 = p_row[5]
    return n_k, kidx, fr, tt0, w, ttmin


@njit(cache=True, parallel=True)
def _population_positions(
    params, xl, normals, n_t, k_cap, dt_s, l_veh, x0, v0, tt0_mode, vl0, out_x, out_v
):
    n_p = params.shape[0]
    n_r = normals.shape[0]
    for p in prange(n_p):
        if not _valid_candidate(params[p], dt_s, l_veh):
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
        for r in range(n_r):
            x[0] = x0
            v[0] = v0
            tt[0] = tt0
            _step_model(
                xl_nodes, x, v, tt, normals[r], n_k, vmax, a, tau, w, tau * sig, ttmin, ttmax
            )
            _expand(x, v, tt, kidx, fr, out_x[p, r], out_v[p, r], tt_out)


@njit(cache=True, parallel=True)
def _population_armpse(
    params, xl, normals, n_t, k_cap, dt_s, l_veh, x0, v0, tt0_mode, vl0, x_obs, inv_d, i0, out
):
    n_p = params.shape[0]
    n_r = normals.shape[0]
    m = n_t - i0 - 1
    for p in prange(n_p):
        if not _valid_candidate(params[p], dt_s, l_veh):
            out[p] = np.inf
            continue
        xl_nodes = np.empty(k_cap + 1)
        n_k, kidx, fr, tt0, w, ttmin = _candidate_setup(
            params[p], xl, n_t, dt_s, l_veh, x0, tt0_mode, vl0, xl_nodes
        )
        x = np.empty(n_k + 1)
        v = np.empty(n_k + 1)
        tt = np.empty(n_k + 1)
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
            acc = 0.0
            for i in range(i0, n_t):
                k = kidx[i]
                f = fr[i]
                xs = x[k] if f == 0.0 else x[k] + f * (x[k + 1] - x[k])
                e = (xs - x_obs[i]) * inv_d[i]
                acc += e * e
            tot += math.sqrt(acc) / m
        out[p] = tot / n_r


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
    i0 = int(math.ceil(t_from_s / dt_s - SNAP_SAMPLES)) if t_from_s > 0 else 0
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
        _population_positions(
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
            out_x,
            out_v,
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
    i0 = int(math.ceil(eval_from_s / dt_s - SNAP_SAMPLES)) if eval_from_s > 0 else 0
    if not (0 <= i0 <= n_t - 2):
        raise input_error(
            where,
            "argument 'eval_from_s'",
            repr(eval_from_s),
            f"a time leaving >= 2 samples of the {n_t}-sample record",
        )
    out = np.empty(pa.shape[0])
    with _numba_threads(threads):
        _population_armpse(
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
            xf,
            1.0 / d,
            i0,
            out,
        )
    return out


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
        """Long table ``vehicle_id, time_s, position_m, speed_mps, rubbernecking`` (by vehicle, time)."""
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
def _bottleneck_kernel(
    n_k,
    tau,
    vmax,
    a,
    w,
    eps_sd,
    ttmin,
    ttmax,
    tt0,
    road_l,
    zs,
    p_rub,
    d_rub,
    h_rub,
    init_x,
    q_in,
    feed,
    out_times,
    cap,
    max_ids,
    state,
    ki,
    wi,
    fi,
    o_id,
    o_t,
    o_x,
    o_v,
    o_rub,
    rubbed,
):
    """Step-tau open-road simulation with rubbernecking (see :func:`simulate_bottleneck`)."""
    xs = np.empty(cap)
    vs = np.empty(cap)
    ts = np.empty(cap)
    xo = np.empty(cap)
    rub_state = np.zeros(cap, dtype=np.int64)  # 0 not yet in zone, 1 braking, 2 done
    rub_rem = np.zeros(cap)
    z = np.empty(1)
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
    n_out = 0
    queue = 0
    err = 0
    j_out = 0
    n_ot = out_times.size
    while j_out < n_ot and out_times[j_out] <= 1e-12:  # t = 0
        for i in range(first, last + 1):
            s = i % cap
            o_id[n_out] = i
            o_t[n_out] = out_times[j_out]
            o_x[n_out] = xs[s]
            o_v[n_out] = vs[s]
            o_rub[n_out] = False
            n_out += 1
        j_out += 1
    for k in range(n_k):
        t0 = k * tau
        t1 = (k + 1) * tau
        first_k = first
        last_k = last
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
                _fill_normals(state, z, ki, wi, fi)
                tn = tp + eps_sd * z[0]
                if tn < ttmin:
                    tn = ttmin
                elif tn > ttmax:
                    tn = ttmax
                ts[s] = tn
            if rub_state[s] == 1 and rub_rem[s] <= 1e-12:
                rub_state[s] = 2
            elif rub_state[s] == 0 and xp < zs and xn >= zs:
                if _uniform(state) < p_rub:
                    rub_state[s] = 1
                    rub_rem[s] = h_rub
                    rubbed[i] = True
                else:
                    rub_state[s] = 2
        # output samples in (t0, t1]: positions linear between the nodes, speed of the step
        while j_out < n_ot and out_times[j_out] <= t1 + 1e-9:
            f = (out_times[j_out] - t0) / tau
            if f > 1.0:
                f = 1.0
            for i in range(first_k, last_k + 1):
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
        # removal past L (the most downstream vehicle first; no overtaking)
        while first <= last and xs[first % cap] > road_l:
            first += 1
            exited += 1
        # inflow: point queue fed at the initial flow q_in (arrival j at t = j / q_in)
        if feed:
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
      vehicles at ``x = j/k`` (``j = 0, 1, ...``, ``x <= L``), ``tau~0 = tau``, speed ``v_max``. ``1/k`` must be at least the jam spacing ``L_veh + s0``.
    * **Dynamics.** The stochastic Newell model with step ``tau`` for all vehicles (module
      doc); the most downstream vehicle has no leader (free term only). Output samples every
      ``output_dt_s`` are interpolated between the steps (speed = the step's speed).
    * **Rubbernecking.** When a vehicle's front crosses the zone start ``0.8 L`` (vehicles
      inside the zone at ``t = 0`` never rubberneck) during a step, it draws once
      ``U < p_rub``; if so, from the next step on and for ``h_rub`` seconds eq. 17 is replaced
      by the braking target ``v_free = max(0, v_n(t) - d_rub tau)`` (``d_rub * remaining``
      in the last, partial step, so the speed drops by exactly ``d_rub h_rub`` if nothing
      else binds, never below 0), while the congested term of eq. 18 still applies (the
      ``min``). At most once per driver, even if the braking outlasts the zone.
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
        Seed of ``numpy.random.default_rng`` (seeds the noise and rubbernecking draws).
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
    if not isinstance(params, StochasticNewellParams):
        raise input_error(
            where, "argument 'params'", type(params).__name__, "StochasticNewellParams"
        )
    _check_dt(dt_s, params.tau_s, where)

    def _pos(name: str, v: Any, allow_zero: bool = False) -> float:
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

    road_l = _pos("road_length_m", road_length_m)
    zl = _pos("zone_length_m", zone_length_m)
    zf = _pos("zone_start_frac", zone_start_frac, True)
    if zf >= 1.0:
        raise input_error(
            where, "argument 'zone_start_frac'", repr(zone_start_frac), "a fraction in [0, 1)"
        )
    p = _pos("p_rub", p_rub, True)
    if p > 1.0:
        raise input_error(where, "argument 'p_rub'", repr(p_rub), "a probability in [0, 1]")
    d_rub = _pos("d_rub_mps2", d_rub_mps2, True)
    h_rub = _pos("h_rub_s", h_rub_s, True)
    k_dens = _pos("density_veh_per_km", density_veh_per_km)
    dur = _pos("duration_s", duration_s)
    out_dt = _pos("output_dt_s", output_dt_s)
    spacing = 1000.0 / k_dens
    jam = params.l_veh_m + params.s0_m
    if spacing < jam - 1e-9:
        raise input_error(
            where,
            "argument 'density_veh_per_km'",
            repr(density_veh_per_km),
            f"at most the jam density 1000/(L_veh + s0) = {1000.0 / jam:.4g} veh/km",
        )
    if inflow not in ("demand", "none"):
        raise input_error(where, "argument 'inflow'", repr(inflow), "'demand' or 'none'")
    out_every = int(round(out_dt / dt_s))
    if out_every < 1 or abs(out_every * dt_s - out_dt) > 1e-9 * max(1.0, out_dt):
        raise input_error(
            where,
            "argument 'output_dt_s'",
            repr(output_dt_s),
            f"a positive multiple of dt_s = {dt_s}",
        )
    n_t = int(round(dur / dt_s)) + 1
    t_last = (n_t - 1) * dt_s
    n_k = _n_steps(t_last, params.tau_s)
    zs = zf * road_l
    init_x = np.arange(int(math.floor(road_l / spacing + 1e-9)), -1, -1) * spacing
    q_in = k_dens / 1000.0 * params.vmax_mps
    cap = int(road_l / params.l_veh_m) + 4
    feed = inflow == "demand"
    max_ids = init_x.size + (int(q_in * n_k * params.tau_s) + 2 if feed else 0)
    out_times = np.arange(0, (n_t - 1) // out_every + 1) * (out_every * dt_s)
    rows = out_times.size * cap
    o_id = np.empty(rows, dtype=np.int64)
    o_t = np.empty(rows)
    o_x = np.empty(rows)
    o_v = np.empty(rows)
    o_rub = np.empty(rows, dtype=np.bool_)
    rubbed = np.zeros(max_ids, dtype=np.bool_)
    state = _rng_states(seed, 1)[0].copy()
    n_out, entered, exited, queue, n_ids, err = _bottleneck_kernel(
        n_k,
        params.tau_s,
        params.vmax_mps,
        params.a_mps2,
        params.w_mps,
        params.tau_s * params.sigma_tilde_s,
        params.tau_tilde_min_s,
        params.tau_tilde_max_s,
        params.tau_tilde0_s,
        road_l,
        zs,
        p,
        d_rub,
        h_rub,
        init_x,
        q_in,
        feed,
        out_times,
        cap,
        max_ids,
        state,
        _KI,
        _WI,
        _FI,
        o_id,
        o_t,
        o_x,
        o_v,
        o_rub,
        rubbed,
    )
    if err:  # pragma: no cover - guarded by construction (spacing >= L_veh)
        raise RuntimeError("simulate_bottleneck: vehicle capacity exceeded")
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
