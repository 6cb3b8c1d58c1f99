# Step 1 — ingest & validate raw files into the canonical tidy table (one job per run).


rule ingest:
    input:
        raw_file,
    output:
        f"{R}/{{dataset}}/canonical/{{run}}.parquet",
    log:
        f"{R}/logs/ingest/{{dataset}}/{{run}}.log",
    group:
        "spine"
    conda:
        "../../envs/environment.yaml"
    resources:
        mem_mb=500,
        runtime=5,
    params:
        reader=lambda wc: reader_params(wc.dataset, wc.run),
    script:
        "../scripts/ingest.py"
