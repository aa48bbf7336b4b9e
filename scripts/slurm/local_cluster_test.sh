#!/usr/bin/env bash
# A real Slurm test on one machine: installs Debian's slurm-wlm and munge (if missing), starts munged,
# slurmctld and slurmd on localhost, submits a 4-task array of a tiny sweep with sweep.sbatch and a
# 3-task array of a split population with run.sbatch, waits, and checks that the merged results equal
# those of the same sweep and population run as one task. The daemons it started are stopped when it
# exits, also when it fails.
#
#   sudo scripts/slurm/local_cluster_test.sh [target/release/protocell]
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=$(realpath "${1:-target/release/protocell}")
if ! command -v slurmctld >/dev/null; then
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q slurm-wlm munge
fi
WORK=$(mktemp -d /tmp/protocell-slurm.XXXXXX)
chmod 755 "$WORK"
HOST=$(hostname -s)
CPUS=$(nproc)
mkdir -p /etc/slurm /var/spool/slurmctld /var/spool/slurmd /var/log/slurm /run/munge
cat > /etc/slurm/slurm.conf <<CONF
ClusterName=protocell-test
SlurmctldHost=$HOST
AuthType=auth/munge
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SwitchType=switch/none
MpiDefault=none
ReturnToService=2
SlurmctldPidFile=/run/slurmctld.pid
SlurmdPidFile=/run/slurmd.pid
SlurmdSpoolDir=/var/spool/slurmd
StateSaveLocation=/var/spool/slurmctld
SlurmUser=root
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobCompType=jobcomp/none
AccountingStorageType=accounting_storage/none
SlurmctldLogFile=/var/log/slurm/slurmctld.log
SlurmdLogFile=/var/log/slurm/slurmd.log
NodeName=$HOST CPUs=$CPUS State=UNKNOWN
PartitionName=test Nodes=$HOST Default=YES MaxTime=INFINITE State=UP
CONF
[ -f /etc/munge/munge.key ] || (dd if=/dev/urandom bs=1 count=1024 of=/etc/munge/munge.key 2>/dev/null)
chown munge:munge /etc/munge/munge.key /run/munge 2>/dev/null || true
chmod 400 /etc/munge/munge.key
STARTED=()
start() {  # start daemon $1 (command "${@:2}") unless it runs already, and remember it
    pgrep -x "$1" >/dev/null && return
    "${@:2}" && STARTED+=("$1")
}
stop_started() {  # and wait (up to 10 s each) until they have exited
    for d in "${STARTED[@]}"; do
        pkill -x "$d" || true
        for _ in $(seq 20); do pgrep -x "$d" >/dev/null || break; sleep 0.5; done
    done
}
trap stop_started EXIT
start munged sh -c 'su -s /bin/sh munge -c munged 2>/dev/null || munged --force'
start slurmctld slurmctld
start slurmd slurmd
for _ in $(seq 60); do sinfo -h -o %T 2>/dev/null | grep -qE "idle|mixed" && break; sleep 1; done
sinfo

cat > "$WORK/tiny.toml" <<TOML
[sweep]
name = "tiny"
seed = 4
replicates = 2
[sweep.set]
"scenario.t_end_s" = 400.0
"population.mode" = "lineage"
[axes]
"membrane.doubling_time_s" = [250.0, 400.0]
"chemistry.k3" = [0.4, 0.6]
TOML
JOB=$(cd "$WORK" && PROTOCELL="$BIN" sbatch --parsable --array=0-3 --cpus-per-task=1 --time=00:10:00 \
    "$OLDPWD/scripts/slurm/sweep.sbatch" "$WORK/tiny.toml" "$WORK/slurm")
echo "submitted array job $JOB"
for _ in $(seq 600); do [ -z "$(squeue -h -j "$JOB" 2>/dev/null)" ] && break; sleep 1; done
cat "$WORK"/protocell-sweep-*.out
"$BIN" stats "$WORK/slurm" >/dev/null
"$BIN" sweep "$WORK/tiny.toml" --out "$WORK/one" --threads 1 >/dev/null
"$BIN" stats "$WORK/one" >/dev/null
python3 - "$WORK" <<'PY'
import sys, pathlib
w = pathlib.Path(sys.argv[1])
a, b = (w / "slurm" / "reliability.parquet").read_bytes(), (w / "one" / "reliability.parquet").read_bytes()
tasks = sorted(p.relative_to(w / "slurm") for p in (w / "slurm").glob("**/cells.parquet"))
same = all((w / "slurm" / t).read_bytes() == (w / "one" / t).read_bytes() for t in tasks)
print(f"{len(tasks)} task outputs; identical cells.parquet: {same}; identical reliability.parquet: {a == b}")
sys.exit(0 if same and a == b and len(tasks) == 8 else 1)
PY
cat > "$WORK/pop.toml" <<TOML
[scenario]
name = "pop"
seed = 3
t_end_s = 400.0
[membrane]
rigid = false
[population]
mode = "tree"
founders = 3
max_generations = 2
TOML
JOB=$(cd "$WORK" && PROTOCELL="$BIN" sbatch --parsable --array=0-2 --cpus-per-task=1 --time=00:10:00 \
    "$OLDPWD/scripts/slurm/run.sbatch" "$WORK/pop.toml" "$WORK/pop_slurm")
echo "submitted array job $JOB"
for _ in $(seq 600); do [ -z "$(squeue -h -j "$JOB" 2>/dev/null)" ] && break; sleep 1; done
"$BIN" merge "$WORK/pop_slurm"
"$BIN" run "$WORK/pop.toml" --out "$WORK/pop_one" --threads 1 --quiet
"$BIN" reproduce "$WORK/pop_slurm" --hashes-only --threads 1
for t in cells divisions timeseries; do
    cmp "$WORK/pop_slurm/$t.parquet" "$WORK/pop_one/$t.parquet"
done
echo "slurm test passed ($WORK)"
