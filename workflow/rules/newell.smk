# Step 2 — Newell calibration by a genetic algorithm (section 3.2, eq. 1-3 and 6).


def newell_params():
    n = config["newell"]
    return {
        "tau_bounds_s": n["tau_bounds_s"],
        "w_bounds_mps": n["w_bounds_mps"],
        "vmax_mps": n.get("vmax_mps"),
        "n_starts": n["n_starts"],
        "ga": n["ga"],
        "seed": config["seed"],
    }


rule newell_calibrate:
    input:
        f"{R}/{{dataset}}/canonical/{{run}}.parquet",
    output:
        f"{R}/{{dataset}}/newell/{{run}}.parquet",
    params:
        newell=newell_params(),
    group:
        batch_group
    resources:
        mem_mb=400,
        runtime=10,
    log:
        f"{R}/logs/newell_calibrate/{{dataset}}/{{run}}.log",
    benchmark:
        f"{R}/benchmarks/newell_calibrate/{{dataset}}/{{run}}.tsv"
    script:
        "../scripts/newell_calibrate.py"


rule newell_gather:
    input:
        lambda wc: per_run("{R}/{dataset}/newell/{run}.parquet", wc.dataset),
    output:
        f"{R}/{{dataset}}/newell.parquet",
    params:
        sort_by=["run", "follower"],
    log:
        f"{R}/logs/newell_gather/{{dataset}}.log",
    script:
        "../scripts/gather.py"


rule newell_landscape:
    input:
        canon=f"{R}/{{dataset}}/canonical/{{run}}.parquet",
        newell=f"{R}/{{dataset}}/newell/{{run}}.parquet",
    output:
        f"{R}/{{dataset}}/newell_landscape/{{run}}.parquet",
    params:
        grid=config["newell"].get("landscape", {}),
        vmax_mps=config["newell"].get("vmax_mps"),
    group:
        batch_group
    resources:
        mem_mb=400,
        runtime=10,
    log:
        f"{R}/logs/newell_landscape/{{dataset}}/{{run}}.log",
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
    script:
        "../scripts/newell_identifiability.py"
