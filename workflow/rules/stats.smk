# Steps 4-5 — ADF tests on every xi series and the Vasicek MLE (eq. 7-16): the per-run step
# is generated per batch in batch.smk; here its gather (of the batch tables) into the data
# set's adf.parquet and vasicek.parquet. The robust OU fit, the dt diagnostic and the
# adequacy tests are gathered by rule gather (newell.smk).


rule adf_vasicek_gather:
    input:
        lambda wc: batch_tables("adf_vasicek", wc.dataset),
    output:
        adf=f"{R}/{{dataset}}/adf.parquet",
        vasicek=f"{R}/{{dataset}}/vasicek.parquet",
    log:
        f"{R}/logs/adf_vasicek_gather/{{dataset}}.log",
    conda:
        "../../envs/environment.yaml"
    script:
        "../scripts/adf_vasicek_gather.py"
