# Step 2 — Newell calibration by a genetic algorithm (section 3.2, eq. 1-3 and 6).


rule newell_calibrate:
    input:
        f"{R}/{{dataset}}/canonical/{{run}}.parquet",
    output:
        f"{R}/{{dataset}}/newell/{{run}}.parquet",
    log:
        f"{R}/logs/newell_calibrate/{{dataset}}/{{run}}.log",
    benchmark:
        f"{R}/benchmarks/newell_calibrate/{{dataset}}/{{run}}.tsv"
    group:
        batch_group
    conda:
        "../../envs/environment.yaml"
    resources:
        mem_mb=400,
        runtime=10,
    params:
        newell=newell_params(),
    script:
        "../scripts/newell_calibrate.py"


rule newell_gather:
    input:
        lambda wc: per_run("{R}/{dataset}/newell/{run}.parquet", wc.dataset),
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


rule newell_landscape:
    input:
        canon=f"{R}/{{dataset}}/canonical/{{run}}.parquet",
        newell=f"{R}/{{dataset}}/newell/{{run}}.parquet",
    output:
        f"{R}/{{dataset}}/newell_landscape/{{run}}.parquet",
    log:
        f"{R}/logs/newell_landscape/{{dataset}}/{{run}}.log",
    group:
        batch_group
    conda:
        "../../envs/environment.yaml"
    resources:
        mem_mb=400,
        runtime=10,
    params:
        grid=config["newell"].get("landscape", {}),
        vmax_mps=config["newell"].get("vmax_mps"),
    script:
        "../scripts/newell_landscape.py"


rule newell_identifiability:
    input:
        landscapes=lambda wc: per_run(
            "{R}/{dataset}/newell_landscape/{run}.parquet", wc.dataset
        ),
        newell=f"{R}/{{dataset}}/newell.parquet",
    output:
        summary=f"{R}/{{dataset}}/newell_identifiability.parquet",
        landscape=f"{R}/{{dataset}}/newell_landscape.parquet",
    log:
        f"{R}/logs/newell_identifiability/{{dataset}}.log",
    conda:
        "../../envs/environment.yaml"
    script:
        "../scripts/newell_identifiability.py"
