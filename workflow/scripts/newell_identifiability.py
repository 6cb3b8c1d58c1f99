"""Rule newell_identifiability: eq. 6 RMSPE over a (tau, w) grid for every pair of a dataset,
and how well it pins down tau, w and delta per pair."""

from wavetime.errors import user_errors
from wavetime.meta import write_parquet
from wavetime.pipeline import identifiability_summary, landscape_runs
from wavetime.pipeline.batch import iter_canonical
from wavetime.pipeline.batch_tables import iter_batches

with user_errors(snakemake.log[0]):
    g = snakemake.params.grid
    land = landscape_runs(
        iter_canonical(snakemake.input.canon),
        iter_batches(snakemake.input.newell),
        tau_grid=g["tau_s"],
        w_grid=g["w_mps"],
        vmax_mps=snakemake.params.vmax_mps,
    )
    write_parquet(
        identifiability_summary(land), snakemake.output.summary, params=dict(snakemake.params)
    )
    write_parquet(land, snakemake.output.landscape, params=dict(snakemake.params))
