# The stochastic Newell model and its simulations (sections 5-7): Figs. 9, 11, 14.


rule fig09_sqrt_n:
    output:
        png=report(
            f"{R}/figures/fig09.png",
            caption="../report/fig09.rst",
            category="Model",
            labels={"artefact": "Fig. 9", "content": "sqrt(n) theorem"},
        ),
        parquet=f"{R}/figures/fig09.parquet",
    log:
        f"{R}/logs/model/fig09.log",
    benchmark:
        f"{R}/benchmarks/model/fig09.tsv"
    conda:
        "../../envs/environment.yaml"
    resources:
        mem_mb=1000,
        runtime=10,
    params:
        model=to_params(S.model),
        sqrt_n=to_params(S.sqrt_n),
        seed=S.seed,
        dt_s=S.dt_s,
    script:
        "../scripts/fig09_sqrt_n.py"


rule bottleneck_case:
    output:
        f"{R}/model/bottleneck_{{case}}.parquet",
    log:
        f"{R}/logs/model/bottleneck_{{case}}.log",
    benchmark:
        f"{R}/benchmarks/model/bottleneck_{{case}}.tsv"
    wildcard_constraints:
        case="|".join(S.bottleneck.cases),
    conda:
        "../../envs/environment.yaml"
    params:
        bottleneck={
            k: v
            for k, v in to_params(S.bottleneck).items()
            if k not in ("cases", "ngsim")
        },
        case=lambda wc: to_params(S.bottleneck.cases[wc.case]),
        l_veh_m=S.model.l_veh_m,
        seed=S.seed,
        dt_s=S.dt_s,
    script:
        "../scripts/bottleneck_case.py"


rule fig11_bottleneck:
    input:
        cases=expand(
            f"{R}/model/bottleneck_{{case}}.parquet",
            case=list(S.bottleneck.cases),
        ),
        ngsim=ngsim_input(),
    output:
        png=report(
            f"{R}/figures/fig11.png",
            caption="../report/fig11.rst",
            category="Model",
            labels={"artefact": "Fig. 11", "content": "rubbernecking bottleneck"},
        ),
        parquet=f"{R}/figures/fig11.parquet",
    log:
        f"{R}/logs/model/fig11.log",
    conda:
        "../../envs/environment.yaml"
    params:
        cases=list(S.bottleneck.cases),
        lanes=list(S.bottleneck.ngsim.lanes),
    script:
        "../scripts/fig11_bottleneck.py"


rule fig14_ssa:
    input:
        fit=lambda wc: [
            f
            for d in S.ssa.fit_datasets
            for f in per_run("{R}/{dataset}/canonical/{run}.parquet", d)
        ],
        leader=f"{R}/{S.ssa.leader.dataset}/canonical/{S.ssa.leader.run}.parquet",
    output:
        png=report(
            f"{R}/figures/fig14.png",
            caption="../report/fig14.rst",
            category="Model",
            labels={"artefact": "Fig. 14", "content": "SSA-type model"},
        ),
        parquet=f"{R}/figures/fig14.parquet",
        summary=f"{R}/model/ssa.parquet",
    log:
        f"{R}/logs/model/fig14.log",
    benchmark:
        f"{R}/benchmarks/model/fig14.tsv"
    conda:
        "../../envs/environment.yaml"
    params:
        ssa=to_params(S.ssa),
        newell=newell_step(S).calibration(),
        adf=to_params(S.adf),
        dt_s=S.dt_s,
        l_veh_m=S.model.l_veh_m,
    script:
        "../scripts/fig14_ssa.py"


# Table 3 + Fig. 10 - platoon oscillation calibration (eq. 27), one job per set of runs


PSETS = list(S.platoon_calibration.sets)


rule platoon_calibration:
    input:
        lambda wc: pset_runs(wc.pset),
    output:
        table=f"{R}/model/platoon_calibration/{{pset}}.parquet",
        std_profile=f"{R}/model/platoon_calibration/{{pset}}_std_profile.parquet",
        length=f"{R}/model/platoon_calibration/{{pset}}_length.parquet",
        example=f"{R}/model/platoon_calibration/{{pset}}_example.parquet",
    log:
        f"{R}/logs/model/platoon_calibration_{{pset}}.log",
    benchmark:
        f"{R}/benchmarks/model/platoon_calibration_{{pset}}.tsv"
    wildcard_constraints:
        pset="|".join(PSETS),
    conda:
        "../../envs/environment.yaml"
    threads: 2
    resources:
        mem_mb=1000,
        runtime=30,
    params:
        calib={k: v for k, v in to_params(S.platoon_calibration).items() if k != "sets"},
        seed=S.seed,
        dt_s=S.dt_s,
        l_veh_m=S.model.l_veh_m,
    script:
        "../scripts/platoon_calibration.py"


rule table3:
    input:
        expand(f"{R}/model/platoon_calibration/{{pset}}.parquet", pset=PSETS),
    output:
        parquet=f"{R}/tables/table3.parquet",
        png=report(
            f"{R}/tables/table3.png",
            caption="../report/table3.rst",
            category="Tables",
            labels={"artefact": "Table 3", "content": "model parameters"},
        ),
    log:
        f"{R}/logs/model/table3.log",
    conda:
        "../../envs/environment.yaml"
    params:
        paper=to_params(S.model.paper_table3),
    script:
        "../scripts/table3.py"


rule fig10_platoon:
    input:
        # no set (every one removed with null): the figure says so
        **(
            {
                "std_profile": f"{R}/model/platoon_calibration/{PSETS[0]}_std_profile.parquet",
                "length": f"{R}/model/platoon_calibration/{PSETS[0]}_length.parquet",
                "example": f"{R}/model/platoon_calibration/{PSETS[0]}_example.parquet",
            }
            if PSETS
            else {}
        ),
    output:
        png=report(
            f"{R}/figures/fig10.png",
            caption="../report/fig10.rst",
            category="Model",
            labels={
                "artefact": "Fig. 10",
                "content": "platoon oscillation calibration",
            },
        ),
        parquet=f"{R}/figures/fig10.parquet",
    log:
        f"{R}/logs/model/fig10.log",
    conda:
        "../../envs/environment.yaml"
    params:
        pset=PSETS[0] if PSETS else None,
    script:
        "../scripts/fig10_platoon.py"


# Figs. 12-13 - stochastic trajectory calibration (eq. 28-29), one job per run


rule trajectory_calibration:
    input:
        f"{R}/{{dataset}}/canonical/{{run}}.parquet",
    output:
        f"{R}/{{dataset}}/stochastic_calibration/{{run}}.parquet",
    log:
        f"{R}/logs/trajectory_calibration/{{dataset}}/{{run}}.log",
    benchmark:
        f"{R}/benchmarks/trajectory_calibration/{{dataset}}/{{run}}.tsv"
    group:
        "per_run"
    conda:
        "../../envs/environment.yaml"
    resources:
        mem_mb=600,
        runtime=20,
    params:
        calib=to_params(trajectory_calibration_step(S)),
        seed=S.seed,
        dt_s=S.dt_s,
        l_veh_m=S.model.l_veh_m,
    script:
        "../scripts/trajectory_calibration.py"


TRAJ_KEYS = [[d, r] for d in S.trajectory_calibration.datasets for r in runs_of(d)]


rule figs_trajectory_calibration:
    input:
        calib=[f"{R}/{d}/stochastic_calibration/{r}.parquet" for d, r in TRAJ_KEYS],
        canon=[f"{R}/{d}/canonical/{r}.parquet" for d, r in TRAJ_KEYS],
    output:
        fig12_png=report(
            f"{R}/figures/fig12.png",
            caption="../report/fig12.rst",
            category="Model",
            labels={"artefact": "Fig. 12", "content": "ARMPSE distribution"},
        ),
        fig12_parquet=f"{R}/figures/fig12.parquet",
        fig13_png=report(
            f"{R}/figures/fig13.png",
            caption="../report/fig13.rst",
            category="Model",
            labels={"artefact": "Fig. 13", "content": "trajectory examples"},
        ),
        fig13_parquet=f"{R}/figures/fig13.parquet",
    log:
        f"{R}/logs/model/fig12-13.log",
    conda:
        "../../envs/environment.yaml"
    params:
        pairs=TRAJ_KEYS,
        n_runs=S.trajectory_calibration.n_runs,
        dt_s=S.dt_s,
        l_veh_m=S.model.l_veh_m,
    script:
        "../scripts/figs_trajectory_calibration.py"
