"""Rules spine_<dataset>_<k>: steps 1-5 (ingest, Newell GA, tau~, ADF/Vasicek, the robust OU
fit) of a batch of runs, each run's outputs at its per-run paths (wavetime.pipeline.batch)."""

from pathlib import Path

from wavetime.errors import user_errors
from wavetime.pipeline.batch import run_batch

with user_errors(snakemake.log[0]):
    p = snakemake.params
    # the batch's runs, from its outputs (not a param: Snakemake stores params per output)
    runs = [Path(f).name.removesuffix(".parquet") for f in snakemake.output.newell]
    run_batch(
        runs,
        {k: list(v) for k, v in snakemake.input.items()},
        {k: list(v) for k, v in snakemake.output.items()},
        {
            "newell": p.newell,
            "wave_travel_time": p.wave_travel_time,
            "stationarity": p.stationarity,
            "ou_robust": p.ou_robust,
        },
        dataset=p.dataset,
        on_bad_input=p.on_bad_input,
    )
