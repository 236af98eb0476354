#!/usr/bin/env bash
# A robustness study as a Slurm job array: one shard per task, then a merge job
# that runs once every task has succeeded.
#
#   RUNS=1000 SPREAD=0.3 OUT=$PWD/study sbatch --array=1-8 deploy/slurm/robustness.sbatch
#
# Each task finds its shard in SLURM_ARRAY_TASK_ID / _MIN / _COUNT (smartjoint
# reads them when --shard is absent) and writes robustness-shard-i-of-n.json
# into $OUT; the first task submits the merge with --dependency=afterok.
#SBATCH --job-name=smartjoint-robustness
#SBATCH --cpus-per-task=2
#SBATCH --time=02:00:00
#SBATCH --output=smartjoint-robustness-%A_%a.out
set -euo pipefail
: "${RUNS:=1000}" "${SPREAD:=0.3}" "${SCENARIO:=sine-0.04}" "${SEED:=1}" "${OUT:=$PWD/out}"
SMARTJOINT=${SMARTJOINT:-smartjoint}
if [ "${SLURM_ARRAY_TASK_ID}" = "${SLURM_ARRAY_TASK_MIN}" ]; then
  sbatch --dependency="afterok:${SLURM_ARRAY_JOB_ID}" --job-name=smartjoint-robustness-merge \
    --output="smartjoint-robustness-merge-%j.out" \
    --wrap="$SMARTJOINT robustness merge $OUT/robustness-shard-*-of-${SLURM_ARRAY_TASK_COUNT}.json --out $OUT"
fi
exec "$SMARTJOINT" robustness --runs "$RUNS" --spread "$SPREAD" --scenario "$SCENARIO" --seed "$SEED" \
  --threads "${SLURM_CPUS_PER_TASK:-1}" --out "$OUT"
