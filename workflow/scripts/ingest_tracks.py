"""Rules ingest_tracks_<dataset>_<i>: a track file (NGSIM, highD) read once and cut into its
leader-follower runs, each written as a canonical table, and each batch's tables as one bundle
(wavetime.pipeline.batch)."""

from pathlib import Path

from wavetime.errors import user_errors
from wavetime.pipeline.batch import batches_of, split_tracks

with user_errors(snakemake.log[0]):
    p = snakemake.params
    canonical = list(snakemake.output.canonical)
    runs = [Path(f).name.removesuffix(".parquet") for f in canonical]
    # the file's batches, in order: those of workflow/rules/common.smk (_batches)
    members = batches_of(runs, p.batch_size)
    bundles = dict(zip(snakemake.output.bundles, members, strict=True))
    summary = split_tracks(snakemake.input.raw, runs, canonical, p.reader, bundles)
    print(f"wavetime: {snakemake.input.raw}: {summary}")
