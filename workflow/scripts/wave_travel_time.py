"""Rule wave_travel_time: tau~ and xi of every pair of one run (wavetime.wave, eq. 4-5)."""

import pandas as pd

from wavetime.errors import user_errors
from wavetime.meta import rejections, write_parquet
from wavetime.pipeline import wave_travel_time_run

with user_errors(snakemake.log[0]):
    p = snakemake.params
    out = wave_travel_time_run(
        pd.read_parquet(snakemake.input.canon),
        pd.read_parquet(snakemake.input.newell),
        dt_s=p.dt_s,
        segments=p.segments,
        segment_params=dict(p.segment_params),
    )
    write_parquet(
        out,
        snakemake.output[0],
        params=dict(p),
        extra={
            "rejected": rejections(snakemake.input.canon),
            "units": {"time_s": "s", "tau_tilde_s": "s", "xi": "s/s"},
        },
    )
