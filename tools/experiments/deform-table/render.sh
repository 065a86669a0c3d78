#!/usr/bin/env bash
# Renders deform-table's results side by side: for every case one PNG, <case>.png, with the rest
# shape followed by stretch, bend, combined, total-alt, total-gn and laplacian, each a headless
# meshviz snapshot (--snapshot, its free view fitted to that mesh).
#   tools/experiments/deform-table/render.sh [--dir DIR] [--meshviz PATH] [--size WxH]
# DIR: deform-table's --out (default build/experiments/deform-table); PATH: the meshviz binary
# (default build/bin/meshviz). Progress on stderr; exit 2 when DIR or meshviz is missing.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)
dir=$root/build/experiments/deform-table
meshviz=$root/build/bin/meshviz
size=480x360
while (($#)); do
  case "$1" in
    --dir) dir=$2; shift 2 ;;
    --meshviz) meshviz=$2; shift 2 ;;
    --size) size=$2; shift 2 ;;
    -h|--help) sed -n '2,7p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "render.sh: unknown option '$1' (try --help)" >&2; exit 2 ;;
  esac
done
[[ -x "$meshviz" ]] || { echo "render.sh: no meshviz at $meshviz (build it or pass --meshviz PATH)" >&2; exit 2; }
[[ -f "$dir/results.json" ]] || { echo "render.sh: $dir has no deform-table results (run deform-table --out $dir)" >&2; exit 2; }
for case in bumpy-plane cylinder cube; do
  tiles=()
  for method in rest stretch bend combined total-alt total-gn laplacian; do
    ply=$dir/$case-$method.ply
    [[ -f "$ply" ]] || { echo "render.sh: $ply is missing" >&2; exit 2; }
    png=$dir/$case-$method.png
    echo "render.sh: $case $method" >&2
    "$meshviz" "$ply" --mode smooth --snapshot "$png" --size "$size" >/dev/null
    tiles+=("$png")
  done
  python3 "$here/montage.py" "$dir/$case.png" "${tiles[@]}"
  echo "render.sh: wrote $dir/$case.png" >&2
done
