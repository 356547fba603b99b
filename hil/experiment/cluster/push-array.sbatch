#!/usr/bin/env bash
# Slurm job array for a split push sweep: one array task per line of the jobs file that
#   darwin-experiment push ... --out SWEEP --emit-jobs SWEEP/jobs.txt
# wrote. The paths in the lines are absolute: the build tree, the assets and SWEEP must be on a file
# system every node sees (or the same paths on each node). Submit with as many tasks as lines:
#   sbatch --array=1-$(wc -l < SWEEP/jobs.txt) hil/experiment/cluster/push-array.sbatch SWEEP/jobs.txt
# and when every task is done:
#   darwin-experiment collect SWEEP
#SBATCH --job-name=darwin-push
#SBATCH --cpus-per-task=2
#SBATCH --time=00:30:00
#SBATCH --output=darwin-push-%A_%a.log
set -euo pipefail
jobs_file=${1:?usage: sbatch --array=1-N push-array.sbatch JOBS_FILE}
line=$(sed -n "${SLURM_ARRAY_TASK_ID:?not inside a Slurm array}p" "$jobs_file")
[[ -n "$line" ]] || { echo "push-array: no line ${SLURM_ARRAY_TASK_ID} in $jobs_file" >&2; exit 2; }
# Each line is a complete, shell-quoted darwin-experiment command (one cell, --jobs 1).
eval "$line"
