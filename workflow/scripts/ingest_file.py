"""Rules ingest_file_<dataset>_<i>: a file of many runs (a track file, NGSIM or highD, cut into
its leader-follower runs, or a run file whose pieces are kept, keep_pieces: all) read once,
each run written as a canonical table and each batch's tables as one bundle
(wavetime.pipeline.batch.split_file)."""

from pathlib import Path

from wavetime.errors import user_errors
from wavetime.pipeline.batch import batches_of, split_file

with user_errors(snakemake.log[0]):
    p = snakemake.params
    canonical = list(snakemake.output.canonical)
    runs = [Path(f).name.removesuffix(".parquet") for f in canonical]
    # the file's batches, in order: those of workflow/rules/common.smk (_batches)
    members = batches_of(runs, p.batch_size)
    bundles = dict(zip(snakemake.output.bundles, members, strict=True))
    summary = split_file(snakemake.input.raw, runs, canonical, p.reader, bundles)
    print(f"wavetime: {snakemake.input.raw}: {summary}")
