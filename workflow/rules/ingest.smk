# Step 1 — ingest & validate raw files into the canonical tidy table (one job per run).


rule ingest:
    input:
        raw_file,
    output:
        f"{R}/{{dataset}}/canonical/{{run}}.parquet",
    params:
        reader=lambda wc: reader_params(wc.dataset, wc.run),
    group:
        batch_group
    resources:
        mem_mb=500,
        runtime=5,
    log:
        f"{R}/logs/ingest/{{dataset}}/{{run}}.log",
    script:
        "../scripts/ingest.py"
