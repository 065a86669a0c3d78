#!/usr/bin/env bash
# Benchmark: meshviz's frame time in the smooth and mean-curvature modes (panels and legend
# drawn) against a bare draw of the very same vertex buffer with no UI — the limit of this
# machine's GL (Mesa's llvmpipe here, headless through EGL) — at 1280x720, on igea (268,686
# triangles) and igea split once (1,074,744 triangles, made by the benchmark); and ray-cast
# picking on the split mesh. Goals: viewer <= 1.3x bare, picking <= 5 ms.
#   tools/bench/render/run.sh [--build DIR] [bench-render options: --frames N --rounds R --picks P --json]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)
build="$root/build"
args=()
while (($#)); do
  case "$1" in
    --build) build=$2; shift 2 ;;
    --build=*) build=${1#*=}; shift ;;
    -h|--help) sed -n '2,8p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) args+=("$1"); shift ;;
  esac
done
shared=${FIRES_SHARED_DIR:-$root/../shared}
[[ -d "$shared/meshes" ]] || shared=/work/shared
if [[ ! -f "$shared/meshes/igea.ply" ]]; then
  echo "run.sh: igea.ply not found under $shared/meshes (set FIRES_SHARED_DIR)" >&2
  exit 2
fi
if [[ ! -f "$build/CMakeCache.txt" ]]; then
  cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
fi
cmake --build "$build" --target bench-render >/dev/null
FIRES_SHARED_DIR=$shared "$build/bin/bench-render" --mesh "$shared/meshes/igea.ply" "${args[@]}"
