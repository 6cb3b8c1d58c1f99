"""The scorecard rows: our value for each of the paper's numbers, :func:`build_scorecard`."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import pandas as pd

from ..errors import input_error
from ._shared import (
    _NOT_COMPUTED,
    _WHERE,
    KMH_PER_MPS,
    PAPER_COLUMNS,
    ROBUST_SUFFIX,
    SCORECARD_COLUMNS,
    STOP_SPEED_MPS,
    _Missing,
    _require,
)
from .paper_numbers import _is_not_comparable
from .why import _FIG_CRITERIA, _fill, _t_fields, _why_template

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
    robust: bool = False,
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
    if "estimator" in rows.columns:  # Tables 1-2 carry the paper's and the robust estimator
        kind = "robust" if robust else "paper"
        rows = rows[rows["estimator"].astype(str).str.startswith(kind)]
    elif robust:
        raise _Missing(f"{name} has no robust-estimator rows")
    if rows.empty:
        raise _Missing(f"{name} has no row '{quantity}'")
    return _finite(rows[statistic].iloc[0], f"{name} {quantity} {statistic}")


_ROBUST_STATS = ("median", "mean", "std")
_ROBUST_WHY = (
    "ours: the processing-robust estimator (tau~ as the integral of an OU xi with measurement "
    "error, exact likelihood at a coarser step), which the data's smoothing and noise do not "
    "bias; the paper's number is eq. 14-16 at 0.1 s on other data, so the two need not agree "
    "(README 'What alpha measures')"
)


def _robust_rows(paper: pd.DataFrame) -> pd.DataFrame:
    """The Table 1-2 rows of ``paper`` that get a second, robust-estimator comparison."""
    sel = (
        paper["artefact"].isin(["Table 1", "Table 2"])
        & paper["quantity"].isin(list(_TABLE_PARAMS))
        & paper["statistic"].isin(list(_ROBUST_STATS))
    )
    return paper[sel].assign(statistic=paper.loc[sel, "statistic"] + ROBUST_SUFFIX)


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


def _tau_models_value(df: pd.DataFrame | None) -> tuple[float, str]:
    """Share of series whose selected τ̃ model is the paper's (``iou``, with or without the
    speed regressor), and the verdict with the counts per member and data set."""
    if df is None:
        raise _Missing("no tau_models input")
    sel = df[df["selected"].astype(bool)]
    if not len(sel):
        raise _Missing("tau_models has no series")
    base = sel["model"].astype(str).str.split("+").str[0]
    share = float((base == "iou").mean())
    counts = ", ".join(f"{m} {int(n)}" for m, n in base.value_counts().sort_index().items())
    per = ""
    if "dataset" in sel:
        per = "; " + ", ".join(
            f"{d}: iou {int((b == 'iou').sum())} of {len(b)}"
            for d, b in base.groupby(sel["dataset"].astype(str), sort=True)
        )
    verdict = "supported" if share >= 0.5 else "not supported"
    return share, f" — {verdict} on our data: of {len(sel)} series {counts}{per}"


#: The model whose prediction the Fig. 10 claim is scored on, and the tolerance of "agrees".
GROWTH_MODEL, GROWTH_TOLERANCE = "paper", 0.25


def _growth_value(scores: pd.DataFrame | None, growth: pd.DataFrame | None) -> tuple[float, str]:
    """The paper's claim that the model reproduces the concave growth of the oscillations
    (sec. 6.1, Fig. 10), on our platoons (issue 19): the median over data sets and followers
    of ``|predicted - observed| / observed`` sigma_v of the paper's model (Table 3) driven by
    the real leader, and a verdict with each data set's observed and predicted growth shape.

    Supported when that median is at most :data:`GROWTH_TOLERANCE` and the pooled predicted
    shape equals the observed one in every data set.
    """
    if scores is None or growth is None:
        raise _Missing("no prediction input")
    sc = scores[scores["model"].astype(str) == GROWTH_MODEL]
    if not len(sc):
        raise _Missing(f"no '{GROWTH_MODEL}' rows in the platoon scores")
    rel_all = (sc["sd_error_mps"].abs() / sc["sd_obs_mps"]).to_numpy(dtype=float)
    med = float(np.nanmedian(rel_all))
    parts, same = [], True
    pooled = growth[growth["run"].astype(str) == "pooled"]
    for ds, g in pooled.groupby(pooled["dataset"].astype(str), sort=True):
        by = g.set_index(g["source"].astype(str))
        if "observed" not in by.index or GROWTH_MODEL not in by.index:
            continue
        obs, mod = by.loc["observed"], by.loc[GROWTH_MODEL]
        rel = sc.loc[sc["dataset"].astype(str) == ds]
        err = float(np.nanmedian(rel["sd_error_mps"].abs() / rel["sd_obs_mps"]))
        same &= bool(obs["shape"] == mod["shape"])
        parts.append(
            f"{ds}: observed {obs['shape']} (exponent {obs['exponent']:.2f}), predicted "
            f"{mod['shape']} ({mod['exponent']:.2f}), median error {err:.0%}"
        )
    verdict = "supported" if med <= GROWTH_TOLERANCE and same else "not supported"
    return med, f" — {verdict} on our data: " + "; ".join(parts)


# =========================================================================== the scorecard
@dataclass(frozen=True)
class _Inputs:
    """The validated inputs of :func:`build_scorecard` (None where not given)."""

    table1: pd.DataFrame | None
    table1_meta: Mapping[str, Any] | None
    table2: pd.DataFrame | None
    table2_meta: Mapping[str, Any] | None
    table3: pd.DataFrame | None
    table3_set: str | None
    figs: dict[str, pd.DataFrame | None]  # "Fig. 4" … "Fig. 6"
    fig09: pd.DataFrame | None
    fig12: pd.DataFrame | None
    fig13: pd.DataFrame | None
    ssa: Mapping[str, Any] | None
    intervals: pd.DataFrame | None
    tau_models: pd.DataFrame | None = None
    prediction_scores: pd.DataFrame | None = None
    prediction_growth: pd.DataFrame | None = None


def _optional(df: pd.DataFrame | None, name: str, columns: list[str]) -> pd.DataFrame | None:
    return None if df is None else _require(df, name, columns)


def _check_meta(name: str, meta: Any) -> None:
    if meta is not None and not isinstance(meta, Mapping):
        raise input_error(
            _WHERE,
            f"argument '{name}'",
            type(meta).__name__,
            "the table's wavetime metadata (a mapping) or None",
        )


def _fig12_value(f12: pd.DataFrame | None, statistic: str) -> float:
    if f12 is None:
        raise _Missing("no fig12 input")
    a = pd.to_numeric(f12["armpse"], errors="coerce").to_numpy(dtype=float)
    a = a[np.isfinite(a)]
    if statistic == "sample_size":
        return float(a.size)
    if statistic == "median":
        if a.size == 0:
            raise _Missing("fig12 has no finite armpse")
        return float(np.median(a))
    raise _Missing(f"unknown statistic '{statistic}' for Fig. 12")


def _our_value(art: str, q: str, s: str, inp: _Inputs) -> tuple[float, str]:
    """Our value of the paper's number ``(art, q, s)`` and a suffix for ``why``.

    Raises :class:`_Missing` (with the reason) when it cannot be computed.
    """
    robust = s.endswith(ROBUST_SUFFIX)
    base = s.removesuffix(ROBUST_SUFFIX)
    if art == "Table 1":
        return _table_value(inp.table1, inp.table1_meta, "table1", q, base, robust), ""
    if art == "Table 2":
        return _table_value(inp.table2, inp.table2_meta, "table2", q, base, robust), ""
    if art == "Table 3":
        return _model_value(inp.table3, "table3", q, inp.table3_set)
    if art in inp.figs:
        return _fig_pair_value(inp.figs[art], "fig0" + art[-1], q, s), ""
    if art == "Fig. 9":
        return _fig09_value(inp.fig09, q, s)
    if art == "Fig. 12":
        return _fig12_value(inp.fig12, s), ""
    if art == "Fig. 13":
        return _fig13_value(inp.fig13, inp.fig12, q, s), ""
    if art == "Fig. 14":
        return _ssa_value(inp.ssa, q), ""
    if art == "Sec. 4":
        return _intervals_value(inp.intervals, s), ""
    if art == "Sec. 3.2" and q == "xi_ou_process":
        return _tau_models_value(inp.tau_models)
    if art == "Fig. 10" and q == "oscillation_growth":
        return _growth_value(inp.prediction_scores, inp.prediction_growth)
    raise _Missing(f"no source for artefact '{art}'")


def _why_text(
    art: str, q: str, s: str, pv: float, ours: float, dataset: str, paper: pd.DataFrame
) -> str:
    """The :data:`WHY` template of ``(art, q, s)`` filled with this row's fields."""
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
    return _fill(_why_template(art, q, s), fields)


def _relative_difference(ours: float, pv: float) -> float:
    """``(ours - paper) / |paper|``; NaN where the paper's value is 0 or NaN or ours is NaN."""
    if math.isfinite(pv) and pv != 0 and math.isfinite(ours):
        return (ours - pv) / abs(pv)
    return math.nan


def _scorecard_row(
    row: Any, inp: _Inputs, datasets: Mapping[str, str], paper: pd.DataFrame
) -> dict[str, Any]:
    """One scorecard row for one row of the paper's numbers."""
    art, q, s = str(row.artefact), str(row.quantity), str(row.statistic)
    pv = float(row.paper)
    dataset = str(datasets.get(art, datasets.get("*", "")))
    ours, suffix, missing = math.nan, "", None
    if not _is_not_comparable(row.note, s):  # not comparable: ours stays NaN
        try:
            ours, suffix = _our_value(art, q, s, inp)
        except _Missing as exc:
            missing = str(exc)
    if missing is not None:
        why = f"{_NOT_COMPUTED}: {missing}"
    elif s.endswith(ROBUST_SUFFIX):
        why = _ROBUST_WHY
    else:
        why = _why_text(art, q, s, pv, ours, dataset, paper) + suffix
    return {
        "artefact": art,
        "quantity": q,
        "statistic": s,
        "paper": pv,
        "ours": ours,
        "unit": str(row.unit),
        "dataset": dataset,
        "relative_difference": _relative_difference(ours, pv),
        "why": why,
    }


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
    tau_models: pd.DataFrame | None = None,
    prediction_scores: pd.DataFrame | None = None,
    prediction_growth: pd.DataFrame | None = None,
) -> pd.DataFrame:
    """Put our value beside every number of the paper (Tables 1-3, Figs. 4-6, 9, 11-14, sec. 4).

    Every input but ``paper`` is optional: a missing one gives ``ours`` = NaN and a ``why``
    starting with ``not computed:`` on the rows that need it.

    Parameters
    ----------
    paper
        :func:`load_paper_numbers` output.
    table1, table2
        Tables 1-2 (:func:`wavetime.pipeline.paper_table`): ``parameter`` (alpha/mu/sigma),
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
        Speed std per car (eq. 26, :func:`wavetime.pipeline.sqrt_n_experiment`): a car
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
        Figure data of Figs. 4-6 (:func:`wavetime.pipeline.window_series` long form with
        ``panel``, or one row per panel): ``leader_speed_std_mps``, ``tau_tilde_std_s``.
    fig13
        The Fig. 13 examples: ``panel`` (0/1 or "a"/"b") and either the
        :data:`wavetime.model.PARAM_NAMES` columns or ``dataset, run, follower`` to look the
        pair's parameters up in ``fig12`` (the per-pair calibration table).
    intervals
        Section 4 oscillation intervals, one row each, column ``leader_min_speed_mps``.
    table3_set
        Which ``set`` of ``table3`` is compared with the paper's Table 3 (see ``table3``).
    tau_models
        The gathered ``tau_models.parquet`` rows (with a ``dataset`` column where several
        data sets are stacked): the paper's claim "ξ is an OU process" (sec. 3.2) is
        supported when its model (``iou``) is selected for at least half of the series.
    prediction_scores, prediction_growth
        The stacked ``platoon_scores.parquet`` and ``prediction_growth.parquet`` of the platoon
        data sets (issue 19; column ``dataset``): the claim of Fig. 10 that the model
        reproduces the concave growth of the oscillations, scored by the paper's model driven
        by the real leader (:func:`_growth_value`).

    Returns
    -------
    pandas.DataFrame
        One row per row of ``paper``, in its order, then one per Table 1-2 median, mean and
        std of α, μ, σ compared with our robust estimator (statistic suffixed
        :data:`ROBUST_SUFFIX`), with the columns
        :data:`SCORECARD_COLUMNS`; ``relative_difference = (ours - paper)/|paper|`` (NaN where
        ``paper`` is 0 or NaN or ``ours`` is NaN), ``why`` the reason they differ by design
        (:data:`WHY`) or why ours is not computed.

    Raises
    ------
    WavetimeInputError
        ``paper`` lacks a column, or a given input lacks the columns it needs.
    """
    _require(paper, "paper", list(PAPER_COLUMNS))
    pair_columns = list(_FIG_PAIR_COLUMNS.values())
    figs = {"Fig. 4": fig04, "Fig. 5": fig05, "Fig. 6": fig06}
    inp = _Inputs(
        table1=_optional(table1, "table1", ["parameter", *_TABLE_STATS]),
        table1_meta=table1_meta,
        table2=_optional(table2, "table2", ["parameter", *_TABLE_STATS]),
        table2_meta=table2_meta,
        table3=_optional(table3, "table3", [c for c, _ in _MODEL_PARAMS.values()]),
        table3_set=table3_set,
        fig12=_optional(fig12, "fig12", ["armpse"]),
        fig13=_optional(fig13, "fig13", ["panel"]),
        figs={art: _optional(df, "fig0" + art[-1], pair_columns) for art, df in figs.items()},
        intervals=_optional(intervals, "intervals", ["leader_min_speed_mps"]),
        fig09=_optional(fig09, "fig09", []),
        ssa=ssa,
        tau_models=_optional(tau_models, "tau_models", ["model", "selected"]),
        prediction_scores=_optional(
            prediction_scores,
            "prediction_scores",
            ["dataset", "model", "sd_error_mps", "sd_obs_mps"],
        ),
        prediction_growth=_optional(
            prediction_growth,
            "prediction_growth",
            ["dataset", "run", "source", "shape", "exponent"],
        ),
    )
    _check_meta("table1_meta", table1_meta)
    _check_meta("table2_meta", table2_meta)
    ds = dict(datasets or {})
    rows = pd.concat([paper, _robust_rows(paper)], ignore_index=True)
    out = [_scorecard_row(row, inp, ds, paper) for row in rows.itertuples(index=False)]
    return pd.DataFrame(out, columns=list(SCORECARD_COLUMNS)).astype(
        {"paper": float, "ours": float, "relative_difference": float}
    )
