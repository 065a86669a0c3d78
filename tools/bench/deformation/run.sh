#!/usr/bin/env bash
# Deformation benchmark: our methods (build/bin/deformation-bench) against CGAL 5.5
# Surface_mesh_deformation ARAP and SR-ARAP (build/bin/deformation-peer-cgal) in one run, on
# rocker-arm (10k vertices) and bunny (35k): the bottom 10 % fixed, the top 5 % a handle moved by
# 2 % of the height per frame for 20 frames, then held until converged.
#   tools/bench/deformation/run.sh [--meshes DIR] [--out DIR] [--iterations N] [--only MESH]
# --iterations: nonlinear iterations per frame for the fixed-count rows, and CGAL's (default 5).
# Builds both programs first (the CGAL peer is EXCLUDE_FROM_ALL: ~1.5 min of compiler time) and
# installs libcgal-dev with apt-get when it is missing. Prints the table (tools/bench/deformation/
# README.md explains the columns); raw JSON lines go to OUT (default /tmp/fires-deformation-bench).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)
build=$root/build
meshes=""
out=/tmp/fires-deformation-bench
iterations=5
only=""
while (($#)); do
  case "$1" in
    --meshes) meshes=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --iterations) iterations=$2; shift 2 ;;
    --only) only=$2; shift 2 ;;
    -h|--help) sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "run.sh: unknown option '$1' (try --help)" >&2; exit 2 ;;
  esac
done
if [[ -z "$meshes" ]]; then
  for d in "${FIRES_SHARED_DIR:-}" "$root/../shared" /work/shared; do
    [[ -n "$d" && -d "$d/meshes" ]] && { meshes=$d/meshes; break; }
  done
fi
[[ -d "$meshes" ]] || { echo "run.sh: no meshes folder (pass --meshes DIR)" >&2; exit 2; }
[[ -f "$build/CMakeCache.txt" ]] || { echo "run.sh: $build is not configured (run tools/setup.sh)" >&2; exit 2; }
if [[ ! -f /usr/include/CGAL/Surface_mesh_deformation.h ]]; then
  echo "run.sh: installing libcgal-dev (apt-get install -y libcgal-dev) for the CGAL peer" >&2
  sudo=""; [[ $(id -u) -ne 0 ]] && sudo=sudo
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq libcgal-dev >/dev/null
  cmake -S "$root" -B "$build" >/dev/null
fi
echo "run.sh: building deformation-bench and deformation-peer-cgal" >&2
cmake --build "$build" --target deformation-bench deformation-peer-cgal >/dev/null
mkdir -p "$out"
echo "run.sh: load average at start: $(cut -d' ' -f1-3 /proc/loadavg)" >&2
for spec in "rocker-arm.obj z x" "bunny.obj y x"; do
  read -r file axis move <<<"$spec"
  name=${file%.*}
  [[ -n "$only" && "$only" != "$name" ]] && continue
  dir=$out/$name
  mkdir -p "$dir"
  echo "run.sh: $name: our methods" >&2
  "$build/bin/deformation-bench" run "$meshes/$file" --out "$dir" --axis "$axis" --move-axis "$move" \
    --iterations-per-frame "$iterations" > "$dir/ours.jsonl"
  : > "$dir/cgal.jsonl"
  for algo in arap sr-arap; do
    echo "run.sh: $name: CGAL $algo, $iterations iterations per frame" >&2
    line=$("$build/bin/deformation-peer-cgal" "$dir" "$algo" "$iterations" 30)
    result=$(python3 -c 'import json,sys; print(json.loads(sys.argv[1])["result"])' "$line")
    eval_line=$("$build/bin/deformation-bench" evaluate "$dir/rest.off" "$result")
    python3 -c 'import json,sys; a=json.loads(sys.argv[1]); a.update(json.loads(sys.argv[2])); print(json.dumps(a))' \
      "$line" "$eval_line" >> "$dir/cgal.jsonl"
  done
done
echo "run.sh: load average at end: $(cut -d' ' -f1-3 /proc/loadavg)" >&2
python3 "$here/summarise.py" "$out"
