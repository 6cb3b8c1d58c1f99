# The stochastic Newell model and its simulations (sections 5-7): Figs. 9, 11, 14.


rule fig09_sqrt_n:
    output:
        png=f"{R}/figures/fig09.png",
        parquet=f"{R}/figures/fig09.parquet",
    params:
        model=config["model"],
        sqrt_n=config["sqrt_n"],
        seed=config["seed"],
        dt_s=config["dt_s"],
    log:
        f"{R}/logs/model/fig09.log",
    benchmark:
        f"{R}/benchmarks/model/fig09.tsv"
    script:
        "../scripts/fig09_sqrt_n.py"


rule bottleneck_case:
    output:
        f"{R}/model/bottleneck_{{case}}.parquet",
    params:
        bottleneck=lambda wc: {
            k: v for k, v in config["bottleneck"].items() if k not in ("cases", "ngsim")
        },
        case=lambda wc: config["bottleneck"]["cases"][wc.case],
        l_veh_m=config["model"]["l_veh_m"],
        seed=config["seed"],
        dt_s=config["dt_s"],
    wildcard_constraints:
        case="|".join(config["bottleneck"]["cases"]),
    log:
        f"{R}/logs/model/bottleneck_{{case}}.log",
    benchmark:
        f"{R}/benchmarks/model/bottleneck_{{case}}.tsv"
    script:
        "../scripts/bottleneck_case.py"


def ngsim_input():
    path = (config["bottleneck"].get("ngsim") or {}).get("path")
    return [path] if path else []


rule fig11_bottleneck:
    input:
        cases=expand(f"{R}/model/bottleneck_{{case}}.parquet", case=list(config["bottleneck"]["cases"])),
        ngsim=ngsim_input(),
    output:
        png=f"{R}/figures/fig11.png",
        parquet=f"{R}/figures/fig11.parquet",
    params:
        cases=list(config["bottleneck"]["cases"]),
        lanes=(config["bottleneck"].get("ngsim") or {}).get("lanes", [1, 5]),
    log:
        f"{R}/logs/model/fig11.log",
    script:
        "../scripts/fig11_bottleneck.py"


rule fig14_ssa:
    input:
        fit=lambda wc: [
            f for d in config["ssa"]["fit_datasets"]
            for f in per_run("{R}/{dataset}/canonical/{run}.parquet", d)
        ],
        leader=f"{R}/{config['ssa']['leader']['dataset']}/canonical/{config['ssa']['leader']['run']}.parquet",
    output:
        png=f"{R}/figures/fig14.png",
        parquet=f"{R}/figures/fig14.parquet",
        summary=f"{R}/model/ssa.parquet",
    params:
        ssa=config["ssa"],
        newell=newell_params(),
        adf=config["adf"],
        dt_s=config["dt_s"],
        l_veh_m=config["model"]["l_veh_m"],
    log:
        f"{R}/logs/model/fig14.log",
    benchmark:
        f"{R}/benchmarks/model/fig14.tsv"
    script:
        "../scripts/fig14_ssa.py"
