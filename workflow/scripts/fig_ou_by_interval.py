"""Rule fig_ou_by_interval: alpha(dt) and sigma(dt) of eq. 14-16 per dataset, with the robust
fit (wavetime.pipeline.interval_summary, wavetime.plots.ou_by_interval_plot)."""

import pandas as pd

from wavetime.errors import user_errors
from wavetime.meta import save_png, write_parquet
from wavetime.pipeline import interval_summary
from wavetime.plots import ou_by_interval_plot

with user_errors(snakemake.log[0]):
    names = list(snakemake.params.datasets)
    by_interval = {
        d: pd.read_parquet(f) for d, f in zip(names, snakemake.input.by_interval, strict=True)
    }
    robust = {d: pd.read_parquet(f) for d, f in zip(names, snakemake.input.robust, strict=True)}
    summary = interval_summary(by_interval, robust)
    write_parquet(
        summary,
        snakemake.output.parquet,
        params=dict(snakemake.params),
        extra={"units": {"alpha": "1/s", "sigma": "1/sqrt(s)", "dt_s": "s"}},
    )
    fig = ou_by_interval_plot(
        summary, "What α measures: the paper's Vasicek fit at each Δt, and the robust fit"
    )
    save_png(fig, snakemake.output.png)
