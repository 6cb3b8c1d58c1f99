# Steps 4-5 — ADF tests on every xi series and the Vasicek MLE (eq. 7-16), and the robust OU
# fit: the per-run steps are generated per batch in batch.smk; here their gathers (of the
# batch tables).


rule stationarity_gather:
    input:
        lambda wc: batch_tables("stats", wc.dataset),
    output:
        adf=f"{R}/{{dataset}}/adf.parquet",
        vasicek=f"{R}/{{dataset}}/vasicek.parquet",
    log:
        f"{R}/logs/stationarity_gather/{{dataset}}.log",
    conda:
        "../../envs/environment.yaml"
    script:
        "../scripts/stationarity_gather.py"


rule ou_robust_gather:
    input:
        robust=lambda wc: batch_tables("ou_robust", wc.dataset),
        by_interval=lambda wc: batch_tables("ou_by_interval", wc.dataset),
        adequacy=lambda wc: batch_tables("adequacy", wc.dataset),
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
