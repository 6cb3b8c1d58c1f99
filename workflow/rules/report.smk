# Paper-vs-ours scorecard (one row per number the paper reports that we compute).


_INT_CANON, _INT_CANON_COUNTS, _INT_WTT, _INT_WTT_COUNTS = pair_table_inputs(
    S.tables.table2
)


rule scorecard:
    input:
        paper="data/paper/paper_numbers.csv",
        table1=f"{R}/tables/table1.parquet",
        table2=f"{R}/tables/table2.parquet",
        table3=f"{R}/tables/table3.parquet",
        fig04=f"{R}/figures/fig04.parquet",
        fig05=f"{R}/figures/fig05.parquet",
        fig06=f"{R}/figures/fig06.parquet",
        fig09=f"{R}/figures/fig09.parquet",
        fig12=f"{R}/figures/fig12.parquet",
        fig13=f"{R}/figures/fig13.parquet",
        ssa=f"{R}/model/ssa.parquet",
        interval_canon=_INT_CANON,
        interval_wtt=_INT_WTT,
        tau_models=expand(f"{R}/{{dataset}}/tau_models.parquet", dataset=DATASETS),
        prediction_scores=[
            f"{R}/{d}/platoon_scores.parquet" for d in prediction_datasets(S)
        ],
        prediction_growth=[
            f"{R}/{d}/prediction_growth.parquet" for d in prediction_datasets(S)
        ],
    output:
        parquet=f"{R}/tables/scorecard.parquet",
        png=report(
            f"{R}/tables/scorecard.png",
            caption="../report/scorecard.rst",
            category="Tables",
            labels={"artefact": "Scorecard", "content": "paper vs ours"},
        ),
        html=f"{R}/tables/scorecard.html",
    log:
        f"{R}/logs/scorecard.log",
    conda:
        "../../envs/environment.yaml"
    params:
        datasets={
            "Table 1": ", ".join(S.tables.table1),
            "Table 2": ", ".join(S.tables.table2),
            "Table 3": ", ".join(S.platoon_calibration.sets),
            "Fig. 12": ", ".join(S.trajectory_calibration.datasets),
            "Sec. 3.2": ", ".join(DATASETS),
            "Fig. 10": ", ".join(prediction_datasets(S)) or "no platoon data set",
            "*": "simulation",
        },
        tau_datasets=DATASETS,
        prediction_datasets=prediction_datasets(S),
        canon_counts=_INT_CANON_COUNTS,
        wtt_counts=_INT_WTT_COUNTS,
    script:
        "../scripts/scorecard.py"
