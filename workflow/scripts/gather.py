"""Gather per-run tables of one dataset into one, in a fixed row order."""

import pandas as pd

from wavetime.errors import user_errors
from wavetime.meta import read_metadata, write_parquet
from wavetime.pipeline import concat_sorted

with user_errors(snakemake.log[0]):
    frames = [pd.read_parquet(f) for f in snakemake.input]
    out = concat_sorted(frames, snakemake.params.sort_by)
    hashes = sorted({read_metadata(f).get("config_hash", "") for f in snakemake.input})
    extra = None
    if snakemake.params.keep_units and snakemake.input:
        extra = {"units": read_metadata(snakemake.input[0]).get("units", {})}
    write_parquet(out, snakemake.output[0], params={"inputs": hashes}, extra=extra)
