"""Rule ingest: one raw run file -> the canonical tidy table (wavetime.io)."""

import sys

from wavetime.errors import user_errors
from wavetime.io import ReaderLimits, read_or_reject
from wavetime.meta import write_parquet

with user_errors(snakemake.log[0]):
    p = snakemake.params.reader
    df, rejected = read_or_reject(
        snakemake.input[0],
        p["format"],
        ReaderLimits(**p["limits"]),
        p["on_bad_input"],
        **p["options"],
    )
    if rejected:
        print(
            f"wavetime: warning: run excluded (reader.on_bad_input: exclude): {rejected}",
            file=sys.__stderr__,
        )
    extra = {
        "source": str(snakemake.input[0]),
        "rejected": rejected,
        "units": {"time_s": "s", "position_m": "m", "speed_mps": "m/s"},
    }
    if df.attrs.get("split"):
        # cut at position jumps or leader changes: the pieces and the one kept
        extra["split"] = df.attrs["split"]
    write_parquet(df, snakemake.output[0], params=p, extra=extra)
