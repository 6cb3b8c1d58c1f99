"""Rule ou_robust_gather: the per-run robust fits, dt diagnostics and adequacy tests of one
dataset, each in one table in a fixed row order."""

import pandas as pd

from wavetime.errors import user_errors
from wavetime.meta import read_metadata, write_parquet
from wavetime.pipeline import concat_sorted

with user_errors(snakemake.log[0]):
    for name, keys in [
        ("robust", ["run", "follower", "segment"]),
        ("by_interval", ["run", "follower", "segment", "dt_s"]),
        ("adequacy", ["run", "follower", "segment"]),
    ]:
        files = list(snakemake.input[name])
        out = concat_sorted([pd.read_parquet(f) for f in files], keys)
        hashes = sorted({read_metadata(f).get("config_hash", "") for f in files})
        write_parquet(out, snakemake.output[name], params={"inputs": hashes})
