"""Why our numbers differ from the paper's by design: the :data:`WHY` templates and their fields."""

from __future__ import annotations

import math
import string
from collections.abc import Mapping
from typing import Any

import pandas as pd

from ._shared import (
    PAPER_DT_S,
)

_FIG_CRITERIA = {
    "Fig. 4": "the largest leader speed std",
    "Fig. 5": "the smallest leader speed std",
    "Fig. 6": "the smallest tau~ std among the top quartile of leader speed std",
}

_T_SIGMA = (
    "not reproducible at these series lengths: with observed-information SEs an "
    "exact-likelihood fit has SE(sigma) ~ sigma/sqrt(2M), i.e. t_sigma ~ sqrt(2M) whatever "
    "the data, so the paper's mean |t| = {paper:.1f} needs M ~ {m_paper:.1e} samples per "
    "series ({h_paper:.1f} h at dt = 0.1 s); ours, {ours:.1f}, corresponds to "
    "M ~ {m_ours:.1e} (our series length)"
)
_T_ALPHA = (
    "not reproducible at these series lengths: t_alpha ~ sqrt(alpha M dt/2) for an "
    "exact-likelihood fit (SE(alpha) ~ sqrt(2 alpha/(M dt))), so mean |t| = {paper:.1f} at "
    "the paper's mean alpha = {alpha_paper:.3g} /s needs M ~ {m_paper:.1e} samples per series "
    "({h_paper:.1f} h at dt = 0.1 s); see the sigma row"
)
_T_MU = (
    "not reproducible at these series lengths: like every t-statistic of the fit, t_mu grows "
    "like sqrt(M); the alpha and sigma rows show the series length the paper's values imply"
)

#: The reasons why our numbers differ from the paper's by design, keyed by
#: ``(artefact, quantity, statistic)``; ``"*"`` matches anything, the most specific key wins.
#: Templates: ``{dataset}`` (the caller's description of our data), ``{paper}``, ``{ours}`` and
#: row-specific fields (t-statistics: ``m_paper``, ``h_paper``, ``m_ours``, ``alpha_paper``).
WHY: dict[tuple[str, str, str], str] = {
    ("Table 1", "*", "*"): (
        "different data: ours is {dataset}, not the paper's 624 stationary-state xi series of the "
        "25-car Hefei platoon runs"
    ),
    ("Table 1", "sigma", "mean_abs_t"): _T_SIGMA,
    ("Table 1", "alpha", "mean_abs_t"): _T_ALPHA,
    ("Table 1", "mu", "mean_abs_t"): _T_MU,
    ("Table 1", "mean_reverting", "*"): (
        "different data: ADF on {dataset}, not on the paper's 624 series; the paper does not "
        "state its ADF settings (lags, deterministic terms)"
    ),
    ("Table 2", "*", "*"): (
        "different data: ours is {dataset}, not the paper's 4 km suburban 5-car experiment "
        "(160 xi series: 4 followers x 40 oscillation intervals)"
    ),
    ("Table 2", "sigma", "mean_abs_t"): _T_SIGMA,
    ("Table 2", "alpha", "mean_abs_t"): _T_ALPHA,
    ("Table 2", "mu", "mean_abs_t"): _T_MU,
    ("Table 2", "mean_reverting", "*"): (
        "different data: ADF on {dataset}, not on the paper's 160 series; the paper does not "
        "state its ADF settings (lags, deterministic terms)"
    ),
    ("Sec. 4", "*", "*"): (
        "different data: the oscillation intervals found in {dataset}, not the paper's 40 "
        "intervals (2 per round) of its 4 km suburban 5-car experiment"
    ),
    ("Sec. 4", "oscillation_intervals", "leader_stopped"): (
        "different data: intervals of {dataset} whose leader's minimum speed is below "
        "{stop_mps} m/s, not the paper's 19 stops"
    ),
    ("Sec. 4", "oscillation_intervals", "leader_slowed"): (
        "different data: intervals of {dataset} whose leader's minimum speed is at least "
        "{stop_mps} m/s, not the paper's 21 decelerations to 10 km/h"
    ),
    ("Fig. 4", "*", "*"): (
        "different pair by design: ours is the window with {criterion} among the {dataset} "
        "pairs (wavetime.pipeline.select_figure_windows); the paper shows hand-picked example pairs"
    ),
    ("Fig. 5", "*", "*"): (
        "different pair by design: ours is the window with {criterion} among the {dataset} "
        "pairs (wavetime.pipeline.select_figure_windows); the paper shows hand-picked example pairs"
    ),
    ("Fig. 6", "*", "*"): (
        "different pair by design: ours is the window with {criterion} among the {dataset} "
        "pairs (wavetime.pipeline.select_figure_windows); the paper shows hand-picked example pairs"
    ),
    ("Fig. 9", "*", "*"): (
        "qualitative in the paper ('predicts quite well', no number): ours compares our "
        "simulation ({dataset}) with eq. 26 in its dimensionally consistent form sqrt(n) w "
        "sigma~ (eq. 25 drops the w/tau of eq. 23)"
    ),
    ("Table 3", "*", "*"): (
        "different data: eq. 27 calibrated on {dataset}, not on the paper's 25-car Hefei platoon "
        "runs (leader at 50/40/30 km/h, Fig. 10)"
    ),
    ("Fig. 11", "*", "*"): (
        "not comparable: an input of the bottleneck simulation (section 6.2), not an estimate"
    ),
    ("Fig. 11", "a", "*"): (
        "not comparable: an input of the bottleneck simulation (section 6.2), not an estimate; "
        "the paper's a = 1.0 m/s^2 here differs from Table 3's 0.5"
    ),
    ("Fig. 12", "*", "*"): (
        "different data: ours are the {dataset} pairs, not the paper's 160 trajectories "
        "(4 followers x 40 intervals)"
    ),
    ("Fig. 12", "armpse", "median"): (
        "qualitative in the paper ('the errors are rather small', values only in the figure "
        "image): ours is the median ARMPSE (eq. 29) over the {dataset} pairs; eq. 28 as printed "
        "shrinks like 1/sqrt(M) with the record length"
    ),
    ("Fig. 13", "*", "*"): (
        "different pair: ours is our example pair ({statistic}) calibrated by eq. 28-29 on "
        "{dataset}; the paper's examples are two of its 160 trajectories"
    ),
    ("Sec. 3.2", "xi_ou_process", "*"): (
        "a model comparison, not an estimate: each series of {dataset} is fitted by the "
        "continuous-time family of wavetime.tau_models (iou = the paper's eq. 7, ou, ouf; exact "
        "likelihood with measurement error and smoothing) and one member selected (AICc, with "
        "a unit-root test of the right size across iou-ouf); ours is the share the paper's "
        "model wins"
    ),
    ("Fig. 10", "oscillation_growth", "*"): (
        "qualitative in the paper ('increases in a concave way ... agrees with the experimental "
        "results quite well', fitted to the data it is compared with); ours is a prediction: "
        "the paper's model (Table 3) driven by each run's real leader, R runs from the recorded "
        "initial state, its sigma_v(n) against the observed one ({dataset})"
    ),
    ("Fig. 14", "*", "*"): (
        "reconstructed SSA: the SSA model's equations and parameters (Tian et al. 2019) are not "
        "available; ours is the SSA-type model of wavetime.ssa ({dataset}), so its xi statistics "
        "differ by construction"
    ),
    ("*", "*", "*"): "",
}


def _why_template(artefact: str, quantity: str, statistic: str) -> str:
    for a in (artefact, "*"):
        for q in (quantity, "*"):
            for s in (statistic, "*"):
                if (a, q, s) in WHY:
                    return WHY[(a, q, s)]
    return ""


class _Fields(dict):
    def __missing__(self, key: str) -> str:
        return "{" + key + "}"


def _fill(template: str, fields: Mapping[str, Any]) -> str:
    """Fill a :data:`WHY` template; unknown fields are left as written, bad formats as text."""
    try:
        return string.Formatter().vformat(template, (), _Fields(fields))
    except (ValueError, TypeError):
        return template


def _t_fields(
    artefact: str, quantity: str, paper_value: float, ours: float, paper: pd.DataFrame
) -> dict[str, Any]:
    """Series lengths implied by a mean |t| (package docstring).

    t_sigma ~ sqrt(2M), t_alpha ~ sqrt(alpha M dt / 2).
    """
    f: dict[str, Any] = {}
    if quantity == "sigma":
        m = paper_value**2 / 2.0
        f.update(m_paper=m, h_paper=m * PAPER_DT_S / 3600.0, m_ours=ours**2 / 2.0)
    elif quantity == "alpha":
        sel = paper[
            (paper["artefact"] == artefact)
            & (paper["quantity"] == "alpha")
            & (paper["statistic"] == "mean")
        ]
        alpha = float(sel["paper"].iloc[0]) if len(sel) else math.nan
        m = 2.0 * paper_value**2 / (alpha * PAPER_DT_S) if alpha > 0 else math.nan
        f.update(alpha_paper=alpha, m_paper=m, h_paper=m * PAPER_DT_S / 3600.0)
    return f
