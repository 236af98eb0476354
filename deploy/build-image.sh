#!/usr/bin/env bash
# Builds the cluster image localhost/smartjoint:latest with podman (or
# buildah's `bud`), from a release build of this checkout: the binary and the
# shared libraries `ldd` lists, on an empty base. Then checks that it runs.
# Usage: bash deploy/build-image.sh [TAG]
set -euo pipefail
cd "$(dirname "$0")/.."
tag=${1:-localhost/smartjoint:latest}
tool=$(command -v podman || command -v buildah || true)
if [ -z "$tool" ]; then
  echo "build-image.sh: needs podman or buildah (apt-get install podman)" >&2
  exit 2
fi
cargo build --release -p smartjoint-cli --quiet
bin=target/release/smartjoint
ctx=$(mktemp -d)
trap 'rm -rf "$ctx"' EXIT
mkdir -p "$ctx/rootfs/usr/local/bin" "$ctx/rootfs/study"
cp "$bin" "$ctx/rootfs/usr/local/bin/smartjoint"
# The loader and every library the binary links, at the paths it looks for them.
ldd "$bin" | awk '/=>/ {print $3} !/=>/ && $1 ~ /^\// {print $1}' | while read -r lib; do
  [ -e "$lib" ] || continue
  mkdir -p "$ctx/rootfs$(dirname "$lib")"
  cp -L "$lib" "$ctx/rootfs$lib"
done
cp deploy/Containerfile "$ctx/Containerfile"
storage=()
# Inside a container (as CI runs) the overlay driver is often unavailable.
[ -n "${CONTAINER_STORAGE_DRIVER:-}" ] && storage=(--storage-driver "$CONTAINER_STORAGE_DRIVER")
if [ "$(basename "$tool")" = buildah ]; then
  "$tool" "${storage[@]}" bud --isolation chroot -t "$tag" "$ctx"
else
  "$tool" "${storage[@]}" build --isolation chroot -t "$tag" "$ctx"
fi
# The image runs: a shard of a small study on a volume, then its merge. Where
# the container runtime may not start containers (inside an unprivileged
# container, crun cannot set its rlimits), the image's own filesystem is
# exported and run under chroot instead: the same binary and libraries.
pod=$(command -v podman || true)
[ -n "$pod" ] || { echo "build-image.sh: $tag built (buildah); not run: no podman"; exit 0; }
vol=$(mktemp -d)
root=$(mktemp -d)
trap 'rm -rf "$ctx" "$vol" "$root"' EXIT
study() {
  "$@" robustness --runs 4 --spread 0.3 --shard 1/2 --threads 1 --out /study >/dev/null
  "$@" robustness --runs 4 --spread 0.3 --shard 2/2 --threads 1 --out /study >/dev/null
  "$@" robustness merge /study/robustness-shard-1-of-2.json /study/robustness-shard-2-of-2.json --out /study >/dev/null
}
if "$pod" "${storage[@]}" run --rm "$tag" --version >/dev/null 2>&1; then
  study "$pod" "${storage[@]}" run --rm -v "$vol:/study" "$tag"
  how="in a container"
else
  cid=$("$pod" "${storage[@]}" create "$tag")
  "$pod" "${storage[@]}" export "$cid" | tar -x -C "$root"
  "$pod" "${storage[@]}" rm "$cid" >/dev/null
  vol="$root/study"
  study chroot "$root" /usr/local/bin/smartjoint
  how="from its exported filesystem under chroot (this machine cannot start containers)"
fi
test -s "$vol/robustness.json"
echo "build-image.sh: $tag built; it ran a sharded study and its merge $how"
