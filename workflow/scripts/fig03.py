"""Rule fig03_spatiotemporal: spatiotemporal diagram of one platoon run (paper Fig. 3)."""

import pandas as pd

from wavetime.errors import user_errors
from wavetime.meta import save_png, write_parquet
from wavetime.plots import fig03_spatiotemporal

with user_errors(snakemake.log[0]):
    ref = snakemake.params.ref
    traj = pd.read_parquet(snakemake.input.canon)
    write_parquet(traj, snakemake.output.parquet, params=dict(ref))
    fig = fig03_spatiotemporal(
        traj, f"Fig. 3 — spatiotemporal diagram, {ref['dataset']} run {ref['run']}"
    )
    save_png(fig, snakemake.output.png)
