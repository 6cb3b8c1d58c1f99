"""Rule paper_table: Table 1 / Table 2 (statistics of alpha, mu, sigma) as Parquet + PNG, with
the paper's estimator (eq. 14-16, values unchanged) and the processing-robust one beside it."""

import pandas as pd

from wavetime.errors import user_errors
from wavetime.meta import derive_seed, read_metadata, save_png, write_parquet
from wavetime.pipeline import both_estimators_table, robust_notes, table_display, table_notes
from wavetime.plots import render_table


def _concat(files):
    return pd.concat([pd.read_parquet(f) for f in files], ignore_index=True)


with user_errors(snakemake.log[0]):
    inp, p = snakemake.input, snakemake.params
    table, extra = both_estimators_table(
        _concat(inp.vasicek),
        _concat(inp.adf),
        _concat(inp.robust),
        _concat(inp.adequacy),
        _concat(inp.newell),
        n_boot=p.n_boot,
        seed=derive_seed(p.seed, "median-bootstrap", snakemake.wildcards.table) % 2**32,
    )
    extra["rejected_runs"] = [m for f in inp.adf for m in read_metadata(f).get("rejected_runs", [])]
    write_parquet(table, snakemake.output.parquet, params=dict(p), extra=extra)
    number = snakemake.wildcards.table.replace("table", "")
    names = ", ".join(p.datasets)
    fig = render_table(
        table_display(table),
        f"Table {number} — statistics of μ, α and σ ({names})",
        notes=table_notes(extra) + " " + robust_notes(extra),
        float_format={"mean_abs_t": "{:.1f}"},
        columns={"median_low": "Median: 95 % low", "median_high": "95 % high"},
    )
    save_png(fig, snakemake.output.png)
