"""Rule table3: Table 3 (parameters of the stochastic Newell model) as Parquet + PNG."""

import pandas as pd

from wavetime.errors import user_errors
from wavetime.meta import save_png, write_parquet
from wavetime.plots import render_table

COLS = ["vmax_mps", "a_mps2", "tau_s", "sigma_tilde_s", "s0_m", "tau_tilde_max_s"]
UNITS = {"vmax_mps": "km/h", "a_mps2": "m/s²", "tau_s": "s", "sigma_tilde_s": "s",
         "s0_m": "m", "tau_tilde_max_s": "s"}

with user_errors(snakemake.log[0]):
    ours = pd.concat([pd.read_parquet(f) for f in snakemake.input], ignore_index=True)
    paper = pd.DataFrame([{"set": "paper (Hefei 25-car)", **snakemake.params.paper}])
    table = pd.concat([paper, ours], ignore_index=True)
    write_parquet(table, snakemake.output.parquet, params=dict(snakemake.params))
    shown = table.set_index("set")[COLS].copy()
    shown["vmax_mps"] = shown["vmax_mps"] * 3.6          # the paper prints km/h
    shown.loc["unit"] = [UNITS[c] for c in COLS]
    shown = shown.rename(columns={"vmax_mps": "v_max_kmh"})
    notes = "; ".join(f"{r.set}: eq. 27 = {r.objective:.4f} on {r.n_runs_data} run(s) "
                      f"of {r.n_vehicles} cars" for r in ours.itertuples())
    save_png(render_table(shown, "Table 3 — parameter values of the stochastic Newell model",
                          float_format="{:.3g}", index_header="Parameter", notes=notes),
             snakemake.output.png)
