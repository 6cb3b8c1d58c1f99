"""Shared style, argument checks and drawing helpers of :mod:`wavetime.plots` (private)."""

from __future__ import annotations

import math
import re
import textwrap
from collections.abc import Mapping, Sequence
from typing import Any, Literal

import matplotlib
import numpy as np
import pandas as pd
from matplotlib import colormaps
from matplotlib.axes import Axes
from matplotlib.collections import LineCollection
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from matplotlib.layout_engine import PlaceHolderLayoutEngine

from ..errors import input_error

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


def _color(i: int) -> str:
    return OKABE_ITO[_CYCLE[i % len(_CYCLE)]]


def _vehicle_colors(n: int) -> list[str]:
    """Okabe-Ito colours for up to 7 lines, sampled ``viridis`` beyond (colour-blind safe)."""
    if n <= 7:
        return [_color(i) for i in range(n)]
    cmap = colormaps["viridis"]
    return [matplotlib.colors.to_hex(cmap(x)) for x in np.linspace(0.0, 0.92, n)]


def _new_figure(
    width_in: float,
    height_in: float,
    *,
    layout: Literal["constrained", "compressed", "tight"] | None = "constrained",
) -> Figure:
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


def _wrap_panel_title(text: str, width_in: float, fontsize: float) -> str:
    """Wrap a panel title to ``width_in`` inches, breaking after spaces, ``_`` and ``-``
    (a run name such as ``export_peachtree_p1_f1234_l1230_t5678`` has no spaces), so the
    titles of neighbouring panels never run into each other."""
    chars = max(12, int(width_in * 72.0 / (0.6 * fontsize)))
    lines, cur = [], ""
    for tok in re.split(r"(?<=[ _-])", text):
        if cur and len(cur) + len(tok.rstrip()) > chars:
            lines.append(cur.rstrip())
            cur = ""
        cur += tok
    lines.append(cur.rstrip())
    return "\n".join(line for line in lines if line)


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


def _finish(fig: Figure, title: str) -> Figure:
    """The end of every figure: its (wrapped) title, then the layout run once and frozen."""
    _suptitle(fig, title)
    return _freeze_layout(fig)


def _note_figure(title: str, note: str) -> Figure:
    """A figure with no panel: its title and, in place of the panels, why there are none."""
    fig = _new_figure(9.0, 2.6)
    ax = fig.subplots()
    ax.set_axis_off()
    ax.text(0.5, 0.5, _wrap(note, 8.0, FS_LABEL), ha="center", va="center", fontsize=FS_LABEL)
    return _finish(fig, title)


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
    lc = LineCollection(list(seg_all), cmap=cmap, norm=norm, linewidths=1.0)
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
