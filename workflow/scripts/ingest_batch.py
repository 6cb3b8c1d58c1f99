"""Rules ingest_<dataset>_<k>: step 1 of a batch of run files, each to its canonical table
(wavetime.pipeline.batch.ingest_batch)."""

from pathlib import Path

from wavetime.errors import user_errors
from wavetime.pipeline.batch import ingest_batch

with user_errors(snakemake.log[0]):
    dests = list(snakemake.output.canonical)
    runs = [Path(f).name.removesuffix(".parquet") for f in dests]
    ingest_batch(runs, list(snakemake.input.raw), dests, snakemake.params.reader)
