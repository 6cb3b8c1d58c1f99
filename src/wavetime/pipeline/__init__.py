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

The names below are imported from their submodule on first use (:mod:`wavetime._lazy`), so
``import wavetime.pipeline.batch`` (every batch step's job) does not import the stochastic
model's numba kernels, statsmodels or the figure code it never calls; ``from wavetime.pipeline
import X`` works as before.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .._lazy import lazy_exports

if TYPE_CHECKING:
    from .analysis import ADF_COLUMNS as ADF_COLUMNS
    from .analysis import NEWELL_COLUMNS as NEWELL_COLUMNS
    from .analysis import SERIES_KEYS as SERIES_KEYS
    from .analysis import VASICEK_COLUMNS as VASICEK_COLUMNS
    from .analysis import WTT_COLUMNS as WTT_COLUMNS
    from .analysis import calibrate_run as calibrate_run
    from .analysis import concat_sorted as concat_sorted
    from .analysis import identifiability_summary as identifiability_summary
    from .analysis import landscape_grid as landscape_grid
    from .analysis import landscape_run as landscape_run
    from .analysis import landscape_runs as landscape_runs
    from .analysis import newell_calibration_kwargs as newell_calibration_kwargs
    from .analysis import pairs_of as pairs_of
    from .analysis import paper_table as paper_table
    from .analysis import split_stationarity as split_stationarity
    from .analysis import stationarity_run as stationarity_run
    from .analysis import table_notes as table_notes
    from .analysis import wave_travel_time_run as wave_travel_time_run
    from .figures import BAND_COLUMNS as BAND_COLUMNS
    from .figures import TABLE3_UNITS as TABLE3_UNITS
    from .figures import figure_windows as figure_windows
    from .figures import no_window_note as no_window_note
    from .figures import pair_windows as pair_windows
    from .figures import panels_from_series as panels_from_series
    from .figures import platoon_panels as platoon_panels
    from .figures import select_figure_windows as select_figure_windows
    from .figures import ssa_start_position as ssa_start_position
    from .figures import table3_frames as table3_frames
    from .figures import trajectory_panels as trajectory_panels
    from .figures import window_series as window_series
    from .robust import ADEQUACY_COLUMNS as ADEQUACY_COLUMNS
    from .robust import INTERVAL_COLUMNS as INTERVAL_COLUMNS
    from .robust import ROBUST_COLUMNS as ROBUST_COLUMNS
    from .robust import adequacy_run as adequacy_run
    from .robust import both_estimators_table as both_estimators_table
    from .robust import by_interval_run as by_interval_run
    from .robust import interval_summary as interval_summary
    from .robust import robust_notes as robust_notes
    from .robust import robust_run as robust_run
    from .robust import table_display as table_display
    from .sensitivity import sensitivity_run as sensitivity_run
    from .sensitivity import sensitivity_summary as sensitivity_summary
    from .stochastic_model import PLATOON_COLUMNS as PLATOON_COLUMNS
    from .stochastic_model import bottleneck_experiment as bottleneck_experiment
    from .stochastic_model import model_params as model_params
    from .stochastic_model import pick_trajectory_examples as pick_trajectory_examples
    from .stochastic_model import platoon_calibration_experiment as platoon_calibration_experiment
    from .stochastic_model import sqrt_n_experiment as sqrt_n_experiment
    from .stochastic_model import ssa_experiment as ssa_experiment
    from .stochastic_model import trajectory_band_frames as trajectory_band_frames
    from .stochastic_model import trajectory_calibration_run as trajectory_calibration_run

#: each public name's submodule (the imports above, for the type checker, list the same)
_EXPORTS: dict[str, tuple[str, ...]] = {
    "analysis": (
        "ADF_COLUMNS",
        "NEWELL_COLUMNS",
        "SERIES_KEYS",
        "VASICEK_COLUMNS",
        "WTT_COLUMNS",
        "calibrate_run",
        "concat_sorted",
        "identifiability_summary",
        "landscape_grid",
        "landscape_run",
        "landscape_runs",
        "newell_calibration_kwargs",
        "pairs_of",
        "paper_table",
        "split_stationarity",
        "stationarity_run",
        "table_notes",
        "wave_travel_time_run",
    ),
    "figures": (
        "BAND_COLUMNS",
        "TABLE3_UNITS",
        "figure_windows",
        "no_window_note",
        "pair_windows",
        "panels_from_series",
        "platoon_panels",
        "select_figure_windows",
        "ssa_start_position",
        "table3_frames",
        "trajectory_panels",
        "window_series",
    ),
    "robust": (
        "ADEQUACY_COLUMNS",
        "INTERVAL_COLUMNS",
        "ROBUST_COLUMNS",
        "adequacy_run",
        "both_estimators_table",
        "by_interval_run",
        "interval_summary",
        "robust_notes",
        "robust_run",
        "table_display",
    ),
    "sensitivity": (
        "sensitivity_run",
        "sensitivity_summary",
    ),
    "stochastic_model": (
        "PLATOON_COLUMNS",
        "bottleneck_experiment",
        "model_params",
        "pick_trajectory_examples",
        "platoon_calibration_experiment",
        "sqrt_n_experiment",
        "ssa_experiment",
        "trajectory_band_frames",
        "trajectory_calibration_run",
    ),
}
__all__, __getattr__, __dir__ = lazy_exports(__name__, _EXPORTS)
