"""Rule newell_identifiability: how well eq. 6 pins down tau, w and delta per pair."""

import pandas as pd

from wavetime.errors import user_errors
from wavetime.meta import write_parquet
from wavetime.steps import concat_sorted, identifiability_summary

with user_errors(snakemake.log[0]):
    land = concat_sorted([pd.read_parquet(f) for f in snakemake.input.landscapes],
                         ["run", "follower", "tau_s", "w_mps"])
    write_parquet(identifiability_summary(land), snakemake.output.summary)
    write_parquet(land, snakemake.output.landscape)
