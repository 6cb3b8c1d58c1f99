"""Rule fig08_oscillation: trajectories and tau~ through oscillations (paper Fig. 8)."""

import pandas as pd

from wavetime.errors import user_errors
from wavetime.meta import save_png, write_parquet
from wavetime.pipeline.batch_tables import read_batch_runs
from wavetime.plots import fig08_oscillation

with user_errors(snakemake.log[0]):
    ref = snakemake.params.ref
    traj = pd.read_parquet(snakemake.input.canon)
    tau = read_batch_runs(snakemake.input.wtt, [ref["run"]])[ref["run"]]
    data = traj.merge(
        tau.rename(columns={"follower": "vehicle"}), on=["time_s", "vehicle"], how="left"
    ).sort_values(["vehicle", "time_s"], kind="stable")
    write_parquet(data, snakemake.output.parquet, params=dict(ref))
    fig = fig08_oscillation(
        traj, tau, f"Fig. 8 — trajectories and τ̃, {ref['dataset']} run {ref['run']}"
    )
    save_png(fig, snakemake.output.png)
