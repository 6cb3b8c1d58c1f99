"""Rule scorecard: every number of the paper we compute, paper vs ours, with the reason why."""

import pandas as pd

from wavetime.errors import user_errors
from wavetime.meta import save_png, write_parquet
from wavetime.pipeline.batch import read_pair_tables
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
    p = snakemake.params
    canon, wtt = read_pair_tables(i.interval_canon, p.canon_counts, i.interval_wtt, p.wtt_counts)
    intervals = [interval_summary(c, wtt[k]) for k, c in canon.items()]
    tau = [
        pd.read_parquet(f).assign(dataset=d)
        for d, f in zip(p.tau_datasets, i.tau_models, strict=True)
    ]
    stacked = {}
    for key in ("prediction_scores", "prediction_growth"):
        parts = [
            pd.read_parquet(f).assign(dataset=d)
            for d, f in zip(p.prediction_datasets, i[key], strict=True)
        ]
        stacked[key] = pd.concat(parts, ignore_index=True) if parts else None
    card = build_scorecard(
        load_paper_numbers(i.paper),
        **inputs,
        intervals=pd.concat(intervals, ignore_index=True) if intervals else None,
        tau_models=pd.concat(tau, ignore_index=True) if tau else None,
        datasets=dict(p.datasets),
        **stacked,
    )
    write_parquet(
        card,
        snakemake.output.parquet,
        params={"datasets": dict(p.datasets)},  # not how the inputs were cut into files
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
