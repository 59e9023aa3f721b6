#!/bin/bash
# A slushsim study as a Slurm job array (one task per shard) and a merge job
# that runs when every task has succeeded. Submit from a directory on a
# file system all nodes share:
#
#   jid=$(sbatch --parsable --array=0-3 study.sbatch plan.toml /shared/study)
#   sbatch --dependency=afterok:$jid study.sbatch merge /shared/study
#
# Task K of the array runs the design points with index mod N = K (N = the
# array's task count, from SLURM_ARRAY_TASK_ID/SLURM_ARRAY_TASK_COUNT) into
# /shared/study/shards/K-of-N.csv; no two tasks write the same file. A task
# that is requeued or resubmitted (same command) resumes where it stopped.
# The merge checks that every point is there exactly once and writes
# runs.csv, study.json, sensitivity.csv/.json and the figures.
#
# Set SLUSHSIM to the binary if it is not on the nodes' PATH.
#SBATCH --job-name=slushsim-study
#SBATCH --cpus-per-task=1
#SBATCH --requeue
#SBATCH --output=slushsim-%A_%a.out
set -euo pipefail
SLUSHSIM=${SLUSHSIM:-slushsim}
if [ "${1:-}" = merge ]; then
    exec "$SLUSHSIM" study merge "$2"
fi
exec "$SLUSHSIM" study "$1" --out "$2" --threads "${SLURM_CPUS_PER_TASK:-1}"
