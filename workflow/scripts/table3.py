"""Rule table3: Table 3 (parameters of the stochastic Newell model) as Parquet + PNG."""

import pandas as pd

from wavetime.errors import user_errors
from wavetime.meta import read_metadata, save_png, write_parquet
from wavetime.pipeline import PLATOON_COLUMNS, table3_frames
from wavetime.plots import render_table

with user_errors(snakemake.log[0]):
    frames = [pd.read_parquet(f) for f in snakemake.input]
    used = [f for f in frames if len(f)] or frames[:1]
    # no set at all (platoon_calibration.sets empty): the paper's row only, and a note
    ours = (
        pd.concat(used, ignore_index=True)
        if used
        else pd.DataFrame(columns=list(PLATOON_COLUMNS["table3"]))
    )
    table, shown, notes = table3_frames(snakemake.params.paper, ours)
    # a set with no run usable for eq. 27 has no row: its note says why
    left = [n for f in snakemake.input if (n := read_metadata(f).get("note"))]
    if not frames:
        left = ["no platoon calibration set (platoon_calibration.sets is empty in the config)"]
    notes = "; ".join([x for x in (notes, *left) if x])
    write_parquet(
        table,
        snakemake.output.parquet,
        params=dict(snakemake.params),
        extra={"notes": left} if left else None,
    )
    save_png(
        render_table(
            shown,
            "Table 3 — parameter values of the stochastic Newell model",
            float_format="{:.3g}",
            index_header="Parameter",
            notes=notes,
        ),
        snakemake.output.png,
    )
