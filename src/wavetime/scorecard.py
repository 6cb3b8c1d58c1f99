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

from __future__ import annotations

import json
import math
import os
import string
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from .errors import input_error

__all__ = [
    "PAPER_COLUMNS",
    "SCORECARD_COLUMNS",
    "WHY",
    "STOP_SPEED_MPS",
    "load_paper_numbers",
    "build_scorecard",
    "interval_summary",
    "read_scorecard_inputs",
    "scorecard_summary",
    "scorecard_html",
]

_WHERE = "wavetime.scorecard"

#: Columns of ``data/paper/paper_numbers.csv``, in this order.
PAPER_COLUMNS = ("artefact", "quantity", "statistic", "paper", "unit", "page_ref", "note")
#: Columns of the scorecard, in this order.
SCORECARD_COLUMNS = (
    "artefact",
    "quantity",
    "statistic",
    "paper",
    "ours",
    "unit",
    "dataset",
    "relative_difference",
    "why",
)
#: A section 4 interval whose leader's minimum speed is below this counts as "leader stopped".
STOP_SPEED_MPS = 1.0
#: The paper's sampling step (s), for the series length a t-statistic implies.
PAPER_DT_S = 0.1
KMH_PER_MPS = 3.6

_QUALITATIVE = "qualitative"
_NOT_COMPARABLE = "not comparable"
_NOT_COMPUTED = "not computed"

# Table 3 / Figs. 11, 13 quantity -> (our column, factor from our unit to the paper's unit)
_MODEL_PARAMS: dict[str, tuple[str, float]] = {
    "v_max": ("vmax_mps", KMH_PER_MPS),
    "a": ("a_mps2", 1.0),
    "tau": ("tau_s", 1.0),
    "sigma_tilde": ("sigma_tilde_s", 1.0),
    "s0": ("s0_m", 1.0),
    "tau_tilde_max": ("tau_tilde_max_s", 1.0),
}
_TABLE_STATS = ("sample_size", "median", "mean", "std", "mean_abs_t")
_TABLE_PARAMS = ("alpha", "mu", "sigma")
_FIG_PAIR_COLUMNS = {"leader_speed_std": "leader_speed_std_mps", "tau_tilde_std": "tau_tilde_std_s"}
_FIG09_CAR = ("car", "n", "vehicle")
_FIG09_SIM = ("std_sim_mps", "sim_std_mps", "simulated_std_mps", "speed_std_sim_mps")
_FIG09_THEORY = ("std_theory_mps", "theory_std_mps", "analytical_std_mps", "speed_std_theory_mps")
_FIG_CRITERIA = {
    "Fig. 4": "the largest leader speed std",
    "Fig. 5": "the smallest leader speed std",
    "Fig. 6": "the smallest tau~ std among the top quartile of leader speed std",
}

_T_SIGMA = (
    "not reproducible at these series lengths: with observed-information SEs an "
    "exact-likelihood fit has SE(sigma) ~ sigma/sqrt(2M), i.e. t_sigma ~ sqrt(2M) whatever "
    "the data, so the paper's mean |t| = {paper:.1f} needs M ~ {m_paper:.1e} samples per "
    "series ({h_paper:.1f} h at dt = 0.1 s); ours, {ours:.1f}, corresponds to M ~ {m_ours:.1e} (our series length)"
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
        "pairs (wavetime.steps.select_figure_windows); the paper shows hand-picked example pairs"
    ),
    ("Fig. 5", "*", "*"): (
        "different pair by design: ours is the window with {criterion} among the {dataset} "
        "pairs (wavetime.steps.select_figure_windows); the paper shows hand-picked example pairs"
    ),
    ("Fig. 6", "*", "*"): (
        "different pair by design: ours is the window with {criterion} among the {dataset} "
        "pairs (wavetime.steps.select_figure_windows); the paper shows hand-picked example pairs"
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
    ("Fig. 14", "*", "*"): (
        "reconstructed SSA: the SSA model's equations and parameters (Tian et al. 2019) are not "
        "available; ours is the SSA-type model of wavetime.ssa ({dataset}), so its xi statistics "
        "differ by construction"
    ),
    ("*", "*", "*"): "",
}


# =========================================================================== paper numbers
def _is_qualitative(note: str) -> bool:
    return str(note).strip().lower().startswith(_QUALITATIVE)


def _is_not_comparable(note: str, statistic: str) -> bool:
    return str(note).strip().lower().startswith(_NOT_COMPARABLE) or statistic == "input"


def load_paper_numbers(path: str | os.PathLike[str]) -> pd.DataFrame:
    """Read and validate ``data/paper/paper_numbers.csv`` (the numbers the paper reports).

    Parameters
    ----------
    path
        CSV with exactly the columns :data:`PAPER_COLUMNS`, one number per row.

    Returns
    -------
    pandas.DataFrame
        The columns of :data:`PAPER_COLUMNS` in that order; ``paper`` as float (NaN only for
        qualitative claims), the other columns as str.

    Raises
    ------
    WavetimeInputError
        Missing file or columns, an empty key field, a duplicated
        ``(artefact, quantity, statistic)``, or a ``paper`` value that is not a finite number
        (blank is allowed only when ``note`` starts with ``qualitative``). Rows are named by
        their line in the file.
    """
    p = Path(path)
    if not p.is_file():
        raise input_error(
            p, "file", "no such file", "the paper numbers CSV (data/paper/paper_numbers.csv)"
        )
    try:
        raw = pd.read_csv(p, dtype=str, keep_default_na=False)
    except (pd.errors.ParserError, UnicodeDecodeError, pd.errors.EmptyDataError) as exc:
        raise input_error(
            p, "file", f"unreadable CSV ({exc})", f"a CSV with columns {list(PAPER_COLUMNS)}"
        ) from None
    cols = [str(c).strip() for c in raw.columns]
    if sorted(cols) != sorted(PAPER_COLUMNS):
        missing = [c for c in PAPER_COLUMNS if c not in cols]
        extra = [c for c in cols if c not in PAPER_COLUMNS]
        raise input_error(
            p,
            "header",
            f"columns {cols} (missing {missing}, unexpected {extra})",
            f"exactly the columns {list(PAPER_COLUMNS)}",
        )
    raw.columns = cols
    df = raw[list(PAPER_COLUMNS)].apply(lambda s: s.str.strip())
    values = []
    for i, row in enumerate(df.itertuples(index=False)):
        line = f"row {i + 1} (line {i + 2})"
        for name in ("artefact", "quantity", "statistic", "unit", "page_ref"):
            if not getattr(row, name):
                raise input_error(
                    p, f"{line}, column '{name}'", "an empty value", "a non-empty text"
                )
        text = row.paper
        if text == "":
            if not _is_qualitative(row.note):
                raise input_error(
                    p,
                    f"{line}, column 'paper'",
                    "an empty value",
                    "a finite number (blank only when 'note' starts with 'qualitative')",
                )
            values.append(math.nan)
            continue
        try:
            v = float(text)
        except ValueError:
            raise input_error(p, f"{line}, column 'paper'", repr(text), "a finite number") from None
        if not math.isfinite(v):
            raise input_error(p, f"{line}, column 'paper'", repr(text), "a finite number")
        values.append(v)
    df["paper"] = np.asarray(values, dtype=float)
    dup = df.duplicated(["artefact", "quantity", "statistic"], keep="first")
    if dup.any():
        i = int(np.flatnonzero(dup.to_numpy())[0])
        r = df.iloc[i]
        raise input_error(
            p,
            f"row {i + 1} (line {i + 2})",
            f"a second row for ({r['artefact']}, {r['quantity']}, {r['statistic']})",
            "one row per (artefact, quantity, statistic)",
        )
    return df.reset_index(drop=True)


# =========================================================================== helpers
class _Missing(Exception):
    """Our value cannot be computed; the message is the reason."""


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


def _require(df: Any, name: str, columns: tuple[str, ...] | list[str]) -> pd.DataFrame:
    if not isinstance(df, pd.DataFrame):
        raise input_error(
            _WHERE, f"argument '{name}'", type(df).__name__, "a pandas DataFrame or None"
        )
    missing = [c for c in columns if c not in df.columns]
    if missing:
        raise input_error(
            _WHERE,
            f"argument '{name}'",
            f"columns {list(df.columns)} (missing {missing})",
            f"columns {list(columns)}",
        )
    return df


def _pick_column(df: pd.DataFrame, name: str, options: tuple[str, ...]) -> str:
    for c in options:
        if c in df.columns:
            return c
    raise input_error(
        _WHERE,
        f"argument '{name}'",
        f"columns {list(df.columns)}",
        f"one of the columns {list(options)}",
    )


def _finite(value: Any, what: str) -> float:
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise _Missing(f"{what} is {value!r}, not a number") from None
    if not math.isfinite(v):
        raise _Missing(f"{what} is {v}")
    return v


def _table_value(
    table: pd.DataFrame | None,
    meta: Mapping[str, Any] | None,
    name: str,
    quantity: str,
    statistic: str,
) -> float:
    if quantity == "mean_reverting":
        if meta is None:
            raise _Missing(f"no {name}_meta input")
        mr = meta.get("mean_reverting") if isinstance(meta, Mapping) else None
        if not isinstance(mr, Mapping) or not {"k", "n"} <= set(mr):
            raise _Missing(f"{name}_meta has no 'mean_reverting' with k and n")
        if statistic == "share":
            n = _finite(mr["n"], f"{name}_meta mean_reverting.n")
            if n <= 0:
                raise _Missing(f"{name}_meta mean_reverting.n is {n:g}")
            return 100.0 * _finite(mr["k"], f"{name}_meta mean_reverting.k") / n
        if statistic in ("k", "n"):
            return _finite(mr[statistic], f"{name}_meta mean_reverting.{statistic}")
        raise _Missing(f"unknown statistic '{statistic}' for mean_reverting")
    if table is None:
        raise _Missing(f"no {name} input")
    if statistic not in _TABLE_STATS or quantity not in _TABLE_PARAMS:
        raise _Missing(f"{name} has no ({quantity}, {statistic})")
    rows = table[table["parameter"].astype(str) == quantity]
    if rows.empty:
        raise _Missing(f"{name} has no row '{quantity}'")
    return _finite(rows[statistic].iloc[0], f"{name} {quantity} {statistic}")


def _table3_rows(df: pd.DataFrame, table3_set: str | None) -> tuple[pd.DataFrame, str]:
    """Our calibrated set(s) of ``table3``: rows whose ``set`` starts with "paper" are dropped."""
    if "set" not in df.columns:
        return df, ""
    names = df["set"].astype(str)
    ours = df[~names.str.lower().str.startswith("paper")]
    if table3_set is not None:
        rows = ours[ours["set"].astype(str) == table3_set]
        if rows.empty:
            raise _Missing(
                f"table3 has no set '{table3_set}' (sets: {', '.join(ours['set'].astype(str))})"
            )
        return rows.head(1), f" (set '{table3_set}')"
    if ours.empty:
        raise _Missing("table3 has only the paper's row")
    note = f" (set '{ours['set'].iloc[0]}'" + (
        f", the first of {len(ours)} sets)" if len(ours) > 1 else ")"
    )
    return ours.head(1), note


def _model_value(
    df: pd.DataFrame | None, name: str, quantity: str, table3_set: str | None = None
) -> tuple[float, str]:
    if df is None:
        raise _Missing(f"no {name} input")
    if quantity not in _MODEL_PARAMS:
        raise _Missing(f"unknown parameter '{quantity}'")
    df, set_note = _table3_rows(df, table3_set)
    col, factor = _MODEL_PARAMS[quantity]
    vals = pd.to_numeric(df[col], errors="coerce").to_numpy(dtype=float)
    vals = vals[np.isfinite(vals)]
    if vals.size == 0:
        raise _Missing(f"{name} has no finite '{col}'")
    note = set_note if vals.size == 1 else f" (ours: median of {vals.size} calibrated sets)"
    return float(np.median(vals)) * factor, note


def _panel_rows(df: pd.DataFrame) -> pd.DataFrame:
    """One row per panel, in panel order (long-form figure data or one row per window)."""
    if "panel" in df.columns:
        return df.groupby("panel", sort=True).head(1).sort_values("panel", kind="stable")
    return df


def _panel_index(statistic: str) -> int:
    if statistic.startswith("panel_") and len(statistic) == 7 and statistic[6].isalpha():
        return ord(statistic[6].lower()) - 97
    raise _Missing(f"statistic '{statistic}' is not a panel")


def _fig_pair_value(df: pd.DataFrame | None, name: str, quantity: str, statistic: str) -> float:
    if df is None:
        raise _Missing(f"no {name} input")
    col = _FIG_PAIR_COLUMNS.get(quantity)
    if col is None:
        raise _Missing(f"unknown quantity '{quantity}'")
    panels = _panel_rows(df)
    i = _panel_index(statistic)
    if i >= len(panels):
        raise _Missing(f"{name} has {len(panels)} panels, no {statistic}")
    return _finite(panels[col].iloc[i], f"{name} {statistic} {col}")


_PAIR_KEYS = ["dataset", "run", "follower"]


def _panel_letter(label: Any) -> str:
    """Panel label -> letter: 0, 1, … -> a, b, …; "a", "(a)", "panel_a" -> a."""
    if isinstance(label, (int, np.integer)) or (isinstance(label, str) and label.strip().isdigit()):
        return chr(97 + int(label))
    return str(label).replace("panel_", "").strip("() ").lower()


def _fig13_panels(fig13: pd.DataFrame, fig12: pd.DataFrame | None) -> pd.DataFrame:
    """One row per Fig. 13 panel with the parameter columns (from fig13, or joined from fig12)."""
    params = [c for c, _ in _MODEL_PARAMS.values()]
    rows = _panel_rows(fig13).copy()
    rows["_letter"] = [_panel_letter(v) for v in rows["panel"]]
    if all(c in rows.columns for c in params):
        return rows
    if (
        fig12 is not None
        and all(c in fig12.columns for c in params + _PAIR_KEYS)
        and all(c in rows.columns for c in _PAIR_KEYS)
    ):
        right = fig12[_PAIR_KEYS + params].drop_duplicates(_PAIR_KEYS)
        left = rows.drop(columns=[c for c in params if c in rows.columns])
        return left.merge(right, on=_PAIR_KEYS, how="left")
    raise _Missing(
        "fig13 has no parameter columns and fig12 cannot supply them "
        f"(needs {_PAIR_KEYS} + {params})"
    )


def _fig13_value(
    df: pd.DataFrame | None, fig12: pd.DataFrame | None, quantity: str, statistic: str
) -> float:
    if df is None:
        raise _Missing("no fig13 input")
    if quantity not in _MODEL_PARAMS:
        raise _Missing(f"unknown parameter '{quantity}'")
    panels = _fig13_panels(df, fig12)
    want = statistic.replace("panel_", "")
    rows = panels[panels["_letter"] == want]
    if rows.empty:
        raise _Missing(f"fig13 has no panel '{want}'")
    col, factor = _MODEL_PARAMS[quantity]
    return _finite(rows[col].iloc[0], f"fig13 panel {want} {col}") * factor


def _fig09_value(df: pd.DataFrame | None, quantity: str, statistic: str) -> tuple[float, str]:
    if df is None:
        raise _Missing("no fig09 input")
    car_c = _pick_column(df, "fig09", _FIG09_CAR)
    sim_c = _pick_column(df, "fig09", _FIG09_SIM)
    th_c = _pick_column(df, "fig09", _FIG09_THEORY)
    car = pd.to_numeric(df[car_c], errors="coerce").to_numpy(dtype=float)
    sim = pd.to_numeric(df[sim_c], errors="coerce").to_numpy(dtype=float)
    th = pd.to_numeric(df[th_c], errors="coerce").to_numpy(dtype=float)
    ok = np.isfinite(car) & np.isfinite(sim) & np.isfinite(th) & (car >= 1) & (th > 0)
    if not ok.any():
        raise _Missing("fig09 has no follower with a finite simulated and positive analytical std")
    car, sim, th = car[ok], sim[ok], th[ok]
    rel = (sim - th) / th
    if statistic == "max_abs_relative_error":
        i = int(np.argmax(np.abs(rel)))
        return float(abs(rel[i])), f" (largest at car {car[i]:g} of {car.size} followers)"
    if statistic == "relative_error":
        hit = np.flatnonzero(car == 25)
        if hit.size:
            return float(rel[hit[0]]), ""
        i = int(np.argmax(car))
        return float(rel[i]), f" (no car 25 in the Fig. 9 data: at the last car, {car[i]:g})"
    raise _Missing(f"unknown statistic '{statistic}' for Fig. 9")


def _ssa_value(ssa: Mapping[str, Any] | None, quantity: str) -> float:
    if ssa is None:
        raise _Missing("no ssa input")
    if not isinstance(ssa, Mapping):
        raise input_error(
            _WHERE,
            "argument 'ssa'",
            type(ssa).__name__,
            "a mapping with alpha_per_s (or alpha), sigma, mean_reverting",
        )
    keys = {
        "alpha": ("alpha_per_s", "alpha"),
        "sigma": ("sigma",),
        "mean_reverting": ("mean_reverting",),
    }
    for k in keys.get(quantity, ()):
        if k in ssa and ssa[k] is not None:
            v = ssa[k]
            if quantity == "mean_reverting":
                return 1.0 if bool(v) else 0.0
            return _finite(v, f"ssa {k}")
    raise _Missing(f"ssa has no {' or '.join(keys.get(quantity, (quantity,)))}")


def _intervals_value(df: pd.DataFrame | None, statistic: str) -> float:
    if df is None:
        raise _Missing("no intervals input")
    if statistic == "count":
        return float(len(df))
    vmin = pd.to_numeric(df["leader_min_speed_mps"], errors="coerce").to_numpy(dtype=float)
    if not np.isfinite(vmin).all():
        raise _Missing("intervals has a non-finite leader_min_speed_mps")
    if statistic == "leader_stopped":
        return float(np.sum(vmin < STOP_SPEED_MPS))
    if statistic == "leader_slowed":
        return float(np.sum(vmin >= STOP_SPEED_MPS))
    raise _Missing(f"unknown statistic '{statistic}' for the intervals")


def _t_fields(
    artefact: str, quantity: str, paper_value: float, ours: float, paper: pd.DataFrame
) -> dict[str, Any]:
    """Series lengths implied by a mean |t| (module docstring): t_sigma ~ sqrt(2M), t_alpha ~ sqrt(alpha M dt / 2)."""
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


# =========================================================================== the scorecard
def build_scorecard(
    paper: pd.DataFrame,
    *,
    table1: pd.DataFrame | None = None,
    table1_meta: Mapping[str, Any] | None = None,
    table2: pd.DataFrame | None = None,
    table2_meta: Mapping[str, Any] | None = None,
    table3: pd.DataFrame | None = None,
    fig09: pd.DataFrame | None = None,
    fig12: pd.DataFrame | None = None,
    ssa: Mapping[str, Any] | None = None,
    datasets: Mapping[str, str] | None = None,
    fig04: pd.DataFrame | None = None,
    fig05: pd.DataFrame | None = None,
    fig06: pd.DataFrame | None = None,
    fig13: pd.DataFrame | None = None,
    intervals: pd.DataFrame | None = None,
    table3_set: str | None = None,
) -> pd.DataFrame:
    """Put our value beside every number of the paper (Tables 1-3, Figs. 4-6, 9, 11-14, sec. 4).

    Every input but ``paper`` is optional: a missing one gives ``ours`` = NaN and a ``why``
    starting with ``not computed:`` on the rows that need it.

    Parameters
    ----------
    paper
        :func:`load_paper_numbers` output.
    table1, table2
        Tables 1-2 (:func:`wavetime.steps.paper_table`): ``parameter`` (alpha/mu/sigma),
        ``sample_size, median, mean, std, mean_abs_t`` (eq. 14-16 estimates).
    table1_meta, table2_meta
        Their ``wavetime`` Parquet metadata (:func:`wavetime.meta.read_metadata`), whose
        ``mean_reverting: {k, n, ...}`` gives the ADF share (sections 3.2, 4).
    table3
        Calibrated parameter sets of eq. 27 (section 6.1), one row each, with the columns of
        :data:`wavetime.model.PARAM_NAMES` (``vmax_mps`` is converted to km/h). With a ``set``
        column (the ``table3`` rule's output): rows whose set starts with "paper" are dropped
        and ours is the set ``table3_set`` (default: the first remaining one). Without it:
        the only row, or the median of several.
    fig09
        Speed std per car (eq. 26, :func:`wavetime.experiments.sqrt_n_experiment`): a car
        column (``car``/``n``/``vehicle``, 0 = leader), simulated (``std_sim_mps``, or
        ``sim_std_mps``/``simulated_std_mps``/``speed_std_sim_mps``) and analytical
        (``std_theory_mps``, or ``theory_std_mps``/``analytical_std_mps``/``speed_std_theory_mps``).
    fig12
        ARMPSE per trajectory (eq. 29), column ``armpse``.
    ssa
        Statistics of ξ from the simulated SSA pair (Fig. 14, :mod:`wavetime.ssa`):
        ``alpha_per_s`` (or ``alpha``), ``sigma``, optional ``mean_reverting``.
    datasets
        Artefact (``"Table 1"``, ``"Fig. 12"`` …) -> description of the data it ran on, for the
        ``dataset`` column and the ``why`` texts; key ``"*"`` is the default.
    fig04, fig05, fig06
        Figure data of Figs. 4-6 (:func:`wavetime.steps.window_series` long form with
        ``panel``, or one row per panel): ``leader_speed_std_mps``, ``tau_tilde_std_s``.
    fig13
        The Fig. 13 examples: ``panel`` (0/1 or "a"/"b") and either the
        :data:`wavetime.model.PARAM_NAMES` columns or ``dataset, run, follower`` to look the
        pair's parameters up in ``fig12`` (the per-pair calibration table).
    intervals
        Section 4 oscillation intervals, one row each, column ``leader_min_speed_mps``.
    table3_set
        Which ``set`` of ``table3`` is compared with the paper's Table 3 (see ``table3``).

    Returns
    -------
    pandas.DataFrame
        One row per row of ``paper``, in its order, with the columns
        :data:`SCORECARD_COLUMNS`; ``relative_difference = (ours - paper)/|paper|`` (NaN where
        ``paper`` is 0 or NaN or ``ours`` is NaN), ``why`` the reason they differ by design
        (:data:`WHY`) or why ours is not computed.

    Raises
    ------
    WavetimeInputError
        ``paper`` lacks a column, or a given input lacks the columns it needs.
    """
    _require(paper, "paper", list(PAPER_COLUMNS))
    t1 = None if table1 is None else _require(table1, "table1", ["parameter", *_TABLE_STATS])
    t2 = None if table2 is None else _require(table2, "table2", ["parameter", *_TABLE_STATS])
    t3 = (
        None
        if table3 is None
        else _require(table3, "table3", [c for c, _ in _MODEL_PARAMS.values()])
    )
    f12 = None if fig12 is None else _require(fig12, "fig12", ["armpse"])
    f13 = None if fig13 is None else _require(fig13, "fig13", ["panel"])
    figs = {
        "Fig. 4": None
        if fig04 is None
        else _require(fig04, "fig04", list(_FIG_PAIR_COLUMNS.values())),
        "Fig. 5": None
        if fig05 is None
        else _require(fig05, "fig05", list(_FIG_PAIR_COLUMNS.values())),
        "Fig. 6": None
        if fig06 is None
        else _require(fig06, "fig06", list(_FIG_PAIR_COLUMNS.values())),
    }
    iv = None if intervals is None else _require(intervals, "intervals", ["leader_min_speed_mps"])
    if fig09 is not None:
        _require(fig09, "fig09", [])
    for name, meta in (("table1_meta", table1_meta), ("table2_meta", table2_meta)):
        if meta is not None and not isinstance(meta, Mapping):
            raise input_error(
                _WHERE,
                f"argument '{name}'",
                type(meta).__name__,
                "the table's wavetime metadata (a mapping) or None",
            )
    ds = dict(datasets or {})

    out = []
    for row in paper.itertuples(index=False):
        art, q, s = str(row.artefact), str(row.quantity), str(row.statistic)
        pv = float(row.paper)
        dataset = str(ds.get(art, ds.get("*", "")))
        suffix = ""
        ours = math.nan
        missing: str | None = None
        comparable = not _is_not_comparable(row.note, s)
        try:
            if not comparable:
                pass
            elif art == "Table 1":
                ours = _table_value(t1, table1_meta, "table1", q, s)
            elif art == "Table 2":
                ours = _table_value(t2, table2_meta, "table2", q, s)
            elif art == "Table 3":
                ours, suffix = _model_value(t3, "table3", q, table3_set)
            elif art in figs:
                ours = _fig_pair_value(figs[art], "fig0" + art[-1], q, s)
            elif art == "Fig. 9":
                ours, suffix = _fig09_value(fig09, q, s)
            elif art == "Fig. 12":
                if f12 is None:
                    raise _Missing("no fig12 input")
                a = pd.to_numeric(f12["armpse"], errors="coerce").to_numpy(dtype=float)
                a = a[np.isfinite(a)]
                if s == "sample_size":
                    ours = float(a.size)
                elif s == "median":
                    if a.size == 0:
                        raise _Missing("fig12 has no finite armpse")
                    ours = float(np.median(a))
                else:
                    raise _Missing(f"unknown statistic '{s}' for Fig. 12")
            elif art == "Fig. 13":
                ours = _fig13_value(f13, f12, q, s)
            elif art == "Fig. 14":
                ours = _ssa_value(ssa, q)
            elif art == "Sec. 4":
                ours = _intervals_value(iv, s)
            else:
                raise _Missing(f"no source for artefact '{art}'")
        except _Missing as exc:
            missing = str(exc)
            ours = math.nan
        if missing is not None:
            why = f"{_NOT_COMPUTED}: {missing}"
        else:
            fields: dict[str, Any] = {
                "dataset": dataset or "our data",
                "paper": pv,
                "ours": ours,
                "statistic": s,
                "quantity": q,
                "stop_mps": f"{STOP_SPEED_MPS:g}",
                "criterion": _FIG_CRITERIA.get(art, ""),
            }
            if s == "mean_abs_t":
                fields.update(_t_fields(art, q, pv, ours, paper))
            why = _fill(_why_template(art, q, s), fields) + suffix
        rd = (
            (ours - pv) / abs(pv)
            if (math.isfinite(pv) and pv != 0 and math.isfinite(ours))
            else math.nan
        )
        out.append(
            {
                "artefact": art,
                "quantity": q,
                "statistic": s,
                "paper": pv,
                "ours": ours,
                "unit": str(row.unit),
                "dataset": dataset,
                "relative_difference": rd,
                "why": why,
            }
        )
    return pd.DataFrame(out, columns=list(SCORECARD_COLUMNS)).astype(
        {"paper": float, "ours": float, "relative_difference": float}
    )


# =========================================================================== section 4 intervals
def interval_summary(canon: pd.DataFrame, wtt: pd.DataFrame) -> pd.DataFrame:
    """The oscillation intervals of one run and the platoon leader's minimum speed in each (sec. 4).

    Parameters
    ----------
    canon
        The run's canonical table (``run, vehicle, time_s, speed_mps``; vehicle 1 = leader).
    wtt
        The run's wave travel time table (``time_s, follower, segment``), whose segments are
        the oscillation intervals (cut at the platoon leader, the same for every follower).

    Returns
    -------
    pandas.DataFrame
        One row per segment: ``run, segment, t_start_s, t_end_s, leader_min_speed_mps`` (the
        leader's minimum recorded speed over ``[t_start_s, t_end_s]``, the segment's first and
        last sample), the ``intervals`` input of :func:`build_scorecard`.

    Raises
    ------
    WavetimeInputError
        Missing columns, or no vehicle 1 in ``canon``.
    """
    _require(canon, "canon", ["run", "vehicle", "time_s", "speed_mps"])
    _require(wtt, "wtt", ["time_s", "segment"])
    lead = canon[canon["vehicle"] == 1]
    if lead.empty:
        raise input_error(
            _WHERE,
            "argument 'canon', column 'vehicle'",
            "no vehicle 1",
            "the platoon leader as vehicle 1",
        )
    run = str(canon["run"].iloc[0])
    t = lead["time_s"].to_numpy(dtype=float)
    v = lead["speed_mps"].to_numpy(dtype=float)
    rows = []
    for seg, g in wtt.groupby("segment", sort=True):
        a, b = float(g["time_s"].min()), float(g["time_s"].max())
        m = (t >= a - 1e-9) & (t <= b + 1e-9)
        rows.append(
            {
                "run": run,
                "segment": int(seg),
                "t_start_s": a,
                "t_end_s": b,
                "leader_min_speed_mps": float(np.min(v[m])) if m.any() else math.nan,
            }
        )
    return pd.DataFrame(
        rows, columns=["run", "segment", "t_start_s", "t_end_s", "leader_min_speed_mps"]
    )


# =========================================================================== reading inputs
_FRAME_INPUTS = (
    "table1",
    "table2",
    "table3",
    "fig04",
    "fig05",
    "fig06",
    "fig09",
    "fig12",
    "fig13",
    "intervals",
)


def _read_ssa(path: Path) -> dict[str, Any] | None:
    if path.suffix == ".json":
        try:
            data = json.loads(path.read_text())
        except json.JSONDecodeError as exc:
            raise input_error(
                path, "file", f"invalid JSON ({exc})", "a JSON object with alpha_per_s, sigma"
            ) from None
        return data if isinstance(data, dict) else None
    from .meta import read_metadata

    meta = read_metadata(path)
    for cand in (meta.get("ssa"), meta):
        if isinstance(cand, Mapping) and ("alpha_per_s" in cand or "alpha" in cand):
            return dict(cand)
    df = pd.read_parquet(path)
    if len(df) and ("alpha_per_s" in df.columns or "alpha" in df.columns):
        return {
            k: df[k].iloc[0]
            for k in ("alpha_per_s", "alpha", "sigma", "mean_reverting")
            if k in df.columns
        }
    return None


def read_scorecard_inputs(paths: Mapping[str, str | os.PathLike[str] | None]) -> dict[str, Any]:
    """Read the scorecard's optional inputs from files; absent ones become None.

    Parameters
    ----------
    paths
        Keys among ``table1, table2, table3, fig04, fig05, fig06, fig09, fig12, fig13,
        intervals`` (Parquet files) and ``ssa`` (Parquet whose ``wavetime`` metadata - or its
        ``ssa`` entry, or its first row - holds ``alpha_per_s``/``alpha``, ``sigma``,
        ``mean_reverting``; or a ``.json`` object). A value that is None or a file that does
        not exist gives None (the scorecard then says "not computed").

    Returns
    -------
    dict
        Keyword arguments for :func:`build_scorecard` (``table1_meta``/``table2_meta`` are read
        from the tables' metadata).

    Raises
    ------
    WavetimeInputError
        An unknown key.
    """
    from .meta import read_metadata

    known = set(_FRAME_INPUTS) | {"ssa"}
    out: dict[str, Any] = {}
    for key, value in paths.items():
        if key not in known:
            raise input_error(
                _WHERE, f"key '{key}' of argument 'paths'", repr(key), f"one of {sorted(known)}"
            )
        p = None if value is None else Path(value)
        exists = p is not None and p.is_file()
        if key == "ssa":
            out["ssa"] = _read_ssa(p) if exists else None
            continue
        out[key] = pd.read_parquet(p) if exists else None
        if key in ("table1", "table2"):
            out[f"{key}_meta"] = read_metadata(p) if exists else None
    return out


# =========================================================================== rendering
def _fmt(x: float) -> str:
    return "–" if not math.isfinite(x) else f"{x:.3g}"


def scorecard_summary(df: pd.DataFrame) -> str:
    """A few lines of markdown summarising the scorecard (for the README and the report).

    Parameters
    ----------
    df
        :func:`build_scorecard` output.

    Returns
    -------
    str
        One sentence with the counts (numbers, computed, not computed, qualitative/not
        comparable, within 10 % and 50 %), then a markdown table per artefact: numbers,
        computed, within 10 %, median |relative difference|.
    """
    _require(df, "df", list(SCORECARD_COLUMNS))
    why = df["why"].astype(str)
    not_computed = why.str.startswith(_NOT_COMPUTED)
    not_comparable = why.str.startswith(_NOT_COMPARABLE)
    computed = df["ours"].notna() & ~not_computed
    rd = df["relative_difference"].abs()
    has_rd = rd.notna()
    qual = df["paper"].isna()
    lines = [
        f"**Paper vs ours.** {len(df)} numbers from the paper: {int(computed.sum())} computed, "
        f"{int(not_computed.sum())} not computed, {int(not_comparable.sum())} not comparable "
        f"(model inputs), {int(qual.sum())} qualitative claims (our number only). "
        f"Of the {int(has_rd.sum())} comparable pairs, {int((rd[has_rd] <= 0.1).sum())} agree within "
        f"10 % and {int((rd[has_rd] <= 0.5).sum())} within 50 % (median |relative difference| "
        f"{_fmt(float(rd[has_rd].median()) if has_rd.any() else math.nan)}); the `why` column gives "
        f"the reason for each difference by design.",
        "",
        "| artefact | numbers | computed | within 10 % | median abs. rel. difference |",
        "|---|---:|---:|---:|---:|",
    ]
    for art, g in df.groupby("artefact", sort=False):
        r = g["relative_difference"].abs().dropna()
        comp = g["ours"].notna() & ~g["why"].astype(str).str.startswith(_NOT_COMPUTED)
        lines.append(
            f"| {art} | {len(g)} | {int(comp.sum())} | {int((r <= 0.1).sum())} | "
            f"{_fmt(float(r.median()) if len(r) else math.nan)} |"
        )
    return "\n".join(lines) + "\n"


def scorecard_html(df: pd.DataFrame, title: str = "Paper vs ours") -> str:
    """A self-contained HTML page of the scorecard (for the Snakemake report, which shows HTML inline).

    Parameters
    ----------
    df
        :func:`build_scorecard` output.
    title
        Page heading.

    Returns
    -------
    str
        UTF-8 HTML with the table (numbers to 4 significant digits, relative difference in %).
    """
    _require(df, "df", list(SCORECARD_COLUMNS))
    show = df.copy()
    show["paper"] = show["paper"].map(lambda v: "–" if not math.isfinite(v) else f"{v:.4g}")
    show["ours"] = show["ours"].map(lambda v: "–" if not math.isfinite(v) else f"{v:.4g}")
    show["relative_difference"] = show["relative_difference"].map(
        lambda v: "–" if not math.isfinite(v) else f"{100.0 * v:+.1f} %"
    )
    table = show.to_html(index=False, escape=True, border=0, classes="scorecard")
    import html

    return (
        '<!doctype html>\n<html><head><meta charset="utf-8">'
        f"<title>{html.escape(title)}</title><style>"
        "body{font-family:sans-serif;font-size:13px;margin:1em}"
        "table.scorecard{border-collapse:collapse}"
        "table.scorecard th,table.scorecard td{border-bottom:1px solid #ccc;padding:2px 6px;"
        "text-align:left;vertical-align:top}"
        "</style></head><body>"
        f"<h1>{html.escape(title)}</h1>\n{table}\n</body></html>\n"
    )
