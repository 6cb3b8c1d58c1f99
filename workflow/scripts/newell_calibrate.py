"""Rule newell_calibrate: (tau, w) of every pair of one run by GA (wavetime.newell, eq. 6)."""

import pandas as pd

from wavetime.errors import user_errors
from wavetime.meta import rejections, write_parquet
from wavetime.pipeline import calibrate_run

with user_errors(snakemake.log[0]):
    p = dict(snakemake.params.newell)
    canon = pd.read_parquet(snakemake.input[0])
    out = calibrate_run(canon, dataset=snakemake.wildcards.dataset, **p)
    write_parquet(
        out,
        snakemake.output[0],
        params=p,
        extra={
            "rejected": rejections(snakemake.input[0]),
            "units": {"tau_s": "s", "w_mps": "m/s", "delta_m": "m", "rmspe": "eq. 6 as printed"},
        },
    )
