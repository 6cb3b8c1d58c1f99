"""Rule fig14_ssa: the SSA-type model's tau~ and xi, analysed as the data are (Fig. 14, sec. 7)."""

import pandas as pd

from wavetime.errors import user_errors
from wavetime.meta import derive_seed, save_png, write_parquet
from wavetime.pipeline import (
    newell_calibration_kwargs,
    pairs_of,
    ssa_experiment,
    ssa_start_position,
)
from wavetime.plots import fig14_ssa

with user_errors(snakemake.log[0]):
    p = snakemake.params
    pairs = []
    for f in snakemake.input.fit:
        for _, lead, foll in pairs_of(pd.read_parquet(f)):
            pairs.append(
                (
                    lead["time_s"].to_numpy(),
                    lead["speed_mps"].to_numpy(),
                    foll["speed_mps"].to_numpy(),
                )
            )
    canon = pd.read_parquet(snakemake.input.leader)
    _, lead, foll = next(iter(pairs_of(canon)))
    bounds = p.ssa["bounds"]
    x0 = ssa_start_position(
        lead["position_m"].iloc[0], foll["position_m"].iloc[0], p.l_veh_m, bounds["s_jam_m"]
    )
    n = dict(p.newell)
    newell_kwargs = newell_calibration_kwargs(
        tau_bounds_s=n["tau_bounds_s"],
        w_bounds_mps=n["w_bounds_mps"],
        vmax_mps=n["vmax_mps"],
        n_starts=n["n_starts"],
        ga=n["ga"],
        seed=derive_seed(n["seed"], "ssa-newell"),
    )
    series, summary = ssa_experiment(
        pairs,
        (lead["time_s"].to_numpy(), lead["position_m"].to_numpy(), lead["speed_mps"].to_numpy()),
        x0_m=x0,
        v0_mps=float(foll["speed_mps"].iloc[0]),
        bounds=bounds,
        smooth_s=p.ssa["smooth_s"],
        dt_s=p.dt_s,
        seed=derive_seed(n["seed"], "ssa"),
        newell_kwargs=newell_kwargs,
        adf_kwargs=p.adf,
    )
    write_parquet(series, snakemake.output.parquet, params=dict(p))
    write_parquet(pd.DataFrame([summary]), snakemake.output.summary, params=dict(p))
    title = (
        f"Fig. 14 — SSA-type model behind {p.ssa['leader']['run']} "
        f"(λ = {summary['lambda_per_s']:.3f} 1/s, delay {summary['lag_s']:.1f} s)"
    )
    save_png(
        fig14_ssa(
            series["time_s"],
            series["v_leader_mps"],
            series["v_follower_mps"],
            series["spacing_m"],
            series["tau_tilde_s"],
            series["xi"],
            summary["alpha_per_s"],
            summary["sigma"],
            title,
        ),
        snakemake.output.png,
    )
