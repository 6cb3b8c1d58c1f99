"""Rule fig10_platoon: speed std along the platoon, platoon length, simulated diagram (Fig. 10)."""

import pandas as pd

from wavetime.errors import user_errors
from wavetime.meta import save_png, write_parquet
from wavetime.pipeline import platoon_panels
from wavetime.plots import fig10_platoon

with user_errors(snakemake.log[0]):
    std = pd.read_parquet(snakemake.input.std_profile)
    panels = platoon_panels(
        std,
        pd.read_parquet(snakemake.input.length),
        pd.read_parquet(snakemake.input.example),
        snakemake.params.pset,
    )
    write_parquet(std, snakemake.output.parquet)
    save_png(
        fig10_platoon(
            panels,
            f"Fig. 10 — platoon oscillations, model calibrated by eq. 27 ({snakemake.params.pset})",
        ),
        snakemake.output.png,
    )
