"""Rule paper_table: Table 1 / Table 2 (statistics of alpha, mu, sigma) as Parquet + PNG."""

import pandas as pd

from wavetime.errors import user_errors
from wavetime.meta import read_metadata, save_png, write_parquet
from wavetime.pipeline import paper_table, table_notes
from wavetime.plots import render_table

with user_errors(snakemake.log[0]):
    vas = pd.concat([pd.read_parquet(f) for f in snakemake.input.vasicek], ignore_index=True)
    adf = pd.concat([pd.read_parquet(f) for f in snakemake.input.adf], ignore_index=True)
    table, extra = paper_table(vas, adf)
    extra["rejected_runs"] = [
        m for f in snakemake.input.adf for m in read_metadata(f).get("rejected_runs", [])
    ]
    write_parquet(table, snakemake.output.parquet, params=dict(snakemake.params), extra=extra)
    number = snakemake.wildcards.table.replace("table", "")
    names = ", ".join(snakemake.params.datasets)
    fig = render_table(
        table.set_index("parameter"),
        f"Table {number} — statistics of μ, α and σ ({names})",
        notes=table_notes(extra),
        float_format={"mean_abs_t": "{:.1f}"},
    )
    save_png(fig, snakemake.output.png)
