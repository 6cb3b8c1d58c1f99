"""Rule ingest: one raw run file -> the canonical tidy table (wavetime.io)."""

from wavetime.errors import user_errors
from wavetime.io import ReaderLimits, read_trajectories
from wavetime.meta import write_parquet

with user_errors(snakemake.log[0]):
    p = snakemake.params.reader
    df = read_trajectories(
        snakemake.input[0], p["format"], ReaderLimits(**p["limits"]), **p["options"]
    )
    write_parquet(df, snakemake.output[0], params=p,
                  extra={"source": str(snakemake.input[0]),
                         "units": {"time_s": "s", "position_m": "m", "speed_mps": "m/s"}})
