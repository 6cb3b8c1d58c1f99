"""Rule fig_tau_models: the figures and the table of the tau~ model comparison over the data
sets (issue 17): the semivariogram of tau~ against the fitted models, the rates against the
step, and which process tau~ follows (wavetime.plots.tau_models, wavetime.plots.render_table)."""

import pandas as pd

from wavetime.errors import user_errors
from wavetime.meta import save_png, write_parquet
from wavetime.pipeline.tau_models import which_process_display
from wavetime.plots import render_table
from wavetime.plots.tau_models import tau_steps_plot, tau_variogram_plot

with user_errors(snakemake.log[0]):
    i, o = snakemake.input, snakemake.output

    def stacked(paths):
        return pd.concat([pd.read_parquet(p) for p in paths], ignore_index=True)

    params = dict(snakemake.params)
    var, steps, which = stacked(i.variogram), stacked(i.steps), stacked(i.which)
    write_parquet(var, o.variogram, params=params, extra={"units": {"lag_s": "s"}})
    save_png(
        tau_variogram_plot(var, "Semivariogram of the wave travel time: data and models"),
        o.variogram_png,
    )
    write_parquet(steps, o.steps, params=params, extra={"units": {"step_s": "s"}})
    save_png(tau_steps_plot(steps, "Rates of each tau~ model against the model step"), o.steps_png)
    write_parquet(which, o.which, params=params)
    shown = which_process_display(which)
    fig = render_table(
        shown,
        "Which process the wave travel time follows (selected member per series; pooled fits)",
        notes="median [95 % bootstrap interval] over the series a member wins; pooled: one "
        "parameter vector per data set (Wald interval). Complex ouf roots: alpha = kappa = "
        "the damping rate, with the period.",
    )
    save_png(fig, o.which_png)
