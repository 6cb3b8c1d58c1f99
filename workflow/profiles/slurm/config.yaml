# SLURM profile: snakemake --profile workflow/profiles/slurm
# needs: pip install snakemake-executor-plugin-slurm   (pinned in envs/requirements.txt)
# Per-rule threads/resources are set in the rules; see group-components below for batching.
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
# batch size: the per-run rules form the group "spine"; this many runs' chains (ingest,
# newell_calibrate, wave_travel_time, stationarity, ...) become one SLURM job, run one after
# the other on one core. 50 runs of a 10-pair platoon = 500 pairs per job.
group-components:
  - "spine=50"
# Snakemake's default 100/1s rate limit costs O(jobs^1.8) scheduler CPU on big DAGs
max-jobs-per-timespan: "1000/10s"
set-resources:
  platoon_calibration:
    cpus_per_task: 2
