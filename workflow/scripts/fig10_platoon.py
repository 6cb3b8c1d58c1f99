"""Rule fig10_platoon: speed std along the platoon, platoon length, simulated diagram (Fig. 10).

With no platoon calibration set (every set removed with ``null``), or a set with no run
usable for eq. 27, the figure says why instead (its parquet is then empty)."""

import pandas as pd

from wavetime.errors import user_errors
from wavetime.meta import read_metadata, save_png, write_parquet
from wavetime.pipeline import PLATOON_COLUMNS, platoon_panels
from wavetime.plots import fig10_platoon

with user_errors(snakemake.log[0]):
    pset = snakemake.params.pset
    if pset is None:  # no set: platoon_calibration.sets is empty
        std = pd.DataFrame(columns=list(PLATOON_COLUMNS["std_profile"]))
        panels = []
        note = "no platoon calibration set (platoon_calibration.sets is empty in the config)"
    else:
        std = pd.read_parquet(snakemake.input.std_profile)
        panels = platoon_panels(
            std,
            pd.read_parquet(snakemake.input.length),
            pd.read_parquet(snakemake.input.example),
            pset,
        )
        note = read_metadata(snakemake.input.std_profile).get("note")  # no run usable: why
    write_parquet(std, snakemake.output.parquet, extra={"note": note} if note else None)
    n_runs = std["run"].nunique()
    shown = f"; {len(panels)} of its {n_runs} runs shown" if len(panels) < n_runs else ""
    save_png(
        fig10_platoon(
            panels,
            "Fig. 10 — platoon oscillations, model calibrated by eq. 27 "
            + (f"({pset}{shown})" if pset is not None else "(no set)"),
            note=note if not panels else None,
        ),
        snakemake.output.png,
    )
