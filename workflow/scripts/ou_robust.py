"""Rule ou_robust: the processing-robust OU fit of every tau~ series of one run, the dt
diagnostic and the adequacy tests (wavetime.pipeline.robust; wavetime.stats.integrated_ou)."""

import pandas as pd

from wavetime.errors import user_errors
from wavetime.meta import rejections, write_parquet
from wavetime.pipeline import adequacy_run, by_interval_run, robust_run

with user_errors(snakemake.log[0]):
    p = snakemake.params
    run = snakemake.wildcards.run
    wtt = pd.read_parquet(snakemake.input.wtt)
    rejected = {"rejected": rejections(snakemake.input.wtt)}
    robust = robust_run(
        wtt,
        pd.read_parquet(snakemake.input.canon),
        pd.read_parquet(snakemake.input.newell),
        run=run,
        dt_s=p.dt_s,
        step_s=p.robust["step_s"],
        min_obs=p.robust["min_obs"],
        smoothing_s=p.robust.get("smoothing_s", "auto"),
        segments=p.segments,
        segment_params=dict(p.segment_params),
    )
    units = {"alpha": "1/s", "sigma": "1/sqrt(s)", "noise_s": "s", "dt_s": "s", "w_mps": "m/s"}
    write_parquet(
        robust, snakemake.output.robust, params=dict(p), extra=rejected | {"units": units}
    )
    intervals = by_interval_run(wtt, run=run, dt_s=p.dt_s, intervals_s=p.robust["intervals_s"])
    write_parquet(intervals, snakemake.output.by_interval, params=dict(p), extra=rejected)
    adequacy = adequacy_run(
        wtt, run=run, dt_s=p.dt_s, lags=p.robust["ljung_box_lags"], regression=p.regression
    )
    write_parquet(adequacy, snakemake.output.adequacy, params=dict(p), extra=rejected)
