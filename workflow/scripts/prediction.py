"""Rule prediction: one platoon data set's models driven by the real leader, scored (issue 19)."""

import pandas as pd

from wavetime.errors import user_errors
from wavetime.meta import save_png, write_parquet
from wavetime.pipeline.batch import read_canonical
from wavetime.pipeline.prediction import prediction_tables
from wavetime.plots.prediction import prediction_plot, prediction_table_plot
from wavetime.prediction import PredictionSettings
from wavetime.workflow.settings import from_params, to_params
from wavetime.workflow.steps import PredictionStep

with user_errors(snakemake.log[0]):
    i, o, ds = snakemake.input, snakemake.output, snakemake.wildcards.dataset
    settings = snakemake.params.settings
    step = from_params(PredictionStep, settings)
    kw = to_params(step)
    segments = kw.pop("segments", None)
    s = PredictionSettings(**{**kw, "models": tuple(kw["models"])})
    out = prediction_tables(
        read_canonical(list(i.canon)),
        pd.read_parquet(i.newell),
        pd.read_parquet(i.robust),
        pd.read_parquet(i.tau_models),
        s,
        segments=segments,
        threads=snakemake.threads,
    )
    for key, path in (
        ("speed_sd_by_position", o.speed_sd),
        ("platoon_scores", o.scores),
        ("growth", o.growth),
        ("params", o.params),
        ("summary", o.table),
        ("bands", o.fig),
    ):
        write_parquet(out[key], path, params=settings)
    n_runs = out["platoon_scores"]["run"].nunique()
    save_png(
        prediction_table_plot(
            out["summary"],
            f"Prediction of the {ds} platoons: scores by model (median [95 % bootstrap], rank)",
            notes=f"{n_runs} runs, leave-one-run-out, R = {s.n_runs} per model",
        ),
        o.table_png,
    )
    save_png(
        prediction_plot(
            out["bands"],
            out["speed_sd_by_position"],
            f"Prediction of the {ds} platoons driven by the real leader (R = {s.n_runs})",
        ),
        o.fig_png,
    )
