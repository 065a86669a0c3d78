#!/usr/bin/env bash
# run-published.sh [BUILD_DIR] [REPEAT] — the "published" part of the reconstruction benchmark:
# PolylineMesh published → SurfaceMesh received through a running fires-reconstructor, for
# networks of 10, 50, 200 and 1,000 faces, V1 (S = 2, 2 Catmull–Clark steps) and V2 (n_MAX = 5,
# 5 outer iterations, 2 Catmull–Clark steps), p50/p99, beside the node's own reconstruction time
# (the difference is messaging: copy, encode, decode, verify). The in-memory part and the
# OpenSubdiv peer are bench-reconstruction. Prints markdown tables; exit 0, 1 on a failed run.
set -euo pipefail
build=${1:-build}
repeat=${2:-20}
here=$(cd "$(dirname "$0")" && pwd)
fires=$build/bin/fires
for b in "$fires" "$build/bin/fires-reconstructor" "$build/bin/bench-reconstruction-published"; do
  [[ -x $b ]] || { echo "run-published.sh: $b is missing (build fires, fires-reconstructor and bench-reconstruction-published)" >&2; exit 2; }
done
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
run() {  # label, extra --set arguments...
  local label=$1
  shift
  echo "run-published.sh: $label ..." >&2
  "$fires" launch "$here/published.yaml" --namespace "bench-recon-$$-$label" --set "bench.repeat=$repeat" \
    --set "bench.label=$label" --set "bench.out=$tmp/$label.md" --set "bench.json=$tmp/$label.json" "$@" \
    >"$tmp/$label.log" 2>&1 || { cat "$tmp/$label.log" >&2; exit 1; }
  cat "$tmp/$label.md"
  echo
}
run v1 --set recon.method=v1 --set recon.refinement_steps=2
run v2 --set recon.method=v2
