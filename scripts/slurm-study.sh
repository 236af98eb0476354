#!/usr/bin/env bash
# CI: a small robustness study as a 4-task Slurm array plus its dependent merge
# (deploy/slurm/robustness.sbatch), compared with the same study on one machine.
# Needs a running Slurm (scripts/slurm-single-node.sh) and a release build.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=$PWD/target/release/smartjoint
work=$(mktemp -d)
chmod 755 "$work"
export RUNS=8 SPREAD=0.1 SCENARIO=obstacle SEED=3 OUT=$work/cluster SMARTJOINT=$bin
mkdir -p "$OUT"
start=$(date +%s)
(cd "$work" && sbatch --parsable --array=1-4 --cpus-per-task=1 "$OLDPWD/deploy/slurm/robustness.sbatch") >"$work/job"
echo "submitted array job $(cat "$work/job") (4 tasks) and, from its first task, the merge"
for _ in $(seq 1 600); do
  queue=$(squeue -h -o '%i %r' 2>/dev/null || true)
  if [ -s "$OUT/robustness.json" ] && [ -z "$queue" ]; then break; fi
  if [ -z "$queue" ] || grep -q DependencyNeverSatisfied <<<"$queue"; then
    # Everything ended without a merged study, or a shard failed so the merge never runs.
    sleep 2
    [ -s "$OUT/robustness.json" ] && break
    echo "FAILED: a shard failed; the task logs:"; tail -n 5 "$work"/*.out; scancel --state=PENDING || true
    exit 1
  fi
  sleep 1
done
test -s "$OUT/robustness.json" || { echo "FAILED: no merged study"; cat "$work"/*.out 2>/dev/null | tail -n 30; exit 1; }
echo "cluster: 4 shards + merge in $(( $(date +%s) - start )) s wall"
"$bin" robustness --runs "$RUNS" --spread "$SPREAD" --scenario "$SCENARIO" --seed "$SEED" --out "$work/one" >/dev/null 2>&1
if cmp -s "$OUT/robustness.json" "$work/one/robustness.json"; then
  echo "the merged study is byte-identical to the one-machine study ($(stat -c %s "$OUT/robustness.json") bytes)"
else
  echo "FAILED: the merged study differs from the one-machine study"; diff "$OUT/robustness.json" "$work/one/robustness.json" | head; exit 1
fi
rm -rf "$work"
