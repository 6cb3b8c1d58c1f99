"""Rule newell_landscape: eq. 6 RMSPE over a (tau, w) grid for every pair of one run."""

import pandas as pd

from wavetime.errors import user_errors
from wavetime.meta import rejections, write_parquet
from wavetime.steps import landscape_run

with user_errors(snakemake.log[0]):
    g = snakemake.params.grid
    out = landscape_run(pd.read_parquet(snakemake.input.canon),
                        pd.read_parquet(snakemake.input.newell),
                        tau_grid=g["tau_s"], w_grid=g["w_mps"],
                        vmax_mps=snakemake.params.vmax_mps)
    write_parquet(out, snakemake.output[0], params=dict(snakemake.params),
                  extra={"rejected": rejections(snakemake.input.canon)})
