# SLURM profile: snakemake --profile workflow/profiles/slurm
# needs: pip install snakemake-executor-plugin-slurm   (pinned in envs/requirements.txt)
# Per-rule threads/resources are set in the rules; see group-components below for batching.
executor: slurm
jobs: 200                       # concurrent SLURM jobs
# In cluster mode --cores is the most CPUs one SLURM job may ask for. Without it Snakemake
# sizes a group job as if all its components ran side by side (~2 CPUs per run): the smoke
# config's 3-run "per_run" group asked for 6 CPUs and pended forever (PartitionConfig) on a
# 2-CPU node, and per_run=50 would ask for ~100. cores: 1 stacks a group's jobs one after the
# other on one core. It also caps every rule's threads at 1; outputs do not depend on
# threads (.ci/slurm_smoke.sh compares them with a local -c2 run).
cores: 1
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
# steps 1-5 are batched by the rules themselves (config batch_size runs per job, one SLURM
# job per step and batch); the per-run rules left (sensitivity_run, trajectory_calibration)
# form the group "per_run": this many of them become one SLURM job, run one after the other on one core.
group-components:
  - "per_run=50"
# Snakemake's default 100/1s rate limit costs O(jobs^1.8) scheduler CPU on big DAGs
max-jobs-per-timespan: "1000/10s"
