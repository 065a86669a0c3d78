#!/usr/bin/env bash
# Linear-solver comparison for the smoothing flows (§1.6): the same noisy mesh smoothed by
# implicit MCF, BLF and NL-SDF with each solver meshproc offers, timing the flow alone
# (meshproc's flow_seconds: no file IO). "auto" is meshproc's default: CHOLMOD for the
# factorised systems and, for BLF/NL-SDF step 2, CG preconditioned by one Cholesky of
# sqrt(lambda)·I − L (SquaredLaplacianSolver); an explicit --solver assembles the normal
# matrix L² + λI (2-ring fill) and factorises or iterates on it.
#   tools/bench/smoothing/solver_bench.sh [--meshes DIR] [--out DIR] [--mesh fandisk|igea|both]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)
meshproc=$root/build/bin/meshproc
meshes=""
out=/tmp/fires-solver-bench
which=both
while (($#)); do
  case "$1" in
    --meshes) meshes=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --mesh) which=$2; shift 2 ;;
    -h|--help) sed -n '2,8p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "solver_bench.sh: unknown option '$1' (try --help)" >&2; exit 2 ;;
  esac
done
if [[ -z "$meshes" ]]; then
  for d in "${FIRES_SHARED_DIR:-}" "$root/../shared" /work/shared; do
    [[ -n "$d" && -d "$d/meshes" ]] && { meshes=$d/meshes; break; }
  done
fi
[[ -d "$meshes" ]] || { echo "solver_bench.sh: no meshes folder (pass --meshes DIR)" >&2; exit 2; }
[[ -x "$meshproc" ]] || { echo "solver_bench.sh: $meshproc is not built (run tools/setup.sh)" >&2; exit 2; }
mkdir -p "$out"
field() { python3 -c "import json,sys; d=json.loads(sys.stdin.read().strip().splitlines()[-1]); print(d['$1'])"; }
echo "machine: $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg) at start"
printf '\n| mesh | method | solver | flow s | max Krylov iterations | normal error ° |\n|---|---|---|---|---|---|\n'
specs=()
[[ $which == both || $which == fandisk ]] && specs+=("fandisk.off -0.6 10")
[[ $which == both || $which == igea ]] && specs+=("igea.ply 0.8 20")
for spec in "${specs[@]}"; do
  read -r file c iters <<<"$spec"
  name=${file%%.*}
  noisy=$out/$name-noisy.ply
  "$meshproc" noise "$meshes/$file" "$noisy" --c1 "$c" --c2 "$c" --seed 1 --binary >/dev/null
  for method in mcf blf nlsdf; do
    for solver in auto ldlt cholmod pcg cg; do
      res=$out/$name-$method-$solver.ply
      if ! j=$("$meshproc" smooth "$noisy" "$res" --method "$method" --iterations "$iters" --solver "$solver" --binary --json 2>"$out/err.log"); then
        printf '| %s | %s | %s | failed: %s | | |\n' "$name" "$method" "$solver" "$(tail -1 "$out/err.log")"
        continue
      fi
      e=$("$meshproc" compare "$meshes/$file" "$res" --json | field normal_error_deg_mean)
      printf '| %s | %s | %s | %.2f | %s | %.2f |\n' "$name" "$method" "$solver" "$(field flow_seconds <<<"$j")" \
        "$(field max_solver_iterations <<<"$j")" "$e"
    done
  done
done
echo "load average at end: $(cut -d' ' -f1-3 /proc/loadavg)"
