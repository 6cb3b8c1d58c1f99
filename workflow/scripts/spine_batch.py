"""Rules spine_<dataset>_<k>: steps 2-5 (Newell GA, tau~, ADF/Vasicek, the robust OU fit) of a
batch of runs, one batch table per step (wavetime.pipeline.batch)."""

from wavetime.errors import user_errors
from wavetime.pipeline.batch import run_batch

with user_errors(snakemake.log[0]):
    p = snakemake.params
    run_batch(
        list(p.runs),
        {k: list(v) for k, v in snakemake.input.items()},
        dict(snakemake.output.items()),
        {
            "newell": p.newell,
            "wave_travel_time": p.wave_travel_time,
            "stationarity": p.stationarity,
            "ou_robust": p.ou_robust,
        },
        dataset=p.dataset,
        on_bad_input=p.on_bad_input,
    )
