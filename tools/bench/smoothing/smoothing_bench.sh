#!/usr/bin/env bash
# Smoothing benchmark: NL-SDF (meshproc) against MeshLab's "TwoStep Smooth" and "Taubin Smooth"
# on the same noisy fandisk (c1 = c2 = -0.6) and igea (c1 = c2 = 0.8), in one run.
#   tools/bench/smoothing/smoothing_bench.sh [--meshes DIR] [--out DIR] [--seed N] [--repeat N]
# Prints normal error, distance and whole-process wall time per method and the ratios
# NL-SDF / MeshLab. Installs meshlab and xvfb with apt-get when they are missing (docs/architecture.md §8).
# MeshLab runs with its default filter parameters (TwoStep: 3 steps, 60°, 20 normal / 20 fit
# steps; Taubin: lambda 0.5, mu -0.53, 10 steps); NL-SDF with meshproc's defaults, 20 iterations
# on igea as in Table 2.2. Times are the best of --repeat runs (default 3), whole process:
# file read + smoothing + file write (MeshLab's also include xvfb-run's start-up; a load+save
# row without a filter shows that fixed cost). Wall and CPU (user + sys) time are both printed:
# on a shared machine CPU time is the steadier one.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../../.." && pwd)
meshproc=$root/build/bin/meshproc
meshes=""
out=/tmp/fires-smoothing-bench
seed=1
repeat=3
while (($#)); do
  case "$1" in
    --meshes) meshes=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    --repeat) repeat=$2; shift 2 ;;
    -h|--help) sed -n '2,12p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "smoothing_bench.sh: unknown option '$1' (try --help)" >&2; exit 2 ;;
  esac
done
if [[ -z "$meshes" ]]; then
  for d in "${FIRES_SHARED_DIR:-}" "$root/../shared" /work/shared; do
    [[ -n "$d" && -d "$d/meshes" ]] && { meshes=$d/meshes; break; }
  done
fi
[[ -d "$meshes" ]] || { echo "smoothing_bench.sh: no meshes folder (pass --meshes DIR)" >&2; exit 2; }
[[ -x "$meshproc" ]] || { echo "smoothing_bench.sh: $meshproc is not built (run tools/setup.sh)" >&2; exit 2; }

if ! command -v meshlabserver >/dev/null || ! command -v xvfb-run >/dev/null; then
  echo "smoothing_bench.sh: installing meshlab and xvfb (apt-get install -y meshlab xvfb) for the MeshLab peer" >&2
  sudo=""; [[ $(id -u) -ne 0 ]] && sudo=sudo
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq meshlab xvfb >/dev/null
fi
mkdir -p "$out"
cat > "$out/twostep.mlx" <<'X'
<!DOCTYPE FilterScript>
<FilterScript>
 <filter name="TwoStep Smooth">
  <Param type="RichInt" value="3" name="stepSmoothNum"/>
  <Param type="RichFloat" value="60" name="normalThr"/>
  <Param type="RichInt" value="20" name="stepNormalNum"/>
  <Param type="RichInt" value="20" name="stepFitNum"/>
  <Param type="RichBool" value="false" name="Selected"/>
 </filter>
</FilterScript>
X
cat > "$out/taubin.mlx" <<'X'
<!DOCTYPE FilterScript>
<FilterScript>
 <filter name="Taubin Smooth">
  <Param type="RichFloat" value="0.5" name="lambda"/>
  <Param type="RichFloat" value="-0.53" name="mu"/>
  <Param type="RichInt" value="10" name="stepSmoothNum"/>
  <Param type="RichBool" value="false" name="Selected"/>
 </filter>
</FilterScript>
X

# best_time CMD...: runs CMD $repeat times; prints "WALL CPU": the fastest wall time and the
# smallest CPU time (user + sys of the whole process tree, MeshLab's including Xvfb), seconds.
# On a shared machine the CPU time is the steadier measure; both are reported.
best_time() {
  python3 - "$repeat" "$out/last.log" "$@" <<'P' || { echo "smoothing_bench.sh: failed: ${*}" >&2; tail -5 "$out/last.log" >&2; exit 1; }
import os, subprocess, sys, time
repeat, log, cmd = int(sys.argv[1]), sys.argv[2], sys.argv[3:]
best_wall = best_cpu = None
for _ in range(repeat):
    before = os.times()
    t0 = time.monotonic()
    with open(log, "w") as f:
        rc = subprocess.call(cmd, stdout=f, stderr=subprocess.STDOUT)
    wall = time.monotonic() - t0
    after = os.times()
    if rc != 0:
        sys.exit(1)
    cpu = (after.children_user - before.children_user) + (after.children_system - before.children_system)
    best_wall = wall if best_wall is None else min(best_wall, wall)
    best_cpu = cpu if best_cpu is None else min(best_cpu, cpu)
print("%.3f %.3f" % (best_wall, best_cpu))
P
}
field() { python3 -c "import json,sys; print(json.loads(sys.stdin.read().strip().splitlines()[-1])['$1'])"; }

echo "machine: $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg) at start; $(meshlabserver --version 2>/dev/null | head -1 || true)"
printf '\n| mesh | method | normal error ° | mean dist / diag | max dist / diag | ΔV %% vs noisy | wall s | CPU s |\n|---|---|---|---|---|---|---|---|\n'
summary=""
for spec in "fandisk.off -0.6 10" "igea.ply 0.8 20"; do
  read -r file c iters <<<"$spec"
  name=${file%%.*}
  clean=$meshes/$file
  noisy=$out/$name-noisy.ply
  "$meshproc" noise "$clean" "$noisy" --c1 "$c" --c2 "$c" --seed "$seed" --binary --json >/dev/null
  base=$("$meshproc" compare "$clean" "$noisy" --json)
  diag=$(field reference_bbox_diagonal <<<"$base")
  printf '| %s | noisy | %.2f | %.2e | %.2e | 0 | | |\n' "$name" "$(field normal_error_deg_mean <<<"$base")" \
    "$(python3 -c "print($(field distance_mean <<<"$base") / $diag)")" "$(python3 -c "print($(field distance_max <<<"$base") / $diag)")"
  declare -A err=() wall=() cpu=()
  for method in nlsdf twostep taubin; do
    result=$out/$name-$method.ply
    case $method in
      nlsdf) t=$(best_time "$meshproc" smooth "$noisy" "$result" --method nlsdf --iterations "$iters" --binary) ;;
      *) t=$(best_time xvfb-run -a meshlabserver -i "$noisy" -o "$result" -s "$out/$method.mlx") ;;
    esac
    cmp=$("$meshproc" compare "$clean" "$result" --json)
    cin=$("$meshproc" compare "$noisy" "$result" --json)
    err[$method]=$(field normal_error_deg_mean <<<"$cmp")
    read -r wall[$method] cpu[$method] <<<"$t"
    printf '| %s | %s | %.2f | %.2e | %.2e | %+.2e | %.2f | %.2f |\n' "$name" "$method" "${err[$method]}" \
      "$(python3 -c "print($(field distance_mean <<<"$cmp") / $diag)")" "$(python3 -c "print($(field distance_max <<<"$cmp") / $diag)")" \
      "$(field volume_change_pct <<<"$cin")" "${wall[$method]}" "${cpu[$method]}"
  done
  # MeshLab's fixed cost (xvfb-run, start-up, read, write) without a filter, for reading the ratios.
  read -r io_wall io_cpu <<<"$(best_time xvfb-run -a meshlabserver -i "$noisy" -o "$out/$name-meshlab-io.ply")"
  printf '| %s | *MeshLab load+save only* | | | | | %.2f | %.2f |\n' "$name" "$io_wall" "$io_cpu"
  summary+=$(python3 - "$name" "${err[nlsdf]}" "${err[twostep]}" "${err[taubin]}" "${wall[nlsdf]}" "${wall[twostep]}" "${wall[taubin]}" \
    "${cpu[nlsdf]}" "${cpu[twostep]}" "${cpu[taubin]}" <<'P'
import sys
n, en, e2, et, tn, t2, tt, cn, c2, ct = sys.argv[1], *map(float, sys.argv[2:])
print(f"{n}: normal error NL-SDF/TwoStep {en/e2:.2f}, NL-SDF/Taubin {en/et:.2f} ({'better than both' if en < e2 and en < et else 'NOT better than both'}); "
      f"wall time NL-SDF/TwoStep {tn/t2:.2f}x, NL-SDF/Taubin {tn/tt:.2f}x; CPU time NL-SDF/TwoStep {cn/c2:.2f}x, NL-SDF/Taubin {cn/ct:.2f}x")
P
)$'\n'
done
printf '\n%s' "$summary"
echo "load average at end: $(cut -d' ' -f1-3 /proc/loadavg)"
