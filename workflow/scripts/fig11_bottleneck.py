"""Rule fig11_bottleneck: speed-coloured spatiotemporal diagrams (Fig. 11)."""

import pandas as pd

from wavetime.errors import user_errors
from wavetime.io import read_ngsim
from wavetime.meta import read_metadata, save_png, write_parquet
from wavetime.plots import fig11_bottleneck

with user_errors(snakemake.log[0]):
    panels, frames = [], []
    if snakemake.input.ngsim:
        ngsim = read_ngsim(snakemake.input.ngsim[0], lanes=snakemake.params.lanes)
        for lane in snakemake.params.lanes:
            g = ngsim[ngsim["lane"] == lane]
            panels.append({"label": f"NGSIM US-101 lane {lane}", "traj": g})
            frames.append(g.assign(case=f"ngsim_lane{lane}"))
    for f in snakemake.input.cases:
        traj = pd.read_parquet(f)
        s = read_metadata(f)["summary"]
        panels.append(
            {
                "label": (
                    f"({s['case']}) p_rub = {s['p_rub']}, d_rub = {s['d_rub_mps2']} "
                    f"m/s², h_rub = {s['h_rub_s']} s"
                ),
                "traj": traj,
            }
        )
        frames.append(traj)
    write_parquet(pd.concat(frames, ignore_index=True), snakemake.output.parquet)
    save_png(
        fig11_bottleneck(
            panels,
            "Fig. 11 — congested patterns at a rubbernecking bottleneck (stochastic Newell model)",
        ),
        snakemake.output.png,
    )
