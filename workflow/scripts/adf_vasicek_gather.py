"""Rule adf_vasicek_gather: the data set's adf.parquet and vasicek.parquet."""

import pandas as pd

from wavetime.errors import user_errors
from wavetime.meta import read_metadata, rejections, write_parquet
from wavetime.pipeline import SERIES_KEYS, concat_sorted, split_stationarity

with user_errors(snakemake.log[0]):
    stats = concat_sorted([pd.read_parquet(f) for f in snakemake.input], SERIES_KEYS)
    adf, vas = split_stationarity(stats)
    hashes = sorted({read_metadata(f).get("config_hash", "") for f in snakemake.input})
    rejected = rejections(snakemake.input)
    write_parquet(
        adf, snakemake.output.adf, params={"inputs": hashes}, extra={"rejected_runs": rejected}
    )
    write_parquet(
        vas,
        snakemake.output.vasicek,
        params={"inputs": hashes},
        extra={
            "rejected_runs": rejected,
            "units": {"alpha": "1/s", "mu": "s/s", "sigma": "1/sqrt(s)"},
        },
    )
