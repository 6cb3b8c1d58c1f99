"""Rule fig10_platoon: speed std along the platoon, platoon length, simulated diagram (Fig. 10)."""

import pandas as pd

from wavetime.errors import user_errors
from wavetime.meta import read_metadata, save_png, write_parquet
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
    note = read_metadata(snakemake.input.std_profile).get("note")  # no run usable: why
    write_parquet(std, snakemake.output.parquet, extra={"note": note} if note else None)
    n_runs = std["run"].nunique()
    shown = f"; {len(panels)} of its {n_runs} runs shown" if len(panels) < n_runs else ""
    save_png(
        fig10_platoon(
            panels,
            "Fig. 10 — platoon oscillations, model calibrated by eq. 27 "
            f"({snakemake.params.pset}{shown})",
            note=note if not panels else None,
        ),
        snakemake.output.png,
    )
