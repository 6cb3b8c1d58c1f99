# Step 7 — Figures 3-8 (PNG + the data behind each as Parquet) and the RMSPE landscape.

SPINE_FIGURES = ["fig03", "fig04", "fig05", "fig06", "fig07", "fig08"]


def fig_run_inputs(fig):
    ref = config["figures"][fig]
    return {
        "canon": f"{R}/{ref['dataset']}/canonical/{ref['run']}.parquet",
        "wtt": f"{R}/{ref['dataset']}/wave_travel_time/{ref['run']}.parquet",
    }


rule fig03_spatiotemporal:
    input:
        **fig_run_inputs("fig03"),
    output:
        png=f"{R}/figures/fig03.png",
        parquet=f"{R}/figures/fig03.parquet",
    params:
        ref=config["figures"]["fig03"],
    log:
        f"{R}/logs/figures/fig03.log",
    script:
        "../scripts/fig03.py"


rule figs_tau_tilde_pairs:
    input:
        canon=[per_run("{R}/{dataset}/canonical/{run}.parquet", d) for d in config["figures"]["pair_datasets"]],
        wtt=[per_run("{R}/{dataset}/wave_travel_time/{run}.parquet", d) for d in config["figures"]["pair_datasets"]],
    output:
        windows=f"{R}/figures/pair_windows.parquet",
        png=expand(f"{R}/figures/{{fig}}.png", fig=["fig04", "fig05", "fig06", "fig07"]),
        parquet=expand(f"{R}/figures/{{fig}}.parquet", fig=["fig04", "fig05", "fig06", "fig07"]),
    params:
        pairs=[[d, r] for d in config["figures"]["pair_datasets"] for r in runs_of(d)],
        window_s=config["figures"]["window_s"],
    log:
        f"{R}/logs/figures/fig04-07.log",
    script:
        "../scripts/figs_tau_tilde.py"


rule fig08_oscillation:
    input:
        **fig_run_inputs("fig08"),
    output:
        png=f"{R}/figures/fig08.png",
        parquet=f"{R}/figures/fig08.parquet",
    params:
        ref=config["figures"]["fig08"],
    log:
        f"{R}/logs/figures/fig08.log",
    script:
        "../scripts/fig08.py"


rule fig_newell_landscape:
    input:
        landscape=f"{R}/{DATASETS[0]}/newell_landscape.parquet",
        summary=f"{R}/{DATASETS[0]}/newell_identifiability.parquet",
    output:
        png=f"{R}/figures/newell_landscape.png",
    params:
        dataset=DATASETS[0],
    log:
        f"{R}/logs/figures/newell_landscape.log",
    script:
        "../scripts/fig_newell_landscape.py"
