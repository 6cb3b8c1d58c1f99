"""Rule scorecard: every number of the paper we compute, paper vs ours, with the reason why."""

import pandas as pd

from wavetime.errors import user_errors
from wavetime.meta import save_png, write_parquet
from wavetime.plots import render_table
from wavetime.scorecard import (
    build_scorecard,
    interval_summary,
    load_paper_numbers,
    read_scorecard_inputs,
    scorecard_html,
    scorecard_summary,
)

KEYS = ["table1", "table2", "table3", "fig04", "fig05", "fig06", "fig09", "fig12", "fig13", "ssa"]

with user_errors(snakemake.log[0]):
    i = snakemake.input
    inputs = read_scorecard_inputs({k: getattr(i, k) for k in KEYS})
    intervals = [
        interval_summary(pd.read_parquet(c), pd.read_parquet(w))
        for c, w in zip(i.interval_canon, i.interval_wtt, strict=True)
    ]
    card = build_scorecard(
        load_paper_numbers(i.paper),
        **inputs,
        intervals=pd.concat(intervals, ignore_index=True) if intervals else None,
        datasets=dict(snakemake.params.datasets),
    )
    write_parquet(
        card,
        snakemake.output.parquet,
        params=dict(snakemake.params),
        extra={"summary": scorecard_summary(card)},
    )
    with open(snakemake.output.html, "w") as fh:
        fh.write(scorecard_html(card))
    shown = card[card["ours"].notna()][
        ["artefact", "quantity", "statistic", "paper", "ours", "relative_difference"]
    ]
    shown = shown.set_index(shown["artefact"] + " " + shown["quantity"] + " " + shown["statistic"])
    save_png(
        render_table(
            shown.drop(columns=["artefact", "quantity", "statistic"]),
            "Scorecard — the paper's numbers next to ours",
            float_format="{:.4g}",
            index_header="number",
        ),
        snakemake.output.png,
    )
