"""Rule stationarity: ADF test + Vasicek MLE of every xi series of one run (wavetime.stats)."""

import pandas as pd

from wavetime.errors import user_errors
from wavetime.meta import rejections, write_parquet
from wavetime.pipeline import stationarity_run

with user_errors(snakemake.log[0]):
    p = snakemake.params
    out = stationarity_run(
        pd.read_parquet(snakemake.input[0]),
        run=snakemake.wildcards.run,
        dt_s=p.dt_s,
        adf=dict(p.adf),
    )
    write_parquet(
        out, snakemake.output[0], params=dict(p), extra={"rejected": rejections(snakemake.input[0])}
    )
