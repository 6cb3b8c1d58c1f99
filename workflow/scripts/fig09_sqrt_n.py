"""Rule fig09_sqrt_n: simulated speed std per car vs the sqrt(n) theorem (Fig. 9, eq. 25-26)."""

from wavetime.errors import user_errors
from wavetime.meta import derive_seed, save_png, write_parquet
from wavetime.pipeline import model_params, sqrt_n_experiment
from wavetime.plots import fig09_sqrt_n

with user_errors(snakemake.log[0]):
    p = snakemake.params
    params = model_params(p.model["paper_table3"], p.model["l_veh_m"])
    s = p.sqrt_n
    df = sqrt_n_experiment(
        params,
        n_followers=s["n_followers"],
        leader_speed_mps=s["leader_speed_mps"],
        duration_s=s["duration_s"],
        warmup_s=s["warmup_s"],
        n_runs=s["n_runs"],
        seed=derive_seed(p.seed, "fig09"),
        dt_s=p.dt_s,
    )
    write_parquet(
        df,
        snakemake.output.parquet,
        params=dict(p),
        extra={"units": {"std_sim_mps": "m/s", "std_theory_mps": "m/s"}},
    )
    followers = df[df["car"] > 0]
    title = (
        f"Fig. 9 — speed std along a platoon behind a {s['leader_speed_mps'] * 3.6:.0f} km/h "
        f"leader (Table 3 parameters, {s['n_runs']} runs)"
    )
    save_png(
        fig09_sqrt_n(
            followers["car"], followers["std_sim_mps"], followers["std_theory_mps"], title
        ),
        snakemake.output.png,
    )
