"""Rule platoon_calibration: one stochastic-model parameter set for a set of runs (eq. 27)."""

import sys

import pandas as pd

from wavetime.errors import user_errors
from wavetime.meta import derive_seed, write_parquet
from wavetime.pipeline import platoon_calibration_experiment

with user_errors(snakemake.log[0]):
    p = snakemake.params
    c = p.calib
    pset = snakemake.wildcards.pset
    out = platoon_calibration_experiment(
        [pd.read_parquet(f) for f in snakemake.input],
        name=pset,
        window_start_s=c["window_start_s"],
        bounds=c["bounds"],
        n_runs=c["n_runs"],
        ga=c["ga"],
        seed=derive_seed(p.seed, "platoon_calibration", pset),
        dt_s=p.dt_s,
        l_veh_m=p.l_veh_m,
        threads=snakemake.threads,
    )
    # runs eq. 27 cannot use are left out with their reason; a set with none says so (note)
    extra = {"note": out["note"], "left_out": out["left_out"]} if out["left_out"] else None
    for line in out["left_out"]:
        print(f"wavetime: note: platoon_calibration {pset}: left out {line}", file=sys.__stderr__)
    if out["note"]:
        print(f"wavetime: note: {out['note']}", file=sys.__stderr__)
    for key, path in [
        ("table3", snakemake.output.table),
        ("std_profile", snakemake.output.std_profile),
        ("length_series", snakemake.output.length),
        ("example", snakemake.output.example),
    ]:
        write_parquet(out[key], path, params=dict(p), extra=extra)
