"""Every figure (Figs. 3-14) and rendered table (Tables 1-3) of the paper, as matplotlib Figures.

Each public function takes pandas DataFrames / numpy arrays with the canonical column names of
``docs/DESIGN.md`` and returns a :class:`matplotlib.figure.Figure`. Nothing here writes a file:
callers save with :func:`wavetime.meta.save_png` (byte-reproducible, no ``Software`` chunk).

House rules applied to every figure
-----------------------------------
* Figures are built on :class:`matplotlib.figure.Figure` directly (no pyplot state, nothing to
  close, safe in parallel jobs); the Agg backend is selected at import unless pyplot was
  already imported by the caller (so an interactive session keeps its backend).
* Every axis label (and colour-bar label) carries its unit in parentheses; dimensionless
  quantities say so: ``(–)`` for pure numbers (car number, RMSPE, scaling factor), ``(s/s)``
  for :math:`\\xi_n = d\\tilde\\tau_n/dt` (Sect. 3.2).
* The figure title (``suptitle``) names the paper artefact. Functions drawing one fixed
  figure (``fig03_…``, ``fig07_…`` …) prefix ``"Fig. N — "`` unless the caller's title already
  starts with ``"Fig. N"``; :func:`fig_tau_tilde_pairs` serves Figs. 4-6, so its caller names
  the figure. Panel titles carry the data set / run / pair label the caller passes.
* Colours are the Okabe-Ito colour-blind-safe palette; speed colour maps are ``viridis``
  (perceptually uniform, colour-blind safe) where the paper used a rainbow map. Lines are
  also told apart by line style/marker, not by colour alone.
* Deterministic: no random jitter, no timestamps, constrained layout; the same inputs give
  byte-identical PNGs. Sizes at most 12 x 8 in (at 120 dpi).

Choices where the paper is ambiguous (documented per function as well)
----------------------------------------------------------------------
* Fig. 8 "trajectories with relocated position that starts from zero": one offset for the
  whole platoon (the smallest position at the first sample, i.e. the rear car's start), so
  the rear car starts at 0 m and the spacings are preserved.
* Fig. 14 / sensitivity: :math:`\\xi_n` is dimensionless, so in Eq. (7) :math:`\\alpha` is in
  1/s and :math:`\\sigma` in 1/√s; the paper's "σ = 0.022 s" is printed with the consistent
  unit s^-1/2.
* Fig. 11 accepts 1-4 panels (the paper has 4; the NGSIM empirical panels (a, b) are
  optional); the colour scale is fixed to 0-25 m/s by default, as in the paper.
* ``rmspe_landscape_plot``: ``rmspe[i, j]`` is the value at ``tau_grid_s[i]``,
  ``w_grid_mps[j]``; non-positive or non-finite values are left blank (grey).
"""

from __future__ import annotations

import sys

import matplotlib

if "matplotlib.pyplot" not in sys.modules:  # headless pipeline; keep a user's backend otherwise
    matplotlib.use("Agg")

from ._shared import OKABE_ITO
from .analysis import (
    fig03_spatiotemporal,
    fig07_xi,
    fig08_oscillation,
    fig_tau_tilde_pairs,
    rmspe_landscape_plot,
    sensitivity_plot,
)
from .model import (
    fig09_sqrt_n,
    fig10_platoon,
    fig11_bottleneck,
    fig12_armpse,
    fig13_trajectory,
    fig14_ssa,
)
from .robust import ou_by_interval_plot
from .tables import render_table
from .tau_models import tau_steps_plot, tau_variogram_plot

__all__ = [
    "OKABE_ITO",
    "render_table",
    "fig03_spatiotemporal",
    "fig_tau_tilde_pairs",
    "fig07_xi",
    "fig08_oscillation",
    "fig09_sqrt_n",
    "fig10_platoon",
    "fig11_bottleneck",
    "fig12_armpse",
    "fig13_trajectory",
    "fig14_ssa",
    "rmspe_landscape_plot",
    "sensitivity_plot",
    "ou_by_interval_plot",
    "tau_steps_plot",
    "tau_variogram_plot",
]
