# Issue 17 — which stochastic process tau~ follows. The per-run steps tau_models (the model
# comparison of every series) and tau_models_steps (its step invariance) are batch steps
# (BATCH_STEPS, batch.smk) gathered by `gather` (GATHERED, newell.smk); here the data-set
# tables and the figures.


rule tau_models_dataset:
    input:
        fits=f"{R}/{{dataset}}/tau_models.parquet",
        steps=f"{R}/{{dataset}}/tau_models_steps.parquet",
        wtt=lambda wc: batch_tables("wave_travel_time", wc.dataset),
    output:
        which=f"{R}/{{dataset}}/tau_which_process.parquet",
        pooled=f"{R}/{{dataset}}/tau_pooled.parquet",
        variogram=f"{R}/{{dataset}}/tau_variogram.parquet",
        steps=f"{R}/{{dataset}}/tau_steps.parquet",
    log:
        f"{R}/logs/tau_models_dataset/{{dataset}}.log",
    conda:
        "../../envs/environment.yaml"
    params:
        settings=to_params(tau_models_dataset_step(S)),
    script:
        "../scripts/tau_models_dataset.py"


rule fig_tau_models:
    input:
        which=expand(f"{R}/{{dataset}}/tau_which_process.parquet", dataset=DATASETS),
        variogram=expand(f"{R}/{{dataset}}/tau_variogram.parquet", dataset=DATASETS),
        steps=expand(f"{R}/{{dataset}}/tau_steps.parquet", dataset=DATASETS),
    output:
        variogram_png=report(
            f"{R}/figures/tau_variogram.png",
            caption="../report/tau_variogram.rst",
            category="Which process tau~ follows",
            labels={
                "artefact": "tau~ semivariogram",
                "content": "data, selected and paper's model",
            },
        ),
        variogram=f"{R}/figures/tau_variogram.parquet",
        steps_png=report(
            f"{R}/figures/tau_steps.png",
            caption="../report/tau_steps.rst",
            category="Which process tau~ follows",
            labels={
                "artefact": "tau~ step invariance",
                "content": "rates against the step",
            },
        ),
        steps=f"{R}/figures/tau_steps.parquet",
        which_png=report(
            f"{R}/tables/tau_which_process.png",
            caption="../report/tau_which_process.rst",
            category="Which process tau~ follows",
            labels={
                "artefact": "which process",
                "content": "share won, medians, pooled fits",
            },
        ),
        which=f"{R}/tables/tau_which_process.parquet",
    log:
        f"{R}/logs/figures/tau_models.log",
    conda:
        "../../envs/environment.yaml"
    params:
        datasets=DATASETS,
    script:
        "../scripts/fig_tau_models.py"
