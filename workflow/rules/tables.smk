# Step 6 — Tables 1 and 2 in the paper's layout (Parquet + rendered PNG).


rule paper_table:
    input:
        vasicek=lambda wc: [
            f"{R}/{d}/vasicek.parquet" for d in table_datasets(wc.table)
        ],
        adf=lambda wc: [f"{R}/{d}/adf.parquet" for d in table_datasets(wc.table)],
        robust=lambda wc: [
            f"{R}/{d}/ou_robust.parquet" for d in table_datasets(wc.table)
        ],
        adequacy=lambda wc: [
            f"{R}/{d}/adequacy.parquet" for d in table_datasets(wc.table)
        ],
        newell=lambda wc: [f"{R}/{d}/newell.parquet" for d in table_datasets(wc.table)],
    output:
        parquet=f"{R}/tables/{{table}}.parquet",
        png=report(
            f"{R}/tables/{{table}}.png",
            caption="../report/paper_table.rst",
            category="Tables",
            labels={
                "artefact": "{table}",
                "content": "statistics of alpha, mu, sigma (paper's and robust estimator)",
            },
        ),
    log:
        f"{R}/logs/paper_table/{{table}}.log",
    conda:
        "../../envs/environment.yaml"
    params:
        datasets=lambda wc: table_datasets(wc.table),
        n_boot=S.ou_robust.n_boot,
        seed=S.seed,
    script:
        "../scripts/paper_table.py"
