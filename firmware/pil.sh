#!/usr/bin/env bash
# Processor-in-the-loop (issue 32): builds the PIL firmware and the host side,
# runs the scenario with JointController<f32> on an emulated Cortex-M4F (qemu
# mps2-an386) and the rig on the host, and prints one JSON object as its last
# line. Usage: bash firmware/pil.sh [--scenario NAME] [--target thumbv7em]
#              [--no-preview] [other `smartjoint pil` options]
set -euo pipefail
cd "$(dirname "$0")/.."
target=thumbv7em
args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --target) target="$2"; shift 2 ;;
    --target=*) target="${1#--target=}"; shift ;;
    *) args+=("$1"); shift ;;
  esac
done
if [ "$target" != thumbv7em ]; then
  echo "pil.sh: --target $target: only thumbv7em (Cortex-M4F, mps2-an386) is built so far; thumbv6m and riscv32imac are not (their Rust targets cannot be installed on this machine)" >&2
  exit 2
fi
command -v qemu-system-arm >/dev/null 2>&1 || {
  echo "pil.sh: qemu-system-arm is not installed (apt-get install qemu-system-arm)" >&2
  exit 2
}
(cd firmware && cargo build --release --bin pil --quiet)
cargo build --release -p smartjoint-cli --quiet
./target/release/smartjoint pil --elf firmware/target/thumbv7em-none-eabihf/release/pil "${args[@]}" | tr -d '\n'
echo
