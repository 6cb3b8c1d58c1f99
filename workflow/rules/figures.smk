# Step 7 — Figures 3-8 (PNG + the data behind each as Parquet) and the RMSPE landscape.

DATA_FIGURES = ["fig03", "fig04", "fig05", "fig06", "fig07", "fig08"]


rule fig03_spatiotemporal:
    input:
        # the run's trajectories alone (its tau~ would rerun Fig. 3 for nothing)
        canon=fig_run_inputs("fig03")["canon"],
    output:
        png=report(
            f"{R}/figures/fig03.png",
            caption="../report/fig03.rst",
            category="Data analysis",
            labels={"artefact": "Fig. 3", "content": "spatiotemporal diagram"},
        ),
        parquet=f"{R}/figures/fig03.parquet",
    log:
        f"{R}/logs/figures/fig03.log",
    conda:
        "../../envs/environment.yaml"
    params:
        ref=to_params(S.figures.fig03),
    script:
        "../scripts/fig03.py"


_PAIR_CANON, _PAIR_CANON_COUNTS, _PAIR_WTT, _PAIR_WTT_COUNTS = pair_table_inputs(
    S.figures.pair_datasets
)


rule figs_tau_tilde_pairs:
    input:
        canon=_PAIR_CANON,
        wtt=_PAIR_WTT,
    output:
        windows=f"{R}/figures/pair_windows.parquet",
        png=[
            report(
                f"{R}/figures/{f}.png",
                caption=f"../report/{f}.rst",
                category="Data analysis",
                labels={"artefact": f"Fig. {int(f[3:])}", "content": c},
            )
            for f, c in [
                ("fig04", "tau~, strongly fluctuating leader"),
                ("fig05", "tau~, steady leader"),
                ("fig06", "constant tau~, fluctuating leader"),
                ("fig07", "xi series"),
            ]
        ],
        parquet=expand(
            f"{R}/figures/{{fig}}.parquet", fig=["fig04", "fig05", "fig06", "fig07"]
        ),
    log:
        f"{R}/logs/figures/fig04-07.log",
    conda:
        "../../envs/environment.yaml"
    params:
        pairs=[[d, r] for d in S.figures.pair_datasets for r in runs_of(d)],
        canon_counts=_PAIR_CANON_COUNTS,
        wtt_counts=_PAIR_WTT_COUNTS,
        window_s=S.figures.window_s,
    script:
        "../scripts/figs_tau_tilde.py"


rule fig08_oscillation:
    input:
        **fig_run_inputs("fig08"),
    output:
        png=report(
            f"{R}/figures/fig08.png",
            caption="../report/fig08.rst",
            category="Data analysis",
            labels={
                "artefact": "Fig. 8",
                "content": "trajectories and tau~ through oscillations",
            },
        ),
        parquet=f"{R}/figures/fig08.parquet",
    log:
        f"{R}/logs/figures/fig08.log",
    conda:
        "../../envs/environment.yaml"
    params:
        ref=to_params(S.figures.fig08),
    script:
        "../scripts/fig08.py"


rule fig_newell_landscape:
    input:
        landscape=f"{R}/{DATASETS[0]}/newell_landscape.parquet",
        summary=f"{R}/{DATASETS[0]}/newell_identifiability.parquet",
    output:
        png=report(
            f"{R}/figures/newell_landscape.png",
            caption="../report/newell_landscape.rst",
            category="Checks",
            labels={"artefact": "Newell landscape", "content": "RMSPE over (tau, w)"},
        ),
    log:
        f"{R}/logs/figures/newell_landscape.log",
    conda:
        "../../envs/environment.yaml"
    params:
        dataset=DATASETS[0],
    script:
        "../scripts/fig_newell_landscape.py"


# What alpha measures: eq. 14-16 at each dt of ou_robust.intervals_s, and the robust fit
rule fig_ou_by_interval:
    input:
        by_interval=expand(f"{R}/{{dataset}}/ou_by_interval.parquet", dataset=DATASETS),
        robust=expand(f"{R}/{{dataset}}/ou_robust.parquet", dataset=DATASETS),
    output:
        png=report(
            f"{R}/figures/ou_by_interval.png",
            caption="../report/ou_by_interval.rst",
            category="What alpha measures",
            labels={
                "artefact": "dt diagnostic",
                "content": "alpha and sigma against dt",
            },
        ),
        parquet=f"{R}/figures/ou_by_interval.parquet",
    log:
        f"{R}/logs/figures/ou_by_interval.log",
    conda:
        "../../envs/environment.yaml"
    params:
        datasets=DATASETS,
    script:
        "../scripts/fig_ou_by_interval.py"
