"""Rule bottleneck_case: one rubbernecking-bottleneck simulation (sec. 6.2, Fig. 11 c/d)."""

from wavetime.errors import user_errors
from wavetime.meta import derive_seed, write_parquet
from wavetime.pipeline import bottleneck_experiment, model_params

with user_errors(snakemake.log[0]):
    p = snakemake.params
    b = dict(p.bottleneck)
    params = model_params(b.pop("params"), p.l_veh_m)
    traj, summary = bottleneck_experiment(
        params,
        case=snakemake.wildcards.case,
        **p.case,
        **b,
        seed=derive_seed(p.seed, "bottleneck", snakemake.wildcards.case),
        dt_s=p.dt_s,
    )
    write_parquet(traj, snakemake.output[0], params=dict(p), extra={"summary": summary})
