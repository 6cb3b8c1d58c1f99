"""The paper-vs-ours scorecard: every number the paper reports that we can compute, side by side.

``data/paper/paper_numbers.csv`` lists the paper's numbers, one per row (Tables 1-3, the share
of mean-reverting series of sections 3.2 and 4, the oscillation intervals of section 4, the
example statistics of Figs. 4-6, the parameter sets of Figs. 11 and 13, the sample size of
Fig. 12 and the SSA estimates of Fig. 14) with a reference to the section / table / figure and
the line of the paper's markdown. :func:`build_scorecard` puts our value beside each one, the
relative difference, and - where the numbers differ by design - a short reason (``why``).

Choices (each is tested)
------------------------
* **Units.** The paper's numbers are stored in the unit it prints (``v_max`` in km/h, the
  share in %); our values are converted to that unit here (m/s x 3.6, share x 100).
* **Relative difference** ``(ours - paper) / |paper|``; NaN where the paper's value is 0 or
  missing, or ours is missing.
* **Qualitative claims** (Fig. 9 "eq. 26 predicts ... quite well", Fig. 12 "the errors are
  rather small") have no paper number (``paper`` blank, ``note`` starting with
  ``qualitative``); we still report our number: the relative error of the simulated against
  the analytical speed standard deviation at car 25 (and the largest over the cars), the median
  ARMPSE.
* **Not comparable** rows (Fig. 11: the parameters are *inputs* of the bottleneck simulation,
  not estimates; ``note`` starting with ``not comparable``) keep the paper's value, ``ours`` is
  NaN and ``why`` says so.
* **Table 3's set**: the ``table3`` rule's output carries the paper's row and one row per
  calibrated set; ours is the set the caller names (``table3_set``), by default the first one
  (the set Fig. 10 shows); without a ``set`` column several rows give their median.
* **Fig. 9 at car 25**: if the Fig. 9 data has no car 25, the largest car number is used and
  ``why`` says which.
* **Section 4 interval types**: an interval counts as "leader stopped" when the leader's
  minimum speed in it is below :data:`STOP_SPEED_MPS` (1 m/s = 3.6 km/h, between a stop and
  the paper's other type, "decelerated to 10 km/h" = 2.8 m/s).
* **Missing inputs** never raise: the row's ``ours`` is NaN and ``why`` starts with
  ``not computed:`` and names the missing input. Malformed inputs (missing columns) raise
  :class:`wavetime.errors.WavetimeInputError`.
* **The ``why`` texts** live in one mapping, :data:`WHY`, keyed by
  ``(artefact, quantity, statistic)`` with ``"*"`` as a wildcard; the most specific key wins.
  They are templates filled with the data set description the caller passes (``datasets``)
  and with numbers derived from the row (e.g. the series length a t-statistic implies).

Why the paper's mean |t| cannot be reproduced (Tables 1-2)
----------------------------------------------------------
For the Vasicek MLE (eq. 13-16) with observed-information standard errors,
``SE(sigma_hat) ~ sigma_hat / sqrt(2 M)`` (the Gaussian scale estimate), so ``t_sigma ~
sqrt(2 M)`` whatever the data; and ``SE(alpha_hat) ~ sqrt(2 alpha / (M dt))`` for ``alpha dt
<< 1``, so ``t_alpha ~ sqrt(alpha M dt / 2)``. The paper's mean ``|t_sigma|`` = 859.3 (Table 1)
thus needs ``M ~ 859.3^2 / 2 = 3.7e5`` samples per series (10 h at dt = 0.1 s), and its
``|t_alpha|`` = 73.6 at mean ``alpha`` = 0.432 /s needs ``M ~ 2.5e5``: far longer than the
stationary runs the paper describes. The tests check both approximations on simulated series.
"""

from ._shared import PAPER_COLUMNS, ROBUST_SUFFIX, SCORECARD_COLUMNS, STOP_SPEED_MPS
from .inputs import interval_summary, read_scorecard_inputs
from .paper_numbers import load_paper_numbers
from .render import scorecard_html, scorecard_summary
from .rows import build_scorecard
from .why import WHY

__all__ = [
    "PAPER_COLUMNS",
    "SCORECARD_COLUMNS",
    "ROBUST_SUFFIX",
    "WHY",
    "STOP_SPEED_MPS",
    "load_paper_numbers",
    "build_scorecard",
    "interval_summary",
    "read_scorecard_inputs",
    "scorecard_summary",
    "scorecard_html",
]
