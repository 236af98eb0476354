#!/usr/bin/env bash
# Real third-party clients against our emulators on pseudo-terminals:
#   scikit-surgerynditracker (ndicapi) on the TX and the BX path, with a MISSING sensor;
#   pyvisa + pyvisa-py, and PyMeasure's Aim-TTi class (CR LF, V<n>V) on the supply.
# Installs its Python packages from PyPI into a venv it creates (INTEROP_VENV, default
# target/interop-venv). Needs the release binary: cargo build --release.
set -euo pipefail
cd "$(dirname "$0")/.."
venv=${INTEROP_VENV:-target/interop-venv}
bin=target/release/smartjoint
[ -x "$bin" ] || cargo build --release
if [ ! -x "$venv/bin/python" ] || ! "$venv/bin/python" -c "import sksurgerynditracker, pyvisa, pymeasure" 2>/dev/null; then
  python3 -m venv "$venv"
  if ! "$venv/bin/pip" install -q ndicapi==3.7.6 scikit-surgerynditracker==1.0.6 pyvisa==1.16.2 \
       pyvisa-py==0.8.1 pyserial==3.5 pymeasure==0.16.0; then
    echo "SKIPPED: the Python clients could not be installed from PyPI here"
    exit 0
  fi
fi
py="$venv/bin/python"
log=$(mktemp -d)
# `start` runs in a command substitution (a subshell), so the emulators' pids go to a file, not an
# array the subshell would keep to itself: every emulator is stopped on the way out.
cleanup() {
  [ -f "$log/pids" ] && while read -r p; do kill "$p" 2>/dev/null || true; done < "$log/pids"
  rm -rf "$log"
}
trap cleanup EXIT

start() { # name, args… → prints the pty path
  local name=$1; shift
  "$bin" emulate --log "$@" > "$log/$name.path" 2> "$log/$name.rx" &
  echo $! >> "$log/pids"
  for _ in $(seq 50); do [ -s "$log/$name.path" ] && break; sleep 0.1; done
  head -n 1 "$log/$name.path"
}

for path_kind in "TX:AURORA Rev 008" "BX:AURORA Rev 015"; do
  kind=${path_kind%%:*}; tag=${path_kind#*:}
  port=$(start "aurora-$kind" aurora --sensors 3 --bend-deg 20 --missing 0C --freeze-tag "$tag")
  echo "== scikit-surgerynditracker, $kind path ($tag) on $port"
  timeout 120 "$py" interop/aurora_client.py "$port" 20 2
  grep -q "rx $kind:0801" "$log/aurora-$kind.rx" || { echo "FAILED: the client never sent $kind:0801"; exit 1; }
  echo "the client read frames with $kind:0801 ($(grep -c "rx $kind:0801" "$log/aurora-$kind.rx") frames)"
done

port=$(start psu psu --load-ohm 20)
echo "== pyvisa-py and PyMeasure on $port"
timeout 120 "$py" -W ignore interop/psu_client.py "$port" 20
grep -q "rx V1V 12" "$log/psu.rx" || { echo "FAILED: PyMeasure's verify form V1V never arrived"; exit 1; }
echo "PyMeasure sent the verify form: $(grep -m1 'rx V1V' "$log/psu.rx")"
echo "interop: all clients passed"
