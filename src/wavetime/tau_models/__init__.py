"""Which stochastic process the wave travel time τ̃ follows: a continuous-time model family.

The paper models ξ = dτ̃/dt as an OU process (eq. 7), so τ̃ is its integral. This subpackage
fits a nested family of linear Gaussian continuous-time models to τ̃ observed with
measurement error and moving-average smoothing, by exact likelihood, and chooses among them
(the practice of ctmm / crawl in movement ecology):

* ``iou`` — the paper's model: ξ OU at rate α, τ̃ its integral (κ = 0, a unit root);
* ``ou`` — τ̃ itself OU at rate κ (no memory in ξ);
* ``ouf`` — both: τ̃ mean-reverting at κ with an OU rate at α (CAR(2); complex roots are a
  damped oscillation, its period reported);

each also with the follower's speed as a regressor (``+speed``: τ̃ = m + b(v − v̄) + process).

Modules: :mod:`.family` (the members, Van Loan discretisation, stationary law, simulation),
:mod:`.likelihood` (the exact banded likelihood of the increments), :mod:`.fit` (one member,
intervals, validity), :mod:`.critical` (the unit-root boundary's critical values),
:mod:`.compare` (all members of a series and the selection rule), :mod:`.pooled` (series
sharing one parameter vector), :mod:`.variogram` (empirical and model semivariograms,
bootstrap bands), :mod:`.results` (the row types and their columns/units).
"""

from .compare import compare_series, prepare_series, select
from .critical import critical_value
from .family import MEMBERS, Rates, rates_from_car2, simulate_member, stationary_cov, transition
from .fit import Series, fit_member, member_names, w_scale_sd
from .results import TAU_MODELS_TABLE, MemberFit, PooledFit, columns, to_frame, units

__all__ = [
    "MEMBERS",
    "MemberFit",
    "PooledFit",
    "Rates",
    "Series",
    "TAU_MODELS_TABLE",
    "columns",
    "compare_series",
    "critical_value",
    "fit_member",
    "member_names",
    "prepare_series",
    "rates_from_car2",
    "select",
    "simulate_member",
    "stationary_cov",
    "to_frame",
    "transition",
    "units",
    "w_scale_sd",
]
