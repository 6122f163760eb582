#!/usr/bin/env bash
# A one-node Slurm cluster in a temporary folder (Debian's slurm-wlm and munge, installed if
# missing), a sweep submitted to it as a two-task job array (tests/cluster/sweep.sbatch), the
# shards merged, and the merge compared with the same sweep run whole: sweep.csv must be equal.
# Run from the repository's root, as root (CI is). Stops the cluster at the end.
set -euo pipefail
cd "$(dirname "$0")/../.."
sweep=${1:-tests/data/sweeps/small.ron}
if ! command -v slurmctld >/dev/null 2>&1; then
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq slurm-wlm munge >/dev/null
fi
cargo build --quiet --release --locked -p xtask
tmp=$(mktemp -d)
host=$(hostname -s)
cleanup() {
    [ -f "$tmp/slurmd.pid" ] && kill "$(cat "$tmp/slurmd.pid")" 2>/dev/null || true
    [ -f "$tmp/slurmctld.pid" ] && kill "$(cat "$tmp/slurmctld.pid")" 2>/dev/null || true
    [ -f "$tmp/munged.pid" ] && kill "$(cat "$tmp/munged.pid")" 2>/dev/null || true
    sleep 1
    rm -rf "$tmp"
}
trap cleanup EXIT
# munge: a key of our own, its socket in the temporary folder.
mkdir -p "$tmp/munge" "$tmp/state" "$tmp/spool"
chmod 700 "$tmp/munge"
dd if=/dev/urandom of="$tmp/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$tmp/munge/munge.key"
socket="$tmp/munge/munge.socket"
munged --force --key-file="$tmp/munge/munge.key" --socket="$socket" \
    --pid-file="$tmp/munged.pid" --log-file="$tmp/munged.log" --seed-file="$tmp/munge/seed"
cpus=$(nproc)
cat > "$tmp/slurm.conf" <<CONF
ClusterName=visuomotor
SlurmctldHost=$host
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
SlurmctldPort=16817
SlurmdPort=16818
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
SchedulerType=sched/backfill
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
NodeName=$host CPUs=$cpus State=UNKNOWN
PartitionName=local Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF="$tmp/slurm.conf"
slurmctld
slurmd
for _ in $(seq 60); do
    sinfo -h -o %T 2>/dev/null | grep -q idle && break
    sleep 1
done
sinfo
out="$tmp/results"
mkdir -p "$out"
job=$(SWEEP="$sweep" OUT="$out" sbatch --parsable --array=0-1 --chdir="$PWD" \
    --output="$tmp/slurm-%A_%a.out" tests/cluster/sweep.sbatch)
echo "submitted job array $job"
for _ in $(seq 600); do
    [ -z "$(squeue -h -j "$job" 2>/dev/null)" ] && break
    sleep 1
done
cat "$tmp"/slurm-*.out
target/release/xtask merge "$out/shard0" "$out/shard1" --out "$out/merged"
target/release/xtask sweep "$sweep" --out "$out/whole"
cmp "$out/merged/sweep.csv" "$out/whole/sweep.csv"
echo "the sweep's two shards, run as a Slurm job array and merged, equal the sweep run whole"
