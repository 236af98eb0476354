#!/usr/bin/env bash
# Runs the study on a cluster: the volume, the sharded Job, then the merge
# once every shard has completed. Needs kubectl and the image of
# deploy/Containerfile in a registry the cluster pulls from.
set -euo pipefail
cd "$(dirname "$0")"
kubectl apply -f study-pvc.yaml
kubectl apply -f robustness-job.yaml
kubectl wait --for=condition=complete --timeout=2h job/smartjoint-robustness
kubectl apply -f merge-job.yaml
kubectl wait --for=condition=complete --timeout=10m job/smartjoint-robustness-merge
