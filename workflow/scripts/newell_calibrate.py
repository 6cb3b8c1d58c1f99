"""Rule newell_calibrate: (tau, w) of every pair of one run by GA (wavetime.newell, eq. 6), with
the eq. 6 profile interval of w and the at-bound flag (wavetime.wave_speed)."""

import pandas as pd

from wavetime.errors import user_errors
from wavetime.meta import rejections, write_parquet
from wavetime.pipeline import calibrate_run

with user_errors(snakemake.log[0]):
    p = dict(snakemake.params.newell) | dict(snakemake.params.identification)
    canon = pd.read_parquet(snakemake.input[0])
    out = calibrate_run(canon, dataset=snakemake.wildcards.dataset, **p)
    write_parquet(
        out,
        snakemake.output[0],
        params=p,
        extra={
            "rejected": rejections(snakemake.input[0]),
            "units": {
                "tau_s": "s",
                "w_mps": "m/s",
                "delta_m": "m",
                "rmspe": "eq. 6 as printed",
                "w_low_mps": "m/s, 95 % profile-likelihood interval of w",
                "w_high_mps": "m/s",
                "m_eff": "effective number of independent spacing errors",
            },
        },
    )
