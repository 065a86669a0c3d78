#!/usr/bin/env bash
# Curve insertion latency: a stroke crossing k faces of grid networks of 10, 100 and 1,000 faces
# (p50 / p99 / max over noisy strokes, each applied through the session and undone). There is no
# peer implementation of polyline-mesh insertion to run beside it; the table reports the p99 at
# 100 faces against the 2 ms goal instead.
#   tools/bench/iss/run.sh [BUILD_DIR] [--trials N]
set -euo pipefail
cd "$(dirname "$0")/../../.."
build=${1:-build}
shift || true
if [[ ! -x "$build/bin/fires-bench-iss" ]]; then
  echo "run.sh: $build/bin/fires-bench-iss is missing; build it: cmake --build $build --target fires-bench-iss" >&2
  exit 2
fi
echo "# $(date -u +%Y-%m-%dT%H:%MZ) $(uname -m), $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
"$build/bin/fires-bench-iss" "$@"
