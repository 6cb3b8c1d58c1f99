"""Rule newell_identifiability: eq. 6 RMSPE over a (tau, w) grid for every pair of a dataset,
and how well it pins down tau, w and delta per pair."""

import pandas as pd

from wavetime.errors import user_errors
from wavetime.meta import write_parquet
from wavetime.pipeline import concat_sorted, identifiability_summary, landscape_run

with user_errors(snakemake.log[0]):
    g = snakemake.params.grid
    land = concat_sorted(
        [
            landscape_run(
                pd.read_parquet(c),
                pd.read_parquet(n),
                tau_grid=g["tau_s"],
                w_grid=g["w_mps"],
                vmax_mps=snakemake.params.vmax_mps,
            )
            for c, n in zip(snakemake.input.canon, snakemake.input.newell, strict=True)
        ],
        ["run", "follower", "tau_s", "w_mps"],
    )
    write_parquet(
        identifiability_summary(land), snakemake.output.summary, params=dict(snakemake.params)
    )
    write_parquet(land, snakemake.output.landscape, params=dict(snakemake.params))
