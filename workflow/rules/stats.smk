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


# The processing-robust OU fit (README "What alpha measures"), the dt diagnostic and the
# adequacy tests of the Vasicek model, per run; tau~ is re-extracted at the ends of each
# pair's w interval to show how far the fit moves over what eq. 6 leaves undetermined.
rule ou_robust:
    input:
        wtt=f"{R}/{{dataset}}/wave_travel_time/{{run}}.parquet",
        canon=f"{R}/{{dataset}}/canonical/{{run}}.parquet",
        newell=f"{R}/{{dataset}}/newell/{{run}}.parquet",
    output:
        robust=f"{R}/{{dataset}}/ou_robust/{{run}}.parquet",
        by_interval=f"{R}/{{dataset}}/ou_by_interval/{{run}}.parquet",
        adequacy=f"{R}/{{dataset}}/adequacy/{{run}}.parquet",
    log:
        f"{R}/logs/ou_robust/{{dataset}}/{{run}}.log",
    benchmark:
        f"{R}/benchmarks/ou_robust/{{dataset}}/{{run}}.tsv"
    group:
        "spine"
    conda:
        "../../envs/environment.yaml"
    resources:
        mem_mb=500,
        runtime=5,
    params:
        dt_s=config["dt_s"],
        robust=config["ou_robust"],
        regression=config["adf"]["regression"],
        segments=lambda wc: config["datasets"][wc.dataset].get("segments", "none"),
        segment_params=lambda wc: (
            config.get("segments", {})
            if config["datasets"][wc.dataset].get("segments", "none") != "none"
            else {}
        ),
    script:
        "../scripts/ou_robust.py"


rule ou_robust_gather:
    input:
        robust=lambda wc: per_run("{R}/{dataset}/ou_robust/{run}.parquet", wc.dataset),
        by_interval=lambda wc: per_run(
            "{R}/{dataset}/ou_by_interval/{run}.parquet", wc.dataset
        ),
        adequacy=lambda wc: per_run("{R}/{dataset}/adequacy/{run}.parquet", wc.dataset),
    output:
        robust=f"{R}/{{dataset}}/ou_robust.parquet",
        by_interval=f"{R}/{{dataset}}/ou_by_interval.parquet",
        adequacy=f"{R}/{{dataset}}/adequacy.parquet",
    log:
        f"{R}/logs/ou_robust_gather/{{dataset}}.log",
    conda:
        "../../envs/environment.yaml"
    script:
        "../scripts/ou_robust_gather.py"
