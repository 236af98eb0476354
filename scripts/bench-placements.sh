#!/usr/bin/env bash
# The controller-step benchmark at several stack placements.
#
# One binary, run with address-space randomization off and the environment
# padded by 0, 512, ... bytes, so the stack starts at a different offset
# within its page each time. On the shared x86 machines here our step's
# time moves by up to 2x with that offset alone (4K aliasing between the
# step's stack frame and the controller's state) while the `pid` crate's
# moves by < 10 %; a single criterion run is one placement. Prints one line
# per placement and the median ratio.
#
# Usage: scripts/bench-placements.sh [bench-name-filter]   (default: dismc_f64|pid_crate)
set -euo pipefail
filter="${1:-dismc_f64|pid_crate}"
cd "$(dirname "$0")/.."
cargo bench --bench controller_step --no-run 2>&1 | tail -1
bin=$(ls -t "${CARGO_TARGET_DIR:-target}"/release/deps/controller_step-* | grep -v '\.d$' | head -1)
ratios=()
for pad in 0 512 1024 1536 2048 2560 3072 3584; do
    line=$(PAD=$(head -c "$pad" /dev/zero | tr '\0' x) setarch -R "$bin" --bench "$filter" \
        --warm-up-time 1 --measurement-time 2 2>/dev/null |
        awk '/^controller_step\// {name=$1} /time:/ {printf "%s %s ", name, $(NF-3)}')
    echo "pad $pad: $line"
    ratio=$(echo "$line" | awk '{for (i=1;i<NF;i+=2) t[$i]=$(i+1)} END {
        if (("controller_step/dismc_f64" in t) && ("controller_step/pid_crate_f64" in t))
            printf "%.2f", t["controller_step/dismc_f64"] / t["controller_step/pid_crate_f64"] }')
    [ -n "$ratio" ] && ratios+=("$ratio")
done
if [ "${#ratios[@]}" -gt 0 ]; then
    printf '%s\n' "${ratios[@]}" | sort -n | awk '{r[NR]=$1} END {
        printf "dismc_f64 / pid_crate_f64: min %s, median %s, max %s over %d placements\n",
            r[1], (NR % 2 ? r[(NR+1)/2] : (r[NR/2] + r[NR/2+1]) / 2), r[NR], NR }'
fi
