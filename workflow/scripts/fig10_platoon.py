"""Rule fig10_platoon: speed std along the platoon, platoon length, simulated diagram (Fig. 10)."""

import pandas as pd

from wavetime.errors import user_errors
from wavetime.meta import save_png, write_parquet
from wavetime.plots import fig10_platoon

with user_errors(snakemake.log[0]):
    std = pd.read_parquet(snakemake.input.std_profile)
    length = pd.read_parquet(snakemake.input.length)
    example = pd.read_parquet(snakemake.input.example)
    panels = []
    for run, s in std.groupby("run", sort=True):
        ln = length[length["run"] == run]
        panels.append({
            "label": f"{snakemake.params.pset} {run}",
            "vehicle": s["vehicle"].to_numpy(), "std_emp_mps": s["speed_std_emp_mps"].to_numpy(),
            "std_sim_mps": s["speed_std_sim_mps"].to_numpy(), "time_s": ln["time_s"].to_numpy(),
            "length_emp_m": ln["platoon_length_emp_m"].to_numpy(),
            "length_sim_m": ln["platoon_length_sim_mean_m"].to_numpy(),
            "traj": example[example["run"] == run] if "run" in example else example,
        })
    write_parquet(std, snakemake.output.parquet)
    save_png(fig10_platoon(panels, f"Fig. 10 — platoon oscillations, model calibrated by eq. 27 "
                                   f"({snakemake.params.pset})"), snakemake.output.png)
