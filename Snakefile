# wavetime — Tian et al., "Car following behavioral stochasticity ... wave travel time".
# Thin entry point: config + validation + one include per stage. See README for the map
# paper artefact -> rule -> output path. `snakemake --report results/report.html` assembles
# every table and figure with its caption (workflow/report/*.rst).

from snakemake.utils import min_version

min_version("9.0")


report: "workflow/report/intro/workflow.rst"


configfile: "config/config.yaml"


include: "workflow/rules/common.smk"
include: "workflow/rules/batch.smk"
include: "workflow/rules/newell.smk"
include: "workflow/rules/stats.smk"
include: "workflow/rules/tau_models.smk"
include: "workflow/rules/tables.smk"
include: "workflow/rules/figures.smk"
include: "workflow/rules/model.smk"
include: "workflow/rules/sensitivity.smk"
include: "workflow/rules/prediction.smk"
include: "workflow/rules/report.smk"


rule all:
    default_target: True
    input:
        all_outputs(),


# Named targets: `snakemake -c2 tables --configfile my.yaml` (a target goes BEFORE
# --configfile, which takes every following word as a config file)


rule tables:
    input:
        table_outputs(),


rule analysis:
    input:
        analysis_outputs(),
