#!/usr/bin/env bash
# Benchmark: `simplify` against MeshLab's Quadric Edge Collapse Decimation and OpenMesh's
# Decimater on the large rows of Table 2.5 (horse, igea at 99 / 99.9 %), same face count, same
# run; prints whole-process wall/CPU time, peak memory and time / faster-peer ratios.
# Installs meshlab + xvfb with apt-get when missing (says so). Needs a Release build (build/).
#   tools/bench/simplify/run.sh [--repeat N] [--build DIR]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
exec python3 "$here/../../experiments/simplify-table/run.py" --algos ours,meshlab,openmesh \
  --rows horse.ply:99,horse.ply:99.9,igea.ply:99,igea.ply:99.9 --work "$here/../../../build/bench/simplify" "$@"
