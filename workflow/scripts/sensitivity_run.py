"""Rule sensitivity_run: per-series results of one run under a scaled w and other ADF lags."""

import pandas as pd

from wavetime.errors import user_errors
from wavetime.meta import derive_seed, rejections, write_parquet
from wavetime.pipeline import sensitivity_run
from wavetime.pipeline.batch_tables import read_batch_runs

with user_errors(snakemake.log[0]):
    p = snakemake.params
    run = snakemake.wildcards.run
    out = sensitivity_run(
        pd.read_parquet(snakemake.input.canon),
        read_batch_runs(snakemake.input.newell, [run])[run],
        dt_s=p.dt_s,
        segments=p.segments,
        segment_params=dict(p.segment_params),
        adf=dict(p.adf),
        w_scales=p.sensitivity["w_scales"],
        adf_variants=p.sensitivity["adf_variants"],
        position_noise_m=p.sensitivity.get("position_noise_m", []),
        seed=derive_seed(
            p.seed, "sensitivity", snakemake.wildcards.dataset, snakemake.wildcards.run
        ),
    )
    write_parquet(
        out,
        snakemake.output[0],
        params=dict(p),
        extra={"rejected": rejections(snakemake.input.canon)},
    )
