"""Rule figs_trajectory_calibration: ARMPSE distribution (Fig. 12), two example pairs (Fig. 13)."""

import pandas as pd

from wavetime.calibration import armpse_statistics
from wavetime.errors import user_errors
from wavetime.meta import save_png, write_parquet
from wavetime.pipeline import pick_trajectory_examples, trajectory_band_frames, trajectory_panels
from wavetime.plots import fig12_armpse, fig13_trajectory

with user_errors(snakemake.log[0]):
    p = snakemake.params
    keys = [tuple(k) for k in p.pairs]
    calib = pd.concat(
        [
            pd.read_parquet(f).assign(dataset=k[0])
            for k, f in zip(keys, snakemake.input.calib, strict=True)
        ],
        ignore_index=True,
    )
    calib = calib.sort_values(["dataset", "run", "follower"], kind="stable").reset_index(drop=True)
    stats = armpse_statistics(calib["armpse"].to_numpy())
    write_parquet(
        calib,
        snakemake.output.fig12_parquet,
        params=dict(p),
        extra={"armpse_statistics": stats.iloc[0].to_dict()},
    )
    names = ", ".join(sorted(calib["dataset"].unique()))
    save_png(
        fig12_armpse(
            calib["armpse"].to_numpy(),
            stats,
            f"Fig. 12 — ARMPSE (eq. 29, R = {p.n_runs}) over {len(calib)} pairs ({names})",
        ),
        snakemake.output.fig12_png,
    )
    canons = {k: pd.read_parquet(f) for k, f in zip(keys, snakemake.input.canon, strict=True)}
    band = trajectory_band_frames(
        pick_trajectory_examples(calib), canons, n_runs=p.n_runs, dt_s=p.dt_s, l_veh_m=p.l_veh_m
    )
    write_parquet(band, snakemake.output.fig13_parquet, params=dict(p))
    panels = trajectory_panels(band)
    save_png(
        fig13_trajectory(
            panels, "Fig. 13 — real vs simulated spacing and speed (mean and 5-95 % band of R runs)"
        ),
        snakemake.output.fig13_png,
    )
