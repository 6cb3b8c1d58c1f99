# Issue 19 - does the stochastic model predict real platoons? Per platoon data set: every
# model's followers behind the real leader, leave-one-run-out, scored (wavetime.prediction).


rule prediction:
    input:
        canon=lambda wc: canonical_inputs(wc.dataset),
        newell=f"{R}/{{dataset}}/newell.parquet",
        robust=f"{R}/{{dataset}}/ou_robust.parquet",
        tau_models=f"{R}/{{dataset}}/tau_models.parquet",
    output:
        speed_sd=f"{R}/{{dataset}}/speed_sd_by_position.parquet",
        scores=f"{R}/{{dataset}}/platoon_scores.parquet",
        growth=f"{R}/{{dataset}}/prediction_growth.parquet",
        params=f"{R}/{{dataset}}/prediction_params.parquet",
        table=f"{R}/tables/prediction_{{dataset}}.parquet",
        table_png=report(
            f"{R}/tables/prediction_{{dataset}}.png",
            caption="../report/prediction_table.rst",
            category="Prediction",
            labels={"artefact": "Prediction table", "data set": "{dataset}"},
        ),
        fig=f"{R}/figures/prediction_{{dataset}}.parquet",
        fig_png=report(
            f"{R}/figures/prediction_{{dataset}}.png",
            caption="../report/prediction.rst",
            category="Prediction",
            labels={"artefact": "Prediction figure", "data set": "{dataset}"},
        ),
    log:
        f"{R}/logs/prediction/{{dataset}}.log",
    benchmark:
        f"{R}/benchmarks/prediction/{{dataset}}.tsv"
    wildcard_constraints:
        dataset="|".join(prediction_datasets(S)) or "__none__",
    conda:
        "../../envs/environment.yaml"
    threads: 2
    resources:
        mem_mb=2000,
        runtime=20,
    params:
        settings=lambda wc: to_params(prediction_step(S, wc.dataset)),
    script:
        "../scripts/prediction.py"
