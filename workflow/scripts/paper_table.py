"""Rule paper_table: Table 1 / Table 2 (statistics of alpha, mu, sigma) as Parquet + PNG."""

import pandas as pd

from wavetime.errors import user_errors
from wavetime.meta import read_metadata, save_png, write_parquet
from wavetime.plots import render_table
from wavetime.steps import paper_table

with user_errors(snakemake.log[0]):
    vas = pd.concat([pd.read_parquet(f) for f in snakemake.input.vasicek], ignore_index=True)
    adf = pd.concat([pd.read_parquet(f) for f in snakemake.input.adf], ignore_index=True)
    table, extra = paper_table(vas, adf)
    rejected = [m for f in snakemake.input.adf for m in read_metadata(f).get("rejected_runs", [])]
    extra["rejected_runs"] = rejected
    names = ", ".join(snakemake.params.datasets)
    write_parquet(table, snakemake.output.parquet, params=dict(snakemake.params), extra=extra)
    dropped = [r for r in extra["excluded"] if r["excluded_from_table"]]
    excluded = sum(int(r["n_series"]) for r in dropped)
    notes = (f"ADF: {extra['mean_reverting']['text']} series mean-reverting. "
             f"{excluded} series excluded from the table"
             + (": " + "; ".join(f"{r['n_series']} {r['reason']}" for r in dropped)
                if excluded else "."))
    if rejected:
        notes += f" {len(rejected)} run(s) rejected on input: " + "; ".join(rejected)
    number = snakemake.wildcards.table.replace("table", "")
    fig = render_table(table.set_index("parameter"), f"Table {number} — statistics of μ, α and σ ({names})",
                       notes=notes, float_format={"mean_abs_t": "{:.1f}"})
    save_png(fig, snakemake.output.png)
