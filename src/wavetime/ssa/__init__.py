"""The SSA-type comparison model of the paper's section 7 (Fig. 14) — a reconstruction.

Section 7 of Tian et al. cites Tian et al. (2019): the follower's acceleration
:math:`a_n(t)` and the lagged speed difference
:math:`\\Delta v_n(t-\\tau) = v_{n-1}(t-\\tau) - v_n(t-\\tau)` are strikingly similar;
:math:`\\lambda` is found by the linear regression :math:`a_n(t) = \\lambda\\,\\Delta v_n(t-\\tau)`,
and the residual :math:`\\zeta(t) = a_n(t) - \\lambda\\,\\Delta v_n(t-\\tau)` is a mean-reverting
process. The Stochastic Speed Adaptation (SSA) model was built on that. **The original SSA
equations and parameter values are not available to us**; this module builds the SSA-*type*
model that section 7 describes, and states every reconstructed piece here.

What is taken from the paper (section 7)
----------------------------------------
* the regression :math:`a_n(t) = \\lambda\\Delta v_n(t-\\tau)`, without intercept, as printed;
* the residual :math:`\\zeta(t)` modelled as a mean-reverting (Ornstein–Uhlenbeck / Vasicek,
  eq. 7) process, fitted with the same MLE as :math:`\\xi` (eq. 13–16,
  :func:`wavetime.stats.vasicek_mle`);
* the comparison: simulate a leader–follower pair, extract :math:`\\tilde\\tau_n(t)` (eq. 4–5)
  and :math:`\\xi_n(t)` from the simulated trajectories and run the ADF test and the Vasicek MLE
  on :math:`\\xi_n` (Fig. 14: the paper reports :math:`\\alpha = 0.71`, :math:`\\sigma = 0.022`).

What is reconstructed (our choices, not the paper's)
----------------------------------------------------
Estimation (:func:`fit_speed_adaptation`, :func:`fit_speed_adaptation_pairs`):

* **acceleration**: the follower's speed is optionally smoothed by a centred moving average of
  ``round(smooth_s / dt_s)`` samples rounded up to the next odd number (default
  ``smooth_s = 0.5`` s, i.e. 5 samples at 10 Hz; ``smooth_s = 0`` disables it), and
  differentiated by the central difference :math:`a(t) = (v(t+dt) - v(t-dt)) / (2dt)`. Samples
  whose smoothing window or difference stencil leaves the record are dropped (no edge padding).
  Smoothing is applied to the acceleration only; :math:`\\Delta v` uses the raw speeds.
  ``difference="forward"`` uses :math:`(v(t+dt) - v(t))/dt` instead, the exact inverse of the
  speed update of :func:`simulate_ssa_pair`. The central difference averages two consecutive
  accelerations, i.e. :math:`\\hat\\zeta_m \\approx (\\zeta_m + \\zeta_{m-1})/2`; for an OU
  :math:`\\zeta` with white innovations this raises the lag-1 correlation from
  :math:`\\phi = e^{-\\alpha dt}` to :math:`(1+\\phi)/2` and so biases :math:`\\alpha_\\zeta`
  down (about halves it at :math:`\\alpha dt = 0.1`) unless other white noise (e.g. a rough
  leader speed) offsets it. :math:`\\lambda` and :math:`\\tau` are hardly affected
  (:math:`\\tau` may move by one grid step). Smoothing biases :math:`\\alpha_\\zeta` further
  the same way. On measured (already smooth GPS) speeds the effect is small.
* **lag** :math:`\\tau`: if ``lag_s`` is None it is chosen on ``lag_grid_s`` (multiples of
  ``dt_s``) as the lag with the largest :math:`R^2`. All lags of the grid are compared on the
  *same* samples (those for which the largest lag of the grid is available), so maximising
  :math:`R^2` is exactly minimising the residual sum of squares; ties go to the smallest lag.
* :math:`R^2` is the centred coefficient of determination
  :math:`1 - \\sum(a - \\lambda\\Delta v)^2 / \\sum(a - \\bar a)^2` of the no-intercept fit
  (the fraction of the acceleration's variance explained; it can be negative).
* :math:`\\lambda = \\sum a\\,\\Delta v / \\sum \\Delta v^2` (least squares without intercept).
* :math:`\\zeta` is fitted with :func:`wavetime.stats.vasicek_mle` at step ``dt_s``, giving its
  own :math:`\\alpha_\\zeta`, :math:`\\mu_\\zeta`, :math:`\\sigma_\\zeta`.
* **pooling over pairs**: one :math:`\\lambda` and one :math:`\\tau` for all pairs, from the
  pooled least squares (each pair lagged within itself, never across pair boundaries; the
  pooled :math:`R^2` uses the pooled mean). The OU parameters of :math:`\\zeta` are the
  **medians of the per-pair fits** (each pair's residual under the common :math:`\\lambda,\\tau`,
  fitted separately, only fits with ``valid`` True), because a single OU fit on concatenated
  series would treat the jump between pairs as an OU step.

Simulation (:func:`simulate_ssa_pair`), on a grid of step :math:`dt`, :math:`k = \\tau/dt`:

1. :math:`\\zeta_{m+1} = \\zeta_m e^{-\\alpha_\\zeta dt} + \\sigma_\\zeta
   \\sqrt{(1 - e^{-2\\alpha_\\zeta dt}) / (2\\alpha_\\zeta)}\\, N(0, 1)` — the exact
   discretisation of OU(:math:`\\alpha_\\zeta`, 0, :math:`\\sigma_\\zeta`) (eq. 11–12 with
   :math:`\\mu = 0`); :math:`\\zeta_0` is drawn from the stationary law
   :math:`N(0, \\sigma_\\zeta^2 / (2\\alpha_\\zeta))`.
2. SSA acceleration :math:`a^{\\rm SSA}_m = \\lambda\\,(v_{n-1,m-k} - v_{n,m-k}) + \\zeta_m`;
   before the record starts the pair is taken to have been in its initial state
   (:math:`\\Delta v_{m<0} = \\Delta v_0`).
3. optional upper spacing bound (``time_gap_max_s``, default ``inf`` = off; a reconstruction
   of Tian et al.'s "spacing indifference": the driver ignores the spacing only inside a
   band): where the net gap exceeds :math:`s_{\\rm jam} + v_m T_{\\max}` the acceleration is
   at least the free acceleration :math:`a_{\\max}(1 - v_m/v_{\\max})` (the form of eq. 20).
   Without it the spacing under pure speed adaptation drifts like an integrated OU process
   (std growing like :math:`\\sigma_\\zeta/(\\lambda\\alpha_\\zeta)\\sqrt{t}`, i.e. to
   ~100 m over a Hefei run with the Hefei fit), bounded below by the safety bound only.
4. comfort/free-flow bounds: the acceleration is clipped to :math:`[-b_{\\max}, a_{\\max}]`,
   :math:`v^{\\rm des} = \\min(v_{\\max}, v_m + a\\,dt)`.
5. **safety bound** (a Newell/Krauss-style hard bound, our choice over Gipps' safe speed because
   it holds for any — also real, measured — leader trajectory): the leader moves first, and the
   follower's next position must keep a net gap of at least
   :math:`s_{\\rm jam} + v_{m+1} T` (``time_gap_s``) behind the leader's next position:
   :math:`x_{m+1} = x_m + v_{m+1} dt \\le x_{n-1,m+1} - l_{\\rm veh} - s_{\\rm jam} - v_{m+1}T`,
   i.e. :math:`v_{m+1} \\le v^{\\rm safe} = (x_{n-1,m+1} - l_{\\rm veh} - s_{\\rm jam} - x_m) /
   (dt + T)`. Braking for safety may exceed the comfortable :math:`b_{\\max}` (emergency).
6. no reversing: :math:`v_{m+1} = \\max(0, \\min(v^{\\rm des}, v^{\\rm safe}))`, and the position
   update is :math:`x_{m+1} = x_m + v_{m+1}\\,dt` (Krauss-type, so a stopped car does not move).

If the initial net gap is at least :math:`s_{\\rm jam}` (checked) and the leader does not move
backwards, the net gap never falls below :math:`s_{\\rm jam}` (induction: a net gap
:math:`\\ge s_{\\rm jam} + v_m T` at step :math:`m` implies :math:`v^{\\rm safe}_{m+1} \\ge 0`);
with a measured leader that jitters backwards by a few cm the gap can dip below
:math:`s_{\\rm jam}` by that much, never overlap for ``s_jam_m`` larger than the jitter.
Parameters are supplied by the caller (e.g. :func:`fit_speed_adaptation_pairs` on the Hefei
pairs for :math:`\\lambda, \\tau, \\alpha_\\zeta, \\sigma_\\zeta`); none is hard-coded.

Wave-travel-time analysis (:func:`ssa_wave_travel_time_analysis`): the analysis steps' own
:func:`wavetime.wave.wave_travel_time`, :func:`wavetime.wave.wave_travel_time_rate`,
:func:`wavetime.stats.adf_test` and :func:`wavetime.stats.vasicek_mle` run on the simulated
pair; :math:`w` is given, or calibrated with :func:`wavetime.newell.calibrate_newell`.
"""

from __future__ import annotations

from ..results import SpeedAdaptationFit, SpeedAdaptationPoolFit
from .analysis import ssa_wave_travel_time_analysis
from .fit import fit_speed_adaptation, fit_speed_adaptation_pairs
from .simulate import BOUND_CODES, SSAParams, simulate_ssa_pair

__all__ = [
    "BOUND_CODES",
    "SSAParams",
    "SpeedAdaptationFit",
    "SpeedAdaptationPoolFit",
    "fit_speed_adaptation",
    "fit_speed_adaptation_pairs",
    "simulate_ssa_pair",
    "ssa_wave_travel_time_analysis",
]
