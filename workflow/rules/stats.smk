# Steps 4-5 — ADF tests on every xi series and the Vasicek MLE (eq. 7-16), per run.


rule stationarity:
    input:
        f"{R}/{{dataset}}/wave_travel_time/{{run}}.parquet",
    output:
        f"{R}/{{dataset}}/stats/{{run}}.parquet",
    log:
        f"{R}/logs/stationarity/{{dataset}}/{{run}}.log",
    benchmark:
        f"{R}/benchmarks/stationarity/{{dataset}}/{{run}}.tsv"
    group:
        "spine"
    conda:
        "../../envs/environment.yaml"
    resources:
        mem_mb=500,
        runtime=5,
    params:
        dt_s=config["dt_s"],
        adf=config["adf"],
    script:
        "../scripts/stationarity.py"


rule stationarity_gather:
    input:
        lambda wc: per_run("{R}/{dataset}/stats/{run}.parquet", wc.dataset),
    output:
        adf=f"{R}/{{dataset}}/adf.parquet",
        vasicek=f"{R}/{{dataset}}/vasicek.parquet",
    log:
        f"{R}/logs/stationarity_gather/{{dataset}}.log",
    conda:
        "../../envs/environment.yaml"
    script:
        "../scripts/stationarity_gather.py"
