#!/bin/bash
# A Slurm array job running one share of a population's founders per array task.
#
#   JOB=$(sbatch --parsable --array=0-3 scripts/slurm/run.sbatch scenarios/lineage_stats_example.toml runs/big)
#   sbatch --dependency=afterok:$JOB --wrap "protocell merge runs/big"   # joins the shares
#   protocell stats runs/big
#
# Array task I of N runs the founders k with k mod N = I into OUT/task-I-of-N, a complete run
# directory; `protocell run` reads I and N from SLURM_ARRAY_TASK_ID (minus SLURM_ARRAY_TASK_MIN) and
# SLURM_ARRAY_TASK_COUNT. A share that was killed or timed out is finished with
# `protocell run --resume OUT/task-I-of-N`.
#SBATCH --job-name=protocell-run
#SBATCH --cpus-per-task=2
#SBATCH --time=04:00:00
#SBATCH --output=protocell-run-%A_%a.out
set -euo pipefail
SCENARIO=${1:?usage: sbatch --array=0-N run.sbatch SCENARIO.toml OUT_DIR}
OUT=${2:?usage: sbatch --array=0-N run.sbatch SCENARIO.toml OUT_DIR}
PROTOCELL=${PROTOCELL:-protocell}
exec "$PROTOCELL" run "$SCENARIO" --out "$OUT" --threads "${SLURM_CPUS_PER_TASK:-1}" --quiet
