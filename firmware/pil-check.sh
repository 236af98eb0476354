#!/usr/bin/env bash
# What CI runs for processor-in-the-loop: sine-0.04 and continuous-interlock with
# and without the preview on the emulated Cortex-M4F; the chip's RMS within 1 %
# of the host JointController<f32>'s, every budget in firmware/README.md held;
# a corrupt, a lost and a late frame each end the run (exit 3, outputs off).
set -euo pipefail
cd "$(dirname "$0")/.."
fail=0
for scenario in sine-0.04 continuous-interlock; do
  for preview in on off; do
    extra=()
    [ "$preview" = off ] && extra=(--no-preview)
    out=$(bash firmware/pil.sh --scenario "$scenario" "${extra[@]}" | tail -1)
    echo "$scenario preview=$preview: $out"
    python3 - "$out" "$preview" firmware/README.md <<'PY' || fail=1
import json, sys
r, preview, readme = json.loads(sys.argv[1]), sys.argv[2], sys.argv[3]
bad = []
if abs(r["rms_error_rad"] - r["host_rms_error_rad"]) > 0.01 * r["host_rms_error_rad"]:
    bad.append(f"RMS {r['rms_error_rad']} vs host {r['host_rms_error_rad']}")
for line in open(readme):
    p = line.split()
    if len(p) == 4 and p[0] == "budget" and p[1] in ("any", f"preview={preview}"):
        if r[p[2]] is None or r[p[2]] > float(p[3]):
            bad.append(f"{p[2]} = {r[p[2]]} over its budget {p[3]}")
if bad:
    print("  FAILED: " + "; ".join(bad))
    sys.exit(1)
print("  within budget")
PY
  done
done
for fault in corrupt:5 lose:7 delay:9; do
  set +e
  msg=$(./target/release/smartjoint pil --elf firmware/target/thumbv7em-none-eabihf/release/pil \
    --scenario sine-0.04 --fault "$fault" --deadline-ms 500 2>&1 >/dev/null)
  code=$?
  set -e
  echo "fault $fault: exit $code: $msg"
  if [ "$code" != 3 ] || ! grep -q "outputs off" <<<"$msg"; then
    echo "  FAILED: a $fault frame must end the run with the outputs off (exit 3)"
    fail=1
  fi
done
exit $fail
