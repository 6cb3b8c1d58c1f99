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

Beyond the paper (issue 19): tau~ may follow a linear Gaussian process instead of eq. 19's walk
(:class:`TauProcess`: ``iou``, ``ou``, ``ouf``, exact discretisation, the model's bounds kept;
``simulate_platoon(..., tau_process=)``), and :func:`simulate_chain` runs a platoon from a
recorded initial state behind a recorded leader for the walk, a linear tau~ process or Laval,
Toth & Zhou (2014)'s random-acceleration Newell model (:class:`LavalParams`,
:func:`estimate_laval`).

Random numbers: numpy ``Generator`` streams (:func:`standard_normals`: one stream per run,
``SeedSequence(seed).spawn(R)``), drawn before the numba kernels run, so results are
independent of the number of threads. ``common_normals`` replaces them by caller-given normals.
"""

from __future__ import annotations

from ._shared import SNAP_SAMPLES as SNAP_SAMPLES
from .bottleneck import BottleneckSimulation, simulate_bottleneck
from .chain import chain_normals_shape, simulate_chain
from .kernels import tau_steps
from .laval import LAVAL_PUBLISHED, LavalFit, LavalParams, estimate_laval
from .params import KMH as KMH
from .params import PARAM_NAMES, StochasticNewellParams
from .platoon import Leader, PlatoonSimulation, simulate_platoon
from .population import (
    platoon_statistics_population,
    simulate_followers_population,
    trajectory_armpse_population,
)
from .rng import standard_normals
from .tau_process import TAU_PROCESS_KINDS, TauProcess
from .theory import speed_std_theory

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
    "TauProcess",
    "TAU_PROCESS_KINDS",
    "LavalParams",
    "LavalFit",
    "LAVAL_PUBLISHED",
    "estimate_laval",
    "simulate_chain",
    "chain_normals_shape",
]
