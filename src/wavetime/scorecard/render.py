"""The scorecard rendered: a markdown summary and a self-contained HTML page."""

from __future__ import annotations

import html
import math

import pandas as pd

from ._shared import (
    _NOT_COMPARABLE,
    _NOT_COMPUTED,
    ROBUST_SUFFIX,
    SCORECARD_COLUMNS,
    _require,
)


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
    robust = df[df["statistic"].astype(str).str.endswith(ROBUST_SUFFIX)]
    df = df.drop(index=robust.index)  # the paper's numbers, each once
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
        f"Of the {int(has_rd.sum())} comparable pairs, "
        f"{int((rd[has_rd] <= 0.1).sum())} agree within "
        f"10 % and {int((rd[has_rd] <= 0.5).sum())} within 50 % (median |relative difference| "
        f"{_fmt(float(rd[has_rd].median()) if has_rd.any() else math.nan)}); "
        "the `why` column gives "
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
    if len(robust):
        rr = robust["relative_difference"].abs().dropna()
        lines += [
            "",
            f"Tables 1-2 also set {len(robust)} of the paper's numbers beside our "
            f"processing-robust estimator (statistic '…{ROBUST_SUFFIX}'): {len(rr)} computed, "
            f"{int((rr <= 0.5).sum())} within 50 % (median |relative difference| "
            f"{_fmt(float(rr.median()) if len(rr) else math.nan)}).",
        ]
    return "\n".join(lines) + "\n"


def scorecard_html(df: pd.DataFrame, title: str = "Paper vs ours") -> str:
    """A self-contained HTML page of the scorecard (the Snakemake report shows HTML inline).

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
