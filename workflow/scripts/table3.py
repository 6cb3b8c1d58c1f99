"""Rule table3: Table 3 (parameters of the stochastic Newell model) as Parquet + PNG."""

import pandas as pd

from wavetime.errors import user_errors
from wavetime.meta import save_png, write_parquet
from wavetime.pipeline import table3_frames
from wavetime.plots import render_table

with user_errors(snakemake.log[0]):
    ours = pd.concat([pd.read_parquet(f) for f in snakemake.input], ignore_index=True)
    table, shown, notes = table3_frames(snakemake.params.paper, ours)
    write_parquet(table, snakemake.output.parquet, params=dict(snakemake.params))
    save_png(
        render_table(
            shown,
            "Table 3 — parameter values of the stochastic Newell model",
            float_format="{:.3g}",
            index_header="Parameter",
            notes=notes,
        ),
        snakemake.output.png,
    )
