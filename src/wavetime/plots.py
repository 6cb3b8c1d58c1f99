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

import math
import re
import sys
import textwrap
from collections.abc import Mapping, Sequence
from typing import Any

import matplotlib

if "matplotlib.pyplot" not in sys.modules:  # headless pipeline; keep a user's backend otherwise
    matplotlib.use("Agg")

import numpy as np
import pandas as pd
from matplotlib import colormaps
from matplotlib.axes import Axes
from matplotlib.cm import ScalarMappable
from matplotlib.collections import LineCollection
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from matplotlib.layout_engine import PlaceHolderLayoutEngine

from .errors import input_error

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
]

# --------------------------------------------------------------------------------------------
# style
# --------------------------------------------------------------------------------------------

#: Okabe & Ito (2008) colour-blind-safe palette.
OKABE_ITO: dict[str, str] = {
    "black": "#000000",
    "orange": "#E69F00",
    "sky": "#56B4E9",
    "green": "#009E73",
    "yellow": "#F0E442",
    "blue": "#0072B2",
    "vermillion": "#D55E00",
    "purple": "#CC79A7",
}
_CYCLE = ["blue", "orange", "green", "vermillion", "purple", "sky", "black", "yellow"]
_GREY_BAND = "#BBBBBB"
_SPEED_CMAP = "viridis"

DPI = 120
MAX_W_IN, MAX_H_IN = 12.0, 8.0
FS_SUPTITLE, FS_TITLE, FS_LABEL, FS_TICK, FS_LEGEND = 12, 10, 10, 9, 8

TAU_TILDE = r"$\tilde{\tau}_n(t)$"
XI = r"$\xi_n(t)$"
SPEED_LABEL = "speed (m/s)"
TIME_LABEL = "time (s)"

# Default display names for render_table (math labels for the paper's symbols).
_MATH_LABELS: dict[str, str] = {
    "alpha": r"$\alpha$",
    "alpha_per_s": r"$\alpha$",
    "mu": r"$\mu$",
    "sigma": r"$\sigma$",
    "v_max": r"$v_{\max}$",
    "v_max_kmh": r"$v_{\max}$",
    "v_max_mps": r"$v_{\max}$",
    "a": r"$a$",
    "a_mps2": r"$a$",
    "tau": r"$\tau$",
    "tau_s": r"$\tau$",
    "sigma_tilde": r"$\tilde{\sigma}$",
    "sigma_tilde_s": r"$\tilde{\sigma}$",
    "s0": r"$s_0$",
    "s0_m": r"$s_0$",
    "s_0": r"$s_0$",
    "tau_tilde_max": r"$\tilde{\tau}_{\max}$",
    "tau_tilde_max_s": r"$\tilde{\tau}_{\max}$",
    "w": r"$w$",
    "w_mps": r"$w$",
    "value": "Value",
    "unit": "Unit",
}
_COLUMN_LABELS: dict[str, str] = {
    "n": "Sample size",
    "n_obs": "Sample size",
    "sample_size": "Sample size",
    "median": "Median",
    "mean": "Mean",
    "std": "Std",
    "min": "Min",
    "max": "Max",
    "mean_abs_t": "Mean (|t|-statistic)",
    "mean_abs_t_stat": "Mean (|t|-statistic)",
    "parameter": "Parameter",
}
# Symbol and unit of the Vasicek parameters of Eq. (7) (xi is dimensionless).
_PARAM_SYMBOL_UNIT: dict[str, tuple[str, str]] = {
    "alpha": (r"$\alpha$", "1/s"),
    "mu": (r"$\mu$", "s/s"),
    "sigma": (r"$\sigma$", r"s$^{-1/2}$"),
}


def _color(i: int) -> str:
    return OKABE_ITO[_CYCLE[i % len(_CYCLE)]]


def _vehicle_colors(n: int) -> list[str]:
    """Okabe-Ito colours for up to 7 lines, sampled ``viridis`` beyond (colour-blind safe)."""
    if n <= 7:
        return [_color(i) for i in range(n)]
    cmap = colormaps["viridis"]
    return [matplotlib.colors.to_hex(cmap(x)) for x in np.linspace(0.0, 0.92, n)]


def _new_figure(width_in: float, height_in: float, *, layout: str | None = "constrained") -> Figure:
    return Figure(
        figsize=(min(max(width_in, 2.0), MAX_W_IN), min(max(height_in, 1.5), MAX_H_IN)),
        dpi=DPI,
        layout=layout,
    )


def _protect_math(text: str) -> tuple[str, list[str]]:
    parts: list[str] = []

    def repl(m: re.Match[str]) -> str:
        parts.append(m.group(0))
        return f"\x00{len(parts) - 1}\x00"

    return re.sub(r"\$[^$]*\$", repl, text), parts


def _wrap(text: str, width_in: float, fontsize: float) -> str:
    """Wrap ``text`` to ``width_in`` inches without breaking ``$…$`` math segments."""
    chars = max(20, int(width_in * 72.0 / (0.56 * fontsize)))
    protected, parts = _protect_math(text)
    lines = []
    for para in protected.split("\n"):
        lines.append(textwrap.fill(para, chars, break_long_words=False) if para else "")
    out = "\n".join(lines)
    return re.sub("\x00(\\d+)\x00", lambda m: parts[int(m.group(1))], out)


def _check_title(title: Any, who: str) -> str:
    if not isinstance(title, str) or not title.strip():
        raise input_error(
            who, "argument 'title'", repr(title), "a non-empty title naming the artefact"
        )
    return title.strip()


def _artefact_title(prefix: str, title: str, who: str) -> str:
    title = _check_title(title, who)
    if title.startswith(prefix):
        return title
    return f"{prefix} — {title}"


def _suptitle(fig: Figure, title: str) -> None:
    fig.suptitle(_wrap(title, fig.get_figwidth(), FS_SUPTITLE), fontsize=FS_SUPTITLE)


def _freeze_layout(fig: Figure) -> Figure:
    """Run the constrained layout now and fix the result, so every save gives the same bytes.

    Constrained layout is not idempotent with colour bars and twin axes (the first draw and
    later draws differ by a pixel; some figures alternate between two states), so a figure
    saved twice would differ. One pass is run here (what a first ``savefig`` would do) and the
    engine is then replaced by a no-op placeholder: positions no longer change at draw time.
    """
    engine = fig.get_layout_engine()
    if engine is not None and not isinstance(engine, PlaceHolderLayoutEngine):
        engine.execute(fig)
        fig.set_layout_engine("none")
    return fig


def _style(ax: Axes, xlabel: str | None, ylabel: str | None, title: str | None = None) -> None:
    if xlabel is not None:
        ax.set_xlabel(xlabel, fontsize=FS_LABEL)
    if ylabel is not None:
        ax.set_ylabel(ylabel, fontsize=FS_LABEL)
    if title is not None:
        ax.set_title(title, fontsize=FS_TITLE)
    ax.tick_params(labelsize=FS_TICK)
    ax.grid(True, color="#DDDDDD", linewidth=0.6)
    ax.set_axisbelow(True)


def _legend(ax: Axes, handles: Sequence[Any] | None = None, **kw: Any) -> None:
    if handles is None:
        ax.legend(fontsize=FS_LEGEND, framealpha=0.85, **kw)
    else:
        ax.legend(handles=list(handles), fontsize=FS_LEGEND, framealpha=0.85, **kw)


# --------------------------------------------------------------------------------------------
# input validation
# --------------------------------------------------------------------------------------------


def _require_frame(df: Any, columns: Sequence[str], who: str) -> pd.DataFrame:
    if not isinstance(df, pd.DataFrame):
        raise input_error(who, "argument", type(df).__name__, "a pandas DataFrame")
    missing = [c for c in columns if c not in df.columns]
    if missing:
        raise input_error(
            who,
            f"column '{missing[0]}'",
            f"missing (columns present: {', '.join(map(str, df.columns)) or 'none'})",
            f"columns {', '.join(columns)}",
        )
    if len(df) == 0:
        raise input_error(who, "table", "0 rows", "at least one row")
    return df


def _array(x: Any, name: str, who: str, *, finite_some: bool = True) -> np.ndarray:
    try:
        arr = np.asarray(x, dtype=float)
    except (TypeError, ValueError) as exc:
        raise input_error(who, f"'{name}'", f"non-numeric values ({exc})", "numbers") from None
    if arr.ndim != 1:
        raise input_error(who, f"'{name}'", f"an array of shape {arr.shape}", "a 1-D array")
    if arr.size == 0:
        raise input_error(who, f"'{name}'", "an empty array", "at least one value")
    if finite_some and not np.isfinite(arr).any():
        raise input_error(who, f"'{name}'", "no finite value", "at least one finite value")
    return arr


def _same_length(who: str, **arrays: np.ndarray) -> None:
    lengths = {k: len(v) for k, v in arrays.items()}
    if len(set(lengths.values())) > 1:
        found = ", ".join(f"{k}: {n}" for k, n in lengths.items())
        raise input_error(who, "array lengths", found, "equal lengths")


def _panel_list(
    panels: Any, who: str, *, min_n: int = 1, max_n: int = 12
) -> list[Mapping[str, Any]]:
    if isinstance(panels, Mapping):
        panels = [panels]
    if not isinstance(panels, (list, tuple)) or not all(isinstance(p, Mapping) for p in panels):
        raise input_error(who, "argument 'panels'", type(panels).__name__, "a list of dicts")
    if not (min_n <= len(panels) <= max_n):
        raise input_error(
            who, "argument 'panels'", f"{len(panels)} panels", f"{min_n} to {max_n} panels"
        )
    return list(panels)


def _require_keys(panel: Mapping[str, Any], keys: Sequence[str], who: str, i: int) -> None:
    missing = [k for k in keys if k not in panel]
    if missing:
        raise input_error(
            who,
            f"panel {i} key '{missing[0]}'",
            f"missing (keys present: {', '.join(map(str, panel)) or 'none'})",
            f"keys {', '.join(keys)}",
        )


def _grid(n: int, max_cols: int) -> tuple[int, int]:
    ncols = min(n, max_cols)
    return math.ceil(n / ncols), ncols


# --------------------------------------------------------------------------------------------
# tables
# --------------------------------------------------------------------------------------------


def _format_cell(value: Any, fmt: str) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)) or value is pd.NA:
        return "—"
    if isinstance(value, (bool, np.bool_)):
        return str(bool(value))
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    if isinstance(value, (float, np.floating)):
        if not math.isfinite(float(value)):
            return "—" if math.isnan(float(value)) else str(float(value))
        return fmt.format(float(value))
    return str(value)


def _visible_len(text: str) -> int:
    """Rough rendered width in characters (math commands count as one glyph)."""
    longest = 0
    for line in text.split("\n"):
        t = re.sub(r"\\[A-Za-z]+", "x", line)
        t = re.sub(r"[${}_^]", "", t)
        longest = max(longest, len(t))
    return longest


def render_table(
    df: pd.DataFrame,
    title: str,
    *,
    float_format: str | Mapping[str, str] = "{:.3f}",
    notes: str | None = None,
    columns: Mapping[str, str] | None = None,
    rows: Mapping[str, str] | None = None,
    index_header: str = "",
) -> Figure:
    """Render a table as a figure in the paper's layout (Tables 1-3).

    The first column holds the row labels (``df.index``), e.g. Table 1's :math:`\\alpha`,
    :math:`\\mu`, :math:`\\sigma` (Vasicek parameters of Eq. (7), estimated by Eq. (14)) or
    Table 3's "Value" / "Unit" rows of the new model's parameters (Eqs. (17)-(20)).

    Parameters
    ----------
    df
        The table. Index → row labels, columns → column headers.
    title
        Shown above the table, e.g. ``"Table 1 — Statistics of μ, α and σ (Hefei, 624 series)"``.
    float_format
        ``str.format`` pattern for float cells, or a mapping column → pattern (columns not in
        the mapping use ``"{:.3f}"``). Integers are printed as integers, strings as is, NaN as
        "—".
    notes
        Printed below the table (e.g. ``"2 series excluded: eta1 outside (0,1)"``).
    columns, rows
        Optional display names for column / index labels. Without them the known canonical
        names are mapped (``alpha`` → :math:`\\alpha`, ``mean_abs_t`` → "Mean (|t|-statistic)",
        ``tau_tilde_max_s`` → :math:`\\tilde\\tau_{\\max}` …); other names are shown as is.
    index_header
        Header of the row-label column (empty by default, as in the paper).

    Returns
    -------
    matplotlib.figure.Figure
        One axes (axis off) holding one :class:`matplotlib.table.Table`; the header row is row 0
        and the row-label column is column 0 of the table's cells.
    """
    who = "render_table input"
    title = _check_title(title, who)
    if not isinstance(df, pd.DataFrame):
        raise input_error(who, "argument 'df'", type(df).__name__, "a pandas DataFrame")
    if df.shape[0] == 0 or df.shape[1] == 0:
        raise input_error(who, "table", f"shape {df.shape}", "at least one row and one column")
    col_map = {**_COLUMN_LABELS, **_MATH_LABELS, **(dict(columns) if columns else {})}
    row_map = {**_MATH_LABELS, **(dict(rows) if rows else {})}

    def fmt_for(col: Any) -> str:
        if isinstance(float_format, Mapping):
            return float_format.get(col, "{:.3f}")
        return float_format

    header = [index_header] + [col_map.get(str(c), str(c)) for c in df.columns]
    body = [
        [row_map.get(str(idx), str(idx))]
        + [_format_cell(v, fmt_for(c)) for c, v in zip(df.columns, row)]
        for idx, row in zip(df.index, df.itertuples(index=False, name=None))
    ]
    cells = [header] + body

    ncols = len(header)
    widths_chr = [max(_visible_len(r[j]) for r in cells) + 2 for j in range(ncols)]
    char_in = 0.085  # ~ width of one 10-pt character (in)
    table_w = sum(widths_chr) * char_in
    fig_w = min(max(table_w + 0.6, 4.0), MAX_W_IN)
    title_text = _wrap(title, fig_w - 0.3, FS_SUPTITLE)
    notes_text = _wrap(notes, fig_w - 0.3, 9) if notes else ""
    row_h = 0.36
    title_h = 0.3 + 0.22 * (title_text.count("\n") + 1)
    notes_h = (0.15 + 0.2 * (notes_text.count("\n") + 1)) if notes_text else 0.1
    table_h = row_h * len(cells)
    fig_h = min(title_h + table_h + notes_h, MAX_H_IN)
    fig = _new_figure(fig_w, fig_h, layout=None)
    fig_w, fig_h = fig.get_figwidth(), fig.get_figheight()
    scale = min(1.0, fig_h / (title_h + table_h + notes_h))
    tw = min(table_w, fig_w - 0.4)
    ax = fig.add_axes(
        (
            (fig_w - tw) / 2 / fig_w,
            notes_h * scale / fig_h,
            tw / fig_w,
            table_h * scale / fig_h,
        )
    )
    ax.set_axis_off()
    total = float(sum(widths_chr))
    table = ax.table(
        cellText=cells,
        colWidths=[w / total for w in widths_chr],
        cellLoc="center",
        bbox=(0.0, 0.0, 1.0, 1.0),
    )
    table.auto_set_font_size(False)
    table.set_fontsize(10)
    for (r, c), cell in table.get_celld().items():
        cell.set_edgecolor("#888888")
        cell.set_linewidth(0.6)
        if r == 0:
            cell.set_facecolor("#E8E8E8")
            cell.get_text().set_fontweight("bold")
        elif c == 0:
            cell.set_facecolor("#F5F5F5")
    fig.text(0.5, 1.0 - 0.12 / fig_h, title_text, ha="center", va="top", fontsize=FS_SUPTITLE)
    if notes_text:
        fig.text(0.03, (notes_h - 0.1) * scale / fig_h, notes_text, ha="left", va="top", fontsize=9)
    return fig


# --------------------------------------------------------------------------------------------
# spatiotemporal diagrams
# --------------------------------------------------------------------------------------------

_TRAJ_COLS = ("vehicle", "time_s", "position_m", "speed_mps")


def _draw_spatiotemporal(
    ax: Axes, traj: pd.DataFrame, norm: Normalize, cmap: str
) -> LineCollection:
    """Draw every vehicle's x(t) as a line whose segments are coloured by speed."""
    segs: list[np.ndarray] = []
    vals: list[np.ndarray] = []
    for _, g in traj.groupby("vehicle", sort=True):
        g = g.sort_values("time_s", kind="stable")
        t = g["time_s"].to_numpy(float)
        x = g["position_m"].to_numpy(float)
        v = g["speed_mps"].to_numpy(float)
        if len(t) < 2:
            continue
        pts = np.column_stack([t, x])
        seg = np.stack([pts[:-1], pts[1:]], axis=1)
        val = 0.5 * (v[:-1] + v[1:])
        ok = np.isfinite(seg).all(axis=(1, 2)) & np.isfinite(val)
        segs.append(seg[ok])
        vals.append(val[ok])
    seg_all = np.concatenate(segs) if segs else np.empty((0, 2, 2))
    val_all = np.concatenate(vals) if vals else np.empty(0)
    lc = LineCollection(seg_all, cmap=cmap, norm=norm, linewidths=1.0)
    lc.set_array(val_all)
    ax.add_collection(lc)
    t_all = traj["time_s"].to_numpy(float)
    x_all = traj["position_m"].to_numpy(float)
    ax.set_xlim(
        np.nanmin(t_all),
        np.nanmax(t_all) if np.nanmax(t_all) > np.nanmin(t_all) else np.nanmin(t_all) + 1,
    )
    lo, hi = np.nanmin(x_all), np.nanmax(x_all)
    pad = 0.02 * (hi - lo) if hi > lo else 1.0
    ax.set_ylim(lo - pad, hi + pad)
    return lc


def _speed_norm(speeds: np.ndarray, speed_range_mps: tuple[float, float] | None) -> Normalize:
    if speed_range_mps is not None:
        return Normalize(vmin=float(speed_range_mps[0]), vmax=float(speed_range_mps[1]))
    finite = speeds[np.isfinite(speeds)]
    vmax = float(np.ceil(finite.max())) if finite.size else 1.0
    return Normalize(vmin=0.0, vmax=max(vmax, 1.0))


def fig03_spatiotemporal(
    traj: pd.DataFrame,
    title: str,
    *,
    speed_range_mps: tuple[float, float] | None = None,
) -> Figure:
    """Fig. 3 — experimental spatiotemporal diagram(s): x(t) of every vehicle, coloured by speed.

    Parameters
    ----------
    traj
        Canonical trajectory table (``vehicle, time_s, position_m, speed_mps``; optional
        ``run``). With several runs in a ``run`` column, one panel per run (in order of first
        appearance, at most 6), like the paper's (a)-(c) for v_leading = 50, 40, 30 km/h.
    title
        Figure title (data set / runs); prefixed with "Fig. 3 — " if it does not start so.
    speed_range_mps
        Colour scale limits; default 0 … ceil(max speed).

    Returns
    -------
    matplotlib.figure.Figure
        Panels of position (m) vs time (s); one shared colour bar "speed (m/s)".
    """
    who = "fig03_spatiotemporal input"
    title = _artefact_title("Fig. 3", title, who)
    traj = _require_frame(traj, _TRAJ_COLS, who)
    if "run" in traj.columns:
        runs = list(pd.unique(traj["run"]))
    else:
        runs = [None]
    if len(runs) > 6:
        raise input_error(
            who, "column 'run'", f"{len(runs)} runs", "at most 6 runs (one panel each)"
        )
    norm = _speed_norm(traj["speed_mps"].to_numpy(float), speed_range_mps)
    nrows, ncols = _grid(len(runs), 3)
    fig = _new_figure(4.0 * ncols + 1.2, 3.4 * nrows + 0.8)
    axes = fig.subplots(nrows, ncols, squeeze=False)
    lc = None
    for i, run in enumerate(runs):
        ax = axes.flat[i]
        sub = traj if run is None else traj[traj["run"] == run]
        lc = _draw_spatiotemporal(ax, sub, norm, _SPEED_CMAP)
        label = None if run is None else f"({chr(97 + i)}) run {run}"
        _style(ax, TIME_LABEL, "position (m)", label)
    for ax in list(axes.flat)[len(runs) :]:
        ax.set_axis_off()
    cb = fig.colorbar(ScalarMappable(norm=norm, cmap=_SPEED_CMAP), ax=list(axes.flat), shrink=0.9)
    cb.set_label(SPEED_LABEL, fontsize=FS_LABEL)
    cb.ax.tick_params(labelsize=FS_TICK)
    _suptitle(fig, title)
    return _freeze_layout(fig)


# --------------------------------------------------------------------------------------------
# wave travel time (Figs. 4-8, 14)
# --------------------------------------------------------------------------------------------

_TAU_PANEL_KEYS = (
    "label",
    "time_s",
    "tau_tilde_s",
    "v_leader_mps",
    "v_follower_mps",
    "leader_speed_std_mps",
    "tau_tilde_std_s",
)


def fig_tau_tilde_pairs(panels: list[dict], title: str) -> Figure:
    """Figs. 4-6 — :math:`\\tilde\\tau_n(t)`, :math:`v_n(t)` and :math:`v_{n-1}(t)` of leader-follower pairs.

    :math:`\\tilde\\tau_n(t)` is the wave travel time of Eqs. (4)-(5) (Fig. 1), on the left axis
    in s; the leader's and follower's speeds on a twin right axis in m/s. Each panel title
    quotes the standard deviation of the leader's speed and of the follower's
    :math:`\\tilde\\tau_n(t)`, as the captions of Figs. 4-6 do.

    Parameters
    ----------
    panels
        1-8 dicts with keys ``label`` (e.g. ``"(a) run p101, follower 2"``), ``time_s``,
        ``tau_tilde_s``, ``v_leader_mps``, ``v_follower_mps`` (equal-length arrays; NaN allowed,
        drawn as gaps) and the scalars ``leader_speed_std_mps``, ``tau_tilde_std_s``.
    title
        Figure title naming the artefact, e.g. ``"Fig. 4 — pairs with a fluctuating leader (Hefei)"``.

    Returns
    -------
    matplotlib.figure.Figure
        Panels in a grid of at most two columns.
    """
    who = "fig_tau_tilde_pairs input"
    title = _check_title(title, who)
    panels = _panel_list(panels, who, max_n=8)
    nrows, ncols = _grid(len(panels), 2)
    fig = _new_figure(5.6 * ncols, 3.0 * nrows + 0.7)
    axes = fig.subplots(nrows, ncols, squeeze=False)
    for i, p in enumerate(panels):
        _require_keys(p, _TAU_PANEL_KEYS, who, i)
        t = _array(p["time_s"], "time_s", who)
        tau = _array(p["tau_tilde_s"], "tau_tilde_s", who)
        vl = _array(p["v_leader_mps"], "v_leader_mps", who)
        vf = _array(p["v_follower_mps"], "v_follower_mps", who)
        _same_length(who, time_s=t, tau_tilde_s=tau, v_leader_mps=vl, v_follower_mps=vf)
        ax = axes.flat[i]
        h1 = ax.plot(t, tau, color=OKABE_ITO["black"], lw=1.3, label=TAU_TILDE)[0]
        ax2 = ax.twinx()
        h2 = ax2.plot(
            t, vl, color=OKABE_ITO["orange"], lw=1.1, ls="--", label=r"$v_{n-1}(t)$ leader"
        )[0]
        h3 = ax2.plot(t, vf, color=OKABE_ITO["blue"], lw=1.1, label=r"$v_n(t)$ follower")[0]
        std_txt = (
            f"std($v_{{n-1}}$) = {float(p['leader_speed_std_mps']):.2f} m/s, "
            f"std($\\tilde{{\\tau}}_n$) = {float(p['tau_tilde_std_s']):.2f} s"
        )
        _style(ax, TIME_LABEL, TAU_TILDE + " (s)", f"{p['label']}\n{std_txt}")
        ax2.set_ylabel(SPEED_LABEL, fontsize=FS_LABEL)
        ax2.tick_params(labelsize=FS_TICK)
        _legend(ax2, [h1, h2, h3], loc="best")  # on the twin: it is drawn last, so on top
    for ax in list(axes.flat)[len(panels) :]:
        ax.set_axis_off()
    _suptitle(fig, title)
    return _freeze_layout(fig)


def fig07_xi(panels: list[dict], title: str) -> Figure:
    """Fig. 7 — time series of :math:`\\xi_n(t) = (\\tilde\\tau_n(t) - \\tilde\\tau_n(t-dt))/dt` (Sect. 3.2).

    Parameters
    ----------
    panels
        1-6 dicts with keys ``label``, ``time_s``, ``xi`` (equal-length arrays; NaN allowed).
        Stacked vertically; a zero line marks the level :math:`\\xi_n` oscillates around.
    title
        Figure title; prefixed with "Fig. 7 — " if it does not start so.

    Returns
    -------
    matplotlib.figure.Figure
    """
    who = "fig07_xi input"
    title = _artefact_title("Fig. 7", title, who)
    panels = _panel_list(panels, who, max_n=6)
    fig = _new_figure(9.0, 1.9 * len(panels) + 0.8)
    axes = fig.subplots(len(panels), 1, squeeze=False)[:, 0]
    for i, (ax, p) in enumerate(zip(axes, panels)):
        _require_keys(p, ("label", "time_s", "xi"), who, i)
        t = _array(p["time_s"], "time_s", who)
        xi = _array(p["xi"], "xi", who)
        _same_length(who, time_s=t, xi=xi)
        ax.axhline(0.0, color=OKABE_ITO["vermillion"], lw=0.8, ls="--")
        ax.plot(t, xi, color=OKABE_ITO["blue"], lw=0.8)
        _style(ax, TIME_LABEL, XI + " (s/s)", str(p["label"]))
    _suptitle(fig, title)
    return _freeze_layout(fig)


def fig08_oscillation(
    traj: pd.DataFrame,
    tau: pd.DataFrame,
    title: str,
    *,
    split_time_s: float | None = None,
) -> Figure:
    """Fig. 8 — one oscillation interval of the 5-car platoon: trajectories, speeds and τ̃.

    Panel (a): trajectories with the position relocated to start from zero — one offset for
    the whole platoon (the smallest position at the first sample, i.e. the rear car's start),
    so spacings are preserved (our reading of "relocated position that starts from zero").
    Panels (c): speeds of all vehicles (m/s) and :math:`\\tilde\\tau_n(t)` of the followers (s),
    sharing the time axis; a vehicle has the same colour in every panel.

    Parameters
    ----------
    traj
        Canonical trajectory table of the interval (``vehicle, time_s, position_m, speed_mps``).
    tau
        ``time_s, follower, tau_tilde_s`` (the wave-travel-time table of the run); with a
        ``segment`` column each segment is drawn as its own line (no line across gaps).
    title
        Figure title; prefixed with "Fig. 8 — " if it does not start so.
    split_time_s
        Optional time of the dashed line separating the oscillation from the stationary flow.

    Returns
    -------
    matplotlib.figure.Figure
    """
    who = "fig08_oscillation input"
    title = _artefact_title("Fig. 8", title, who)
    traj = _require_frame(traj, _TRAJ_COLS, who)
    tau = _require_frame(tau, ("time_s", "follower", "tau_tilde_s"), who)
    for name, frame in (("traj", traj), ("tau", tau)):
        if "run" in frame.columns and frame["run"].nunique() > 1:
            raise input_error(
                who,
                f"'{name}' column 'run'",
                f"{frame['run'].nunique()} runs",
                "one run (one interval)",
            )
    vehicles = sorted(int(v) for v in pd.unique(traj["vehicle"]))
    followers = sorted(int(v) for v in pd.unique(tau["follower"]))
    colors = dict(
        zip(
            sorted(set(vehicles) | set(followers)),
            _vehicle_colors(len(set(vehicles) | set(followers))),
        )
    )
    t0 = traj["time_s"].min()
    origin = float(traj.loc[traj["time_s"] == t0, "position_m"].min())

    fig = _new_figure(9.0, 7.8)
    ax_a, ax_v, ax_t = fig.subplots(3, 1, sharex=True, height_ratios=[1.3, 1.0, 1.0])
    for veh in vehicles:
        g = traj[traj["vehicle"] == veh].sort_values("time_s", kind="stable")
        ax_a.plot(
            g["time_s"], g["position_m"] - origin, color=colors[veh], lw=1.1, label=f"vehicle {veh}"
        )
        ax_v.plot(g["time_s"], g["speed_mps"], color=colors[veh], lw=1.0, label=f"vehicle {veh}")
    for fol in followers:
        g = tau[tau["follower"] == fol]
        parts = (
            [g] if "segment" not in g.columns else [s for _, s in g.groupby("segment", sort=True)]
        )
        for j, part in enumerate(parts):  # one line per segment: no line across the gaps
            part = part.sort_values("time_s", kind="stable")
            ax_t.plot(
                part["time_s"],
                part["tau_tilde_s"],
                color=colors[fol],
                lw=1.0,
                label=f"follower {fol}" if j == 0 else None,
            )
    _style(
        ax_a,
        None,
        "relocated position (m)",
        "(a) trajectories, position relocated to start from 0 m",
    )
    _style(ax_v, None, SPEED_LABEL, "(c) speeds")
    _style(
        ax_t,
        TIME_LABEL,
        TAU_TILDE + " (s)",
        r"(c) wave travel time $\tilde{\tau}_n(t)$ of the followers",
    )
    for ax in (ax_a, ax_v, ax_t):
        if split_time_s is not None:
            ax.axvline(float(split_time_s), color=OKABE_ITO["black"], ls="--", lw=1.0)
        _legend(ax, loc="best", ncols=2 if len(vehicles) > 4 else 1)
    _suptitle(fig, title)
    return _freeze_layout(fig)


def fig14_ssa(
    time_s: Any,
    v_leader: Any,
    v_follower: Any,
    spacing_m: Any,
    tau_tilde_s: Any,
    xi: Any,
    alpha: float,
    sigma: float,
    title: str,
) -> Figure:
    """Fig. 14 — an SSA-model pair: (a) speeds and spacing, (b) τ̃, (c) ξ with α and σ.

    Parameters
    ----------
    time_s, v_leader, v_follower, spacing_m, tau_tilde_s, xi
        Equal-length arrays: time (s), leader and follower speeds (m/s), the follower's spacing
        (m), its wave travel time :math:`\\tilde\\tau_n(t)` (s) and
        :math:`\\xi_n(t)` (s/s); NaN allowed (gaps).
    alpha, sigma
        Vasicek estimates of Eq. (14) for this :math:`\\xi_n` series, quoted in panel (c)'s
        title as α in 1/s and σ in s^-1/2 (ξ is dimensionless, so Eq. (7) gives σ the unit
        s^-1/2; the paper prints "σ = 0.022 s").
    title
        Figure title; prefixed with "Fig. 14 — " if it does not start so.

    Returns
    -------
    matplotlib.figure.Figure
    """
    who = "fig14_ssa input"
    title = _artefact_title("Fig. 14", title, who)
    t = _array(time_s, "time_s", who)
    vl = _array(v_leader, "v_leader", who)
    vf = _array(v_follower, "v_follower", who)
    sp = _array(spacing_m, "spacing_m", who)
    tau = _array(tau_tilde_s, "tau_tilde_s", who)
    x = _array(xi, "xi", who)
    _same_length(who, time_s=t, v_leader=vl, v_follower=vf, spacing_m=sp, tau_tilde_s=tau, xi=x)
    fig = _new_figure(9.0, 7.5)
    ax_a, ax_b, ax_c = fig.subplots(3, 1, sharex=True)
    h1 = ax_a.plot(t, vl, color=OKABE_ITO["orange"], ls="--", lw=1.1, label=r"$v_{n-1}$ leader")[0]
    h2 = ax_a.plot(t, vf, color=OKABE_ITO["blue"], lw=1.1, label=r"$v_n$ follower")[0]
    ax_s = ax_a.twinx()
    h3 = ax_s.plot(t, sp, color=OKABE_ITO["green"], ls=":", lw=1.5, label="spacing $d_n$")[0]
    _style(ax_a, None, SPEED_LABEL, "(a) speeds of leader and follower, spacing of the follower")
    ax_s.set_ylabel("spacing (m)", fontsize=FS_LABEL)
    ax_s.tick_params(labelsize=FS_TICK)
    _legend(ax_s, [h1, h2, h3], loc="best")  # on the twin: it is drawn last, so on top
    ax_b.plot(t, tau, color=OKABE_ITO["black"], lw=1.1)
    _style(ax_b, None, TAU_TILDE + " (s)", r"(b) $\tilde{\tau}_n(t)$ of the follower")
    ax_c.axhline(0.0, color=OKABE_ITO["vermillion"], lw=0.8, ls="--")
    ax_c.plot(t, x, color=OKABE_ITO["blue"], lw=0.8)
    _style(
        ax_c,
        TIME_LABEL,
        XI + " (s/s)",
        rf"(c) $\xi_n(t)$ of the follower: $\alpha$ = {float(alpha):.3g} s$^{{-1}}$, "
        rf"$\sigma$ = {float(sigma):.3g} s$^{{-1/2}}$",
    )
    _suptitle(fig, title)
    return _freeze_layout(fig)


# --------------------------------------------------------------------------------------------
# simulations (Figs. 9-13)
# --------------------------------------------------------------------------------------------


def fig09_sqrt_n(n: Any, sim_std_mps: Any, theory_std_mps: Any, title: str) -> Figure:
    """Fig. 9 — speed standard deviation along the platoon: simulation vs Eq. (26), √n σ_ε.

    Parameters
    ----------
    n
        Car numbers (0 = the leading car at constant speed).
    sim_std_mps
        Simulated speed standard deviation of each car (m/s), drawn as markers.
    theory_std_mps
        Analytical standard deviation of Eq. (26) (m/s), drawn as a line and computed by the
        caller. (Eq. (24) carries the factor w/τ that Eq. (25) drops: in m/s it reads
        :math:`\\sqrt{n}\\,(w/\\tau)\\,\\sigma^\\varepsilon_n`; the legend therefore says only
        "analytical, Eq. (26)".)
    title
        Figure title; prefixed with "Fig. 9 — " if it does not start so.

    Returns
    -------
    matplotlib.figure.Figure
    """
    who = "fig09_sqrt_n input"
    title = _artefact_title("Fig. 9", title, who)
    nn = _array(n, "n", who)
    sim = _array(sim_std_mps, "sim_std_mps", who)
    th = _array(theory_std_mps, "theory_std_mps", who)
    _same_length(who, n=nn, sim_std_mps=sim, theory_std_mps=th)
    order = np.argsort(nn, kind="stable")
    fig = _new_figure(6.5, 4.5)
    ax = fig.subplots()
    ax.plot(nn[order], th[order], color=OKABE_ITO["black"], lw=1.4, label="analytical, Eq. (26)")
    ax.plot(
        nn[order],
        sim[order],
        ls="none",
        marker="o",
        ms=5,
        mfc="none",
        mew=1.3,
        color=OKABE_ITO["vermillion"],
        label="simulation",
    )
    _style(ax, "car number n (–)", "speed standard deviation (m/s)", None)
    _legend(ax, loc="upper left")
    _suptitle(fig, title)
    return _freeze_layout(fig)


def fig10_platoon(
    panels: list[dict],
    title: str,
    *,
    speed_range_mps: tuple[float, float] | None = None,
) -> Figure:
    """Fig. 10 — platoon simulations vs the 25-car experiment, one column per leader speed.

    Row 1 (a1-c1): speed standard deviation along the platoon, simulated vs empirical (the
    :math:`\\sigma_{v_n}` of Eq. (27)); row 2 (a2-c2): platoon length :math:`l_p` over time,
    simulated vs empirical; row 3 (a3-c3): the simulated spatiotemporal diagram (colour =
    speed, one shared colour bar).

    Parameters
    ----------
    panels
        1-4 dicts with keys ``label`` (e.g. ``"v_leading = 50 km/h (run p101)"``), ``vehicle``,
        ``std_sim_mps``, ``std_emp_mps`` (equal length; 1 = leading car), ``time_s``,
        ``length_sim_m``, ``length_emp_m`` and ``traj`` (canonical table of the simulated
        platoon). If the empirical length is on its own time grid, give it as
        ``time_emp_s`` (then ``length_emp_m`` matches ``time_emp_s``).
    title
        Figure title; prefixed with "Fig. 10 — " if it does not start so.
    speed_range_mps
        Colour-scale limits of row 3; default 0 … ceil(max simulated speed).

    Returns
    -------
    matplotlib.figure.Figure
    """
    who = "fig10_platoon input"
    title = _artefact_title("Fig. 10", title, who)
    panels = _panel_list(panels, who, max_n=4)
    keys = (
        "label",
        "vehicle",
        "std_sim_mps",
        "std_emp_mps",
        "time_s",
        "length_sim_m",
        "length_emp_m",
        "traj",
    )
    for i, p in enumerate(panels):
        _require_keys(p, keys, who, i)
        _require_frame(p["traj"], _TRAJ_COLS, f"{who} (panel {i} 'traj')")
    speeds = np.concatenate([p["traj"]["speed_mps"].to_numpy(float) for p in panels])
    norm = _speed_norm(speeds, speed_range_mps)
    k = len(panels)
    fig = _new_figure(3.7 * k + 1.0, 8.0)
    axes = fig.subplots(3, k, squeeze=False)
    for j, p in enumerate(panels):
        tag = chr(97 + j)
        veh = _array(p["vehicle"], "vehicle", who)
        s_sim = _array(p["std_sim_mps"], "std_sim_mps", who)
        s_emp = _array(p["std_emp_mps"], "std_emp_mps", who)
        _same_length(who, vehicle=veh, std_sim_mps=s_sim, std_emp_mps=s_emp)
        t = _array(p["time_s"], "time_s", who)
        l_sim = _array(p["length_sim_m"], "length_sim_m", who)
        t_emp = _array(p["time_emp_s"], "time_emp_s", who) if "time_emp_s" in p else t
        l_emp = _array(p["length_emp_m"], "length_emp_m", who)
        _same_length(who, time_s=t, length_sim_m=l_sim)
        _same_length(who, time_emp_s=t_emp, length_emp_m=l_emp)
        a1, a2, a3 = axes[0, j], axes[1, j], axes[2, j]
        a1.plot(veh, s_emp, color=OKABE_ITO["blue"], marker="s", ms=4, lw=1.0, label="empirical")
        a1.plot(
            veh,
            s_sim,
            color=OKABE_ITO["vermillion"],
            marker="o",
            ms=4,
            mfc="none",
            lw=1.0,
            ls="--",
            label="simulation",
        )
        _style(a1, "car number (–)", "speed std (m/s)", f"({tag}1) {p['label']}")
        _legend(a1, loc="upper left")
        a2.plot(t_emp, l_emp, color=OKABE_ITO["blue"], lw=1.1, label="empirical")
        a2.plot(t, l_sim, color=OKABE_ITO["vermillion"], lw=1.1, ls="--", label="simulation")
        _style(a2, TIME_LABEL, "platoon length (m)", f"({tag}2) platoon length")
        _legend(a2, loc="best")
        _draw_spatiotemporal(a3, p["traj"], norm, _SPEED_CMAP)
        _style(a3, TIME_LABEL, "position (m)", f"({tag}3) simulated spatiotemporal diagram")
    cb = fig.colorbar(ScalarMappable(norm=norm, cmap=_SPEED_CMAP), ax=list(axes[2, :]), shrink=0.9)
    cb.set_label(SPEED_LABEL, fontsize=FS_LABEL)
    cb.ax.tick_params(labelsize=FS_TICK)
    _suptitle(fig, title)
    return _freeze_layout(fig)


def fig11_bottleneck(
    panels: list[dict],
    title: str,
    *,
    speed_range_mps: tuple[float, float] = (0.0, 25.0),
    marker_size: float = 0.6,
    max_points_per_panel: int | None = 300_000,
) -> Figure:
    """Fig. 11 — speed-coloured spatiotemporal patterns: NGSIM US101 (optional) and rubberneck simulations.

    Scatter of (time, position) coloured by speed, one shared colour bar "speed (m/s)" with a
    fixed 0-25 m/s scale (as the paper's colour bar), so panels are comparable.

    Parameters
    ----------
    panels
        1-4 dicts with ``label`` (e.g. ``"(c) simulation, p_rub = 0.05, d_rub = 2.25 m/s², h_rub = 6 s"``)
        and either a ``traj`` DataFrame with ``time_s, position_m, speed_mps`` or those three
        keys as equal-length arrays. The paper has four panels: (a, b) NGSIM Lanes 1 and 5
        (present only if the user supplied NGSIM data) and (c, d) the simulations. Four
        panels are laid out 2 x 2, fewer in one row.
    title
        Figure title; prefixed with "Fig. 11 — " if it does not start so.
    speed_range_mps
        Colour-scale limits (m/s).
    marker_size
        Scatter marker area (pt²).
    max_points_per_panel
        Drawing a million markers takes Agg several seconds, so a panel with more points is
        thinned deterministically to every k-th point, k = ceil(n / max_points_per_panel)
        (the canonical table is sorted by vehicle, then time, so this thins each trajectory
        in time). ``None`` draws every point.

    Returns
    -------
    matplotlib.figure.Figure
    """
    who = "fig11_bottleneck input"
    title = _artefact_title("Fig. 11", title, who)
    panels = _panel_list(panels, who, max_n=4)
    norm = Normalize(vmin=float(speed_range_mps[0]), vmax=float(speed_range_mps[1]))
    nrows, ncols = (2, 2) if len(panels) == 4 else (1, len(panels))
    fig = _new_figure(4.6 * ncols + 1.0, 3.6 * nrows + 0.8)
    axes = fig.subplots(nrows, ncols, squeeze=False)
    for i, p in enumerate(panels):
        _require_keys(p, ("label",), who, i)
        if "traj" in p:
            df = _require_frame(
                p["traj"], ("time_s", "position_m", "speed_mps"), f"{who} (panel {i} 'traj')"
            )
            src: Mapping[str, Any] = {
                c: df[c].to_numpy(float) for c in ("time_s", "position_m", "speed_mps")
            }
        else:
            _require_keys(p, ("time_s", "position_m", "speed_mps"), who, i)
            src = p
        t = _array(src["time_s"], "time_s", who)
        x = _array(src["position_m"], "position_m", who)
        v = _array(src["speed_mps"], "speed_mps", who)
        _same_length(who, time_s=t, position_m=x, speed_mps=v)
        if max_points_per_panel is not None and t.size > max_points_per_panel:
            k = math.ceil(t.size / max(int(max_points_per_panel), 1))
            t, x, v = t[::k], x[::k], v[::k]
        ax = axes.flat[i]
        ax.scatter(t, x, c=v, cmap=_SPEED_CMAP, norm=norm, s=marker_size, marker=".", linewidths=0)
        _style(ax, TIME_LABEL, "position (m)", str(p["label"]))
        ax.grid(False)
    cb = fig.colorbar(ScalarMappable(norm=norm, cmap=_SPEED_CMAP), ax=list(axes.flat), shrink=0.9)
    cb.set_label(SPEED_LABEL, fontsize=FS_LABEL)
    cb.ax.tick_params(labelsize=FS_TICK)
    _suptitle(fig, title)
    return _freeze_layout(fig)


_ARMPSE_STATS = ("mean", "median", "std", "min", "max", "n")


def _armpse_stats_rows(
    armpse: np.ndarray, stats: pd.DataFrame | None, who: str
) -> list[tuple[str, str]]:
    if stats is None:
        a = armpse[np.isfinite(armpse)]
        values: dict[str, Any] = {
            "mean": float(a.mean()),
            "median": float(np.median(a)),
            "std": float(a.std(ddof=1)) if a.size > 1 else float("nan"),
            "min": float(a.min()),
            "max": float(a.max()),
            "n": int(a.size),
        }
    elif not isinstance(stats, pd.DataFrame):
        raise input_error(
            who, "argument 'stats'", type(stats).__name__, "a pandas DataFrame or None"
        )
    elif {"statistic", "value"} <= set(stats.columns):
        values = dict(zip(stats["statistic"].astype(str), stats["value"]))
    elif len(stats) == 1:
        values = {str(c): stats[c].iloc[0] for c in stats.columns}
    else:
        raise input_error(
            who,
            "argument 'stats'",
            f"{len(stats)} rows with columns {', '.join(map(str, stats.columns))}",
            "one row with columns mean, median, std, min, max, n, or columns statistic, value",
        )
    out = []
    for key, val in values.items():
        if key == "n" or isinstance(val, (int, np.integer)):
            txt = _format_cell(int(val) if pd.notna(val) else val, "{:.0f}")
        else:
            txt = _format_cell(val, "{:.4f}")
        out.append((key, txt))
    return out


def fig12_armpse(armpse: Any, stats: pd.DataFrame | None, title: str) -> Figure:
    """Fig. 12 — (a) distribution of ARMPSE (Eq. (29)) over the pairs, (b) its statistics.

    Parameters
    ----------
    armpse
        One ARMPSE per leader-follower pair (dimensionless; NaN ignored).
    stats
        The statistics shown in (b): a one-row DataFrame (columns e.g. ``mean, median, std,
        min, max, n``, shown in that order) or a two-column ``statistic, value`` table; ``None``
        computes mean, median, std (ddof = 1), min, max and n from ``armpse``.
    title
        Figure title; prefixed with "Fig. 12 — " if it does not start so.

    Returns
    -------
    matplotlib.figure.Figure
        (a) histogram axes; (b) an axis-off axes holding a two-column table.
    """
    who = "fig12_armpse input"
    title = _artefact_title("Fig. 12", title, who)
    a = _array(armpse, "armpse", who)
    rows = _armpse_stats_rows(a, stats, who)
    finite = a[np.isfinite(a)]
    nbins = int(min(40, max(5, math.ceil(math.sqrt(finite.size)))))
    fig = _new_figure(9.0, 4.2)
    ax_h, ax_t = fig.subplots(1, 2, width_ratios=[2.2, 1.0])
    ax_h.hist(finite, bins=nbins, color=OKABE_ITO["blue"], edgecolor="white", linewidth=0.6)
    _style(
        ax_h,
        "ARMPSE (–)",
        "number of pairs (count)",
        f"(a) distribution of ARMPSE (n = {finite.size})",
    )
    ax_t.set_axis_off()
    ax_t.set_title("(b) statistics of ARMPSE", fontsize=FS_TITLE)
    tab = ax_t.table(
        cellText=[["statistic", "value"]] + [[k, v] for k, v in rows],
        cellLoc="center",
        bbox=(0.05, 0.1, 0.9, 0.8),
    )
    tab.auto_set_font_size(False)
    tab.set_fontsize(10)
    for (r, _c), cell in tab.get_celld().items():
        cell.set_edgecolor("#888888")
        if r == 0:
            cell.set_facecolor("#E8E8E8")
            cell.get_text().set_fontweight("bold")
    _suptitle(fig, title)
    return _freeze_layout(fig)


_FIG13_KEYS = (
    "label",
    "time_s",
    "spacing_obs_m",
    "spacing_sim_mean_m",
    "spacing_q05_m",
    "spacing_q95_m",
    "speed_obs_mps",
    "speed_sim_mean_mps",
    "speed_q05_mps",
    "speed_q95_mps",
)


def fig13_trajectory(panels: list[dict], title: str) -> Figure:
    """Fig. 13 — spacing and speed of simulated followers vs the real ones (Sect. 6.3).

    As in the paper: real data as a blue line, mean of the simulated runs as a red
    (vermillion) line, the 5-95 % band of the runs as a grey area. One column per pair,
    spacing (m) on top, speed (m/s) below.

    Parameters
    ----------
    panels
        1-4 dicts with ``label`` (pair and calibrated parameters) and equal-length arrays
        ``time_s, spacing_obs_m, spacing_sim_mean_m, spacing_q05_m, spacing_q95_m,
        speed_obs_mps, speed_sim_mean_mps, speed_q05_mps, speed_q95_mps``.
    title
        Figure title; prefixed with "Fig. 13 — " if it does not start so.

    Returns
    -------
    matplotlib.figure.Figure
    """
    who = "fig13_trajectory input"
    title = _artefact_title("Fig. 13", title, who)
    panels = _panel_list(panels, who, max_n=4)
    k = len(panels)
    fig = _new_figure(5.0 * k + 0.5, 6.2)
    axes = fig.subplots(2, k, squeeze=False, sharex="col")
    for j, p in enumerate(panels):
        _require_keys(p, _FIG13_KEYS, who, j)
        arr = {key: _array(p[key], key, who) for key in _FIG13_KEYS[1:]}
        _same_length(who, **arr)
        t = arr["time_s"]
        for r, (qty, unit, name) in enumerate(
            (("spacing", "m", "spacing"), ("speed", "mps", "speed"))
        ):
            ax = axes[r, j]
            ax.fill_between(
                t,
                arr[f"{qty}_q05_{unit}"],
                arr[f"{qty}_q95_{unit}"],
                color=_GREY_BAND,
                alpha=0.8,
                linewidth=0,
                label="simulation 5–95 % band",
            )
            ax.plot(t, arr[f"{qty}_obs_{unit}"], color=OKABE_ITO["blue"], lw=1.3, label="real data")
            ax.plot(
                t,
                arr[f"{qty}_sim_mean_{unit}"],
                color=OKABE_ITO["vermillion"],
                lw=1.2,
                ls="--",
                label="simulation mean",
            )
            ylabel = "spacing (m)" if qty == "spacing" else SPEED_LABEL
            ptitle = f"({chr(97 + j)}) {p['label']}" if r == 0 else None
            _style(ax, TIME_LABEL if r == 1 else None, ylabel, ptitle)
            _legend(ax, loc="best")
    _suptitle(fig, title)
    return _freeze_layout(fig)


# --------------------------------------------------------------------------------------------
# supplementary studies
# --------------------------------------------------------------------------------------------


def rmspe_landscape_plot(
    tau_grid_s: Any,
    w_grid_mps: Any,
    rmspe: Any,
    best: tuple[float, ...],
    title: str,
) -> Figure:
    """log10 RMSPE of Newell's model (Eq. (6)) over a (τ, w) grid, optimum marked.

    Used by the Newell identifiability study (is the calibrated (τ, w) of Eqs. (1)-(3) a
    well-defined minimum, or a valley?).

    Parameters
    ----------
    tau_grid_s
        Grid of τ (s), length ``n_tau``, strictly increasing.
    w_grid_mps
        Grid of w (m/s), length ``n_w``, strictly increasing.
    rmspe
        2-D array of shape ``(n_tau, n_w)``: ``rmspe[i, j]`` at ``tau_grid_s[i]``, ``w_grid_mps[j]``.
        Non-positive or non-finite cells are left blank (grey).
    best
        ``(tau_s, w_mps)`` or ``(tau_s, w_mps, rmspe)`` of the optimum, marked with a cross.
    title
        Figure title (data set, run, pair).

    Returns
    -------
    matplotlib.figure.Figure
    """
    who = "rmspe_landscape_plot input"
    title = _check_title(title, who)
    tg = _array(tau_grid_s, "tau_grid_s", who)
    wg = _array(w_grid_mps, "w_grid_mps", who)
    for name, g in (("tau_grid_s", tg), ("w_grid_mps", wg)):
        if g.size < 2 or not np.all(np.diff(g) > 0):
            raise input_error(
                who,
                f"'{name}'",
                f"{g.size} values, not strictly increasing",
                "a strictly increasing grid of at least 2 values",
            )
    r = np.asarray(rmspe, dtype=float)
    if r.shape != (tg.size, wg.size):
        raise input_error(
            who,
            "'rmspe'",
            f"shape {r.shape}",
            f"shape (len(tau_grid_s), len(w_grid_mps)) = {(tg.size, wg.size)}",
        )
    with np.errstate(divide="ignore", invalid="ignore"):
        logr = np.where(np.isfinite(r) & (r > 0), np.log10(np.where(r > 0, r, 1.0)), np.nan)
    if not np.isfinite(logr).any():
        raise input_error(
            who, "'rmspe'", "no positive finite value", "at least one positive finite RMSPE"
        )
    try:
        b_tau, b_w = float(best[0]), float(best[1])
    except (TypeError, ValueError, IndexError):
        raise input_error(
            who, "argument 'best'", repr(best), "a tuple (tau_s, w_mps[, rmspe])"
        ) from None
    fig = _new_figure(7.0, 5.2)
    ax = fig.subplots()
    ax.set_facecolor("#DDDDDD")
    mesh = ax.pcolormesh(tg, wg, logr.T, cmap="viridis", shading="nearest")
    if np.isfinite(logr).sum() >= 4 and min(tg.size, wg.size) >= 2:
        levels = np.linspace(np.nanmin(logr), np.nanmax(logr), 8)
        if np.ptp(levels) > 0:
            ax.contour(
                tg, wg, np.ma.masked_invalid(logr.T), levels=levels, colors="white", linewidths=0.5
            )
    best_txt = f"optimum τ = {b_tau:.2f} s, w = {b_w:.2f} m/s"
    if len(best) > 2:
        best_txt += f", RMSPE = {float(best[2]):.4f}"
    ax.plot(
        [b_tau],
        [b_w],
        marker="X",
        ms=11,
        color=OKABE_ITO["vermillion"],
        mec="white",
        mew=1.2,
        ls="none",
        label=best_txt,
    )
    _style(ax, r"$\tau$ (s)", r"$w$ (m/s)", r"$\log_{10}$ RMSPE of Newell's model, Eq. (6)")
    ax.grid(False)
    _legend(ax, loc="upper right")
    cb = fig.colorbar(mesh, ax=ax)
    cb.set_label(r"$\log_{10}$ RMSPE (–)", fontsize=FS_LABEL)
    cb.ax.tick_params(labelsize=FS_TICK)
    _suptitle(fig, title)
    return _freeze_layout(fig)


def sensitivity_plot(df: pd.DataFrame, title: str) -> Figure:
    """Medians of the Vasicek α, μ, σ (Eq. (14)) vs a scaling factor applied to w.

    A robustness check: τ̃ (Eqs. (4)-(5)) depends on the calibrated wave speed w, so the
    whole chain τ̃ → ξ → (α, μ, σ) is rerun with w scaled; a dashed line marks scale 1.

    Parameters
    ----------
    df
        Columns ``w_scale, parameter, median`` (long format). ``parameter`` values ``alpha``,
        ``mu``, ``sigma`` come first, with their units (1/s, s/s, s^-1/2); any other
        parameter gets its own panel with the name as label and unit "(as estimated)".
    title
        Figure title (data set, rule).

    Returns
    -------
    matplotlib.figure.Figure
        One small panel per parameter.
    """
    who = "sensitivity_plot input"
    title = _check_title(title, who)
    df = _require_frame(df, ("w_scale", "parameter", "median"), who)
    present = [str(p) for p in pd.unique(df["parameter"])]
    order = [p for p in ("alpha", "mu", "sigma") if p in present] + [
        p for p in present if p not in ("alpha", "mu", "sigma")
    ]
    if len(order) > 6:
        raise input_error(
            who, "column 'parameter'", f"{len(order)} parameters", "at most 6 parameters"
        )
    fig = _new_figure(3.6 * len(order) + 0.4, 3.6)
    axes = fig.subplots(1, len(order), squeeze=False)[0]
    for i, (ax, par) in enumerate(zip(axes, order)):
        g = df[df["parameter"].astype(str) == par].sort_values("w_scale", kind="stable")
        x = _array(g["w_scale"], "w_scale", who)
        y = _array(g["median"], "median", who, finite_some=False)
        sym, unit = _PARAM_SYMBOL_UNIT.get(par, (par, "as estimated"))
        ax.plot(x, y, color=_color(i), marker="o", ms=4, lw=1.2)
        ax.axvline(1.0, color=OKABE_ITO["black"], ls="--", lw=0.8)
        _style(ax, "w scaling factor (–)", f"median {sym} ({unit})", f"({chr(97 + i)}) {sym}")
    _suptitle(fig, title)
    return _freeze_layout(fig)
