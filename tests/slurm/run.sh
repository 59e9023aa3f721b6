#!/usr/bin/env bash
# The Slurm path of `slushsim study`, for real, on this machine: installs
# Debian's slurm-wlm and munge (if missing), starts munged, slurmctld and
# slurmd as a single-node cluster, submits examples/slurm/study.sbatch as a
# job array of 4 tasks plus the dependent merge job, and checks that the
# merged runs.csv equals a single-process run of the same study (all
# columns but the measured wall time). Needs root and the Debian package
# registry; the daemons are stopped by their PIDs at the end.
#
#   bash tests/slurm/run.sh          (from .ci/run; ~15 s with the packages installed)
#
# Facts this relies on: /work/shared/notes/single-node-slurm.md.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BIN=${SLUSHSIM_BIN:-$ROOT/target/release/slushsim}
if [ ! -x "$BIN" ]; then
    cargo build --release --locked --manifest-path "$ROOT/Cargo.toml"
fi
start=$(date +%s.%N)

if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null; then
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends slurm-wlm munge >/dev/null
fi

WORK=$(mktemp -d /tmp/slushsim-slurm.XXXXXX)
chmod 755 "$WORK"
mkdir -p "$WORK/state" "$WORK/spool" "$WORK/log"
PIDS=()
cleanup() {
    local status=$?
    # slurmd, slurmctld, then munged: the reverse of the start order
    for ((i = ${#PIDS[@]} - 1; i >= 0; i--)); do
        kill "${PIDS[$i]}" 2>/dev/null || true
        wait "${PIDS[$i]}" 2>/dev/null || true
    done
    if [ $status -ne 0 ]; then
        echo "tests/slurm: FAILED; logs in $WORK/log" >&2
        tail -n 20 "$WORK"/log/* >&2 || true
    fi
    exit $status
}
trap cleanup EXIT

# munge: refuses to run as root; runs as the munge user from /run/munge
if ! (munge -n | unmunge) >/dev/null 2>&1; then
    mkdir -p /run/munge
    chown munge:munge /run/munge
    chmod 755 /run/munge
    if [ ! -s /etc/munge/munge.key ]; then
        setpriv --reuid=munge --regid=munge --init-groups mungekey --create
    fi
    setpriv --reuid=munge --regid=munge --init-groups munged -F >"$WORK/log/munged.log" 2>&1 &
    PIDS+=($!)
    for _ in $(seq 100); do
        (munge -n | unmunge) >/dev/null 2>&1 && break
        sleep 0.1
    done
fi

HOST=$(hostname -s)
NODE=$(slurmd -C 2>/dev/null | head -n 1 | grep '^NodeName=' || echo "NodeName=$HOST CPUs=$(nproc)")
export SLURM_CONF="$WORK/slurm.conf"
cat >"$SLURM_CONF" <<EOF
ClusterName=slushsim-test
SlurmctldHost=$HOST
SlurmUser=root
AuthType=auth/munge
StateSaveLocation=$WORK/state
SlurmdSpoolDir=$WORK/spool
SlurmctldPidFile=$WORK/slurmctld.pid
SlurmdPidFile=$WORK/slurmd.pid
SlurmctldLogFile=$WORK/log/slurmctld.log
SlurmdLogFile=$WORK/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
MailProg=/bin/true
ReturnToService=2
$NODE State=UNKNOWN
PartitionName=test Nodes=ALL Default=YES MaxTime=INFINITE State=UP
EOF
slurmctld -D -i -f "$SLURM_CONF" >"$WORK/log/slurmctld.out" 2>&1 &
PIDS+=($!)
slurmd -D -f "$SLURM_CONF" >"$WORK/log/slurmd.out" 2>&1 &
PIDS+=($!)
for _ in $(seq 300); do
    [ "$(sinfo -h -o %t 2>/dev/null)" = idle ] && break
    sleep 0.1
done
[ "$(sinfo -h -o %t)" = idle ] || { echo "tests/slurm: the node never became idle" >&2; exit 1; }

cat >"$WORK/plan.toml" <<'EOF'
[run]
duration = 3.0
output_interval = 0.02
[design]
kind = "sobol"
n = 16
seed = 2
[analysis]
bootstrap = 100
[[parameter]]
key = "column.height_initial"
distribution = "uniform"
low = 0.02
high = 0.06
[[parameter]]
key = "drive.drum_speed"
from = 8.0
to = 20.0
EOF

export SLUSHSIM="$BIN"
SBATCH="$ROOT/examples/slurm/study.sbatch"
jid=$(sbatch --parsable --array=0-3 --chdir="$WORK" --output="$WORK/log/shard-%a.out" \
    "$SBATCH" "$WORK/plan.toml" "$WORK/sharded")
mid=$(sbatch --parsable --dependency=afterok:"$jid" --chdir="$WORK" \
    --output="$WORK/log/merge.out" "$SBATCH" merge "$WORK/sharded")
for _ in $(seq 1200); do
    [ -z "$(squeue -h)" ] && break
    sleep 0.2
done
[ -z "$(squeue -h)" ] || { echo "tests/slurm: jobs still queued after 4 min" >&2; squeue >&2; exit 1; }

for k in 0 1 2 3; do
    [ -s "$WORK/sharded/shards/$k-of-4.csv" ] || { echo "tests/slurm: shard $k/4 wrote nothing" >&2; exit 1; }
done
[ -s "$WORK/sharded/study.json" ] || { echo "tests/slurm: merge job $mid wrote no study.json" >&2; cat "$WORK/log/merge.out" >&2; exit 1; }

"$BIN" study "$WORK/plan.toml" --out "$WORK/single" --threads 2 -q --no-figures

# every column but wall_s (no field holds a comma: all runs are ok)
strip() {
    local col
    col=$(head -n 1 "$1" | tr , '\n' | grep -n '^wall_s$' | cut -d: -f1)
    cut -d, -f"1-$((col - 1)),$((col + 1))-" "$1"
}
if ! diff <(strip "$WORK/single/runs.csv") <(strip "$WORK/sharded/runs.csv") >"$WORK/log/diff.txt"; then
    echo "tests/slurm: merged runs.csv differs from the single-process run" >&2
    head -n 20 "$WORK/log/diff.txt" >&2
    exit 1
fi
cmp -s "$WORK/single/sensitivity.csv" "$WORK/sharded/sensitivity.csv" ||
    { echo "tests/slurm: sensitivity.csv differs" >&2; exit 1; }
rows=$(($(wc -l <"$WORK/sharded/runs.csv") - 1))
grep -q "4 shards, $rows design points" "$WORK/log/merge.out"
end=$(date +%s.%N)
printf 'tests/slurm: ok: array job %s (4 tasks) + merge job %s on Slurm %s; %d rows equal to a single-process run (%.1f s)\n' \
    "$jid" "$mid" "$(sinfo -V | cut -d' ' -f2)" "$rows" "$(awk "BEGIN { print $end - $start }")"
rm -rf "$WORK"
