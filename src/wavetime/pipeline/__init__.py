"""The paper's steps and experiments applied to whole runs and datasets (tables in, tables out).

This is the glue every workflow script calls, so each script is a read–call–write. The science
lives in the concept modules (:mod:`~wavetime.newell`, :mod:`~wavetime.wave`,
:mod:`~wavetime.stats`, :mod:`~wavetime.model`, :mod:`~wavetime.ssa`,
:mod:`~wavetime.calibration`); the functions here apply it to the canonical tables the workflow
passes around. Every function is pure: same inputs, same output rows in the same order.

* :mod:`.analysis` — steps 2-6 of the data analysis (section 3): Newell calibration and its RMSPE
  landscape, wave travel time, ADF tests and the Vasicek MLE, Tables 1-2;
* :mod:`.figures` — figure and table data: the Figs. 4-7 window choice and panels, Table 3
  and the panels of Figs. 10, 13 and 14;
* :mod:`.robust` — the processing-robust OU fit, the Δt diagnostic, the adequacy tests and
  Tables 1-2 with both estimators;
* :mod:`.sensitivity` — Tables 1-2 under a scaled w, other ADF lag rules, position noise;
* :mod:`.stochastic_model` — the simulation experiments and calibrations of the stochastic model
  (sections 5-7: Fig. 9, Fig. 11 (c, d), Fig. 14, Table 3, Figs. 12-13).
"""

from .analysis import (
    ADF_COLUMNS,
    NEWELL_COLUMNS,
    SERIES_KEYS,
    VASICEK_COLUMNS,
    WTT_COLUMNS,
    calibrate_run,
    concat_sorted,
    identifiability_summary,
    landscape_grid,
    landscape_run,
    landscape_runs,
    newell_calibration_kwargs,
    pairs_of,
    paper_table,
    split_stationarity,
    stationarity_run,
    table_notes,
    wave_travel_time_run,
)
from .figures import (
    BAND_COLUMNS,
    TABLE3_UNITS,
    figure_windows,
    no_window_note,
    pair_windows,
    panels_from_series,
    platoon_panels,
    select_figure_windows,
    ssa_start_position,
    table3_frames,
    trajectory_panels,
    window_series,
)
from .robust import (
    ADEQUACY_COLUMNS,
    INTERVAL_COLUMNS,
    ROBUST_COLUMNS,
    adequacy_run,
    both_estimators_table,
    by_interval_run,
    interval_summary,
    robust_notes,
    robust_run,
    table_display,
)
from .sensitivity import sensitivity_run, sensitivity_summary
from .stochastic_model import (
    PLATOON_COLUMNS,
    bottleneck_experiment,
    model_params,
    pick_trajectory_examples,
    platoon_calibration_experiment,
    sqrt_n_experiment,
    ssa_experiment,
    trajectory_band_frames,
    trajectory_calibration_run,
)

__all__ = [
    # robust OU fit, dt diagnostic, adequacy
    "ROBUST_COLUMNS",
    "INTERVAL_COLUMNS",
    "ADEQUACY_COLUMNS",
    "robust_run",
    "by_interval_run",
    "adequacy_run",
    "both_estimators_table",
    "robust_notes",
    "interval_summary",
    "table_display",
    # data analysis (section 3)
    "SERIES_KEYS",
    "NEWELL_COLUMNS",
    "WTT_COLUMNS",
    "ADF_COLUMNS",
    "VASICEK_COLUMNS",
    "pairs_of",
    "newell_calibration_kwargs",
    "calibrate_run",
    "landscape_run",
    "landscape_runs",
    "identifiability_summary",
    "landscape_grid",
    "wave_travel_time_run",
    "stationarity_run",
    "split_stationarity",
    "paper_table",
    "table_notes",
    "concat_sorted",
    # figures
    "figure_windows",
    "no_window_note",
    "pair_windows",
    "select_figure_windows",
    "window_series",
    "panels_from_series",
    "TABLE3_UNITS",
    "table3_frames",
    "platoon_panels",
    "BAND_COLUMNS",
    "trajectory_panels",
    "ssa_start_position",
    # sensitivity
    "sensitivity_run",
    "sensitivity_summary",
    # stochastic model (sections 5-7)
    "model_params",
    "sqrt_n_experiment",
    "bottleneck_experiment",
    "ssa_experiment",
    "platoon_calibration_experiment",
    "PLATOON_COLUMNS",
    "trajectory_calibration_run",
    "pick_trajectory_examples",
    "trajectory_band_frames",
]
