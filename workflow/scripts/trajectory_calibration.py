"""Rule trajectory_calibration: eq. 28-29 ARMPSE calibration of every pair of one run."""

import pandas as pd

from wavetime.errors import user_errors
from wavetime.meta import rejections, write_parquet
from wavetime.pipeline import trajectory_calibration_run

with user_errors(snakemake.log[0]):
    p = snakemake.params
    c = p.calib
    out = trajectory_calibration_run(
        pd.read_parquet(snakemake.input[0]),
        bounds=c["bounds"],
        n_runs=c["n_runs"],
        ga=c["ga"],
        seed=p.seed,
        dt_s=p.dt_s,
        l_veh_m=p.l_veh_m,
        dataset=snakemake.wildcards.dataset,
        threads=snakemake.threads,
    )
    write_parquet(
        out, snakemake.output[0], params=dict(p), extra={"rejected": rejections(snakemake.input[0])}
    )
