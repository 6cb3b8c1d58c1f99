"""Rule sensitivity_table: how far the Table 1/2 medians move under the perturbations."""

import pandas as pd

from wavetime.errors import user_errors
from wavetime.meta import save_png, write_parquet
from wavetime.pipeline import sensitivity_summary
from wavetime.plots import sensitivity_plot

with user_errors(snakemake.log[0]):
    series = pd.concat([pd.read_parquet(f) for f in snakemake.input], ignore_index=True)
    summary = sensitivity_summary(series)
    write_parquet(summary, snakemake.output.parquet, params=dict(snakemake.params))
    w = summary[summary["kind"] == "w_scale"]
    number = snakemake.wildcards.table.replace("table", "")
    names = ", ".join(snakemake.params.datasets)
    save_png(
        sensitivity_plot(w, f"Sensitivity of Table {number} ({names}) to the wave speed w"),
        snakemake.output.png,
    )
