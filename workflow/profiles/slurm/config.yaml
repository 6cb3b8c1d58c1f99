# SLURM profile: snakemake --profile workflow/profiles/slurm
# needs: pip install snakemake-executor-plugin-slurm   (pinned in envs/requirements.txt)
# Per-rule threads/resources are set in the rules; the per-run rules form groups of
# `batch_size` runs (config), each submitted as one SLURM job.
executor: slurm
jobs: 200                       # concurrent SLURM jobs
latency-wait: 60
rerun-incomplete: true
keep-going: true
printshellcmds: false
default-resources:
  slurm_partition: "standard"   # site-specific: set your partition / account here
  # slurm_account: "myproject"
  mem_mb: 1000
  runtime: 30                   # minutes
  cpus_per_task: 1
# a group holds batch_size runs' chains sequentially on one core
group-components:
  - "*=1"
set-resources:
  platoon_calibration:
    cpus_per_task: 2
