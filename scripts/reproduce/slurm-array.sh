#!/usr/bin/env bash
# A SLURM array job: one task per cell of a sweep's grid (docs/reproduce.md).
#   n=$(build/examples/reproduce --grid scripts/reproduce/paper.grid --out runs --dry-run | grep -c seed-)
#   sbatch --array=0-$((n - 1)) scripts/reproduce/slurm-array.sh scripts/reproduce/paper.grid runs
# Every task runs `reproduce --cell slurm`: the cell SLURM_ARRAY_TASK_ID names, one thread, in
# runs/ on the shared file system. A task that is killed or times out is simply resubmitted
# (the same array index): the cell resumes from its last checkpointed stage. When the array has
# finished, `reproduce --report runs` writes the report.
#SBATCH --job-name=lirf-reproduce
#SBATCH --cpus-per-task=1
#SBATCH --mem=4G              # a guess: check a finished task with sacct -j JOB --format=MaxRSS
#SBATCH --time=06:00:00
#SBATCH --output=slurm-%A_%a.out
set -euo pipefail
grid=${1:?usage: slurm-array.sh GRID_FILE RUNS_DIR}
runs=${2:?usage: slurm-array.sh GRID_FILE RUNS_DIR}
# The build directory: LIRF_BUILD, else build/ in the directory sbatch was run from (SLURM runs
# a copy of this script, so its own path says nothing about the repository).
build=${LIRF_BUILD:-${SLURM_SUBMIT_DIR:-.}/build}
exec "$build/examples/reproduce" --grid "$grid" --out "$runs" --cell slurm
