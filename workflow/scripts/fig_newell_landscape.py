"""Rule fig_newell_landscape: eq. 6 RMSPE over (tau, w) for the first pair (identifiability)."""

import pandas as pd

from wavetime.errors import user_errors
from wavetime.meta import save_png
from wavetime.pipeline import landscape_grid
from wavetime.plots import rmspe_landscape_plot

with user_errors(snakemake.log[0]):
    land = pd.read_parquet(snakemake.input.landscape)
    first = pd.read_parquet(snakemake.input.summary).iloc[0]
    taus, ws, z = landscape_grid(land, first["run"], first["follower"])
    title = (
        f"Newell RMSPE landscape (eq. 6), {snakemake.params.dataset} {first['run']} "
        f"follower {first['follower']}: within 5 % of the minimum, w spans "
        f"{first['w_mps_range']:.1f} m/s, δ spans {first['delta_m_range']:.1f} m"
    )
    save_png(
        rmspe_landscape_plot(taus, ws, z, (first["tau_s_best"], first["w_mps_best"]), title),
        snakemake.output.png,
    )
