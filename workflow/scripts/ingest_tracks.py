"""Rules ingest_tracks_<dataset>_<i>: a track file (NGSIM, highD) read once and cut into its
leader-follower runs, each written as a canonical table (wavetime.pipeline.batch)."""

from wavetime.errors import user_errors
from wavetime.pipeline.batch import split_tracks

with user_errors(snakemake.log[0]):
    p = snakemake.params
    summary = split_tracks(
        snakemake.input.raw, p.runs, list(snakemake.output.canonical), p.reader, p.bundles
    )
    print(f"wavetime: {snakemake.input.raw}: {summary}")
