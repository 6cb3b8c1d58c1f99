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
        "spine"
    conda:
        "../../envs/environment.yaml"
    resources:
        mem_mb=500,
        runtime=10,
    params:
        dt_s=config["dt_s"],
        segments=lambda wc: config["datasets"][wc.dataset].get("segments", "none"),
        segment_params=lambda wc: (
            config.get("segments", {})
            if config["datasets"][wc.dataset].get("segments", "none") != "none"
            else {}
        ),
        adf=config["adf"],
        sensitivity=config["sensitivity"],
        seed=config["seed"],
    script:
        "../scripts/sensitivity_run.py"


rule sensitivity_table:
    input:
        lambda wc: [
            f
            for d in config["tables"][wc.table]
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
        datasets=lambda wc: config["tables"][wc.table],
    script:
        "../scripts/sensitivity_table.py"
