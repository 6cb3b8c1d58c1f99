"""Rule tau_models_dataset: the data-set tables of the tau~ model comparison (issue 17):
which process tau~ follows, the pooled fits, the semivariogram and the step invariance
(wavetime.pipeline.tau_models.tau_models_dataset)."""

import pandas as pd

from wavetime.errors import user_errors
from wavetime.meta import write_parquet
from wavetime.pipeline.batch_tables import read_batches
from wavetime.pipeline.tau_models import tau_models_dataset, tau_series
from wavetime.results import TAU_MODELS_TABLE, units
from wavetime.workflow.settings import from_params
from wavetime.workflow.steps import TauModelsDatasetStep

with user_errors(snakemake.log[0]):
    st = from_params(TauModelsDatasetStep, snakemake.params.settings)
    series = {
        (run, f, s): tau
        for run, wtt in read_batches(snakemake.input.wtt).items()
        for (f, s), (tau, _) in tau_series(wtt).items()
    }
    tables = tau_models_dataset(
        pd.read_parquet(snakemake.input.fits),
        pd.read_parquet(snakemake.input.steps),
        series,
        dataset=snakemake.wildcards.dataset,
        dt_s=st.dt_s,
        step_s=st.step_s,
        n_boot=st.n_boot,
        variogram_boot=st.variogram_boot,
        seed=st.seed,
        pooled_boot=st.pooled_boot,
        pooled_boot_max_work=st.pooled_boot_max_work,
    )
    meta = {"units": units(TAU_MODELS_TABLE)}
    for name in ("which", "pooled", "variogram", "steps"):
        write_parquet(
            tables[name], snakemake.output[name], params=snakemake.params.settings, extra=meta
        )
