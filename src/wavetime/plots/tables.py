"""Tables 1-3 rendered as figures: :func:`render_table`."""

from __future__ import annotations

import re
from collections.abc import Mapping
from typing import Any

import pandas as pd
from matplotlib.figure import Figure
from matplotlib.transforms import Bbox

from ..errors import input_error
from ._shared import (
    FS_SUPTITLE,
    MAX_H_IN,
    MAX_W_IN,
    _check_title,
    _format_cell,
    _new_figure,
    _wrap,
)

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
        + [_format_cell(v, fmt_for(c)) for c, v in zip(df.columns, row, strict=True)]
        for idx, row in zip(df.index, df.itertuples(index=False, name=None), strict=True)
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
    # a figure capped at MAX_H_IN shrinks the table and the notes, never the title's band,
    # so the title cannot overlap the header row
    scale = min(1.0, max(fig_h - title_h, 0.1) / (table_h + notes_h))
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
        bbox=Bbox.from_bounds(0.0, 0.0, 1.0, 1.0),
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
