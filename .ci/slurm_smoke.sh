#!/usr/bin/env bash
# Prove the SLURM profile on a real single-node SLURM (issue 10): run the smoke config once
# through workflow/profiles/slurm (snakemake-executor-plugin-slurm -> sbatch, status via sacct)
# and once locally (snakemake -c2), then require every output to be byte-identical.
#
# usage: .ci/slurm_smoke.sh            (from anywhere; works on the repo it lives in)
#
# If a SLURM controller already answers (`scontrol ping`) it is used as it is. Otherwise, as
# root on Debian/Ubuntu, a one-node cluster is set up and started on this machine: munge,
# MariaDB + slurmdbd (the plugin polls job states with `sacct`, which needs accounting),
# slurmctld and slurmd, partition "standard" (the profile's default). Idempotent: daemons that
# are already running are left alone. No systemd needed (works in a container).
#
# env: SLURM_SMOKE_KEEP=1        keep the work copy results-slurm-smoke/ afterwards
#      SLURM_SMOKE_POLL_S=5      first job-status check this many seconds after a submission
#                                (the plugin's default, 40 s, only makes the smoke slower)
set -euo pipefail
cd "$(dirname "$0")/.."
REPO=$PWD
export PYTHONPATH="$REPO/src${PYTHONPATH:+:$PYTHONPATH}"

log() { printf '[slurm_smoke %(%H:%M:%S)T] %s\n' -1 "$*" >&2; }
die() { log "FAIL: $*"; exit 1; }

running() { pgrep -x "$1" >/dev/null 2>&1; }

wait_for() { # wait_for SECONDS DESCRIPTION CMD...
  local n=$1 what=$2; shift 2
  for _ in $(seq "$n"); do "$@" >/dev/null 2>&1 && return 0; sleep 1; done
  die "timed out after ${n}s waiting for $what"
}

setup_slurm() {
  [ "$(id -u)" = 0 ] || die "no SLURM controller answers and we are not root to start one"
  if ! command -v slurmctld >/dev/null || ! command -v slurmdbd >/dev/null \
    || ! command -v mariadbd >/dev/null; then
    log "installing slurm-wlm, slurmdbd, munge, mariadb-server (apt)"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends slurm-wlm slurmdbd munge mariadb-server \
      >/dev/null
  fi
  local host cpus mem
  host=$(hostname -s)
  cpus=$(nproc)
  # leave ~15 % of RAM to the OS, the controller and the database
  mem=$(awk '/MemTotal/ {printf "%d", $2 / 1024 * 0.85}' /proc/meminfo)

  # --- munge (authentication between the daemons and the client commands) ---
  [ -s /etc/munge/munge.key ] || { /usr/sbin/mungekey --create 2>/dev/null || \
    dd if=/dev/urandom of=/etc/munge/munge.key bs=1 count=1024 status=none; }
  chown munge:munge /etc/munge/munge.key && chmod 400 /etc/munge/munge.key
  mkdir -p /run/munge && chown munge:munge /run/munge
  running munged || runuser -u munge -- /usr/sbin/munged
  wait_for 20 munge munge -n

  # --- MariaDB for slurmdbd ---
  if ! running mariadbd; then
    mkdir -p /run/mysqld && chown mysql:mysql /run/mysqld
    [ -d /var/lib/mysql/mysql ] || mariadb-install-db --user=mysql >/dev/null
    (mysqld_safe --user=mysql >/dev/null 2>&1 &)
  fi
  wait_for 60 mariadb mariadb -e 'SELECT 1'
  mariadb -e "CREATE DATABASE IF NOT EXISTS slurm_acct_db;
    CREATE USER IF NOT EXISTS 'slurm'@'localhost' IDENTIFIED BY 'wavetime-smoke';
    GRANT ALL ON slurm_acct_db.* TO 'slurm'@'localhost'; FLUSH PRIVILEGES;"

  # --- configuration ---
  mkdir -p /etc/slurm /var/log/slurm /var/spool/slurmctld /var/spool/slurmd
  chown slurm:slurm /var/log/slurm /var/spool/slurmctld
  cat >/etc/slurm/slurmdbd.conf <<EOF
# written by wavetime .ci/slurm_smoke.sh
AuthType=auth/munge
DbdHost=localhost
SlurmUser=slurm
StorageType=accounting_storage/mysql
StorageHost=localhost
StorageUser=slurm
StoragePass=wavetime-smoke
StorageLoc=slurm_acct_db
PidFile=/run/slurmdbd.pid
LogFile=/var/log/slurm/slurmdbd.log
EOF
  chown slurm:slurm /etc/slurm/slurmdbd.conf && chmod 600 /etc/slurm/slurmdbd.conf
  cat >/etc/slurm/slurm.conf <<EOF
# written by wavetime .ci/slurm_smoke.sh: one node, no cgroups (containers)
ClusterName=wavetime
SlurmctldHost=$host
AuthType=auth/munge
SlurmUser=slurm
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
SchedulerType=sched/backfill
ReturnToService=2
MpiDefault=none
StateSaveLocation=/var/spool/slurmctld
SlurmdSpoolDir=/var/spool/slurmd
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
AccountingStorageType=accounting_storage/slurmdbd
AccountingStorageHost=localhost
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
MinJobAge=300
NodeName=$host CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=standard Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF

  # --- daemons ---
  running slurmdbd || /usr/sbin/slurmdbd
  wait_for 60 slurmdbd sacctmgr -n list cluster
  sacctmgr -i -Q add cluster wavetime >/dev/null 2>&1 || true
  sacctmgr -i -Q add account wavetime Cluster=wavetime >/dev/null 2>&1 || true
  sacctmgr -i -Q add user "$(id -un)" Account=wavetime >/dev/null 2>&1 || true
  running slurmctld || /usr/sbin/slurmctld
  wait_for 60 slurmctld scontrol ping
  running slurmd || /usr/sbin/slurmd
  wait_for 60 "node $host idle" sh -c "sinfo -h -N -n $host -o %T | grep -qx idle"
}

# a controller that answers is used as it is, provided accounting answers too (the plugin polls
# job states with sacct: without it the run would wait forever); otherwise (re)start what is down
if scontrol ping >/dev/null 2>&1 && sacct -n -X >/dev/null 2>&1 \
  && ! sacct -n -X 2>&1 | grep -qi error; then
  log "using the running SLURM controller: $(scontrol ping | head -n1)"
else
  setup_slurm
fi
sinfo >&2

command -v snakemake >/dev/null || die "snakemake not on PATH (activate the venv)"
python -c 'import snakemake_executor_plugin_slurm' 2>/dev/null \
  || die "snakemake-executor-plugin-slurm is not installed (pip install -e '.[slurm]')"
python -c 'import wavetime, sys; print("wavetime from", wavetime.__file__, file=sys.stderr)'

# Work in a copy whose config/config.yaml IS the smoke config. Snakemake 9.27 does not pass
# --replace-workflow-config on to the jobs it submits, so a job would merge config.yaml with
# smoke.yaml (the table3 job then waited for the ZalaZone platoon the smoke run never made).
# The copy lives inside the repo (results-*/ is git-ignored) so that a multi-node cluster's
# jobs see it on the shared file system; src/ is used from the repo through PYTHONPATH.
WORK=$REPO/results-slurm-smoke
rm -rf "$WORK" && mkdir -p "$WORK"
cp -r Snakefile workflow config envs data "$WORK/"
cp config/smoke.yaml "$WORK/config/config.yaml"
cd "$WORK"

# (--configfile takes several values: every other option goes before it)
smk_slurm=(snakemake --profile workflow/profiles/slurm
  --slurm-init-seconds-before-status-checks "${SLURM_SMOKE_POLL_S:-5}"
  --config results_dir=results-slurm --configfile config/smoke.yaml)
smk_local=(snakemake -c2 --config results_dir=results-local
  --replace-workflow-config --configfile config/smoke.yaml)

log "SLURM run (in $WORK): ${smk_slurm[*]}"
t0=$SECONDS
since=$(date +%Y-%m-%dT%H:%M:%S)
"${smk_slurm[@]}"
t_slurm=$((SECONDS - t0))
log "SLURM run finished in ${t_slurm}s"

log "local run: ${smk_local[*]}"
t0=$SECONDS
"${smk_local[@]}"
t_local=$((SECONDS - t0))
log "local run finished in ${t_local}s"

hashes() { # sorted "sha256  relpath" of every output (no logs/, benchmarks/, report.html)
  (cd "$1" && find . -type f ! -path './logs/*' ! -path './benchmarks/*' ! -name '*.log' \
    ! -name 'report.html' -print0 | sort -z | xargs -0 sha256sum)
}
hashes results-slurm >slurm_smoke.slurm.sha
hashes results-local >slurm_smoke.local.sha
n=$(wc -l <slurm_smoke.local.sha)
[ "$n" -gt 0 ] || die "the local run wrote no outputs"
if ! diff -u slurm_smoke.local.sha slurm_smoke.slurm.sha >slurm_smoke.diff; then
  log "outputs differ between the local run and the SLURM run:"
  paths() { sed 's/^[0-9a-f]*  //' "$1" | sort; }
  comm -23 <(paths slurm_smoke.local.sha) <(paths slurm_smoke.slurm.sha) \
    | sed 's/^/  only in the local run: /' >&2
  comm -13 <(paths slurm_smoke.local.sha) <(paths slurm_smoke.slurm.sha) \
    | sed 's/^/  only in the SLURM run: /' >&2
  join -j 2 <(sort -k2 slurm_smoke.local.sha) <(sort -k2 slurm_smoke.slurm.sha) \
    | awk '$2 != $3 {print "  differs: " $1}' >&2
  die "SLURM outputs are not byte-identical to the local run"
fi
sacct -X -n --starttime "$since" -o JobID,JobName%40,State,Elapsed >slurm_smoke.sacct || true
log "SLURM jobs of the run: $(grep -c COMPLETED slurm_smoke.sacct || true) COMPLETED in sacct"
cd "$REPO"
[ "${SLURM_SMOKE_KEEP:-0}" = 1 ] || rm -rf "$WORK"
log "OK: $n output files byte-identical (local ${t_local}s, SLURM ${t_slurm}s wall)"
