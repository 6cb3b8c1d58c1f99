# Robustness of Tables 1-2: tau~ -> xi -> ADF -> Vasicek with w scaled and other ADF lag rules.


rule sensitivity_run:
    input:
        canon=f"{R}/{{dataset}}/canonical/{{run}}.parquet",
        newell=lambda wc: run_batch_table("newell", wc.dataset, wc.run),
    output:
        f"{R}/{{dataset}}/sensitivity/{{run}}.parquet",
    log:
        f"{R}/logs/sensitivity/{{dataset}}/{{run}}.log",
    group:
        "per_run"
    conda:
        "../../envs/environment.yaml"
    resources:
        mem_mb=500,
        runtime=10,
    params:
        dt_s=S.dt_s,
        segments=lambda wc: wave_travel_time_step(S, wc.dataset).segments,
        segment_params=lambda wc: wave_travel_time_step(S, wc.dataset).segment_params,
        adf=to_params(S.adf),
        sensitivity=to_params(S.sensitivity),
        seed=S.seed,
    script:
        "../scripts/sensitivity_run.py"


rule sensitivity_table:
    input:
        lambda wc: [
            f
            for d in table_datasets(wc.table)
            for f in per_run("{R}/{dataset}/sensitivity/{run}.parquet", d)
        ],
    output:
        parquet=f"{R}/tables/sensitivity_{{table}}.parquet",
        png=report(
            f"{R}/figures/sensitivity_{{table}}.png",
            caption="../report/sensitivity.rst",
            category="Checks",
            labels={
                "artefact": "Sensitivity {table}",
                "content": "medians vs w scale",
            },
        ),
    log:
        f"{R}/logs/sensitivity/{{table}}.log",
    conda:
        "../../envs/environment.yaml"
    params:
        datasets=lambda wc: table_datasets(wc.table),
    script:
        "../scripts/sensitivity_table.py"
