#!/bin/bash
# The Slurm route tested on a real one-node Slurm cluster on this machine:
# installs Debian's slurmctld, slurmd, slurm-client and munge if missing,
# starts munged and the two Slurm daemons as plain processes from a
# slurm.conf in a temporary folder (no cgroups, no accounting), submits
# tools/slurm/ensemble-array.sbatch as a job array for a small ensemble,
# waits by polling squeue, merges the shards and compares the result with
# the unsharded run byte for byte; then stops every daemon it started, by
# PID. Needs root (apt-get, munge's user).
#
#   tools/slurm/test.sh [path/to/sailstab]      (default target/release/sailstab)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
sailstab=$(realpath "${1:-target/release/sailstab}")
[ -x "$sailstab" ] || { echo "slurm test: no binary at $sailstab" >&2; exit 1; }
shards=3
args="--vary gamma,k_ratio --values 2 --ic-points 3 --t-end 200"

start=$(date +%s.%N)
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null || ! command -v sbatch >/dev/null; then
    DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
        slurmctld slurmd slurm-client munge >/dev/null
fi

tmp=$(mktemp -d /tmp/sailstab-slurm.XXXXXX)
chmod 755 "$tmp"
pids=()
cleanup() {
    local status=$?
    for pid in "${pids[@]}"; do kill "$pid" 2>/dev/null || true; done
    for pid in "${pids[@]}"; do
        for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
        kill -9 "$pid" 2>/dev/null || true
    done
    if [ $status -ne 0 ]; then
        for log in "$tmp"/*.log "$tmp"/out/*.log; do
            [ -f "$log" ] && { echo "== $log" >&2; tail -20 "$log" >&2; }
        done
    fi
    rm -rf "$tmp"
    exit $status
}
trap cleanup EXIT

# munge: its own key, socket and PID file, run as the munge user.
mkdir -p "$tmp/munge"
dd if=/dev/urandom of="$tmp/munge/munge.key" bs=1 count=1024 status=none
chown -R munge:munge "$tmp/munge"
chmod 700 "$tmp/munge"
chmod 400 "$tmp/munge/munge.key"
mkdir -p /run/munge /var/log/munge /var/lib/munge
chown munge:munge /run/munge /var/log/munge /var/lib/munge
socket=$tmp/munge/munge.socket
runuser -u munge -- munged --key-file="$tmp/munge/munge.key" --socket="$socket" \
    --pid-file="$tmp/munge/munged.pid" --log-file="$tmp/munge/munged.log" \
    --seed-file="$tmp/munge/munged.seed" --force
for _ in $(seq 50); do [ -s "$tmp/munge/munged.pid" ] && break; sleep 0.1; done
pids+=("$(cat "$tmp/munge/munged.pid")")

host=$(hostname -s)
cpus=$(nproc)
port=$((20000 + RANDOM % 20000))
mkdir -p "$tmp/state" "$tmp/spool" "$tmp/out"
cat > "$tmp/slurm.conf" <<EOF
ClusterName=sailstab-test
SlurmctldHost=$host
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
StateSaveLocation=$tmp/state
SlurmdSpoolDir=$tmp/spool
SlurmctldPidFile=$tmp/slurmctld.pid
SlurmdPidFile=$tmp/slurmd.pid
SlurmctldLogFile=$tmp/slurmctld.log
SlurmdLogFile=$tmp/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
MpiDefault=none
ReturnToService=2
SchedulerParameters=sched_interval=1
MessageTimeout=10
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$tmp/slurm.conf
slurmctld -D -c -f "$SLURM_CONF" >"$tmp/slurmctld.out" 2>&1 &
pids+=($!)
slurmd -D -f "$SLURM_CONF" >"$tmp/slurmd.out" 2>&1 &
pids+=($!)
for _ in $(seq 200); do
    state=$(sinfo -h -n "$host" -o %T 2>/dev/null || true)
    [ "$state" = idle ] && break
    sleep 0.1
done
[ "$state" = idle ] || { echo "slurm test: the node did not become idle (state '$state')" >&2; exit 1; }
ready=$(date +%s.%N)

# The job array, as docs/slurm.md submits it.
cd "$tmp/out"
job=$(SAILSTAB=$sailstab ENSEMBLE_ARGS=$args OUT=$tmp/out/shards \
    sbatch --parsable --array=1-$shards "$here/ensemble-array.sbatch")
job=${job%%;*}
for _ in $(seq 1200); do
    [ -z "$(squeue -h -j "$job" 2>/dev/null)" ] && break
    sleep 0.1
done
[ -z "$(squeue -h -j "$job" 2>/dev/null)" ] || { echo "slurm test: job $job still queued after 120 s" >&2; exit 1; }
ran=$(date +%s.%N)

for i in $(seq $shards); do
    [ -s "shards/shard-$i.jsonl" ] || { echo "slurm test: task $i wrote no shard" >&2; cat "shard-$i.log" >&2 || true; exit 1; }
done
# shellcheck disable=SC2086
"$sailstab" merge shards/shard-*.jsonl --json --output merged.json
# shellcheck disable=SC2086
"$sailstab" ensemble $args --json --output whole.json
cmp merged.json whole.json
end=$(date +%s.%N)
printf 'slurm test: %d shards of job %s merged equal the unsharded run (%s trajectories); ' \
    "$shards" "$job" "$(grep -o '"trajectories":[0-9]*' whole.json | head -1 | cut -d: -f2)"
printf 'install and start %.1f s, array %.1f s, all %.1f s\n' \
    "$(awk "BEGIN{print $ready - $start}")" "$(awk "BEGIN{print $ran - $ready}")" "$(awk "BEGIN{print $end - $start}")"
