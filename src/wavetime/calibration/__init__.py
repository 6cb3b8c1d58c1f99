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
  w tau~0`` (eq. 18) with ``w tau~0`` fixed by the data, so ``s0`` then enters only through
  ``w`` (the noise scale ``w sigma~`` and the clipping bounds) and is weakly identified by
  eq. 29.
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

from ..model import PARAM_NAMES
from ..model._shared import DT_RTOL as DT_RTOL
from ..results import PlatoonFit, TrajectoryFit
from ._shared import (
    DEFAULT_BOUNDS,
    DEFAULT_PLATOON_GA,
    DEFAULT_TRAJECTORY_GA,
)
from ._shared import _params_dict as _params_dict
from .platoon import calibrate_platoon, evaluate_platoon, platoon_rmpse, platoon_targets
from .trajectory import (
    armpse_statistics,
    calibrate_trajectory,
    pair_trajectory_targets,
    simulate_trajectory_band,
    trajectory_rmpse_runs,
    trajectory_targets,
)

__all__ = [
    "PlatoonFit",
    "TrajectoryFit",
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
