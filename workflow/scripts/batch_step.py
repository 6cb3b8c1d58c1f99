"""Rules {step}_<dataset>_<k>: one step of the analysis (Newell GA, tau~, ADF/Vasicek, the
robust OU fit, the dt diagnostic, the adequacy tests) over a batch of runs, written as one
batch table (wavetime.pipeline.batch.run_step)."""

from wavetime.errors import user_errors
from wavetime.pipeline.batch import run_step

with user_errors(snakemake.log[0]):
    p = snakemake.params
    run_step(
        p.step,
        list(p.runs),
        {k: list(v) for k, v in snakemake.input.items()},
        snakemake.output[0],
        p.settings,
        dataset=p.dataset,
        on_bad_input=p.on_bad_input,
    )
