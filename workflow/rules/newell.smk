# Step 2 — Newell calibration by a genetic algorithm (section 3.2, eq. 1-3 and 6): the
# per-run step is generated per batch in batch.smk; here its gather (of the batch tables) and
# the landscape.


rule newell_gather:
    input:
        lambda wc: batch_tables("newell", wc.dataset),
    output:
        f"{R}/{{dataset}}/newell.parquet",
    log:
        f"{R}/logs/newell_gather/{{dataset}}.log",
    conda:
        "../../envs/environment.yaml"
    params:
        sort_by=["run", "follower"],
    script:
        "../scripts/gather.py"


# the eq. 6 landscape is cheap (one numba call per pair): one job per dataset
rule newell_identifiability:
    input:
        canon=lambda wc: canonical_inputs(wc.dataset),
        newell=lambda wc: batch_tables("newell", wc.dataset),
    output:
        summary=f"{R}/{{dataset}}/newell_identifiability.parquet",
        landscape=f"{R}/{{dataset}}/newell_landscape.parquet",
    log:
        f"{R}/logs/newell_identifiability/{{dataset}}.log",
    conda:
        "../../envs/environment.yaml"
    params:
        grid=to_params(S.newell.landscape),
        vmax_mps=S.newell.vmax_mps,
    script:
        "../scripts/newell_identifiability.py"
