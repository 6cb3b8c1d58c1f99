# Step 3 — wave travel time tau~_n(t) and its rate xi_n(t) (Fig. 1, eq. 4-5), per run.


rule wave_travel_time:
    input:
        canon=f"{R}/{{dataset}}/canonical/{{run}}.parquet",
        newell=f"{R}/{{dataset}}/newell/{{run}}.parquet",
    output:
        f"{R}/{{dataset}}/wave_travel_time/{{run}}.parquet",
    log:
        f"{R}/logs/wave_travel_time/{{dataset}}/{{run}}.log",
    group:
        "spine"
    conda:
        "../../envs/environment.yaml"
    resources:
        mem_mb=400,
        runtime=5,
    params:
        dt_s=config["dt_s"],
        segments=lambda wc: config["datasets"][wc.dataset].get("segments", "none"),
        segment_params=lambda wc: (
            config.get("segments", {})
            if config["datasets"][wc.dataset].get("segments", "none") != "none"
            else {}
        ),
    script:
        "../scripts/wave_travel_time.py"
