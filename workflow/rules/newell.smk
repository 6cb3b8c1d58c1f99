# Step 2 — Newell calibration by a genetic algorithm (section 3.2, eq. 1-3 and 6): the
# per-run step is generated per batch in batch.smk; here the gathers of the batch steps'
# tables into one table per data set and step, and the landscape.

#: the batch steps gathered into {dataset}/{step}.parquet, and each one's row order
GATHERED = {
    "newell": ["run", "follower"],
    "ou_robust": ["run", "follower", "segment"],
    "ou_by_interval": ["run", "follower", "segment", "dt_s"],
    "adequacy": ["run", "follower", "segment"],
    "tau_models": ["run", "follower", "segment"],
    "tau_models_steps": ["run", "follower", "segment", "step_s"],
}
#: gathers that keep their batch tables' Parquet `units` metadata
GATHERED_UNITS = ("tau_models",)


rule gather:
    input:
        lambda wc: batch_tables(wc.step, wc.dataset),
    output:
        f"{R}/{{dataset}}/{{step}}.parquet",
    log:
        f"{R}/logs/gather/{{step}}/{{dataset}}.log",
    wildcard_constraints:
        step="|".join(GATHERED),
    conda:
        "../../envs/environment.yaml"
    params:
        sort_by=lambda wc: GATHERED[wc.step],
        keep_units=lambda wc: wc.step in GATHERED_UNITS,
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
