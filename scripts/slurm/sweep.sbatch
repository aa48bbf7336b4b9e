#!/bin/bash
# A Slurm array job running one share of a sweep per array task.
#
#   sbatch --array=0-3 scripts/slurm/sweep.sbatch scenarios/sweep_td_k3.toml runs/sweep_td_k3
#   # when all tasks are done:
#   protocell stats runs/sweep_td_k3
#
# Each array task runs the sweep tasks whose index is SLURM_ARRAY_TASK_ID (minus the array's first
# index) modulo SLURM_ARRAY_TASK_COUNT; `protocell sweep` reads both from the environment. A task
# whose output is complete is skipped, so resubmitting the array after a failure or a time-out
# finishes only what is missing (interrupted tasks resume from their journal).
#SBATCH --job-name=protocell-sweep
#SBATCH --cpus-per-task=2
#SBATCH --time=01:00:00
#SBATCH --output=protocell-sweep-%A_%a.out
set -euo pipefail
SWEEP=${1:?usage: sbatch --array=0-N sweep.sbatch SWEEP.toml OUT_DIR}
OUT=${2:?usage: sbatch --array=0-N sweep.sbatch SWEEP.toml OUT_DIR}
PROTOCELL=${PROTOCELL:-protocell}
exec "$PROTOCELL" sweep "$SWEEP" --out "$OUT" --threads "${SLURM_CPUS_PER_TASK:-1}"
